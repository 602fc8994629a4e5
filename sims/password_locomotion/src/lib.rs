//! Password locomotion simulator (Section 4.2 of the Pylic paper), in 2-D on rapier2d.
//!
//! A top-down planar world (no gravity; linear and angular damping stand in for ground
//! friction): a rover (a disc driven by a bounded force, towing a trailer disc through a
//! revolute joint), three buttons on the floor, and a target enclosed by four walls. A button
//! is pressed when the rover's centre enters its disc (edge-triggered). The buttons form a
//! keypad: the walls around the target are removed as soon as the last `password.len()` presses
//! equal the password. The task is to reach the target.
//!
//! **This replaces the paper's walker.** The paper's robot is a 3-D Mujoco body of rigid links
//! whose actions are joint torques. Here the action is a planar force on the rover, clipped to
//! `[-1, 1]` per axis and scaled by [`Task::max_force`], piecewise constant over segments of
//! [`Task::segment_steps`] steps: `theta[2k..2k + 2]` is the force of segment `k`, so `theta`
//! holds `2 * task.segments()` numbers. The trailer keeps "rigid bodies connected through
//! joints", but the controller pushes the rover directly instead of producing a gait.
//!
//! This crate knows nothing of tracing. The transpiler copies `src/` and instruments it; the
//! planner reads the records of the `if`s labelled `button_press` (condition `d < r`: the
//! rover's centre is within the button's radius), `new_press` (the edge of a press),
//! `password_entered` (the walls open) and `goal_reached` (condition `g < target_radius`) in
//! [`simulate`].
//!
//! ```
//! let task = password_locomotion::task(1);
//! let theta = vec![0.0; task.theta_len()];
//! let outcome = password_locomotion::simulate(&task, &theta);
//! assert!(outcome.presses.is_empty() && !outcome.solved());
//! ```

#![warn(missing_docs)]

mod sim;
mod task;
mod world;

pub use sim::{Outcome, keypad_matches, simulate};
pub use task::{BUTTONS, TASK_COUNT, Task, all_passwords, task};
pub use world::{TIMESTEP, World};
