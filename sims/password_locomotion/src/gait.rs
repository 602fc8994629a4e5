//! The action parameterisation: from `theta` and the torso's heading to the eight joint actions
//! of a step.
//!
//! `theta` holds [`SEGMENT_ACTIONS`] = 2 numbers per action segment: `(u, v) = (theta[2 k],
//! theta[2 k + 1])` in `[-1, 1]` set the translation of segment `k` (steps `segment_steps * k
//! ..`) in the ground plane: `u` walks the robot towards `-45°` (+x and -y), `v` towards
//! `+45°`, so `(1, -1)` walks it towards `-y` and `(1, 1)` towards `+x` (about 0.5 m/s at full
//! stride). The gait is a trot: within a segment every leg follows the same periodic pattern
//! (legs 0 and 2 in phase, legs 1 and 3 half a period later), with
//! `phi = 2 pi t dt / gait_period + pi (l mod 2)`:
//!
//! - hip of leg `l`: `a_l sin(phi)` (the stride: its sign sets which way the foot sweeps
//!   while it is on the ground, its size how far);
//! - knee of leg `l`: `s (b + (1 - b) sin(phi - c))` (`b` is `task.knee_bias`, `c` is
//!   `task.knee_lag`) with `s = max_l |a_l|`, the segment's gait intensity: the foot pushes down
//!   while the hip sweeps with its stride and lifts while the hip swings back.
//!
//! The strides `a_l` come from the translation and the torso's heading `psi` (its yaw since
//! the start, [`crate::World::yaw`]), read at every step (a heading hold, the gait's only
//! feedback):
//!
//! - the translation turned into the torso's frame, `(u', v') = R(-psi) (u, v)`; opposite legs
//!   (0 and 2, 1 and 3) sweep in opposite senses about their hips, so each pair pushes the
//!   torso the same way along its diagonal and neither turns it: strides `(u', v', -u', -v')`;
//! - plus a turn `w = clamp(task.heading_gain * psi, -task.max_turn, task.max_turn)` on every
//!   leg (all four sweeping the same sense turn the robot clockwise seen from above), which
//!   holds the heading at the start's;
//! - each stride clipped to `[-1, 1]`.
//!
//! Without the heading hold a trot of constant `(u, v)` yawed by up to 1.2 rad within 8 s, so
//! the same numbers walked different ways depending on where the robot had turned to (a walk
//! between two buttons curved away from the second); with it (gain 1, turns up to 0.3), walks
//! of constant `(u, v)` in 16 directions from the start keep their heading within about 0.2
//! rad and end within 12° (mean) of the commanded direction (`BENCHMARKS.md`, "The heading
//! hold").
//!
//! The actions are in `[-1, 1]`; [`crate::World::set_torques`] scales them by the task's
//! largest hip and knee torques. A theta of zeros at heading 0 gives no torque at all (the robot
//! sags on its joint limits and stays where it is). NaN numbers count as 0, numbers beyond
//! `[-1, 1]` are clipped.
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

/// The joint actions at step `t` of an episode of `task` under `theta`, with the torso at
/// heading `yaw` (hip, knee of leg 0, then of leg 1, ...).
///
/// # Panics
///
/// If `theta` holds fewer than `SEGMENT_ACTIONS * (task.segment_of(t) + 1)` numbers.
pub fn joint_actions(task: &Task, theta: &[f64], t: usize, yaw: f64) -> [f64; JOINTS] {
    let k = task.segment_of(t);
    segment_actions(
        task,
        &theta[SEGMENT_ACTIONS * k..SEGMENT_ACTIONS * (k + 1)],
        t,
        yaw,
    )
}

/// The strides of the four legs for a segment's numbers `segment` (`(u, v)`, clipped to
/// `[-1, 1]`, NaN and missing ones as 0) at heading `yaw`: `(u', v', -u', -v') + w`, clipped,
/// with the translation turned into the torso's frame and the heading hold's turn `w` (see the
/// module's documentation).
pub fn strides(task: &Task, segment: &[f64], yaw: f64) -> [f64; LEGS] {
    let u = clip(segment.first().copied().unwrap_or(0.0));
    let v = clip(segment.get(1).copied().unwrap_or(0.0));
    let yaw = if yaw.is_finite() { yaw } else { 0.0 };
    let (c, s) = (yaw.cos(), yaw.sin());
    let (ub, vb) = (c * u + s * v, c * v - s * u);
    let w = (task.heading_gain * yaw).clamp(-task.max_turn, task.max_turn);
    [ub + w, vb + w, w - ub, w - vb].map(clip)
}

/// The joint actions at step `t` under a segment's numbers `segment` (`(u, v)`, see
/// [`strides`]) at heading `yaw`: [`joint_actions`] of the segment that holds step `t`.
pub fn segment_actions(task: &Task, segment: &[f64], t: usize, yaw: f64) -> [f64; JOINTS] {
    let strides = strides(task, segment, yaw);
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
