//! Password locomotion simulator (Section 4.2 of the Pylic paper), in 3-D on rapier3d.
//!
//! A four-legged robot (a torso and four two-link legs, eight revolute joints driven by
//! torques alone, under gravity, on a ground with friction; see [`World`]), three buttons on
//! the ground, and a target enclosed by four walls. A button is pressed when the torso's
//! centre comes over its disc (edge-triggered): the robot stands on it. The buttons form a
//! keypad: the walls around the target are removed as soon as the last `password.len()`
//! presses equal the password. The task is to reach the target.
//!
//! The action is joint torques, produced by a periodic trot whose strides are constant over
//! segments of [`Task::segment_steps`] steps ([`gait`]): `(theta[2k], theta[2k + 1])` is the
//! translation `(u, v)` of segment `k` (leg strides `(u, v, -u, -v)`), so `theta` holds
//! `2 * task.segments()` numbers (48 for the built-in tasks).
//!
//! This crate knows nothing of tracing. The transpiler copies `src/` and instruments it; the
//! planner reads the records of the `if`s labelled `button_press` (condition `d < r`: the
//! torso's centre is within the button's radius), `new_press` (the edge of a press),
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

pub mod gait;
mod sim;
mod task;
mod world;

pub use gait::SEGMENT_ACTIONS;
pub use sim::{Episode, Outcome, POSE_EVERY, advance, keypad_matches, simulate};
pub use task::{BUTTONS, TASK_COUNT, Task, all_passwords, task};
pub use world::{JOINTS, LEGS, Link, Proprioception, TIMESTEP, World, start_height};
