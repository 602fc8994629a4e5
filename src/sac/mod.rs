//! The paper's first baseline (Section 4): Soft Actor-Critic (SAC; Haarnoja et al., 2018) as
//! Stable-Baselines3 implements it, over a plain simulator seen through the CEM-MPC's
//! [`Env`](crate::cem_mpc::Env) trait plus observations ([`Observe`]), or through [`SacEnv`]
//! directly where the simulator's state cannot be cloned (`env.rs`); the loop is `train.rs`.
//!
//! # What it is
//! - **Networks** ([`net`]): a tanh-squashed diagonal Gaussian actor and twin Q critics, each an
//!   MLP of `[256, 256]` ReLU layers, on burn's Flex CPU backend with autodiff (chosen by a
//!   measurement, see `BENCHMARKS.md`), in `f32`.
//! - **Defaults** ([`SacSettings::default`], SB3's): Adam with learning rate `3e-4` for actor,
//!   critics and entropy coefficient; buffer `1e6`; `learning_starts` 100 (uniform random
//!   actions before); batch 256; `tau` 0.005; `gamma` 0.99; one gradient step per environment
//!   step; critic loss `0.5 * (MSE(Q1, y) + MSE(Q2, y))` with
//!   `y = r + gamma * (1 - terminal) * (min(Q1', Q2')(s', a') - alpha * log pi(a'|s'))`;
//!   `ent_coef = 'auto'`: `log alpha` learned from `alpha = 1` towards the target entropy
//!   `-dim(A)`; log standard deviation clamped to `[-20, 2]`.
//! - **One update** follows SB3's `SAC.train` in order: sample a batch; the policy's actions and
//!   log-probabilities on it; the entropy coefficient's loss and step (the coefficient used in
//!   this update is the value before the step); the target; the critic step; the actor's loss
//!   with the updated critics; the actor step; the Polyak update of the target critics.
//! - **Episodes** end when the environment says so ([`SacEnv::done`]). Only success is terminal
//!   (no bootstrap); an episode cut by its time limit is bootstrapped from its last state, as
//!   SB3's `handle_timeout_termination`.
//! - **Actions**: the policy acts in `[-1, 1]^A`, rescaled linearly to
//!   [`SacEnv::action_bounds`].
//! - **Network sizes** are settings ([`SacSettings::hidden`]): the case studies use SB3's
//!   `[256, 256]`; the unit tests' tiny task uses smaller ones so that it learns in seconds.
//!
//! # Determinism
//! Weights (PyTorch's default `U(-1/sqrt(fan_in), 1/sqrt(fan_in))`), the exploration noise,
//! the uniform warm-up actions and the replay indices are all drawn from one ChaCha8 stream
//! seeded by [`SacSettings::seed`]; burn's own generator is never used. The network math runs
//! on one thread: [`train`] runs inside a one-thread rayon pool of its own (burn's Flex backend
//! parallelises matrix products on the current rayon pool). So the same seed gives the same
//! learning curve, as long as the run stops on its step budget or on success (a wall-time limit
//! stops at a point that depends on the machine).
//!
//! # Progress over training time
//! Every [`SacSettings::eval_every`] environment steps the deterministic policy (the mean
//! action, SB3's `predict(deterministic=True)`) runs one evaluation episode. The result's
//! `progress_series` is the best progress of any episode so far (training or evaluation, as the
//! other methods report the best they found), `eval_series` the evaluation episodes' own
//! progress; the task is solved by the first episode of either kind that succeeds.
//!
//! # Multitask
//! [`train_multitask`] trains one policy on several tasks (the same action and observation
//! spaces): each training episode is on a task drawn from the seeded stream; at the start and
//! every `eval_every` environment steps the deterministic policy runs one episode on every
//! task ([`SacResult::tasks`]: each task's evaluations, best progress over time and first
//! solving evaluation). A task counts as solved by an evaluation only (the policy solves it),
//! not by an exploring training episode (recorded beside it); the run stops when every task
//! has been solved, or on the budget.

mod buffer;
mod env;
pub mod net;
mod train;

pub use buffer::{Batch, ReplayBuffer};
pub use env::{Observe, SacEnv};
pub use train::{train, train_multitask};

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::fmt;

