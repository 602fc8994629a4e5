//! The fifteen password-locomotion tasks (every password of distinct buttons, length 1 to 3)
//! and the type that describes a task.

/// Number of buttons on the floor.
pub const BUTTONS: usize = 3;

/// Number of built-in tasks (3 + 6 + 6 passwords); [`task`] accepts `1..=TASK_COUNT`.
pub const TASK_COUNT: usize = 15;

/// The region drawn in pictures, `[x0, y0, x1, y1]`, in metres (the ground goes on beyond).
const VIEW: [f64; 4] = [-3.0, -1.0, 3.0, 6.0];
/// Where the robot's torso starts, at rest.
const START: [f64; 2] = [0.0, 0.0];
/// Button centres, indexed by button number.
const BUTTON_CENTRES: [[f64; 2]; BUTTONS] = [[-1.5, 1.5], [1.5, 1.5], [0.0, 2.4]];
/// Radius of a button's disc.
const BUTTON_RADIUS: f64 = 0.4;
/// Centre of the target.
const TARGET: [f64; 2] = [0.0, 4.6];
/// Radius of the target's disc.
const TARGET_RADIUS: f64 = 0.4;
/// Half size of the square the walls enclose around the target (to the walls' centre lines).
const ENCLOSURE_HALF: f64 = 0.9;
/// Half thickness of every wall.
const WALL_HALF_THICKNESS: f64 = 0.1;
/// Steps of an episode (24 s at 50 Hz). Every password's shortest route (about 9 m for three
/// buttons, then the target) takes the walking robot (about 0.5 m/s) some 18 s; with 16 s, a
/// target that depth-first CHOOSE's presses left for the last 8 s was out of reach of every
/// constant walk (`BENCHMARKS.md`, "The heading hold, resumed runs and a 24 s episode").
const HORIZON: usize = 1200;
/// Steps per action segment (1 s): 24 segments, `theta` of 48 numbers.
const SEGMENT_STEPS: usize = 50;
/// Period of the gait, in seconds.
const GAIT_PERIOD: f64 = 0.5;
/// Share of the knee's action that pushes down whatever the phase (it carries the weight).
const KNEE_BIAS: f64 = 0.35;
/// How far the knee's pattern lags the hip's, in radians.
const KNEE_LAG: f64 = 0.0;
/// The heading hold's turn stride per radian of yaw (see [`crate::gait`]).
const HEADING_GAIN: f64 = 1.0;
/// The heading hold's largest turn stride.
const MAX_TURN: f64 = 0.3;
/// Largest hip torque, in N m.
const HIP_TORQUE: f64 = 3.0;
/// Largest knee torque, in N m.
const KNEE_TORQUE: f64 = 5.0;

/// A password-locomotion task: the layout, the password and the time budget.
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    /// Short name, e.g. `"password 2-0"`.
    pub name: String,
    /// The password: button indices, in the order they must be pressed (the last
    /// `password.len()` presses must equal it).
    pub password: Vec<usize>,
    /// The region pictures show, `[x0, y0, x1, y1]` (the ground goes on beyond it).
    pub view: [f64; 4],
    /// Where the robot's torso starts (its ground projection), at rest.
    pub start: [f64; 2],
    /// Button centres, indexed by button number.
    pub buttons: Vec<[f64; 2]>,
    /// Radius of every button's disc.
    pub button_radius: f64,
    /// Centre of the target.
    pub target: [f64; 2],
    /// Radius of the target's disc: the task is solved when the torso's centre is above it.
    pub target_radius: f64,
    /// Half size of the walled square around the target (wall centre lines).
    pub enclosure_half: f64,
    /// Half thickness of every wall.
    pub wall_half_thickness: f64,
    /// Number of physics steps of [`crate::TIMESTEP`] seconds in an episode.
    pub horizon: usize,
    /// Steps per action segment: the strides are constant over a segment.
    pub segment_steps: usize,
    /// Period of the gait's pattern, in seconds.
    pub gait_period: f64,
    /// Share of the knee's action that pushes down whatever the phase (see [`crate::gait`]).
    pub knee_bias: f64,
    /// How far the knee's pattern lags the hip's, in radians (see [`crate::gait`]).
    pub knee_lag: f64,
    /// The heading hold's turn stride per radian of the torso's yaw (see [`crate::gait`]).
    pub heading_gain: f64,
    /// The heading hold's largest turn stride (see [`crate::gait`]).
    pub max_turn: f64,
    /// Hip torque at an action of 1, in N m.
    pub hip_torque: f64,
    /// Knee torque at an action of 1, in N m.
    pub knee_torque: f64,
}

