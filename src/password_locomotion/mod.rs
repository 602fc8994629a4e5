//! Password locomotion (Section 4.2 of the paper) as a Pylic planning problem, on a 3-D
//! four-legged robot in rapier3d (the paper's is a MuJoCo robot of rigid bodies and joints).
//!
//! The simulator is `sims/password_locomotion`, instrumented into
//! `generated/password_locomotion`. A torso and four two-link legs (eight revolute joints,
//! driven by torques alone, under gravity, with ground friction) walk by a periodic trot
//! whose translation `(u, v)` (leg strides `(u, v, -u, -v)`) is constant over 24 segments
//! of 1 s (`theta`: 48 numbers in `[-1, 1]`, two per segment; 1200 steps of 1/50 s; see
//! `password_locomotion::gait`); three
//! buttons lie on the ground, pressed when the torso comes over them; the target is walled in
//! until the last presses equal the password, which the planner is not given. The physics is
//! a black box to the planner: it reads only the records of the high-level button and wall
//! code.
//!
//! The domain knowledge, in the paper's terms:
//!
//! - **Meaningful events** ([`PasswordEvent`]): "press button `j` next, after the current
//!   events", `if_or(filter(input, id == "button_press" && i == j && t > s &&
//!   t <= s + window && n == m))` with `s` the step of the parent's press and `m` the presses
//!   so far ([`press_predicate`]), and "reach the target" ([`goal_predicate`]).
//! - **GROW** traces the solved node's theta, reads the presses and the walls' opening off the
//!   trace, and returns a press event for every button not pressed yet, plus the goal (first
//!   once the walls are open, last before) ([`PasswordDomain`]).
//! - **CHOOSE** is depth-first first-unsolved ([`pylic::plan::DepthFirst`]); once no node is
//!   unexplored, failed nodes (still unsolved) are tried again with new seeds, up to three
//!   attempts each ([`DepthFirstRetry`]), instead of stopping, except a goal offered behind
//!   closed walls, which keeps its one attempt (the named variant `retry_closed_goals` retries
//!   it too); an exhausted tree starts a new round ([`ChooseSettings`]); `max_attempts: 1` is plain
//!   [`pylic::plan::DepthFirst`]; the named variant `keep_retrying` goes on retrying them,
//!   fewest attempts first, while the budget lasts instead of stopping with the tree exhausted;
//!   the named variant `retry_open_goals` never retries a goal offered behind closed walls and
//!   retries the goals offered with the walls open first, and on while the budget lasts.
//! - **SOLVE** is CMA-ES ([`pylic::solve::Cmaes`]) on the translations of the action segments
//!   after the parent's press that act within the event's window, from the parent's theta
//!   ([`PasswordSolver`]); a press's robustness is read off a run that stops at the window's
//!   end (exactly the whole episode's value); a press is solved in stages of growing windows
//!   (the first that succeeds gives the node an early press), and a CMA-ES run that stops
//!   improving ends early ([`SolveSettings`]). The named variant `retry_with_parent`
//!   ([`GrowOptions::retry_with_parent`]) frees the parent's segments too on a retry and asks
//!   for the parent's event and the node's at once ([`PasswordEvent::All`]).
//! - **Progress** is the correct password prefix entered over `len + 1`, and 1 at the goal.
//!
//! [`plan`] puts them together; [`svg`] draws a run. [`mpc`] is the paper's CEM-MPC baseline
//! (given the password as waypoints) on the plain simulator, [`sac`] the paper's SAC baseline
//! (one policy trained across the passwords, on the same environment).

mod domain;
mod event;
pub mod mpc;
mod planner;
pub mod sac;
mod solver;
pub mod svg;
mod variants;

pub use domain::{GrowOptions, Observation, PROBE_WALK, PasswordDomain, probe_theta};
pub use event::{
    BUTTON_PRESS, GOAL_REACHED, NEW_PRESS, PASSWORD_ENTERED, PasswordEvent, goal_predicate,
    press_predicate,
};
pub use planner::{ChooseSettings, DepthFirstRetry, PlanSettings, plan, solver};
pub use solver::{PasswordSolver, SolveSettings};
pub use variants::VariantArgs;
