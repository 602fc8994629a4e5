//! The CEM-MPC baseline on password locomotion (Section 4.2): the paper's second baseline,
//! [`crate::cem_mpc`] over the plain simulator (`sims/password_locomotion`, no tracing),
//! **given the password** as domain knowledge, encoded as a sequence of waypoints: the buttons
//! of the password in order, then the target (as the paper's baselines are given it).
//!
//! - **Decisions**: the task's action segments (24 of 1 s); one action is one segment's
//!   translation `(u, v)` (in `[-1, 1]`, turned into the torso's frame by the gait's heading
//!   hold), the same parameterisation as the planner's theta (`password_locomotion::gait`),
//!   applied for `segment_steps` physics steps.
//! - **State** ([`PwState`]): the committed segments, what they did (presses, the walls'
//!   opening, the target, the waypoints reached) and the physics after them (a clone of the
//!   rapier world: [`World`] is `Clone`, and a clone steps on bit for bit as the original).
//!   An evaluation clones the committed state and simulates the candidate's segments alone,
//!   with the plain simulator's public [`World`] in exactly the order of
//!   `password_locomotion::simulate` (so the committed segments of a whole episode give
//!   `simulate`'s outcome bit for bit, pinned by a test). As in [`crate::marble_run::mpc`],
//!   nothing in the simulator crate is specific to the baseline.
//! - **Waypoints**: `password[0], ..., password[len - 1]` (button centres), then the target.
//!   The waypoint index `k` of a moment is the planner's prefix: the longest `k` such that the
//!   presses so far end with the password's first `k` buttons (`len` once the walls are open,
//!   `len + 1` once the target is reached); a wrong press sends it back, as the keypad does.
//! - **Reward** ([`PwReward`]): [`PwReward::Shaped`], the default, is the paper's ("positive
//!   reward as the robot moves towards and traverses the waypoints"): the waypoint term,
//!   `1 / (len + 1)` for each waypoint reached beyond the furthest one reached so far in the
//!   episode (a wrong press and a re-press pay nothing twice), so an episode's waypoint
//!   rewards sum to its progress, plus, at every physics step, minus the distance still
//!   to go along the waypoints, `|p - W[k]| + sum of the legs W[k] -> ... -> target`, over that
//!   distance from the start and over `segment_steps` (at most about 1 per segment). It is
//!   "minus the distance to the next waypoint" made continuous where a waypoint is reached (the
//!   remaining legs are added), so reaching a waypoint never lowers it; it punishes a wrong
//!   press (the next waypoint goes back) and, summed over the steps, rewards arriving early.
//!   The named variant [`PwReward::Sparse`] keeps the waypoint term alone (Sartoretti et al.'s
//!   reward for reaching a waypoint); it sees nothing until a candidate happens to reach the
//!   next waypoint within the horizon. A candidate's cost is the negative sum over its steps.
//! - **Progress**: the planner's metric, the correct password prefix over `len + 1` (`len`
//!   once the walls are open), 1 at the target, best over the committed run so far.
//!
//! # What a call is
//! One call of the controller is one candidate evaluated (see [`crate::cem_mpc`]): the
//! candidate's segments simulated from the committed state (at most `H` segments), or one
//! executed decision (the new segment). So a call is a partial simulator run; the physics
//! steps actually simulated are counted ([`PwEnv::physics_steps`]), and divided by the
//! episode's length (`Task::horizon`, 1200) they give the whole runs' worth, the figure that compares with the planner's
//! calls (whose runs also start from a saved episode: the step after the parent's press).

use crate::cem_mpc::{CemError, CemSettings, Env, MpcResult};
use password_locomotion::gait::segment_actions;
use password_locomotion::{SEGMENT_ACTIONS, Task, World, keypad_matches};
use pylic::solve::Budget;
use std::sync::atomic::{AtomicU64, Ordering};

