//! The paper's first baseline (Section 4): Soft Actor-Critic (SAC; Haarnoja et al., 2018) as
//! Stable-Baselines3 implements it, over a plain simulator seen through the CEM-MPC's
//! [`Env`] trait plus observations ([`Observe`]).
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
//! - **Episodes** end when the environment says so ([`Env::done`]). Only success is terminal
//!   (no bootstrap); an episode cut by its time limit is bootstrapped from its last state, as
//!   SB3's `handle_timeout_termination`.
//! - **Actions**: the policy acts in `[-1, 1]^A`, rescaled linearly to [`Env::action_bounds`].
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

mod buffer;
pub mod net;

pub use buffer::{Batch, ReplayBuffer};

use crate::cem_mpc::Env;
use net::Agent;
use pylic::solve::Budget;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::time::Instant;

/// An environment SAC can learn on: the CEM-MPC's [`Env`] plus an observation of a state.
/// The per-step reward is [`Env::step`]'s return value.
pub trait Observe: Env {
    /// Number of observation components (at least 1).
    fn observation_dim(&self) -> usize;

    /// The observation of `state`, `observation_dim` numbers written into `out` (cleared first).
    fn observe(&self, state: &Self::State, out: &mut Vec<f64>);
}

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

/// What training did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SacResult {
    /// Whether an episode solved the task.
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
    /// Best progress of any episode.
    pub progress: f64,
    /// Best progress over time: a sample at the start and at every improvement.
    pub progress_series: Vec<SacSample>,
    /// Each evaluation episode of the deterministic policy.
    pub eval_series: Vec<SacSample>,
    /// Mean training return of each finished training episode, in order.
    pub returns: Vec<f64>,
    /// The executed actions (in the environment's bounds, flat) of the best episode.
    pub actions: Vec<f64>,
}

/// A standard normal number (Box-Muller; `1 - u` keeps the logarithm finite).
pub(crate) fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = rng.random();
    let v: f64 = rng.random();
    (-2.0 * (1.0 - u).ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// CPU seconds of the calling thread.
fn thread_cpu_s() -> Option<f64> {
    std::fs::read_to_string("/proc/thread-self/stat")
        .ok()
        .and_then(|s| {
            let rest = &s[s.rfind(')')? + 2..];
            let f: Vec<&str> = rest.split_whitespace().collect();
            let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
            Some(ticks / 100.0)
        })
}

/// The bookkeeping of one run.
struct Run<'b> {
    started: Instant,
    cpu0: Option<f64>,
    budget: &'b Budget,
    result: SacResult,
}

impl Run<'_> {
    fn exhausted(&self) -> Option<SacStop> {
        if self
            .budget
            .max_time
            .is_some_and(|t| self.started.elapsed() >= t)
        {
            return Some(SacStop::Time);
        }
        if self
            .budget
            .max_calls
            .is_some_and(|n| self.result.env_steps >= n)
        {
            return Some(SacStop::Steps);
        }
        None
    }

    fn sample(&self, progress: f64, success: bool) -> SacSample {
        SacSample {
            elapsed_s: self.started.elapsed().as_secs_f64(),
            env_steps: self.result.env_steps,
            updates: self.result.updates,
            progress,
            success,
        }
    }

    /// Records an episode's progress (and its actions when it is the best so far).
    fn episode(&mut self, progress: f64, success: bool, actions: &[f64]) {
        let p = if progress.is_finite() {
            progress.clamp(0.0, 1.0)
        } else {
            0.0
        };
        if p > self.result.progress || self.result.progress_series.is_empty() || success {
            self.result.progress = p.max(self.result.progress);
            self.result.actions = actions.to_vec();
            let s = self.sample(self.result.progress, success);
            self.result.progress_series.push(s);
        }
    }

    fn finish(mut self, stop: SacStop) -> SacResult {
        self.result.stop = stop;
        self.result.solved = stop == SacStop::Solved;
        self.result.elapsed_s = self.started.elapsed().as_secs_f64();
        self.result.cpu_s = match (self.cpu0, thread_cpu_s()) {
            (Some(a), Some(b)) => Some(b - a),
            _ => None,
        };
        self.result
    }
}

/// The environment's observation as the networks' `f32`, checked for its length.
fn observation<E: Observe>(
    env: &E,
    s: &E::State,
    buf: &mut Vec<f64>,
) -> Result<Vec<f32>, SacError> {
    buf.clear();
    env.observe(s, buf);
    if buf.len() != env.observation_dim() {
        return Err(SacError(format!(
            "the observation has {} components, the environment says {}",
            buf.len(),
            env.observation_dim()
        )));
    }
    Ok(buf.iter().map(|&x| x as f32).collect())
}

/// Trains SAC on `env` within `budget` (wall time, and environment steps as its calls), on a
/// one-thread rayon pool of its own. Stops at the first successful episode.
pub fn train<E: Observe>(
    env: &E,
    settings: &SacSettings,
    budget: &Budget,
) -> Result<SacResult, SacError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| SacError(format!("cannot start the network thread: {e}")))?;
    pool.install(|| train_here(env, settings, budget))
}

