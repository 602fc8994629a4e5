//! Marble maze simulator: the motivating example (Section 2, Listing 1) and first case study
//! (Section 4.1) of the Pylic paper.
//!
//! A marble (a disc) is pushed by a bounded thrust through a maze of axis-aligned wall boxes
//! from a start cell to a goal cell. This crate is a plain simulator and knows nothing of
//! tracing: the transpiler copies `src/` and instruments it, and the copy must behave the same.
//!
//! ```
//! use marble_maze::{Maze, simulate, trajectory};
//!
//! let maze = Maze::default_case();
//! let theta = vec![0.5; maze.theta_len()]; // [x0, y0, x1, y1, ...], clipped to [-1, 1]
//! let end = simulate(&maze, &theta);
//! let run = trajectory(&maze, &theta);
//! assert_eq!(&end, run.final_state());
//! println!("contacts (t, obstacle): {:?}", run.collisions);
//! ```
//!
//! # Layout
//! - [`sim`]: [`simulate`], Listing 1 literally, with its two labelled branches
//!   `collision_check` (`v < 0`, `v` the marble's signed distance to obstacle `i` at step `t`)
//!   and `goal_reached` (`g < goal_radius`); and [`trajectory`], the same loop recording every
//!   state and contact for plots.
//! - [`physics`]: [`State`], [`clip`], [`step_nocoll`], [`get_distance`], [`step_coll`],
//!   [`goal_distance`].
//! - [`geometry`]: [`Obstacle`] boxes and the disc-to-box signed distance.
//! - [`maze`]: [`Maze`], [`MazeConfig`], the generator, [`BENCHMARK_SEEDS`] and
//!   [`HELDOUT_SEEDS`].
//! - [`grid`]: cells and passages, depth-first carving, corridor paths.
//! - [`rng`]: [`SplitMix64`], so that a seed gives the same maze forever.
//!
//! Everything numeric is generic over `S: nalgebra::RealField + Copy`, so the same code runs on
//! `f64` and on num-dual's `Dual64` / `DualSVec64<N>`. Square roots are only taken of strictly
//! positive numbers where the marble goes (the corner region of a box, a non-zero goal
//! distance), so derivatives are finite. Runs are deterministic: no clocks, no global state.
//!
//! # Physics
//! Each step (semi-implicit Euler), with the action `a = clip(theta[2t], theta[2t+1])`:
//! `vel += (max_thrust * a - drag * vel) * dt`, `pos += vel * dt`; then, for every obstacle `i`
//! in index order whose signed distance is negative, [`step_coll`] pushes the marble out along
//! the contact normal and, if it is moving into the wall, reflects the normal velocity
//! component scaled by the restitution.
//!
//! # The numbers, and why they make the task under-actuated
//! Defaults ([`MazeConfig::default`]): a 5 x 5 grid of cells of side `c = 1.5`, walls
//! `w = 0.3` thick, marble radius `r = 0.25`; `dt = 0.06`, `T = 200` steps, so the time budget
//! is `T dt = 12 s`; thrust `F = 0.8` per axis, drag `k = 0.05 /s`, restitution `e = 0.85`; the
//! goal is the cell 12 moves from the start along the corridors, with radius 0.5 (the free
//! half-width of a cell is 0.6).
//!
//! - *Required speed.* The corridor route through cell centres is `L = 12 c = 18` long, so the
//!   marble must average `v_req = L / (T dt) = 1.5` per second, starting from rest.
//! - *Turning without walls.* The largest acceleration thrust can give is `sqrt(2) F = 1.13`
//!   (diagonal action). Turning on a circle of radius `R` at speed `v` needs `v^2 / R` of it,
//!   so at `v_req` the tightest turn has `R = v_req^2 / (sqrt(2) F) = 2.0`. But a corridor is
//!   only `c - w = 1.2` wide (2.4 marble diameters) and the marble centre has a lateral band of
//!   `c - w - 2r = 0.7`; a U-turn around a wall end allows `R` of at most about
//!   `0.7 + (w + 2r) / 2 = 1.1`, a 90-degree turn between one-cell corridors about the same.
//!   At `R = 1.1` the contact-free speed limit is `sqrt(1.13 * 1.1) = 1.1 < v_req`, so a marble
//!   that never touches a wall must brake below the average speed it needs at nearly every one
//!   of the route's turns and accelerate again, with a thrust that is small: changing the
//!   velocity by `1.5` takes `1.9 s` of full thrust.
//! - *Turning with walls.* A bounce reverses the normal velocity within one step: at a normal
//!   speed of 1.5 it changes the velocity by `(1 + e) 1.5 = 2.8`, which thrust alone needs
//!   `3.5 s` for. So the fast way through the maze is to let the walls make the turns.
//! - *Drag is mild* (time constant `1 / k = 20 s` beyond the budget), so speed built up is kept,
//!   and terminal speed `F / k = 16` is never approached inside the maze.
//! - *Measured* (when these constants were chosen) with
//!   `cargo run --release -p marble-maze --example under_actuation`: on every benchmark maze a
//!   run with wall contacts reaches the goal in 7.8 to 11.0 s (within the 12 s budget; 6 to 16
//!   contacts on the way), while the same search restricted to contact-free runs needs 13.9 to
//!   16.5 s (13.5 to 16.3 s with 20000 search steps instead of 4000). The solvability half is
//!   pinned by the test `tests/solvable.rs`; the contact-free half is evidence from a local
//!   search, not a proof.
//! - *Direct optimisation fails.* `cargo run --release -p marble-maze --example
//!   direct_optimisation` runs gradient descent on the final goal distance (Section 2's naive
//!   approach); it typically ends pressed against a wall that separates the marble from the
//!   goal.
//! - *No tunnelling.* A step can only jump through a wall if it moves the marble more than
//!   `r + w / 2 = 0.4`, i.e. at a speed above 6.7; the fastest solutions move at about 3.9, and
//!   property tests with aggressive random thrusts check that the marble only changes cells
//!   through open passages.

#![warn(missing_docs)]

pub mod geometry;
pub mod grid;
pub mod maze;
pub mod physics;
pub mod rng;
pub mod sim;

pub use geometry::Obstacle;
pub use grid::{Cell, Grid};
pub use maze::{BENCHMARK_SEEDS, DEFAULT_SEED, HELDOUT_SEEDS, Maze, MazeConfig};
pub use physics::{State, clip, get_distance, goal_distance, step_coll, step_nocoll};
pub use rng::SplitMix64;
pub use sim::{Trajectory, simulate, trajectory};