/// The reward the CEM-MPC maximises on password locomotion.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PwReward {
    /// The paper's: a reward per waypoint (the next password button, then the target) first
    /// reached, plus a shaping term, minus the distance still to go along the waypoints, at
    /// every step (the robot is rewarded as it moves towards and traverses the waypoints).
    #[default]
    Shaped,
    /// The named variant without shaping: the waypoint rewards alone (Sartoretti et al.).
    Sparse,
}

/// What the committed segments did (the part of an episode that can be cloned).
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// Physics steps simulated.
    pub t: usize,
    /// Whether the torso's centre was over each button's disc after the last step.
    pub on: Vec<bool>,
    /// `(step, button)` of every press, as `simulate` reports them.
    pub presses: Vec<(usize, usize)>,
    /// The step at which the walls opened.
    pub opened_at: Option<usize>,
    /// The first step at which the torso's centre was over the target's disc.
    pub reached_at: Option<usize>,
    /// The torso's centre projected on the ground after the last step (the start before the
    /// first).
    pub position: [f64; 2],
    /// The furthest waypoint index reached so far (`0..=len + 1`).
    pub best: usize,
}

/// The controller's state: the committed segments, what they did and the physics after them.
#[derive(Clone)]
pub struct PwState {
    /// The committed actions, flat (a translation `(u, v)` per segment).
    pub committed: Vec<f64>,
    /// What they did.
    pub summary: Summary,
    /// The rapier world after them.
    world: World,
}

impl std::fmt::Debug for PwState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PwState")
            .field("committed", &self.committed)
            .field("summary", &self.summary)
            .finish_non_exhaustive()
    }
}

impl PwState {
    /// Segments committed.
    pub fn segments(&self) -> usize {
        self.committed.len() / SEGMENT_ACTIONS
    }
}

/// An episode being simulated: a fresh world and its summary.
struct Episode<'a> {
    env: &'a PwEnv,
    world: World,
    s: Summary,
}

impl Episode<'_> {
    /// One segment with the translation `a` ([`PwEnv::segment`]).
    fn segment(&mut self, a: &[f64], score: bool, stop_at_goal: bool) -> f64 {
        self.env
            .segment(&mut self.world, &mut self.s, a, score, stop_at_goal)
    }
}

impl PwEnv {
    /// One segment with the translation `a` of the episode in `world` whose summary is `s`: the
    /// steps of `simulate`'s loop, in its order. Returns the reward of the segment's steps
    /// (accumulated only when `score`); stops after the step that reaches the target when
    /// `stop_at_goal`. (SAC steps its episodes with it, in one world.)
    pub(crate) fn segment(
        &self,
        world: &mut World,
        s: &mut Summary,
        a: &[f64],
        score: bool,
        stop_at_goal: bool,
    ) -> f64 {
        let task = &self.task;
        let end =
            ((s.t / task.segment_steps.max(1) + 1) * task.segment_steps.max(1)).min(task.horizon);
        let mut reward = 0.0;
        let mut simulated = 0;
        while s.t < end {
            let t = s.t;
            world.set_torques(&segment_actions(task, a, t, world.yaw()));
            world.step();
            simulated += 1;
            let [x, y, _] = world.torso_position();
            let p = [x, y];
            s.position = p;
            let r = task.button_radius;
            for i in 0..task.buttons.len() {
                let d = distance(p, task.buttons[i]);
                let n = s.presses.len();
                if d < r {
                    if !s.on[i] {
                        s.on[i] = true;
                        s.presses.push((t, i));
                        if n + 1 >= task.password.len()
                            && world.walls_closed()
                            && keypad_matches(&s.presses, &task.password)
                        {
                            world.open_walls();
                            s.opened_at = Some(t);
                        }
                    }
                } else {
                    s.on[i] = false;
                }
            }
            let g = distance(p, task.target);
            if g < task.target_radius && s.reached_at.is_none() {
                s.reached_at = Some(t);
            }
            s.t += 1;
            let k = self.waypoint(s);
            if score {
                let per = 1.0 / (task.password.len() + 1) as f64;
                reward += k.saturating_sub(s.best) as f64 * per;
                if self.reward == PwReward::Shaped {
                    reward -=
                        self.to_go(p, k) / (self.start_to_go * task.segment_steps.max(1) as f64);
                }
            }
            s.best = s.best.max(k);
            if stop_at_goal && s.reached_at.is_some() {
                break;
            }
        }
        self.physics_steps.fetch_add(simulated, Ordering::Relaxed);
        reward
    }
}

