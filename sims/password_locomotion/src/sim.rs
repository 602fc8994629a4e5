//! One password-locomotion episode: the high-level control flow that the planner reads.
//!
//! The transpiler instruments this file. Its labelled `if`s:
//!
//! - `button_press`: `d < r`, the rover's centre is within button `i`'s disc at step `t`
//!   (taken at every step it is; robustness `r - d`); it also records `n`, the number of
//!   presses before this check, so that "the next press is button `j`" is a filter on it;
//! - `new_press`: the rover was not on button `i` at the step before (the edge of a press);
//! - `password_entered`: the presses so far end with the password (the walls open);
//! - `goal_reached`: `g < target_radius`, the rover's centre is in the target's disc.

use crate::task::Task;
use crate::world::World;

/// What happened in one episode.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// `(step, button)` for every press (the rover's centre entering a button's disc), in
    /// order.
    pub presses: Vec<(usize, usize)>,
    /// The step at which the password was entered and the walls were removed.
    pub opened_at: Option<usize>,
    /// The first step at which the rover's centre was inside the target's disc.
    pub reached_at: Option<usize>,
    /// Centre of the rover after every step.
    pub path: Vec<[f64; 2]>,
    /// Centre of the trailer after every step.
    pub trailer_path: Vec<[f64; 2]>,
    /// The smallest distance between the rover's centre and the target's centre.
    pub closest_to_target: f64,
}

impl Outcome {
    /// Whether the rover reached the target (the task's goal).
    pub fn solved(&self) -> bool {
        self.reached_at.is_some()
    }

    /// The buttons pressed, in order.
    pub fn press_order(&self) -> Vec<usize> {
        self.presses.iter().map(|&(_, b)| b).collect()
    }
}

/// Keypad semantics: whether the last `password.len()` presses equal `password`.
pub fn keypad_matches(presses: &[(usize, usize)], password: &[usize]) -> bool {
    presses.len() >= password.len()
        && presses[presses.len() - password.len()..]
            .iter()
            .map(|&(_, b)| b)
            .eq(password.iter().copied())
}

/// Euclidean distance between two points.
fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Runs one episode of `task` with the actions `theta` and reports what happened.
///
/// At step `t` the force of segment `task.segment_of(t)`, `theta[2k..2k + 2]` (clipped to
/// `[-1, 1]`, NaN as 0, scaled by `task.max_force`), pushes the rover; then the physics steps,
/// the buttons are checked (a press when the rover's centre enters a disc it was not in), the
/// walls are removed at the press that completes the password, and the target is checked. The
/// episode always lasts `task.horizon` steps. The same `task` and `theta` always give the same
/// `Outcome`, bit for bit.
///
/// # Panics
///
/// If `theta.len() != task.theta_len()`.
// rustfmt would move the label comments onto the line after their `if`s, but the transpiler
// reads a label from the line of the node it names, so this function is formatted by hand.
// The button loop runs over indices on purpose: `i` is the loop variable that the records of
// `button_press` carry and the planner's predicates filter on (Listing 1's style).
#[rustfmt::skip]
#[allow(clippy::needless_range_loop)]
pub fn simulate(task: &Task, theta: &[f64]) -> Outcome {
    check_theta_len(task, theta);
    let mut world = World::new(task);
    let r = task.button_radius;
    let target_radius = task.target_radius;
    let mut on = vec![false; task.buttons.len()];
    let mut presses = Vec::new();
    let mut opened_at = None;
    let mut reached_at = None;
    let mut closest_to_target = f64::INFINITY;
    let mut path = Vec::with_capacity(task.horizon);
    let mut trailer_path = Vec::with_capacity(task.horizon);
    for t in 0..task.horizon {
        let k = task.segment_of(t);
        world.set_action(theta[2 * k], theta[2 * k + 1]);
        world.step();
        let p = world.rover_position();
        path.push(p);
        trailer_path.push(world.trailer_position());
        for i in 0..task.buttons.len() {
            let d = distance(p, task.buttons[i]);
            let n = presses.len();
            if d < r { // ID: button_press [n]
                if !on[i] { // ID: new_press
                    on[i] = true;
                    presses.push((t, i));
                    if n + 1 >= task.password.len() && world.walls_closed() && keypad_matches(&presses, &task.password) { // ID: password_entered
                        world.open_walls();
                        opened_at = Some(t);
                    }
                }
            } else {
                on[i] = false;
            }
        }
        let g = distance(p, task.target);
        closest_to_target = closest_to_target.min(g);
        if g < target_radius { // ID: goal_reached
            if reached_at.is_none() {
                reached_at = Some(t);
            }
        }
    }
    Outcome {
        presses,
        opened_at,
        reached_at,
        path,
        trailer_path,
        closest_to_target,
    }
}