/// SAC's settings; the defaults are SB3's (see the module docs) plus the evaluation period.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SacSettings {
    /// Adam learning rate of actor, critics and entropy coefficient.
    pub learning_rate: f64,
    /// Replay buffer capacity, in transitions.
    pub buffer_size: usize,
    /// Environment steps taken with uniform random actions before learning starts.
    pub learning_starts: usize,
    /// Minibatch size.
    pub batch_size: usize,
    /// Polyak coefficient of the target critics.
    pub tau: f64,
    /// Discount factor.
    pub gamma: f64,
    /// Gradient steps per environment step (SB3: `train_freq = 1`, `gradient_steps = 1`).
    pub gradient_steps: usize,
    /// Hidden layer widths of actor and critics.
    pub hidden: Vec<usize>,
    /// Initial entropy coefficient `alpha` (learned from there: SB3's `'auto'`).
    pub init_alpha: f64,
    /// Target entropy; `None` is SB3's `-dim(A)`.
    pub target_entropy: Option<f64>,
    /// Environment steps between evaluation episodes of the deterministic policy (0: none).
    pub eval_every: usize,
    /// Seed of the one generator behind weights, noise, warm-up actions and replay sampling.
    pub seed: u64,
}

impl Default for SacSettings {
    fn default() -> Self {
        SacSettings {
            learning_rate: 3e-4,
            buffer_size: 1_000_000,
            learning_starts: 100,
            batch_size: 256,
            tau: 0.005,
            gamma: 0.99,
            gradient_steps: 1,
            hidden: vec![256, 256],
            init_alpha: 1.0,
            target_entropy: None,
            eval_every: 2_000,
            seed: 0,
        }
    }
}

impl SacSettings {
    /// These settings with the fields of the JSON object `text` replacing theirs (for
    /// `--sac-config`); unknown fields and bad values are errors.
    pub fn patched(&self, text: &str) -> Result<SacSettings, String> {
        let mut base = serde_json::to_value(self).map_err(|e| e.to_string())?;
        let patch: serde_json::Value =
            serde_json::from_str(text).map_err(|e| format!("--sac-config: {e}"))?;
        let serde_json::Value::Object(fields) = patch else {
            return Err("--sac-config must be a JSON object".into());
        };
        for (k, v) in fields {
            base[k] = v;
        }
        let s: SacSettings =
            serde_json::from_value(base).map_err(|e| format!("--sac-config: {e}"))?;
        s.validate().map_err(|e| e.to_string())?;
        Ok(s)
    }

    /// Checks the settings, saying which one is wrong.
    pub fn validate(&self) -> Result<(), SacError> {
        let bad = |what: String| Err(SacError(what));
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return bad(format!(
                "learning_rate must be positive, got {}",
                self.learning_rate
            ));
        }
        if self.buffer_size == 0 || self.batch_size == 0 {
            return bad("buffer_size and batch_size must be at least 1".into());
        }
        if !(0.0..=1.0).contains(&self.tau) || !(0.0..=1.0).contains(&self.gamma) {
            return bad(format!(
                "tau and gamma must lie in [0, 1], got {} and {}",
                self.tau, self.gamma
            ));
        }
        if self.hidden.is_empty() || self.hidden.contains(&0) {
            return bad(format!(
                "hidden widths must be at least 1, got {:?}",
                self.hidden
            ));
        }
        if !(self.init_alpha.is_finite() && self.init_alpha > 0.0) {
            return bad(format!(
                "init_alpha must be positive, got {}",
                self.init_alpha
            ));
        }
        if self.target_entropy.is_some_and(|t| !t.is_finite()) {
            return bad("target_entropy must be finite".into());
        }
        Ok(())
    }
}

/// A bad setting or environment, said in words.
#[derive(Clone, Debug, PartialEq)]
pub struct SacError(pub String);

impl fmt::Display for SacError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "SAC: {}", self.0)
    }
}

impl std::error::Error for SacError {}

/// Why training stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SacStop {
    /// An episode (training or evaluation) solved the task.
    Solved,
    /// The wall-time budget ran out.
    Time,
    /// The budget of environment steps ran out.
    Steps,
}

/// One point of a series over training time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SacSample {
    /// The task (its index among a multitask run's tasks; 0 in a single-task run).
    #[serde(default)]
    pub task: usize,
    /// Seconds since training started.
    pub elapsed_s: f64,
    /// Training environment steps so far.
    pub env_steps: u64,
    /// Gradient updates so far.
    pub updates: u64,
    /// Progress (best so far, or the evaluation episode's own).
    pub progress: f64,
    /// Whether the episode succeeded (evaluation series; `true` at the solve in the best series).
    pub success: bool,
}

