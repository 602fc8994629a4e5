//! Every benchmark maze can be solved within the horizon by a run that bounces off walls.
//!
//! The search is the one of `examples/under_actuation.rs`: a waypoint-chasing controller
//! refined by seeded local search. A solution found here proves the maze solvable; the planner
//! is expected to find its own.
#[allow(unused_extern_crates)]
extern crate marble_maze_traced as marble_maze; // added by pylic-transpiler: the copy's library is renamed

#[path = "../examples/support/route_search.rs"]
mod route_search;

use marble_maze::{BENCHMARK_SEEDS, Maze, simulate};

#[test]
fn every_benchmark_maze_is_solvable_by_bouncing() {
    for seed in BENCHMARK_SEEDS {
        let maze = Maze::generate(seed);
        let found = route_search::search(&maze, false, 2000, seed);
        let t = found
            .reached_at
            .unwrap_or_else(|| panic!("seed {seed}: no solution found"));
        assert!(t < maze.horizon);
        assert!(
            found.contacts > 0,
            "seed {seed}: solved without touching a wall"
        );
        assert!(simulate(&maze, &found.theta).reached);
        assert!(found.theta.iter().all(|x| x.abs() <= 1.0));
    }
}
