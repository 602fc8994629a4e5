//! The paper's second baseline (Section 4): a Model Predictive Controller whose trajectory
//! optimiser is the Cross Entropy Method (CEM; Pinneri et al., 2021), with the cost of a
//! candidate action sequence defined as its negative cumulative reward.
//!
//! The controller works on a plain, uninstrumented simulator seen through the small trait
//! [`Env`]: a state that can be cloned, a step with an action that returns the step's reward,
//! the reward of a whole segment of actions, action bounds, and whether an episode is over and
//! whether it succeeded. Per decision, from the current state:
//!
//! 1. draw a population of action sequences of `h = min(H, steps left)` actions from a
//!    diagonal Gaussian (mean and standard deviation per action component and step), clipped
//!    to the action bounds;
//! 2. evaluate each candidate's cumulative reward from the current state
//!    ([`Env::segment_reward`]), in parallel on the current rayon pool;
//! 3. keep the `elites` best, refit the mean and the standard deviation to them (smoothed by
//!    `momentum`, the standard deviation floored at `min_std`), and repeat for `iterations`;
//! 4. execute the first `execute` actions of the best sequence found (or of the mean,
//!    [`Execute`]), then shift the mean by the executed actions (warm start, the last action
//!    repeated at the end) and carry the shifted elites into the next decision's first
//!    population (as iCEM does), and repeat until the episode is over.
//!
//! An episode that ends without success is followed by a fresh one (new random draws, from the
//! initial state) while the budget lasts, as the CMA-ES baseline restarts; the result reports
//! the best episode.
//!
//! # What a "call" is
//! One **call** is one evaluation of one candidate: one simulated action sequence of at most
//! `H` actions from the current state (a segment, not a whole episode). Executing a decision
//! (stepping the real state) counts one call as well. The planner's calls are whole simulator
//! runs, so the result also counts the simulated **steps** (actions simulated, candidates and
//! executed ones): for a simulator whose episode has `T` steps, `steps / T` is the number of
//! whole runs' worth of simulation, the figure that compares with the planner's calls. In the
//! marble run a candidate is evaluated by a whole `simulate` call (see
//! [`crate::marble_run::mpc`]), so there one call is one simulator run.
//!
//! # Determinism
//! All samples of an iteration are drawn (ChaCha8, seeded by [`CemSettings::seed`], one stream
//! per episode) before they are evaluated in parallel; rewards are collected in sample order and
//! every reduction (sorting, refitting, choosing) is sequential, ties broken by sample index.
//! The same seed gives the same result whatever the thread count, as long as the run stops on
//! its call budget or on success (a wall-time limit stops at a point that depends on the
//! machine).
//!
//! # Failures
//! A candidate whose reward is NaN, or whose evaluation panics, gets a reward of minus infinity
//! and is counted in [`MpcResult::failures`]; the controller never panics on its own account.
//! Bad settings are reported as [`CemError`].

use pylic::plan::ProgressSample;
use pylic::solve::Budget;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Instant;

/// A simulator as the CEM-MPC sees it: no tracing, just states, steps and rewards.
pub trait Env: Sync {
    /// The simulator's state (cloned to evaluate a candidate from it).
    type State: Clone + Send + Sync;

    /// The state an episode starts from.
    fn initial(&self) -> Self::State;

    /// Number of components of one action (at least 1).
    fn action_dim(&self) -> usize;

    /// Lower and upper bounds of the action components, `action_dim` each (`lower <= upper`).
    fn action_bounds(&self) -> (Vec<f64>, Vec<f64>);

    /// Actions (decisions) left in the episode from `state`; 0 means the episode is over.
    fn steps_left(&self, state: &Self::State) -> usize;

    /// Applies one action (`action_dim` numbers, within the bounds) to `state` and returns the
    /// reward of that step.
    fn step(&self, state: &mut Self::State, action: &[f64]) -> f64;

    /// Cumulative reward of applying `actions` (a whole number of actions, flat) from `state`.
    ///
    /// The default clones the state and sums [`Env::step`] rewards, stopping when the episode
    /// is over; a simulator whose reward is only defined for whole segments overrides it.
    fn segment_reward(&self, state: &Self::State, actions: &[f64]) -> f64 {
        let mut s = state.clone();
        let mut total = 0.0;
        for a in actions.chunks(self.action_dim().max(1)) {
            if self.done(&s) {
                break;
            }
            total += self.step(&mut s, a);
        }
        total
    }