/// One task's record in a run: its evaluation episodes of the deterministic policy.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TaskRecord {
    /// Best progress of its evaluation episodes.
    pub progress: f64,
    /// Its best evaluation progress over training time: the first evaluation and every
    /// improvement.
    pub progress_series: Vec<SacSample>,
    /// The first evaluation episode that solved it.
    pub solved_at: Option<SacSample>,
    /// The end of the first training (exploring) episode that solved it (multitask runs).
    pub train_solved_at: Option<SacSample>,
    /// The executed actions (in the environment's bounds, flat) of its best evaluation.
    pub actions: Vec<f64>,
}

/// What training did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SacResult {
    /// Whether an episode solved the task (multitask: evaluations solved every task).
    pub solved: bool,
    /// Why it stopped.
    pub stop: SacStop,
    /// Wall seconds it ran.
    pub elapsed_s: f64,
    /// CPU seconds of the training thread (network math and simulation; `None` where the
    /// platform has no per-thread clock).
    pub cpu_s: Option<f64>,
    /// Training environment steps.
    pub env_steps: u64,
    /// Environment steps of evaluation episodes.
    pub eval_steps: u64,
    /// Gradient updates.
    pub updates: u64,
    /// Training episodes started.
    pub episodes: u64,
    /// Steps whose reward was not finite (stored as 0 so learning goes on).
    pub bad_rewards: u64,
    /// Best progress of any episode (multitask: the mean over tasks of their best evaluation
    /// progress).
    pub progress: f64,
    /// Best progress over time: a sample at the start and at every improvement.
    pub progress_series: Vec<SacSample>,
    /// Each evaluation episode of the deterministic policy, in order.
    pub eval_series: Vec<SacSample>,
    /// Each task's evaluations (one task in a single-task run).
    pub tasks: Vec<TaskRecord>,
    /// Mean training return of each finished training episode, in order.
    pub returns: Vec<f64>,
    /// The executed actions (in the environment's bounds, flat) of the best episode
    /// (single-task runs; see [`TaskRecord::actions`] for each task's).
    pub actions: Vec<f64>,
}

impl SacResult {
    /// The record of a run over `tasks` tasks before it starts.
    fn empty(tasks: usize) -> SacResult {
        SacResult {
            solved: false,
            stop: SacStop::Steps,
            elapsed_s: 0.0,
            cpu_s: None,
            env_steps: 0,
            eval_steps: 0,
            updates: 0,
            episodes: 0,
            bad_rewards: 0,
            progress: 0.0,
            progress_series: Vec::new(),
            eval_series: Vec::new(),
            tasks: vec![TaskRecord::default(); tasks],
            returns: Vec::new(),
            actions: Vec::new(),
        }
    }
}