/// Euclidean distance between two points (as `simulate` computes it).
fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Password locomotion as an [`Env`] for the CEM-MPC.
#[derive(Debug)]
pub struct PwEnv {
    task: Task,
    /// Which reward.
    pub reward: PwReward,
    /// The waypoints: the password's buttons in order, then the target.
    waypoints: Vec<[f64; 2]>,
    /// The distance to go along the waypoints from the start (the dense term's scale).
    start_to_go: f64,
    /// Physics steps simulated by this environment so far (every replay included).
    physics_steps: AtomicU64,
}

impl PwEnv {
    /// The environment of `task` with the given reward.
    pub fn new(task: Task, reward: PwReward) -> Result<PwEnv, CemError> {
        if task.horizon == 0 || task.segment_steps == 0 {
            return Err(CemError(format!(
                "task {:?} has no steps or empty segments",
                task.name
            )));
        }
        if task.password.is_empty() || task.password.iter().any(|&b| b >= task.buttons.len()) {
            return Err(CemError(format!(
                "task {:?} has an empty password or one naming no button",
                task.name
            )));
        }
        let waypoints: Vec<[f64; 2]> = task
            .password
            .iter()
            .map(|&b| task.buttons[b])
            .chain(std::iter::once(task.target))
            .collect();
        let mut env = PwEnv {
            task,
            reward,
            waypoints,
            start_to_go: 1.0,
            physics_steps: AtomicU64::new(0),
        };
        env.start_to_go = env.to_go(env.task.start, 0).max(1e-9);
        Ok(env)
    }

    /// The task.
    pub fn task(&self) -> &Task {
        &self.task
    }

    /// The waypoints: the password's button centres in order, then the target.
    pub fn waypoints(&self) -> &[[f64; 2]] {
        &self.waypoints
    }

    /// Physics steps simulated so far by this environment; over the task's horizon, whole
    /// simulator runs' worth.
    pub fn physics_steps(&self) -> u64 {
        self.physics_steps.load(Ordering::Relaxed)
    }

    /// The waypoint index of `s`: `len + 1` at the target, `len` once the walls are open,
    /// else the longest `k` such that the presses end with the password's first `k` buttons.
    pub fn waypoint(&self, s: &Summary) -> usize {
        let password = &self.task.password;
        let len = password.len();
        if s.reached_at.is_some() {
            return len + 1;
        }
        if s.opened_at.is_some() {
            return len;
        }
        (0..=len)
            .rev()
            .find(|&k| {
                s.presses.len() >= k
                    && s.presses[s.presses.len() - k..]
                        .iter()
                        .map(|&(_, b)| b)
                        .eq(password[..k].iter().copied())
            })
            .unwrap_or(0)
    }

    /// The distance still to go from `p` with waypoint `k` next: to `W[k]`, then along the
    /// waypoints to the target (0 once the target is reached).
    pub fn to_go(&self, p: [f64; 2], k: usize) -> f64 {
        let w = &self.waypoints;
        if k >= w.len() {
            return 0.0;
        }
        distance(p, w[k])
            + w[k..]
                .windows(2)
                .map(|pair| distance(pair[0], pair[1]))
                .sum::<f64>()
    }

