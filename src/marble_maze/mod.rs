//! Case study 1 (Section 4.1): the marble maze, solved by the tree planner with gradient SOLVE.
//!
//! The domain knowledge of the paper's Section 2: a solution bounces off some unknown sequence
//! of obstacles and then reaches the goal. In Pylic terms:
//!
//! - **Events** ([`MazeEvent`]): "hit obstacle `j` at a step `t` in the window
//!   `from <= t <= to`" ([`Hit`]; Listing 2 with the window following the parent's event) and
//!   "reach the goal". A node also *keeps* its parent's hit, so its predicate is a
//!   conjunction. In text, the second child of a run might be
//!   ```text
//!   if_or(filter(input, id == "collision_check" && t >= 61 && t <= 160 && i == 9))
//!     && if_or(filter(input, id == "collision_check" && t >= 0 && t <= 70 && i == 4))
//!   ```
//!   The predicates are built with the runtime's predicate API over the labelled branches
//!   `collision_check` and `goal_reached` of the instrumented `simulate`
//!   (`generated/marble_maze`); a goal may also be given as text ([`Goal::parse`], checked
//!   against the simulator's schema).
//! - **Robustness** ([`MazeDomain`] as a `DifferentiableDomain`): the instrumented simulator
//!   traced with a tape of the solver's scalar; with dual numbers, gradient SOLVE
//!   differentiates through the simulator.
//! - **GROW** ([`MazeDomain`]'s `grow`): trace the solved node's theta, see which obstacles
//!   were hit up to its event, and offer "reach the goal" and "hit `j`" for every obstacle not
//!   hit yet, in index order (the paper's GROW, [`GrowOptions::default`]).
//! - **CHOOSE**: the first unexplored node in depth-first order (`DepthFirst`).
//! - **SOLVE** ([`MazeSolver`]): Adam gradient ascent on the robustness (Algorithm 2) over the
//!   thrusts from the kept hit's window on (`Domain::free`), so every earlier event is kept
//!   exactly, starting from the parent's theta ([`Tail::Keep`]); a hit is solved in stages of
//!   growing windows, which finds early contacts.
//! - **Progress**: the fraction of the route (arc length along the waypoint polyline,
//!   [`Route`]) that the committed part of the run, up to the node's event, has covered: a
//!   measurement (the paper's "fraction of the task solved"), not something the planner uses.
//!
//! That is the default, method `pylic`. The named variant `pylic-guided`
//! ([`PlanConfig::guided`]) also knows the corridor route, the waypoints the baselines get:
//! GROW ranks the walls along it ([`rank::Ranker`]: walls the marble must bounce off to turn
//! first, by where along the route the contact would be) and keeps the best 4, puts the goal
//! first only once it is a few cells ahead, offers a wall again after another one, and gives
//! no children to nodes behind schedule or that sent the marble back; SOLVE starts a new
//! window's thrusts from a route-steering guess ([`steer::Steer`]). Settings may be tuned on
//! benchmark mazes 1 to 8 only; the held-out mazes (`marble_maze::HELDOUT_SEEDS`) are never
//! tuned on.
//!
//! [`plan()`] runs it; [`svg`] draws a run; [`mpc`] is the CEM-MPC baseline on the plain
//! simulator, [`sac`] the SAC baseline on the same environment.

pub mod domain;
pub mod event;
pub mod goal;
pub mod mpc;
pub mod plan;
pub mod rank;
pub mod route;
pub mod run;
pub mod sac;
pub mod solver;
pub mod steer;
pub mod svg;

pub use domain::{GoalOrder, GrowOptions, MazeDomain};
pub use event::{Hit, MazeEvent};
pub use goal::{Goal, GoalError};
pub use plan::{METHODS, PlanConfig, plan, plan_counting, start_theta};
pub use route::Route;
pub use run::Run;
pub use solver::{MazeSolver, SolveOptions, Tail};
