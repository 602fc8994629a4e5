//! The action parameterisation: from `theta` to the eight joint actions of a step.
//!
//! `theta` holds [`LEGS`] numbers per action segment: `theta[4 k + l]` in `[-1, 1]` is the
//! **stride** of leg `l` in segment `k` (steps `segment_steps * k ..`). Within a segment every
//! leg follows the same periodic pattern (a trot: legs 0 and 2 in phase, legs 1 and 3 half a
//! period later), with `phi = 2 pi t dt / gait_period + pi (l mod 2)`:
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
//! its joint limits and stays where it is). NaN strides count as 0, strides beyond `[-1, 1]`
//! are clipped.

use crate::task::Task;
use crate::world::{JOINTS, LEGS, TIMESTEP};

/// Clips an action to `[-1, 1]`, NaN as 0.
fn clip(a: f64) -> f64 {
    if a.is_nan() { 0.0 } else { a.clamp(-1.0, 1.0) }
}

/// The joint actions at step `t` of an episode of `task` under `theta` (hip, knee of leg 0,
/// then of leg 1, ...).
///
/// # Panics
///
/// If `theta` holds fewer than `LEGS * (task.segment_of(t) + 1)` numbers.
pub fn joint_actions(task: &Task, theta: &[f64], t: usize) -> [f64; JOINTS] {
    let k = task.segment_of(t);
    segment_actions(task, &theta[LEGS * k..LEGS * (k + 1)], t)
}

/// The joint actions at step `t` under the strides `strides` (one per leg; missing ones count
/// as 0): [`joint_actions`] of the segment that holds step `t`.
pub fn segment_actions(task: &Task, strides: &[f64], t: usize) -> [f64; JOINTS] {
    let strides: Vec<f64> = (0..LEGS)
        .map(|l| clip(strides.get(l).copied().unwrap_or(0.0)))
        .collect();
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