    /// Whether the task is solved in `state`.
    fn success(&self, state: &Self::State) -> bool;

    /// Whether the episode is over in `state` (default: solved, or no steps left).
    fn done(&self, state: &Self::State) -> bool {
        self.success(state) || self.steps_left(state) == 0
    }

    /// The paper's progress of the episode so far, in `[0, 1]` (1 when solved).
    fn progress(&self, state: &Self::State) -> f64;
}

/// Which sequence's first actions a decision executes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Execute {
    /// The best candidate evaluated in this decision.
    Best,
    /// The final mean of the sampling distribution.
    Mean,
}

/// The CEM-MPC's settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CemSettings {
    /// Planning horizon `H`, in actions.
    pub horizon: usize,
    /// Candidates per CEM iteration.
    pub population: usize,
    /// Candidates kept to refit the distribution (at most the population).
    pub elites: usize,
    /// CEM iterations per decision.
    pub iterations: usize,
    /// Initial standard deviation, as a fraction of each component's half range.
    pub init_std: f64,
    /// Smallest standard deviation, as a fraction of each component's half range.
    pub min_std: f64,
    /// Smoothing of the refit: `new = momentum * old + (1 - momentum) * fitted`, in `[0, 1)`.
    pub momentum: f64,
    /// Actions executed per decision (at least 1, at most the horizon).
    pub execute: usize,
    /// Which sequence the decision executes.
    pub execute_from: Execute,
    /// How many of the last decision's elites, shifted, join the next decision's first
    /// population (0: none).
    pub keep_elites: usize,
    /// Start a new episode after one that ended without success, while the budget lasts.
    pub restart: bool,
    /// Seed of the random draws.
    pub seed: u64,
}

impl Default for CemSettings {
    fn default() -> Self {
        CemSettings {
            horizon: 30,
            population: 64,
            elites: 8,
            iterations: 4,
            init_std: 0.5,
            min_std: 0.05,
            momentum: 0.1,
            execute: 1,
            execute_from: Execute::Best,
            keep_elites: 4,
            restart: true,
            seed: 0,
        }
    }
}

/// Why settings or a simulator cannot be run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CemError(pub String);

impl std::fmt::Display for CemError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CEM-MPC: {}", self.0)
    }
}

impl std::error::Error for CemError {}

impl CemSettings {
    /// These settings with the fields named in the JSON object `patch` replaced (how the bench
    /// binaries' `--cem-config` takes them), validated; an unknown field, a value of the wrong
    /// type or settings that do not make sense are errors that say which.
    pub fn patched(&self, patch: &str) -> Result<CemSettings, String> {
        let mut value = serde_json::to_value(self).map_err(|e| e.to_string())?;
        let patch: serde_json::Value =
            serde_json::from_str(patch).map_err(|e| format!("--cem-config: {e}"))?;
        let serde_json::Value::Object(patch) = patch else {
            return Err("--cem-config must be a JSON object".into());
        };
        for (k, v) in patch {
            if value.get(&k).is_none() {
                let known: Vec<&str> = value
                    .as_object()
                    .map(|o| o.keys().map(String::as_str).collect())
                    .unwrap_or_default();
                return Err(format!(
                    "--cem-config: unknown setting {k:?}; known settings: {}",
                    known.join(", ")
                ));
            }
            value[k] = v;
        }
        let settings: CemSettings =
            serde_json::from_value(value).map_err(|e| format!("--cem-config: {e}"))?;
        settings.validate().map_err(|e| e.to_string())?;
        Ok(settings)
    }

