//! Password locomotion (Section 4.2 of the paper) as a Pylic planning problem, on a 2-D
//! rapier2d rover instead of the paper's 3-D Mujoco walker.
//!
//! The simulator is `sims/password_locomotion` (rapier2d, top down, no gravity), instrumented
//! into `generated/password_locomotion`. A rover (a disc towing a trailer through a revolute
//! joint) is pushed by a bounded planar force, piecewise constant over 24 segments of 0.5 s
//! (`theta`: 48 numbers in `[-1, 1]`; 720 steps of 1/60 s); three buttons lie on the floor; the target is walled in
//! until the last presses equal the password, which the planner is not given. **This replaces
//! the paper's walker, whose actions are joint torques**: the planning problem (which buttons,
//! in which order, then the target) is the paper's, the locomotion is much simpler.
//!
//! The domain knowledge, in the paper's terms:
//!
//! - **Meaningful events** ([`PasswordEvent`]): "press button `j` next, after the current
//!   events", `if_or(filter(input, id == "button_press" && i == j && t > s &&
//!   t <= s + window && n == m))` with `s` the step of the parent's press and `m` the presses
//!   so far ([`press_predicate`]), and "reach the target" ([`goal_predicate`]).
//! - **GROW** traces the solved node's theta, reads the presses and the walls' opening off the
//!   trace, and returns a press event for every button not pressed yet, plus the goal once the
//!   walls are open ([`PasswordDomain`]).
//! - **CHOOSE** is depth-first first-unsolved ([`pylic::plan::DepthFirst`]); once no node is
//!   unexplored, failed nodes are tried again with new seeds, up to three attempts each
//!   ([`DepthFirstRetry`]), instead of stopping.
//! - **SOLVE** is CMA-ES ([`pylic::solve::Cmaes`]) on the action segments after the parent's
//!   press ([`solver`]).
//! - **Progress** is the correct password prefix entered over `len + 1`, and 1 at the goal.
//!
//! [`plan`] puts them together; [`svg`] draws a run. [`mpc`] is the paper's CEM-MPC baseline
//! (given the password as waypoints) on the plain simulator.

mod domain;
mod event;
pub mod mpc;
mod planner;
pub mod svg;

pub use domain::{GrowOptions, Observation, PasswordDomain};
pub use event::{
    BUTTON_PRESS, GOAL_REACHED, NEW_PRESS, PASSWORD_ENTERED, PasswordEvent, goal_predicate,
    press_predicate,
};
pub use planner::{ChooseSettings, DepthFirstRetry, PlanSettings, SolveSettings, plan, solver};
