//! Behaviour of the simulator: determinism, bounces, no tunnelling through walls.
#[allow(unused_extern_crates)]
extern crate marble_maze_traced as marble_maze; // added by pylic-transpiler: the copy's library is renamed

use marble_maze::{
    BENCHMARK_SEEDS, Maze, SplitMix64, State, clip, get_distance, simulate, step_coll, trajectory,
};
use proptest::prelude::*;

/// Largest penetration into any wall (positive = inside) over a whole run.
fn max_penetration(maze: &Maze, theta: &[f64]) -> f64 {
    trajectory(maze, theta)
        .states
        .iter()
        .flat_map(|s| maze.obstacles.iter().map(move |o| -get_distance(s, o)))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Checks that the marble only moves between cells through open passages and stays inside.
fn assert_no_tunnelling(maze: &Maze, theta: &[f64]) {
    let run = trajectory(maze, theta);
    let cells: Vec<_> = run
        .positions()
        .into_iter()
        .map(|p| maze.cell_of(p).expect("the marble left the maze"))
        .collect();
    for w in cells.windows(2) {
        assert!(
            w[0] == w[1] || maze.grid.is_open(w[0], w[1]),
            "moved from {:?} to {:?} through a wall",
            w[0],
            w[1]
        );
    }
}

fn random_theta(maze: &Maze, seed: u64, scale: f64) -> Vec<f64> {
    let mut rng = SplitMix64::new(seed);
    (0..maze.theta_len())
        .map(|_| rng.uniform(-scale, scale))
        .collect()
}

#[test]
fn simulation_is_deterministic() {
    let maze = Maze::default_case();
    let theta = random_theta(&maze, 5, 1.0);
    let a = simulate(&maze, &theta);
    let b = simulate(&maze, &theta);
    assert_eq!(a, b);
    assert_eq!(a.pos.x.to_bits(), b.pos.x.to_bits());
    assert_eq!(trajectory(&maze, &theta), trajectory(&maze, &theta));
}

#[test]
fn trajectory_agrees_with_simulate() {
    for seed in BENCHMARK_SEEDS {
        let maze = Maze::generate(seed);
        let theta = random_theta(&maze, seed, 1.2);
        let run = trajectory(&maze, &theta);
        assert_eq!(run.states.len(), maze.horizon + 1);
        assert_eq!(*run.final_state(), simulate(&maze, &theta));
        assert_eq!(run.states[0], State::initial(&maze));
        assert_eq!(run.final_state().reached, run.goal_reached_at.is_some());
    }
}

#[test]
fn zero_thrust_keeps_the_marble_at_rest_inside() {
    for seed in BENCHMARK_SEEDS {
        let maze = Maze::generate(seed);
        let theta = vec![0.0; maze.theta_len()];
        let run = trajectory(&maze, &theta);
        assert!(run.collisions.is_empty());
        for s in &run.states {
            assert_eq!([s.pos.x, s.pos.y], maze.start);
            assert_eq!(maze.cell_of([s.pos.x, s.pos.y]), Some(maze.start_cell));
        }
    }
}

#[test]
fn clip_bounds_each_axis() {
    assert_eq!(clip(3.0, -7.0), nalgebra::Vector2::new(1.0, -1.0));
    assert_eq!(clip(0.25, -0.5), nalgebra::Vector2::new(0.25, -0.5));
    assert_eq!(clip(f64::MAX, f64::MIN), nalgebra::Vector2::new(1.0, -1.0));
}

#[test]
fn thrust_into_a_wall_bounces() {
    // The start cell's west side is the outer wall; push west until the marble hits it.
    let maze = Maze::default_case();
    let mut theta = vec![0.0; maze.theta_len()];
    for t in 0..maze.horizon {
        theta[2 * t] = -1.0;
    }
    let run = trajectory(&maze, &theta);
    let (t, i) = run.collisions[0];
    let before = run.states[t].vel.x;
    let after = run.states[t + 1].vel.x;
    assert!(
        before < 0.0 && after > 0.0,
        "no bounce: {before} -> {after}"
    );
    // After the free step the velocity is reflected and scaled by the restitution.
    let free = before + (-maze.max_thrust - maze.drag * before) * maze.dt;
    assert!((after + maze.restitution * free).abs() < 1e-12);
    // It is the wall along x = 0, and the marble ends touching it.
    let wall = &maze.obstacles[i];
    assert!(wall.center[0].abs() < 1e-12 && wall.half_extents[1] > wall.half_extents[0]);
    let s = &run.states[t + 1];
    assert!(get_distance(s, wall).abs() < 1e-12);
    // It keeps bouncing against the wall, never passing it.
    assert!(run.collisions.iter().all(|&(_, j)| j == i));
    assert!(
        run.states
            .iter()
            .all(|s| s.pos.x >= wall.max()[0] + maze.radius - 1e-9)
    );
}

#[test]
fn step_coll_leaves_separating_marbles_alone() {
    let maze = Maze::default_case();
    let mut s = State::<f64>::initial(&maze);
    // Touching the west wall by 0.01 while moving away from it: pushed out, velocity kept.
    s.pos.x = 0.5 * maze.wall_thickness + maze.radius - 0.01;
    s.vel.x = 0.3;
    let i = (0..maze.obstacles.len())
        .find(|&i| get_distance(&s, &maze.obstacles[i]) < 0.0)
        .expect("touching a wall");
    let out = step_coll(&maze, &s, i);
    assert_eq!(out.vel, s.vel);
    assert!(get_distance(&out, &maze.obstacles[i]).abs() < 1e-12);
}

#[test]
#[should_panic(expected = "theta must hold")]
fn wrong_theta_length_panics_clearly() {
    let maze = Maze::default_case();
    simulate(&maze, &[0.0; 3]);
}

#[test]
fn aggressive_random_thrusts_never_tunnel() {
    for seed in BENCHMARK_SEEDS {
        let maze = Maze::generate(seed);
        for k in 0..20 {
            let theta = random_theta(&maze, 1000 * seed + k, 3.0);
            assert_no_tunnelling(&maze, &theta);
            assert!(max_penetration(&maze, &theta) < 1e-9);
        }
    }
}

/// Thrust held constant over random stretches: builds the highest speeds.
fn held_thrusts(horizon: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec((1usize..60, -1.5f64..1.5, -1.5f64..1.5), 1..20).prop_map(move |segs| {
        let mut theta = Vec::with_capacity(2 * horizon);
        for (len, x, y) in segs.iter().cycle() {
            for _ in 0..*len {
                theta.extend([*x, *y]);
            }
            if theta.len() >= 2 * horizon {
                break;
            }
        }
        theta.truncate(2 * horizon);
        theta
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn marble_never_ends_inside_a_wall(
        seed in prop::sample::select(BENCHMARK_SEEDS.to_vec()),
        theta in prop::collection::vec(-2.0f64..2.0, 400),
    ) {
        let maze = Maze::generate(seed);
        prop_assume!(theta.len() == maze.theta_len());
        prop_assert!(max_penetration(&maze, &theta) < 1e-9);
        assert_no_tunnelling(&maze, &theta);
    }

    #[test]
    fn held_thrusts_never_tunnel(
        seed in prop::sample::select(BENCHMARK_SEEDS.to_vec()),
        theta in held_thrusts(200),
    ) {
        let maze = Maze::generate(seed);
        prop_assume!(theta.len() == maze.theta_len());
        prop_assert!(max_penetration(&maze, &theta) < 1e-9);
        assert_no_tunnelling(&maze, &theta);
    }

    #[test]
    fn any_finite_theta_is_accepted(
        theta in prop::collection::vec(prop::num::f64::NORMAL | prop::num::f64::ZERO, 400),
    ) {
        let maze = Maze::default_case();
        let end = simulate(&maze, &theta);
        prop_assert!(end.pos.x.is_finite() && end.pos.y.is_finite());
    }
}