    /// Checks that the settings make sense.
    pub fn validate(&self) -> Result<(), CemError> {
        let err = |m: String| Err(CemError(m));
        if self.horizon == 0 {
            return err("horizon must be at least 1".into());
        }
        if self.population == 0 {
            return err("population must be at least 1".into());
        }
        if self.elites == 0 || self.elites > self.population {
            return err(format!(
                "elites must be between 1 and the population ({}), got {}",
                self.population, self.elites
            ));
        }
        if self.iterations == 0 {
            return err("iterations must be at least 1".into());
        }
        if self.execute == 0 || self.execute > self.horizon {
            return err(format!(
                "execute must be between 1 and the horizon ({}), got {}",
                self.horizon, self.execute
            ));
        }
        if !(self.init_std.is_finite() && self.init_std > 0.0) {
            return err(format!("init_std must be positive, got {}", self.init_std));
        }
        if !(self.min_std.is_finite() && self.min_std >= 0.0) {
            return err(format!(
                "min_std must be non-negative, got {}",
                self.min_std
            ));
        }
        if !(0.0..1.0).contains(&self.momentum) {
            return err(format!("momentum must be in [0, 1), got {}", self.momentum));
        }
        Ok(())
    }
}

/// Why the controller stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum MpcStop {
    /// An episode solved the task.
    Solved,
    /// The wall-time budget ran out.
    Time,
    /// The call budget ran out.
    Calls,
    /// An episode ended without success and restarts are off.
    EpisodeOver,
}

/// What the controller achieved.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MpcResult {
    /// Whether an episode solved the task.
    pub solved: bool,
    /// Why it stopped.
    pub stop: MpcStop,
    /// Seconds it ran (until solved, or the whole budget).
    pub elapsed_s: f64,
    /// Calls (see the module docs: one per candidate evaluated, one per executed decision).
    pub calls: u64,
    /// Actions simulated (candidates' and executed ones).
    pub steps: u64,
    /// Episodes started.
    pub episodes: u32,
    /// Decisions executed, over all episodes.
    pub decisions: u64,
    /// Candidates whose reward was NaN or whose evaluation panicked.
    pub failures: u64,
    /// Best progress of any episode.
    pub progress: f64,
    /// Best progress over time: a sample at the start and at every improvement.
    pub progress_series: Vec<ProgressSample>,
    /// The executed actions of the best episode (flat; the solution when solved).
    pub actions: Vec<f64>,
}

/// A standard normal number (Box-Muller; `1 - u` keeps the logarithm finite).
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = rng.random();
    let v: f64 = rng.random();
    (-2.0 * (1.0 - u).ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// A candidate's reward, minus infinity for NaN or a panic (the flag says which).
fn evaluate<E: Env>(env: &E, state: &E::State, actions: &[f64]) -> (f64, bool) {
    match catch_unwind(AssertUnwindSafe(|| env.segment_reward(state, actions))) {
        Ok(r) if !r.is_nan() => (r, false),
        _ => (f64::NEG_INFINITY, true),
    }
}

/// The shifted copy of a flat sequence: the first `by` actions dropped, the last action
/// repeated to length `len` actions.
fn shifted(seq: &[f64], d: usize, by: usize, len: usize) -> Vec<f64> {
    let mut out: Vec<f64> = seq.get(by * d..).unwrap_or(&[]).to_vec();
    let last: Vec<f64> = if out.len() >= d {
        out[out.len() - d..].to_vec()
    } else {
        seq.get(seq.len().saturating_sub(d)..)
            .unwrap_or(&[])
            .to_vec()
    };
    out.truncate(len * d);
    while out.len() < len * d && last.len() == d {
        out.extend_from_slice(&last);
    }
    out
}

/// The running state of one controller run.
struct Run<'a> {
    started: Instant,
    budget: &'a Budget,
    result: MpcResult,
}

impl Run<'_> {
    /// Why the budget is spent, if it is.
    fn exhausted(&self) -> Option<MpcStop> {
        let left = self
            .budget
            .remaining(self.result.calls, self.started.elapsed());
        if left.max_calls == Some(0) {
            Some(MpcStop::Calls)
        } else if left.max_time.is_some_and(|t| t.is_zero()) {
            Some(MpcStop::Time)
        } else {
            None
        }
    }

    /// Calls left (`u64::MAX` when unlimited).
    fn calls_left(&self) -> u64 {
        self.budget
            .max_calls
            .map_or(u64::MAX, |m| m.saturating_sub(self.result.calls))
    }

    /// Records a progress value, with a sample when it improves.
    fn progress(&mut self, p: f64, actions: &[f64]) {
        let p = if p.is_finite() {
            p.clamp(0.0, 1.0)
        } else {
            0.0
        };
        if p > self.result.progress || self.result.progress_series.is_empty() {
            self.result.progress = p.max(self.result.progress);
            self.result.actions = actions.to_vec();
            self.result.progress_series.push(ProgressSample {
                elapsed_s: self.started.elapsed().as_secs_f64(),
                calls: self.result.calls,
                progress: self.result.progress,
            });
        }
    }

    /// Finishes with the solving episode's actions.
    fn solved(mut self, executed: &[f64]) -> MpcResult {
        self.progress(1.0, executed);
        self.result.actions = executed.to_vec();
        self.finish(MpcStop::Solved)
    }

    fn finish(mut self, stop: MpcStop) -> MpcResult {
        self.result.stop = stop;
        self.result.solved = stop == MpcStop::Solved;
        self.result.elapsed_s = self.started.elapsed().as_secs_f64();
        self.result
    }
}

