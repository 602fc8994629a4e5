//! Properties of the generated mazes and of the benchmark set.
#[allow(unused_extern_crates)]
extern crate marble_maze_traced as marble_maze; // added by pylic-transpiler: the copy's library is renamed

use marble_maze::{BENCHMARK_SEEDS, HELDOUT_SEEDS, Maze, MazeConfig, trajectory};

#[test]
fn generation_is_deterministic() {
    for seed in [0, 1, 17, u64::MAX] {
        assert_eq!(Maze::generate(seed), Maze::generate(seed));
    }
    assert_ne!(Maze::generate(1).obstacles, Maze::generate(2).obstacles);
}

#[test]
fn generated_mazes_are_connected_perfect_mazes() {
    for seed in (0..200).chain(BENCHMARK_SEEDS).chain(HELDOUT_SEEDS) {
        let maze = Maze::generate(seed);
        let grid = &maze.grid;
        assert_eq!(
            grid.reachable_count(maze.start_cell),
            grid.len(),
            "seed {seed}"
        );
        assert_eq!(grid.open_count(), grid.len() - 1, "seed {seed}: not a tree");
    }
}

#[test]
fn wall_boxes_match_the_grid() {
    for seed in BENCHMARK_SEEDS.into_iter().chain(HELDOUT_SEEDS) {
        let maze = Maze::generate(seed);
        let grid = &maze.grid;
        let blocked = |p: [f64; 2]| maze.obstacles.iter().any(|o| o.contains(p));
        for k in 0..grid.len() {
            let cell = grid.cell(k);
            let c = maze.cell_center(cell);
            assert!(
                !blocked(c),
                "seed {seed}: centre of {cell:?} is inside a wall"
            );
            for n in grid.neighbours(cell) {
                let m = maze.cell_center(n);
                let mid = [0.5 * (c[0] + m[0]), 0.5 * (c[1] + m[1])];
                assert_eq!(
                    blocked(mid),
                    !grid.is_open(cell, n),
                    "seed {seed}: {cell:?}-{n:?}"
                );
            }
        }
        let (lo, hi) = maze.bounds();
        let h = 0.5 * maze.wall_thickness + 1e-12;
        for o in &maze.obstacles {
            assert!(o.min()[0] >= lo[0] - h && o.min()[1] >= lo[1] - h);
            assert!(o.max()[0] <= hi[0] + h && o.max()[1] <= hi[1] + h);
        }
    }
}

#[test]
fn benchmark_goals_are_at_the_same_corridor_distance() {
    for seed in BENCHMARK_SEEDS.into_iter().chain(HELDOUT_SEEDS) {
        let maze = Maze::generate(seed);
        let path = maze.cell_path();
        let moves = MazeConfig::default().goal_moves;
        assert_eq!(path.len(), moves + 1, "seed {seed}");
        assert_eq!(maze.waypoints().len(), path.len());
        assert!((maze.path_length() - moves as f64 * maze.cell_size).abs() < 1e-12);
        assert_eq!(maze.theta_len(), 2 * maze.horizon);
    }
}

#[test]
fn benchmark_goals_are_not_in_line_of_sight() {
    for seed in BENCHMARK_SEEDS.into_iter().chain(HELDOUT_SEEDS) {
        let maze = Maze::generate(seed);
        let (a, b) = (maze.start, maze.goal);
        let hit = maze.obstacles.iter().any(|o| o.intersects_segment(a, b));
        assert!(
            hit,
            "seed {seed}: the straight segment from start to goal is free"
        );
        assert!(maze.straight_line_blocked());
    }
}

#[test]
fn thrusting_straight_at_the_goal_fails_on_every_benchmark_maze() {
    for seed in BENCHMARK_SEEDS.into_iter().chain(HELDOUT_SEEDS) {
        let maze = Maze::generate(seed);
        let d = [maze.goal[0] - maze.start[0], maze.goal[1] - maze.start[1]];
        let n = d[0].hypot(d[1]);
        for gain in [0.25, 0.5, 1.0, 10.0] {
            let theta: Vec<f64> = (0..maze.theta_len()).map(|k| gain * d[k % 2] / n).collect();
            let run = trajectory(&maze, &theta);
            assert_eq!(run.goal_reached_at, None, "seed {seed}, gain {gain}");
        }
    }
}

#[test]
fn default_case_is_a_benchmark_maze() {
    let maze = Maze::default_case();
    assert!(BENCHMARK_SEEDS.contains(&maze.seed));
    assert_eq!(maze, Maze::generate(maze.seed));
}

/// Whether `seed`'s maze has the properties (a) to (c) of [`BENCHMARK_SEEDS`]: a wall across
/// the straight segment from start to goal, not solved by thrusting straight at the goal, the
/// goal at exactly `goal_moves` moves.
fn qualifies(seed: u64) -> bool {
    let maze = Maze::generate(seed);
    let (a, b) = (maze.start, maze.goal);
    let blocked = maze.obstacles.iter().any(|o| o.intersects_segment(a, b));
    let d = [b[0] - a[0], b[1] - a[1]];
    let n = d[0].hypot(d[1]);
    let straight_fails = [0.25, 0.5, 1.0, 10.0].iter().all(|gain| {
        let theta: Vec<f64> = (0..maze.theta_len()).map(|k| gain * d[k % 2] / n).collect();
        trajectory(&maze, &theta).goal_reached_at.is_none()
    });
    let moves = maze.cell_path().len() == MazeConfig::default().goal_moves + 1;
    blocked && straight_fails && moves
}

#[test]
fn benchmark_and_heldout_sets_are_the_first_qualifying_seeds_from_1_and_101() {
    let first = |from: u64| -> Vec<u64> { (from..).filter(|&s| qualifies(s)).take(25).collect() };
    assert_eq!(first(1), BENCHMARK_SEEDS.to_vec());
    assert_eq!(first(101), HELDOUT_SEEDS.to_vec());
    assert!(BENCHMARK_SEEDS.iter().all(|s| !HELDOUT_SEEDS.contains(s)));
}
