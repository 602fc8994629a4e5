//! The marble run (Section 4.3 of the paper) as a Pylic planning problem.
//!
//! The simulator is `sims/marble_run` (rapier2d), instrumented into `generated/marble_run`.
//! The domain knowledge, in the paper's terms:
//!
//! - **Meaningful events** ([`RunEvent`]): "the marble collides with box `j`", the trace
//!   predicate `if_or(filter(input, id == "box_hit" && b == j))` over the labelled collision
//!   test of the simulator ([`hit_predicate`]). The goal is their conjunction over all boxes
//!   ([`all_boxes_predicate`]).
//! - **GROW** traces the node's theta, finds the first row with a box that was not hit, and
//!   returns one event per such box of that row ([`MarbleRun`]); the `pylic-guided` variant
//!   gives each a deadline ([`GUIDED_SLACK`]), which the paper's GROW does not have.
//! - **CHOOSE** is the paper's score: boxes hit so far in the node divided by the times it was
//!   selected, highest first ([`pylic::plan::Score`] with [`MarbleRun::hits_so_far`]).
//! - **SOLVE** is CMA-ES on the one platform the next hit places, inside the scene
//!   ([`RunSolver`]).
//!
//! [`plan`] puts them together; [`baseline`] is the paper's comparison, plain CMA-ES on the
//! whole theta; [`mpc`] the CEM-MPC baseline over the platform placements; [`svg`] draws a
//! run.

pub mod baseline;
mod domain;
mod event;
pub mod mpc;
mod planner;
mod solver;
pub mod svg;

pub use domain::{GUIDED_SLACK, MarbleRun, Observation, hits_in_trace};
pub use event::{BOX_HIT_ID, RunEvent, all_boxes_predicate, hit_predicate};
pub use planner::{PlanSettings, plan};
pub use solver::{RunSolver, SolveSettings};