/// A standard normal number (Box-Muller; `1 - u` keeps the logarithm finite).
pub(crate) fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = rng.random();
    let v: f64 = rng.random();
    (-2.0 * (1.0 - u).ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cem_mpc::Env;
    use pylic::solve::Budget;

    /// A point on a line, from 0 to `goal` in at most `steps` moves of at most `speed`; the
    /// reward is the distance gained, the observation the position, the gap and the time.
    struct Point {
        goal: f64,
        speed: f64,
        steps: usize,
    }

    impl Env for Point {
        type State = (f64, usize);
        fn initial(&self) -> (f64, usize) {
            (0.0, 0)
        }
        fn action_dim(&self) -> usize {
            1
        }
        fn action_bounds(&self) -> (Vec<f64>, Vec<f64>) {
            (vec![-self.speed], vec![self.speed])
        }
        fn steps_left(&self, s: &(f64, usize)) -> usize {
            self.steps - s.1
        }
        fn step(&self, s: &mut (f64, usize), a: &[f64]) -> f64 {
            let before = (self.goal - s.0).abs();
            s.0 += a[0];
            s.1 += 1;
            before - (self.goal - s.0).abs()
        }
        fn success(&self, s: &(f64, usize)) -> bool {
            (self.goal - s.0).abs() < 0.1
        }
        fn progress(&self, s: &(f64, usize)) -> f64 {
            (1.0 - (self.goal - s.0).abs() / self.goal).clamp(0.0, 1.0)
        }
    }

    impl Observe for Point {
        fn observation_dim(&self) -> usize {
            3
        }
        fn observe(&self, s: &(f64, usize), out: &mut Vec<f64>) {
            out.extend([s.0, self.goal - s.0, s.1 as f64 / self.steps as f64]);
        }
    }

    /// 2 m in 16 moves of at most 0.2 m: random moves reach it with a chance of about 1e-5
    /// per episode (the sum's standard deviation is 0.46 m), so a solve is learnt.
    fn point() -> Point {
        Point {
            goal: 2.0,
            speed: 0.2,
            steps: 16,
        }
    }

    /// SB3's defaults with smaller networks and batches, so the test takes seconds.
    fn small() -> SacSettings {
        SacSettings {
            hidden: vec![32, 32],
            batch_size: 64,
            learning_rate: 1e-3,
            eval_every: 160,
            seed: 7,
            ..SacSettings::default()
        }
    }

    #[test]
    fn learns_to_reach_a_point_within_a_fixed_number_of_updates() {
        let r = train(&point(), &small(), &Budget::calls(4_000)).unwrap();
        assert!(
            r.solved,
            "not solved: {:?}",
            (r.stop, r.progress, &r.eval_series)
        );
        assert_eq!(r.stop, SacStop::Solved);
        assert!(
            r.updates > 0 && r.updates <= 4_000 - 100,
            "{} updates",
            r.updates
        );
        assert_eq!(r.progress, 1.0);
        let end: f64 = r.actions.iter().sum();
        assert!(
            (end - 2.0).abs() < 0.1,
            "the best episode reaches the goal: {end}"
        );
        assert!(
            r.actions.iter().all(|a| a.abs() <= 0.2 + 1e-9),
            "actions within bounds"
        );
        assert!(r.eval_steps > 0 && r.cpu_s.is_some());
    }

    #[test]
    fn same_seed_same_learning_curve() {
        let far = Point {
            goal: 50.0, // unreachable: runs until the steps run out
            ..point()
        };
        let go = || train(&far, &small(), &Budget::calls(260)).unwrap();
        let (a, b) = (go(), go());
        assert_eq!(a.stop, SacStop::Steps);
        assert_eq!((a.env_steps, a.updates), (260, 160));
        assert_eq!(a.returns, b.returns);
        assert_eq!(a.actions, b.actions);
        let curve = |r: &SacResult| {
            r.eval_series
                .iter()
                .map(|s| (s.env_steps, s.progress))
                .collect::<Vec<_>>()
        };
        assert_eq!(curve(&a), curve(&b));
        assert_eq!(a.eval_series.len(), 1);
        let other = train(
            &far,
            &SacSettings { seed: 8, ..small() },
            &Budget::calls(260),
        )
        .unwrap();
        assert_ne!(a.returns, other.returns, "the seed matters");
    }

    #[test]
    fn bad_settings_and_environments_are_errors() {
        let e = train(
            &point(),
            &SacSettings {
                tau: 2.0,
                ..small()
            },
            &Budget::calls(10),
        )
        .unwrap_err();
        assert!(e.to_string().starts_with("SAC: tau"), "{e}");
        let p = SacSettings::default()
            .patched(r#"{"batch_size": 32, "hidden": [64]}"#)
            .unwrap();
        assert_eq!((p.batch_size, p.hidden.clone()), (32, vec![64]));
        assert_eq!(p.tau, 0.005, "others kept");
        assert!(
            SacSettings::default()
                .patched(r#"{"batchsize": 3}"#)
                .is_err()
        );
        assert!(SacSettings::default().patched("[1]").is_err());
        assert!(SacSettings::default().patched(r#"{"gamma": -1}"#).is_err());

        struct Short;
        impl Env for Short {
            type State = usize;
            fn initial(&self) -> usize {
                0
            }
            fn action_dim(&self) -> usize {
                1
            }
            fn action_bounds(&self) -> (Vec<f64>, Vec<f64>) {
                (vec![-1.0], vec![1.0])
            }
            fn steps_left(&self, s: &usize) -> usize {
                3 - s
            }
            fn step(&self, s: &mut usize, _: &[f64]) -> f64 {
                *s += 1;
                f64::NAN
            }
            fn success(&self, _: &usize) -> bool {
                false
            }
            fn progress(&self, _: &usize) -> f64 {
                0.0
            }
        }
        impl Observe for Short {
            fn observation_dim(&self) -> usize {
                2
            }
            fn observe(&self, s: &usize, out: &mut Vec<f64>) {
                out.push(*s as f64); // one short
            }
        }
        let e = train(&Short, &small(), &Budget::calls(10)).unwrap_err();
        assert!(
            e.to_string().contains("observation has 1 components"),
            "{e}"
        );
    }
}