/// Runs the CEM-MPC on `env` within `budget` (wall time and/or calls), on the current rayon
/// pool. With a budget of neither limit it runs one episode (restarts need a limit).
pub fn run<E: Env>(
    env: &E,
    settings: &CemSettings,
    budget: &Budget,
) -> Result<MpcResult, CemError> {
    settings.validate()?;
    let d = env.action_dim();
    if d == 0 {
        return Err(CemError("the action dimension must be at least 1".into()));
    }
    let (lo, hi) = env.action_bounds();
    if lo.len() != d || hi.len() != d {
        return Err(CemError(format!(
            "action bounds must have {d} components each, got {} and {}",
            lo.len(),
            hi.len()
        )));
    }
    if let Some(j) = (0..d).find(|&j| !(lo[j].is_finite() && hi[j].is_finite() && lo[j] <= hi[j])) {
        return Err(CemError(format!(
            "action bound {j} is not a finite interval: [{}, {}]",
            lo[j], hi[j]
        )));
    }
    let mid: Vec<f64> = (0..d).map(|j| 0.5 * (lo[j] + hi[j])).collect();
    let half: Vec<f64> = (0..d).map(|j| 0.5 * (hi[j] - lo[j])).collect();
    let mut run = Run {
        started: Instant::now(),
        budget,
        result: MpcResult {
            solved: false,
            stop: MpcStop::EpisodeOver,
            elapsed_s: 0.0,
            calls: 0,
            steps: 0,
            episodes: 0,
            decisions: 0,
            failures: 0,
            progress: 0.0,
            progress_series: Vec::new(),
            actions: Vec::new(),
        },
    };
    let h_max = settings.horizon;
    loop {
        let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
        rng.set_stream(u64::from(run.result.episodes));
        run.result.episodes += 1;
        let mut state = env.initial();
        let mut executed: Vec<f64> = Vec::new();
        run.progress(env.progress(&state), &executed);
        if env.success(&state) {
            return Ok(run.solved(&executed));
        }
        let mut mean: Vec<f64> = mid.repeat(h_max);
        let mut carried: Vec<Vec<f64>> = Vec::new();
        while !env.done(&state) {
            let h = h_max.min(env.steps_left(&state));
            mean = shifted(&mean, d, 0, h);
            let mut std: Vec<f64> = (0..h * d)
                .map(|k| settings.init_std * half[k % d])
                .collect();
            let floor: Vec<f64> = (0..h * d).map(|k| settings.min_std * half[k % d]).collect();
            let mut best: Option<(f64, Vec<f64>)> = None;
            let mut elites: Vec<Vec<f64>> = Vec::new();
            for it in 0..settings.iterations {
                if let Some(stop) = run.exhausted() {
                    return Ok(run.finish(stop));
                }
                let n = (settings.population as u64).min(run.calls_left()) as usize;
                let mut samples: Vec<Vec<f64>> = Vec::with_capacity(n);
                if it == 0 {
                    samples.extend(carried.drain(..).map(|s| shifted(&s, d, 0, h)).take(n));
                }
                while samples.len() < n {
                    samples.push(
                        (0..h * d)
                            .map(|k| {
                                let j = k % d;
                                (mean[k] + std[k] * normal(&mut rng)).clamp(lo[j], hi[j])
                            })
                            .collect(),
                    );
                }
                let scored: Vec<(f64, bool)> = samples
                    .par_iter()
                    .map(|a| evaluate(env, &state, a))
                    .collect();
                run.result.calls += n as u64;
                run.result.steps += (n * h) as u64;
                run.result.failures += scored.iter().filter(|s| s.1).count() as u64;
                let mut order: Vec<usize> = (0..n).collect();
                order.sort_by(|&a, &b| scored[b].0.total_cmp(&scored[a].0).then(a.cmp(&b)));
                if let Some(&top) = order.first()
                    && best.as_ref().is_none_or(|(r, _)| scored[top].0 > *r)
                {
                    best = Some((scored[top].0, samples[top].clone()));
                }
                let k = settings.elites.min(n);
                elites = order[..k].iter().map(|&i| samples[i].clone()).collect();
                if k == 0 {
                    continue;
                }
                for c in 0..h * d {
                    let m = elites.iter().map(|e| e[c]).sum::<f64>() / k as f64;
                    let var = elites.iter().map(|e| (e[c] - m).powi(2)).sum::<f64>() / k as f64;
                    let a = settings.momentum;
                    mean[c] = a * mean[c] + (1.0 - a) * m;
                    std[c] = (a * std[c] + (1.0 - a) * var.sqrt()).max(floor[c]);
                }
            }
            let plan = match (settings.execute_from, best) {
                (Execute::Best, Some((_, seq))) => seq,
                _ => (0..h * d)
                    .map(|k| mean[k].clamp(lo[k % d], hi[k % d]))
                    .collect(),
            };
            let e = settings.execute.min(h);
            let mut done_steps = 0;
            for a in plan.chunks(d).take(e) {
                if env.done(&state) {
                    break;
                }
                let ok = catch_unwind(AssertUnwindSafe(|| {
                    env.step(&mut state, a);
                }))
                .is_ok();
                run.result.calls += 1;
                run.result.steps += 1;
                if !ok {
                    run.result.failures += 1;
                    break;
                }
                executed.extend_from_slice(a);
                done_steps += 1;
            }
            run.result.decisions += 1;
            run.progress(env.progress(&state), &executed);
            if env.success(&state) {
                return Ok(run.solved(&executed));
            }
            if done_steps < e && !env.done(&state) {
                break; // a step panicked: this episode cannot go on
            }
            let next = h_max.min(env.steps_left(&state)).max(1);
            mean = shifted(&mean, d, done_steps, next);
            carried = elites
                .iter()
                .take(settings.keep_elites)
                .map(|s| shifted(s, d, done_steps, next))
                .collect();
        }
        let unlimited = budget.max_calls.is_none() && budget.max_time.is_none();
        if !settings.restart || unlimited {
            return Ok(run.finish(MpcStop::EpisodeOver));
        }
        if let Some(stop) = run.exhausted() {
            return Ok(run.finish(stop));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn settings_are_patched_from_json_and_bad_patches_say_why() {
        let base = CemSettings::default();
        let p = base.patched(r#"{"horizon": 7, "population": 12}"#).unwrap();
        assert_eq!((p.horizon, p.population), (7, 12));
        assert_eq!(p.elites, base.elites, "other settings are kept");
        let e = base.patched(r#"{"horizn": 7}"#).unwrap_err();
        assert!(
            e.contains("unknown setting \"horizn\"; known settings: "),
            "{e}"
        );
        assert!(base.patched(r#"{"horizon": "long"}"#).is_err());
        assert!(base.patched("[1]").unwrap_err().contains("JSON object"));
        assert!(base.patched("{").unwrap_err().starts_with("--cem-config"));
        assert!(base.patched(r#"{"population": 0}"#).is_err(), "validated");
    }

    /// A point on a line that must reach `goal` within `steps` moves of at most 1.
    struct Line {
        goal: f64,
        steps: usize,
    }

    impl Env for Line {
        type State = (f64, usize);
        fn initial(&self) -> (f64, usize) {
            (0.0, 0)
        }
        fn action_dim(&self) -> usize {
            1
        }
        fn action_bounds(&self) -> (Vec<f64>, Vec<f64>) {
            (vec![-1.0], vec![1.0])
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

    fn settings() -> CemSettings {
        CemSettings {
            horizon: 5,
            population: 32,
            elites: 4,
            ..CemSettings::default()
        }
    }

    #[test]
    fn solves_a_line() {
        let env = Line {
            goal: 5.0,
            steps: 8,
        };
        let r = run(&env, &settings(), &Budget::calls(20_000)).unwrap();
        assert!(r.solved, "{r:?}");
        assert_eq!(r.stop, MpcStop::Solved);
        assert_eq!(r.progress_series.last().unwrap().progress, r.progress);
        assert!(r.progress > 0.95);
        let end: f64 = r.actions.iter().sum();
        assert!((end - 5.0).abs() < 0.1, "{end}");
    }

    #[test]
    fn same_seed_same_result_on_one_and_two_threads() {
        let env = Line {
            goal: 50.0, // unreachable: runs until the calls run out, restarting
            steps: 10,
        };
        let go = |threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| run(&env, &settings(), &Budget::calls(3_000)).unwrap())
        };
        let (a, b) = (go(1), go(2));
        assert_eq!(a.stop, MpcStop::Calls);
        assert!(a.episodes > 1, "restarted: {}", a.episodes);
        assert_eq!(a.actions, b.actions);
        assert_eq!(a.calls, b.calls);
        assert_eq!(a.progress, b.progress);
        let series = |r: &MpcResult| {
            r.progress_series
                .iter()
                .map(|s| (s.calls, s.progress))
                .collect::<Vec<_>>()
        };
        assert_eq!(series(&a), series(&b));
    }

    #[test]
    fn budget_exhaustion_returns_a_result() {
        let env = Line {
            goal: 50.0,
            steps: 10,
        };
        let r = run(&env, &settings(), &Budget::calls(0)).unwrap();
        assert!(!r.solved);
        assert_eq!(r.stop, MpcStop::Calls);
        assert_eq!(r.calls, 0);
        let r = run(&env, &settings(), &Budget::calls(7)).unwrap();
        assert_eq!((r.stop, r.calls), (MpcStop::Calls, 7));
        let r = run(&env, &settings(), &Budget::time(Duration::from_millis(50))).unwrap();
        assert_eq!(r.stop, MpcStop::Time);
        let once = CemSettings {
            restart: false,
            ..settings()
        };
        let r = run(&env, &once, &Budget::calls(1_000_000)).unwrap();
        assert_eq!((r.stop, r.episodes), (MpcStop::EpisodeOver, 1));
        let r = run(&env, &settings(), &Budget::UNLIMITED).unwrap();
        assert_eq!((r.stop, r.episodes), (MpcStop::EpisodeOver, 1));
    }

    /// A simulator whose rewards are NaN or panic for some actions.
    struct Bad;

    impl Env for Bad {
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
        fn step(&self, s: &mut usize, a: &[f64]) -> f64 {
            *s += 1;
            if a[0] > 0.5 { f64::NAN } else { a[0] }
        }
        fn segment_reward(&self, _: &usize, a: &[f64]) -> f64 {
            assert!(a[0] > -0.5, "a simulator bug");
            a.iter().sum()
        }
        fn success(&self, _: &usize) -> bool {
            false
        }
        fn progress(&self, s: &usize) -> f64 {
            *s as f64 / 3.0
        }
    }

    #[test]
    fn failures_are_counted_and_bad_settings_are_errors() {
        let r = run(&Bad, &settings(), &Budget::calls(500)).unwrap();
        assert!(r.failures > 0 && !r.solved, "{r:?}");
        for bad in [
            CemSettings {
                horizon: 0,
                ..settings()
            },
            CemSettings {
                elites: 40,
                ..settings()
            },
            CemSettings {
                execute: 6,
                ..settings()
            },
            CemSettings {
                momentum: 1.0,
                ..settings()
            },
            CemSettings {
                init_std: f64::NAN,
                ..settings()
            },
        ] {
            let e = run(&Bad, &bad, &Budget::calls(10)).unwrap_err();
            assert!(e.to_string().starts_with("CEM-MPC: "), "{e}");
        }
    }

    #[test]
    fn shifting_repeats_the_last_action() {
        assert_eq!(
            shifted(&[1.0, 2.0, 3.0, 4.0], 2, 1, 2),
            vec![3.0, 4.0, 3.0, 4.0]
        );
        assert_eq!(shifted(&[1.0, 2.0], 2, 1, 2), vec![1.0, 2.0, 1.0, 2.0]);
        assert_eq!(shifted(&[1.0, 2.0, 3.0], 1, 0, 2), vec![1.0, 2.0]);
    }
}