impl Task {
    /// The built-in layout with `password`, named after it.
    ///
    /// Errors when the password is empty or names a button that does not exist. (Any sequence
    /// of buttons works in the simulator; the built-in tasks use distinct buttons.)
    pub fn with_password(password: &[usize]) -> Result<Task, String> {
        if password.is_empty() {
            return Err("a password has at least one button".into());
        }
        if let Some(b) = password.iter().find(|&&b| b >= BUTTONS) {
            return Err(format!("no button {b}; buttons are 0 to {}", BUTTONS - 1));
        }
        let digits: Vec<String> = password.iter().map(usize::to_string).collect();
        Ok(Task {
            name: format!("password {}", digits.join("-")),
            password: password.to_vec(),
            view: VIEW,
            start: START,
            buttons: BUTTON_CENTRES.to_vec(),
            button_radius: BUTTON_RADIUS,
            target: TARGET,
            target_radius: TARGET_RADIUS,
            enclosure_half: ENCLOSURE_HALF,
            wall_half_thickness: WALL_HALF_THICKNESS,
            horizon: HORIZON,
            segment_steps: SEGMENT_STEPS,
            gait_period: GAIT_PERIOD,
            knee_bias: KNEE_BIAS,
            knee_lag: KNEE_LAG,
            heading_gain: HEADING_GAIN,
            max_turn: MAX_TURN,
            hip_torque: HIP_TORQUE,
            knee_torque: KNEE_TORQUE,
        })
    }

    /// Number of action segments: `ceil(horizon / segment_steps)`.
    pub fn segments(&self) -> usize {
        self.horizon.div_ceil(self.segment_steps.max(1))
    }

    /// Length of `theta`: a translation `(u, v)` (in `[-1, 1]`) per segment (see
    /// [`crate::gait`]).
    pub fn theta_len(&self) -> usize {
        crate::gait::SEGMENT_ACTIONS * self.segments()
    }

    /// The segment whose strides act during step `t`.
    pub fn segment_of(&self, t: usize) -> usize {
        t / self.segment_steps.max(1)
    }
}

/// Every password of distinct buttons of length 1 to 3, in task order: the three of length 1,
/// then the six of length 2, then the six of length 3, each group in lexicographic order.
pub fn all_passwords() -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = (0..BUTTONS).map(|a| vec![a]).collect();
    for a in 0..BUTTONS {
        for b in (0..BUTTONS).filter(|&b| b != a) {
            out.push(vec![a, b]);
        }
    }
    for a in 0..BUTTONS {
        for b in (0..BUTTONS).filter(|&b| b != a) {
            for c in (0..BUTTONS).filter(|&c| c != a && c != b) {
                out.push(vec![a, b, c]);
            }
        }
    }
    out
}

/// The built-in task `n`, for `n` in `1..=TASK_COUNT`: the `n`-th password of
/// [`all_passwords`] on the built-in layout.
///
/// # Panics
///
/// If `n` is not in `1..=TASK_COUNT`.
pub fn task(n: usize) -> Task {
    assert!(
        (1..=TASK_COUNT).contains(&n),
        "password_locomotion::task: no task {n}, expected 1..={TASK_COUNT}"
    );
    let password = &all_passwords()[n - 1];
    Task::with_password(password).expect("built-in passwords are valid")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fifteen_distinct_passwords() {
        let all = all_passwords();
        assert_eq!(all.len(), TASK_COUNT);
        for (k, p) in all.iter().enumerate() {
            let mut q = p.clone();
            q.sort_unstable();
            q.dedup();
            assert_eq!(q.len(), p.len(), "task {}", k + 1);
            assert!(all[..k].iter().all(|o| o != p));
        }
        assert_eq!(task(8).password, vec![2, 0]);
        assert_eq!(task(8).name, "password 2-0");
        assert_eq!(task(1).theta_len(), 48);
    }

    #[test]
    fn bad_passwords_are_errors() {
        assert!(Task::with_password(&[]).is_err());
        assert!(Task::with_password(&[3]).is_err());
    }
}
