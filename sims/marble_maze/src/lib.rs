//! Marble maze simulator (Section 2 and Listing 1 of the Pylic paper).
//!
//! Plain Rust; knows nothing of tracing.

pub mod geometry;
pub mod grid;
pub mod maze;
pub mod physics;
pub mod rng;
pub mod sim;

pub use geometry::Obstacle;
pub use grid::{Cell, Grid};
pub use maze::{BENCHMARK_SEEDS, DEFAULT_SEED, Maze, MazeConfig};
pub use physics::{State, clip, get_distance, goal_distance, step_coll, step_nocoll};
pub use rng::SplitMix64;
pub use sim::{Trajectory, simulate, trajectory};
