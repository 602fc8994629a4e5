//! One password-locomotion episode: the high-level control flow that the planner reads.
//!
//! The transpiler instruments this file. Its labelled `if`s:
//!
//! - `button_press`: `d < r`, the torso's centre is above button `i`'s disc at step `t`
//!   (taken at every step it is; robustness `r - d`); it also records `n`, the number of
//!   presses before this check, so that "the next press is button `j`" is a filter on it;
//! - `new_press`: the robot was not on button `i` at the step before (the edge of a press);
//! - `password_entered`: the presses so far end with the password (the walls open);
//! - `goal_reached`: `g < target_radius`, the torso's centre is above the target's disc.
//!
//! Distances are measured in the ground plane, between the torso's projection and a disc's
//! centre: the robot stands on a button when its torso is over it.

use crate::gait::joint_actions;
use crate::task::Task;
use crate::world::{Link, World};

/// Steps between two of the robot's poses kept in [`Outcome::poses`] (2 s).
pub const POSE_EVERY: usize = 100;

/// What happened in one episode.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// `(step, button)` for every press (the torso's centre entering a button's disc, seen
    /// from above), in order.
    pub presses: Vec<(usize, usize)>,
    /// The step at which the password was entered and the walls were removed.
    pub opened_at: Option<usize>,
    /// The first step at which the torso's centre was above the target's disc.
    pub reached_at: Option<usize>,
    /// The torso's centre projected on the ground after every step.
    pub path: Vec<[f64; 2]>,
    /// The torso's height after every step.
    pub height: Vec<f64>,
    /// `(step, links)`: the robot's eight capsules after step 0 and every [`POSE_EVERY`] steps.
    pub poses: Vec<(usize, Vec<Link>)>,
    /// The smallest ground distance between the torso's centre and the target's centre.
    pub closest_to_target: f64,
}

impl Outcome {
    /// Whether the robot reached the target (the task's goal).
    pub fn solved(&self) -> bool {
        self.reached_at.is_some()
    }

    /// The buttons pressed, in order.
    pub fn press_order(&self) -> Vec<usize> {
        self.presses.iter().map(|&(_, b)| b).collect()
    }