    /// A fresh episode at the start.
    fn episode(&self) -> Episode<'_> {
        Episode {
            env: self,
            world: World::new(&self.task),
            s: self.initial_summary(),
        }
    }

    /// The summary of an episode at its start.
    pub(crate) fn initial_summary(&self) -> Summary {
        Summary {
            t: 0,
            on: vec![false; self.task.buttons.len()],
            presses: Vec::new(),
            opened_at: None,
            reached_at: None,
            position: self.task.start,
            best: 0,
        }
    }

    /// From the committed state `s` (cloned), simulates `actions` (flat, scored, stopping at
    /// the target); the episode and the reward of `actions`.
    fn replay(&self, s: &PwState, actions: &[f64]) -> (Episode<'_>, f64) {
        let mut e = Episode {
            env: self,
            world: s.world.clone(),
            s: s.summary.clone(),
        };
        let mut total = 0.0;
        for a in actions.chunks(SEGMENT_ACTIONS) {
            if e.s.t >= self.task.horizon || e.s.reached_at.is_some() {
                break;
            }
            total += e.segment(a, true, true);
        }
        (e, total)
    }

    /// The summary of a whole run of `theta` (every segment, not stopping at the target):
    /// what `password_locomotion::simulate` reports, computed step by step.
    pub fn run(&self, theta: &[f64]) -> Summary {
        let mut e = self.episode();
        for a in theta.chunks(SEGMENT_ACTIONS) {
            e.segment(a, false, false);
        }
        e.s
    }
}

impl Env for PwEnv {
    type State = PwState;

    fn initial(&self) -> PwState {
        PwState {
            committed: Vec::new(),
            summary: self.initial_summary(),
            world: World::new(&self.task),
        }
    }

    fn action_dim(&self) -> usize {
        SEGMENT_ACTIONS
    }

    fn action_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![-1.0; SEGMENT_ACTIONS], vec![1.0; SEGMENT_ACTIONS])
    }

    fn steps_left(&self, s: &PwState) -> usize {
        self.task.segments().saturating_sub(s.segments())
    }

    /// Commits the segment `a`: simulates it from the committed state (one call), and
    /// returns its reward.
    fn step(&self, s: &mut PwState, a: &[f64]) -> f64 {
        let (e, reward) = self.replay(s, &a[..SEGMENT_ACTIONS]);
        s.committed.extend_from_slice(&a[..SEGMENT_ACTIONS]);
        s.summary = e.s;
        s.world = e.world;
        reward
    }

    /// The reward of `actions` after the committed state.
    fn segment_reward(&self, s: &PwState, actions: &[f64]) -> f64 {
        self.replay(s, actions).1
    }

    fn success(&self, s: &PwState) -> bool {
        s.summary.reached_at.is_some()
    }

    /// The planner's progress: the furthest waypoint index reached over `len + 1`.
    fn progress(&self, s: &PwState) -> f64 {
        s.summary.best as f64 / (self.task.password.len() + 1) as f64
    }
}

/// The CEM-MPC settings used for password locomotion: a horizon of 4 segments (4 s, enough to
/// walk between the two buttons furthest apart), 32 candidates, 6 elites, 3 iterations, one
/// segment committed per decision.
pub fn default_settings(seed: u64) -> CemSettings {
    CemSettings {
        horizon: 4,
        population: 32,
        elites: 6,
        iterations: 3,
        execute: 1,
        keep_elites: 4,
        seed,
        ..CemSettings::default()
    }
}

/// What [`solve`] returns: the controller's result and the physics steps it simulated.
#[derive(Clone, Debug, PartialEq)]
pub struct PwResult {
    /// The controller's result; `actions` are the committed segments of the best episode
    /// (padded with standing still to a whole theta by [`theta`]).
    pub mpc: MpcResult,
    /// Physics steps simulated.
    pub physics_steps: u64,
}

/// The whole theta of `actions` (committed segments), padded with standing still (zeros).
pub fn theta(task: &Task, actions: &[f64]) -> Vec<f64> {
    let mut theta: Vec<f64> = actions.iter().copied().take(task.theta_len()).collect();
    theta.resize(task.theta_len(), 0.0);
    theta
}

