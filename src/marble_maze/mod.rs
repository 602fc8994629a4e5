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
//!   were hit up to its event, and offer "hit `j`" for the obstacles not just hit plus "reach
//!   the goal", ranked along the maze's corridor route ([`rank::Ranker`]): walls the marble
//!   must bounce off to turn first, by where along the route the contact would be; the goal
//!   first once it is a few cells ahead. Nodes that are behind schedule or that sent the
//!   marble back get no children.
//! - **CHOOSE**: the first unexplored node in depth-first order (`DepthFirst`).
//! - **SOLVE** ([`MazeSolver`]): Adam gradient ascent on the robustness (Algorithm 2) over the
//!   thrusts from the kept hit's window on (`Domain::free`), so every earlier event is kept
//!   exactly; a hit is solved in stages of growing windows, which finds early contacts, and
//!   its new thrusts start from a route-steering guess ([`steer::Steer`]).
//! - **Progress**: the fraction of the route (arc length along the waypoint polyline,
//!   [`Route`]) that the committed part of the run, up to the node's event, has covered.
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

pub use domain::{GrowOptions, MazeDomain};
pub use event::{Hit, MazeEvent};
pub use goal::{Goal, GoalError};
pub use plan::{PlanConfig, plan, start_theta};
pub use route::Route;
pub use run::Run;
pub use solver::{MazeSolver, SolveOptions, Tail};