    /// Whether the robot reached the target before the walls opened (or with them never
    /// opened): the walls make that impossible, so it is a simulator bug (a robot climbing a
    /// wall), never a solution. Every method's bench row is checked with it.
    pub fn reached_with_walls_closed(&self) -> bool {
        match (self.reached_at, self.opened_at) {
            (Some(reached), Some(opened)) => reached < opened,
            (Some(_), None) => true,
            (None, _) => false,
        }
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
/// At step `t` the joint torques of [`crate::gait::joint_actions`] (from the translation of
/// segment `k = task.segment_of(t)`, `theta[2k..2k + 2]`, and the torso's heading) drive the
/// robot's joints; then the physics
/// steps, the buttons are checked (a press when the torso's centre enters a disc it was not in), the
/// walls are removed at the press that completes the password, and the target is checked. The
/// episode always lasts `task.horizon` steps. The same `task` and `theta` always give the same
/// `Outcome`, bit for bit: [`advance`] from [`Episode::new`] to the horizon.
///
/// # Panics
///
/// If `theta.len() != task.theta_len()`.
pub fn simulate(task: &Task, theta: &[f64]) -> Outcome {
    check_theta_len(task, theta);
    advance(task, theta, Episode::new(task), task.horizon).outcome()
}

/// An episode in progress: the physics and everything [`advance`]'s loop has seen, after its
/// first [`Episode::steps`] steps.
///
/// Cloning an episode and advancing the clone gives, bit for bit, what advancing the original
/// gives (a test pins this): steps `0..k` need not be simulated again for every theta that
/// shares the actions of those steps.
#[derive(Clone)]
pub struct Episode {
    world: World,
    t: usize,
    on: Vec<bool>,
    presses: Vec<(usize, usize)>,
    opened_at: Option<usize>,
    reached_at: Option<usize>,
    closest_to_target: f64,
    path: Vec<[f64; 2]>,
    height: Vec<f64>,
    poses: Vec<(usize, Vec<Link>)>,
}

impl Episode {
    /// The episode of `task` before its first step: the robot at rest at its start.
    pub fn new(task: &Task) -> Episode {
        Episode {
            world: World::new(task),
            t: 0,
            on: vec![false; task.buttons.len()],
            presses: Vec::new(),
            opened_at: None,
            reached_at: None,
            closest_to_target: f64::INFINITY,
            path: Vec::with_capacity(task.horizon),
            height: Vec::with_capacity(task.horizon),
            poses: Vec::new(),
        }
    }

    /// Steps simulated so far: the next step is step `steps()`.
    pub fn steps(&self) -> usize {
        self.t
    }

    /// What happened in the steps simulated so far (the whole episode's [`Outcome`] once
    /// they are `task.horizon`).
    pub fn outcome(self) -> Outcome {
        Outcome {
            presses: self.presses,
            opened_at: self.opened_at,
            reached_at: self.reached_at,
            path: self.path,
            height: self.height,
            poses: self.poses,
            closest_to_target: self.closest_to_target,
        }
    }
}

/// Simulates steps `episode.steps()..end` of an episode of `task` under `theta` (see
/// [`simulate`]) and returns the episode after them; nothing when `end <= episode.steps()`.
/// `theta` needs the segments that act in those steps (`2 * (task.segment_of(end - 1) + 1)`
/// numbers).
///
/// # Panics
///
/// If `theta` is shorter than that.
// rustfmt would move the label comments onto the line after their `if`s, but the transpiler
// reads a label from the line of the node it names, so this function is formatted by hand.
// The button loop runs over indices on purpose: `i` is the loop variable that the records of
// `button_press` carry and the planner's predicates filter on (Listing 1's style).
#[rustfmt::skip]
#[allow(clippy::needless_range_loop)]
pub fn advance(task: &Task, theta: &[f64], episode: Episode, end: usize) -> Episode {
    let Episode { mut world, t: from, mut on, mut presses, mut opened_at, mut reached_at, mut closest_to_target, mut path, mut height, mut poses } = episode;
    let r = task.button_radius;
    let target_radius = task.target_radius;
    let end = end.max(from);
    for t in from..end {
        world.set_torques(&joint_actions(task, theta, t, world.yaw()));
        world.step();
        let [x, y, z] = world.torso_position();
        let p = [x, y];
        path.push(p);
        height.push(z);
        if t % POSE_EVERY == 0 {
            poses.push((t, world.links()));
        }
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
    Episode { world, t: end, on, presses, opened_at, reached_at, closest_to_target, path, height, poses }
}

/// Panics with a clear message unless `theta` has a translation `(u, v)` per action segment.
fn check_theta_len(task: &Task, theta: &[f64]) {
    assert_eq!(
        theta.len(),
        task.theta_len(),
        "password_locomotion::simulate: theta needs 2 numbers (a translation u, v) per action segment"
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::{Task, task};
    use crate::world::{World, start_height};

    /// A theta whose every segment has the translation `a`.
    fn constant(task: &Task, a: [f64; 2]) -> Vec<f64> {
        a.repeat(task.segments())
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
    fn a_trot_walks_the_torso_metres_while_no_torque_stays_put() {
        let t = task(1);
        let still = simulate(&t, &vec![0.0; t.theta_len()]);
        let walk = simulate(&t, &constant(&t, [1.0, -1.0]));
        let moved = |o: &Outcome| {
            let p = o.path.last().unwrap();
            (p[0] - t.start[0]).hypot(p[1] - t.start[1])
        };
        assert!(moved(&still) < 0.3, "{:?}", still.path.last());
        assert!(moved(&walk) > 3.0, "{:?}", walk.path.last());
        // It walks: the torso stays up off the ground all along.
        assert!(walk.height.iter().all(|&z| z > 0.3 && z < 0.8));
        // No torque: the legs sag onto their joint limits, the torso sinks below its start.
        assert!(
            *still.height.last().unwrap() < start_height() - 0.02,
            "sags on its limits"
        );
        assert_eq!(walk.poses.len(), t.horizon.div_ceil(POSE_EVERY));
        assert_eq!(walk.poses[0].1.len(), crate::JOINTS);
    }

    /// Walks of constant `(u, v)` from the start: the largest |yaw| over 8 s and the angle
    /// between the walk's displacement and the commanded direction, for 8 directions.
    fn walks(t: &Task) -> Vec<(f64, f64)> {
        (0..8)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 8.0;
                let q = std::f64::consts::FRAC_PI_4;
                let uv = [(a + q).cos(), (a - q).cos()];
                let mut w = World::new(t);
                let mut most = 0.0f64;
                for step in 0..400 {
                    w.set_torques(&crate::gait::segment_actions(t, &uv, step, w.yaw()));
                    w.step();
                    most = most.max(w.yaw().abs());
                }
                let [x, y, _] = w.torso_position();
                let off = (y.atan2(x) - a + 3.0 * std::f64::consts::PI)
                    .rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
                (most, off.abs())
            })
            .collect()
    }

    #[test]
    fn the_heading_hold_keeps_walks_straight() {
        let t = task(1);
        for (k, (yaw, off)) in walks(&t).into_iter().enumerate() {
            assert!(yaw < 0.35, "direction {k}: yawed {yaw} rad");
            assert!(
                off < 0.45,
                "direction {k}: {} degrees off",
                off.to_degrees()
            );
        }
        // Without it the same walks turn away.
        let free = Task {
            heading_gain: 0.0,
            max_turn: 0.0,
            ..t
        };
        let most = walks(&free).into_iter().map(|w| w.0).fold(0.0, f64::max);
        assert!(most > 0.6, "yawed at most {most} rad without the hold");
    }

    #[test]
    fn runs_are_deterministic() {
        let t = task(12);
        let theta: Vec<f64> = (0..t.theta_len())
            .map(|i| ((i * 7919) % 17) as f64 / 8.0 - 1.0)
            .collect();
        assert_eq!(simulate(&t, &theta), simulate(&t, &theta));
    }

    #[test]
    fn a_cloned_episode_goes_on_exactly_as_the_original() {
        // A walk over buttons 1, 2 and 0 (presses, the walls opening, turns), cut anywhere.
        let t = task(12);
        let legs: [(usize, [f64; 2]); 4] = [
            (3, [0.0, 1.0]),
            (3, [-1.0, -0.25]),
            (3, [0.0, -1.0]),
            (7, [0.6, 0.9]),
        ];
        let mut theta: Vec<f64> = legs.iter().flat_map(|&(n, uv)| uv.repeat(n)).collect();
        theta.resize(t.theta_len(), 0.0);
        let whole = simulate(&t, &theta);
        assert!(whole.presses.len() >= 2, "{:?}", whole.presses);
        for cut in [1, 49, 50, 146, 147, 333, 799, 1199] {
            let head = advance(&t, &theta, Episode::new(&t), cut);
            assert_eq!(head.steps(), cut);
            let copy = head.clone();
            let resumed = advance(&t, &theta, copy, t.horizon).outcome();
            assert_eq!(resumed, whole, "cut at {cut}");
            // The original was not disturbed by its copy's steps.
            assert_eq!(
                advance(&t, &theta, head, t.horizon).outcome(),
                whole,
                "cut at {cut}"
            );
        }
        // A short theta suffices for a prefix; nothing happens past `end`.
        let head = advance(&t, &theta[..6], Episode::new(&t), 150);
        assert_eq!(advance(&t, &theta, head.clone(), 100).steps(), 150);
        assert_eq!(head.outcome().path[..], whole.path[..150]);
    }

    /// A theta that CMA-ES found for "reach the target" after pressing 1 (password 1-0, seed
    /// 0, 2026-12-17), when the walls were 0.5 m high: it presses 1 and 2 (the walls stay), walks
    /// against the wall south of the target, climbs over it and lies down inside, on the
    /// target's disc at step 1182.
    const OVER_THE_WALL: [f64; 48] = [
        0.23080859723043168,
        0.9470028603709906,
        0.292306184365688,
        0.7837653269246982,
        0.25099686954159295,
        0.9182157455608748,
        0.0,
        0.0,
        -0.4854350689170621,
        0.9089149381923571,
        0.12053378485381927,
        0.25524802942771974,
        -0.9470905452461874,
        0.09932783335127149,
        -0.8882214752550144,
        -0.10650203250236734,
        0.8707086416216427,
        -0.22302167362256586,
        -0.5935691134361855,
        -0.33998884075122426,
        0.11399791389259528,
        -0.3757826863823497,
        -0.8777555910982053,
        -0.3522709396914032,
        0.9653098029656766,
        0.08381489891285332,
        0.14172736014125142,
        0.5141263723050935,
        -0.6564777235080683,
        0.026115050845752164,
        -0.29158665233257564,
        0.6352673416627956,
        0.4838791286634807,
        -0.8206697258187736,
        0.006480794309934312,
        0.7472978706223121,
        -0.43675643562525146,
        -0.1367292713698296,
        -0.4627591319793991,
        0.9018879348659365,
        -0.8542480641890825,
        0.9855025419098027,
        0.44226849490847564,
        -0.036684861345784414,
        0.3160560451204599,
        -0.1971507232656613,
        -0.5036152349280547,
        -0.7679556528854184,
    ];

    #[test]
    fn the_walls_keep_a_climbing_robot_out() {
        let t = task(6);
        let o = simulate(&t, &OVER_THE_WALL);
        assert_eq!(o.press_order()[..2], [1, 2], "{:?}", o.presses);
        assert_eq!(o.opened_at, None, "presses that leave the walls closed");
        // It still walks up to the wall (inner face 0.8 m from the target's centre, the
        // torso's ball 0.25 m) and tries, but stays outside.
        assert!(o.closest_to_target < 1.3, "{}", o.closest_to_target);
        assert_eq!(
            o.reached_at, None,
            "reached the target with the walls closed"
        );
        let [cx, cy] = t.target;
        let inside = |p: &[f64; 2]| {
            (p[0] - cx).abs() < t.enclosure_half && (p[1] - cy).abs() < t.enclosure_half
        };
        assert!(!o.path.iter().any(inside), "the torso got inside the walls");
    }

    #[test]
    fn reaching_the_target_before_the_walls_open_is_flagged() {
        let at = |reached_at, opened_at| Outcome {
            presses: Vec::new(),
            opened_at,
            reached_at,
            path: Vec::new(),
            height: Vec::new(),
            poses: Vec::new(),
            closest_to_target: 0.0,
        };
        assert!(!at(None, None).reached_with_walls_closed());
        assert!(!at(None, Some(5)).reached_with_walls_closed());
        assert!(!at(Some(9), Some(5)).reached_with_walls_closed());
        assert!(!at(Some(5), Some(5)).reached_with_walls_closed());
        assert!(at(Some(4), Some(5)).reached_with_walls_closed());
        assert!(at(Some(4), None).reached_with_walls_closed());
    }

    #[test]
    #[should_panic(expected = "a translation u, v")]
    fn a_theta_of_the_wrong_length_is_refused() {
        let t = task(1);
        simulate(&t, &[0.0; 3]);
    }
}