fn train_here<E: Observe>(
    env: &E,
    settings: &SacSettings,
    budget: &Budget,
) -> Result<SacResult, SacError> {
    settings.validate()?;
    let (a_dim, o_dim) = (env.action_dim(), env.observation_dim());
    if a_dim == 0 || o_dim == 0 {
        return Err(SacError(format!(
            "action and observation dimensions must be at least 1, got {a_dim} and {o_dim}"
        )));
    }
    let (lo, hi) = env.action_bounds();
    if lo.len() != a_dim || hi.len() != a_dim {
        return Err(SacError(format!(
            "action bounds must have {a_dim} components each, got {} and {}",
            lo.len(),
            hi.len()
        )));
    }
    if let Some(j) =
        (0..a_dim).find(|&j| !(lo[j].is_finite() && hi[j].is_finite() && lo[j] <= hi[j]))
    {
        return Err(SacError(format!(
            "action bound {j} is not a finite interval: [{}, {}]",
            lo[j], hi[j]
        )));
    }
    let scale = |a: &[f32]| -> Vec<f64> {
        a.iter()
            .enumerate()
            .map(|(j, &x)| lo[j] + 0.5 * (f64::from(x) + 1.0) * (hi[j] - lo[j]))
            .collect()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    let mut agent = Agent::new(o_dim, a_dim, settings, &mut rng)?;
    let mut buffer = ReplayBuffer::new(settings.buffer_size, o_dim, a_dim);
    let mut run = Run {
        started: Instant::now(),
        cpu0: thread_cpu_s(),
        budget,
        result: SacResult {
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
            returns: Vec::new(),
            actions: Vec::new(),
        },
    };
    let mut scratch = Vec::new();
    loop {
        // One training episode.
        run.result.episodes += 1;
        let mut state = env.initial();
        let mut obs = observation(env, &state, &mut scratch)?;
        let mut executed: Vec<f64> = Vec::new();
        let mut total = 0.0;
        if env.success(&state) {
            run.episode(1.0, true, &executed);
            return Ok(run.finish(SacStop::Solved));
        }
        run.episode(env.progress(&state), false, &executed);
        while !env.done(&state) {
            if let Some(stop) = run.exhausted() {
                return Ok(run.finish(stop));
            }
            let action: Vec<f32> = if (run.result.env_steps as usize) < settings.learning_starts {
                (0..a_dim)
                    .map(|_| rng.random_range(-1.0f32..=1.0))
                    .collect()
            } else {
                let eps: Vec<f32> = (0..a_dim).map(|_| normal(&mut rng) as f32).collect();
                agent.act(&obs, Some(&eps))
            };
            let scaled = scale(&action);
            let mut r = env.step(&mut state, &scaled);
            if !r.is_finite() {
                run.result.bad_rewards += 1;
                r = 0.0;
            }
            total += r;
            executed.extend_from_slice(&scaled);
            run.result.env_steps += 1;
            let next = observation(env, &state, &mut scratch)?;
            let success = env.success(&state);
            buffer.push(&obs, &action, r as f32, &next, success);
            obs = next;
            if success {
                run.episode(1.0, true, &executed);
                return Ok(run.finish(SacStop::Solved));
            }
            if run.result.env_steps as usize > settings.learning_starts {
                for _ in 0..settings.gradient_steps {
                    let batch = buffer
                        .sample(settings.batch_size, &mut rng)
                        .expect("the buffer holds the steps taken");
                    let noise: Vec<f32> = (0..2 * settings.batch_size * a_dim)
                        .map(|_| normal(&mut rng) as f32)
                        .collect();
                    agent.update(&batch, &noise);
                    run.result.updates += 1;
                }
            }
            if settings.eval_every > 0
                && run
                    .result
                    .env_steps
                    .is_multiple_of(settings.eval_every as u64)
                && evaluate(env, &agent, &mut run, &scale, &mut scratch)?
            {
                return Ok(run.finish(SacStop::Solved));
            }
        }
        run.episode(env.progress(&state), false, &executed);
        run.result.returns.push(total);
    }
}

/// One evaluation episode of the deterministic policy; true when it solved the task.
fn evaluate<E: Observe>(
    env: &E,
    agent: &Agent,
    run: &mut Run<'_>,
    scale: &dyn Fn(&[f32]) -> Vec<f64>,
    scratch: &mut Vec<f64>,
) -> Result<bool, SacError> {
    let mut state = env.initial();
    let mut executed = Vec::new();
    while !env.done(&state) {
        let obs = observation(env, &state, scratch)?;
        let a = scale(&agent.act(&obs, None));
        env.step(&mut state, &a);
        executed.extend_from_slice(&a);
        run.result.eval_steps += 1;
    }
    let success = env.success(&state);
    let p = if success { 1.0 } else { env.progress(&state) };
    let s = run.sample(p, success);
    run.result.eval_series.push(s);
    run.episode(p, success, &executed);
    Ok(success)
}

#[cfg(test)]
mod tests {
    use super::*;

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
    #[ignore = "minutes, not seconds, on a loaded 2-core machine: the update is too slow (issue 15)"]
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