/// Runs the CEM-MPC on `task` with `reward` within `budget` (on the current rayon pool).
pub fn solve(
    task: &Task,
    reward: PwReward,
    settings: &CemSettings,
    budget: &Budget,
) -> Result<PwResult, CemError> {
    let env = PwEnv::new(task.clone(), reward)?;
    let mpc = crate::cem_mpc::run(&env, settings, budget)?;
    Ok(PwResult {
        mpc,
        physics_steps: env.physics_steps(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use password_locomotion::{simulate, task};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn the_step_sequence_reproduces_simulate() {
        for n in [1, 13] {
            let task = task(n);
            let env = PwEnv::new(task.clone(), PwReward::Shaped).unwrap();
            let mut rng = ChaCha8Rng::seed_from_u64(n as u64);
            let theta: Vec<f64> = (0..task.theta_len())
                .map(|_| rng.random_range(-1.2..1.2))
                .collect();
            let o = simulate(&task, &theta);
            let whole = env.run(&theta);
            assert_eq!(whole.presses, o.presses);
            assert_eq!(whole.opened_at, o.opened_at);
            assert_eq!(whole.reached_at, o.reached_at);
            assert_eq!(whole.position, *o.path.last().unwrap());
            assert_eq!(whole.t, task.horizon);
            // Env steps, one segment each, up to the target (where an episode ends).
            let mut s = env.initial();
            let mut total = 0.0;
            for a in theta.chunks(SEGMENT_ACTIONS) {
                if env.done(&s) {
                    break;
                }
                total += env.step(&mut s, a);
            }
            assert!(total.is_finite());
            let stop = s.summary.t;
            assert_eq!(s.summary.reached_at, o.reached_at);
            let upto: Vec<_> = o.presses.iter().filter(|p| p.0 < stop).copied().collect();
            assert_eq!(s.summary.presses, upto);
            assert_eq!(s.summary.position, o.path[stop - 1]);
        }
    }

    #[test]
    fn a_scripted_walk_is_rewarded_per_waypoint() {
        // Password [1]: this translation walks over button 1 (and on, past the target), which
        // opens the walls.
        const TOWARDS_BUTTON_1: [f64; 2] = [0.0, 1.0];
        let task = task(2);
        let env = PwEnv::new(task.clone(), PwReward::Sparse).unwrap();
        let mut s = env.initial();
        let mut total = 0.0;
        while !env.done(&s) {
            total += env.step(&mut s, &TOWARDS_BUTTON_1);
        }
        assert!(s.summary.opened_at.is_some());
        assert_eq!(env.progress(&s), 0.5);
        assert!((total - 0.5).abs() < 1e-12, "{total}");
        // The shaped reward prefers walking towards button 1 to standing still.
        let shaped = PwEnv::new(task.clone(), PwReward::Shaped).unwrap();
        let still = shaped.segment_reward(&shaped.initial(), &[0.0; SEGMENT_ACTIONS].repeat(3));
        let walk = shaped.segment_reward(&shaped.initial(), &TOWARDS_BUTTON_1.repeat(3));
        assert!(walk > still, "{walk} vs {still}");
        assert!(env.physics_steps() > 0);
    }

    fn small() -> CemSettings {
        CemSettings {
            horizon: 3,
            population: 12,
            elites: 3,
            iterations: 2,
            ..default_settings(0)
        }
    }

    #[test]
    fn budget_exhaustion_returns_a_result() {
        let task = task(12);
        let r = solve(&task, PwReward::Sparse, &small(), &Budget::calls(30)).unwrap();
        assert!(!r.mpc.solved);
        assert!((30..=31).contains(&r.mpc.calls), "{}", r.mpc.calls);
        assert!(r.mpc.progress < 1.0);
        assert!(r.physics_steps > 0);
    }

    #[test]
    fn same_seed_same_result_on_one_and_two_threads() {
        let task = task(5);
        let go = |threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| solve(&task, PwReward::Shaped, &small(), &Budget::calls(60)).unwrap())
        };
        let (a, b) = (go(1), go(2));
        assert_eq!(a.mpc.actions, b.mpc.actions);
        assert_eq!(a.mpc.calls, b.mpc.calls);
        assert_eq!(a.mpc.progress, b.mpc.progress);
        assert_eq!(a.physics_steps, b.physics_steps);
    }
}
