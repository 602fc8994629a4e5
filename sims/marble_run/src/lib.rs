//! Marble run simulator (Section 4.3 of the Pylic paper), on rapier2d.
//!
//! A marble is dropped from a fixed position above and to the left of the top-left box. The
//! goal is that it collides with every box. The actions are platforms (segments the marble
//! rolls and slides on): one is placed at the start, and one more each time the marble
//! collides with a box for the first time. `theta` holds four numbers per platform
//! (`x1, y1, x2, y2`, see [`platform_from_theta`]), `4 * (boxes + 1)` numbers in all.
//!
//! This crate knows nothing of tracing. The transpiler copies `src/` and instruments it; the
//! planner reads the records of the `if` labelled `box_hit` in [`simulate`], whose condition is
//! `d < CONTACT_TOLERANCE` for the signed distance `d` between the marble and box `b`.
//!
//! ```
//! let task = marble_run::task(1);
//! let theta = vec![0.0; task.theta_len()];
//! let outcome = marble_run::simulate(&task, &theta);
//! assert_eq!(outcome.hit.len(), task.boxes.len());
//! ```

#![warn(missing_docs)]

mod platform;
mod sim;
mod task;
mod world;

pub use platform::platform_from_theta;
pub use sim::{CONTACT_TOLERANCE, Outcome, simulate};
pub use task::{Bounds, BoxSpec, TASK_COUNT, Task, task};
pub use world::{TIMESTEP, World};
