//! The action parameterisation: from `theta` to the eight joint actions of a step.
//!
//! `theta` holds [`SEGMENT_ACTIONS`] = 2 numbers per action segment: `(u, v) = (theta[2 k],
//! theta[2 k + 1])` in `[-1, 1]` set the strides of segment `k` (steps `segment_steps * k
//! ..`): leg `l`'s stride `a_l` is `(u, v, -u, -v)[l]`. Opposite legs (0 and 2, 1 and 3) sweep
//! in opposite senses about their hips, so each pair pushes the torso the same way along its
//! diagonal and neither turns it: `u` walks the robot along one diagonal, `v` along the other,
//! so `(u, v)` is a translation in the ground plane without turning (the trot's translation;
//! `(1, -1)` walks it about 0.8 m/s). Within a segment every leg follows the same periodic
//! pattern (a trot: legs 0 and 2 in phase, legs 1 and 3 half a period later), with
//! `phi = 2 pi t dt / gait_period + pi (l mod 2)`:
//!
//! - hip of leg `l`: `a_l sin(phi)` (the stride: its sign sets which way the foot sweeps
//!   while it is on the ground, its size how far);
//! - knee of leg `l`: `s (b + (1 - b) sin(phi - c))` (`b` is `task.knee_bias`, `c` is
//!   `task.knee_lag`) with
//!   `s = max_l |a_l|`, the segment's gait intensity: the foot pushes down while the hip
//!   sweeps with its stride and lifts while the hip swings back.
//!
//! The actions are in `[-1, 1]`; [`crate::World::set_torques`] scales them by the task's
//! largest hip and knee torques. A theta of zeros gives no torque at all (the robot sags on
//! its joint limits and stays where it is). NaN numbers count as 0, numbers beyond `[-1, 1]`
//! are clipped.
//!
//! (An earlier parameterisation gave each leg its own stride, 4 numbers a segment; it can also
//! turn the robot, but CMA-ES needed about twice the simulator calls per press with it.)

use crate::task::Task;
use crate::world::{JOINTS, LEGS, TIMESTEP};

/// Numbers of `theta` per action segment: the translation `(u, v)`.
pub const SEGMENT_ACTIONS: usize = 2;

/// Clips an action to `[-1, 1]`, NaN as 0.
fn clip(a: f64) -> f64 {
    if a.is_nan() { 0.0 } else { a.clamp(-1.0, 1.0) }
}

/// The joint actions at step `t` of an episode of `task` under `theta` (hip, knee of leg 0,
/// then of leg 1, ...).
///
/// # Panics
///
/// If `theta` holds fewer than `SEGMENT_ACTIONS * (task.segment_of(t) + 1)` numbers.
pub fn joint_actions(task: &Task, theta: &[f64], t: usize) -> [f64; JOINTS] {
    let k = task.segment_of(t);
    segment_actions(
        task,
        &theta[SEGMENT_ACTIONS * k..SEGMENT_ACTIONS * (k + 1)],
        t,
    )
}

/// The strides of the four legs, `(u, v, -u, -v)`, for a segment's numbers `(u, v)`
/// (clipped to `[-1, 1]`, NaN and missing ones as 0).
pub fn strides(segment: &[f64]) -> [f64; LEGS] {
    let u = clip(segment.first().copied().unwrap_or(0.0));
    let v = clip(segment.get(1).copied().unwrap_or(0.0));
    [u, v, -u, -v]
}

/// The joint actions at step `t` under a segment's numbers `segment` (`(u, v)`, see
/// [`strides`]): [`joint_actions`] of the segment that holds step `t`.
pub fn segment_actions(task: &Task, segment: &[f64], t: usize) -> [f64; JOINTS] {
    let strides = strides(segment);
    let s = strides.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    let time = t as f64 * TIMESTEP;
    let mut out = [0.0; JOINTS];
    for (l, &a) in strides.iter().enumerate() {
        let phi =
            std::f64::consts::TAU * time / task.gait_period + std::f64::consts::PI * (l % 2) as f64;
        out[2 * l] = a * phi.sin();
        out[2 * l + 1] =
            s * (task.knee_bias + (1.0 - task.knee_bias) * (phi - task.knee_lag).sin());
    }
    out
}