/// Panics with a clear message unless `theta` has two numbers per action segment.
fn check_theta_len(task: &Task, theta: &[f64]) {
    assert_eq!(
        theta.len(),
        task.theta_len(),
        "password_locomotion::simulate: theta needs 2 numbers per action segment"
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::{Task, task};

    /// A theta whose every segment pushes with `(ax, ay)`.
    fn constant(task: &Task, ax: f64, ay: f64) -> Vec<f64> {
        [ax, ay].repeat(task.segments())
    }

    #[test]
    fn keypad_semantics_look_at_the_last_presses() {
        let p = |v: &[usize]| v.iter().map(|&b| (0, b)).collect::<Vec<_>>();
        assert!(keypad_matches(&p(&[2, 0]), &[2, 0]));
        assert!(keypad_matches(&p(&[1, 2, 0]), &[2, 0]));
        assert!(!keypad_matches(&p(&[2, 0, 1]), &[2, 0]));
        assert!(!keypad_matches(&p(&[0]), &[2, 0]));
    }

    #[test]
    fn driving_straight_up_presses_button_2_once() {
        let t = task(3); // password [2]
        let o = simulate(&t, &constant(&t, 0.0, 0.6));
        assert_eq!(o.press_order(), vec![2]);
        assert!(o.opened_at.is_some());
        assert!(
            o.solved(),
            "the walls opened and the rover drove through the target"
        );
    }

    #[test]
    fn the_walls_block_the_target_before_the_password() {
        let t = task(1); // password [0]: driving straight up presses 2 only
        let o = simulate(&t, &constant(&t, 0.0, 0.6));
        assert_eq!(o.press_order(), vec![2]);
        assert_eq!(o.opened_at, None);
        assert!(!o.solved());
        // Stopped by the lower wall: its inner face is 0.8 below the target's centre.
        let wall_face = t.target[1] - t.enclosure_half - t.wall_half_thickness;
        assert!(
            o.path.iter().all(|p| p[1] < wall_face),
            "{:?}",
            o.path.last()
        );
        assert!(o.closest_to_target > t.enclosure_half);
    }

    #[test]
    fn entering_the_password_first_opens_the_walls() {
        // Password [0]: drive to button 0, then up-right to the target.
        let t = task(1);
        let mut theta = vec![0.0; t.theta_len()];
        for k in 0..t.segments() {
            let (ax, ay) = if k < 3 { (-0.8, 0.55) } else { (0.35, 0.55) };
            theta[2 * k] = ax;
            theta[2 * k + 1] = ay;
        }
        let o = simulate(&t, &theta);
        assert_eq!(o.presses.first().map(|p| p.1), Some(0), "{:?}", o.presses);
        assert!(o.opened_at.is_some());
    }

    #[test]
    fn runs_are_deterministic() {
        let t = task(12);
        let theta: Vec<f64> = (0..t.theta_len())
            .map(|i| ((i * 7919) % 17) as f64 / 8.0 - 1.0)
            .collect();
        assert_eq!(simulate(&t, &theta), simulate(&t, &theta));
    }
}
