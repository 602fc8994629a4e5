//! SAC's training loop: one task ([`train`]: stops at the first episode that solves it) or
//! several ([`train_multitask`]: one policy, a random task per training episode, the
//! deterministic policy judged on every task at points of training time).

use super::net::Agent;
use super::{ReplayBuffer, SacEnv, SacError, SacResult, SacSample, SacSettings, SacStop, normal};
use pylic::solve::Budget;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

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

/// A progress clamped to `[0, 1]`, NaN as 0.
fn clamp01(p: f64) -> f64 {
    if p.is_finite() {
        p.clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// The bookkeeping of one run.
struct Run<'b> {
    started: Instant,
    cpu0: Option<f64>,
    budget: &'b Budget,
    /// Whether this is a multitask run (its record is the tasks' evaluations).
    multitask: bool,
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

    fn sample(&self, task: usize, progress: f64, success: bool) -> SacSample {
        SacSample {
            task,
            elapsed_s: self.started.elapsed().as_secs_f64(),
            env_steps: self.result.env_steps,
            updates: self.result.updates,
            progress,
            success,
        }
    }

    /// Records an episode's progress on the whole run (and its actions when it is the best so
    /// far); single-task runs only.
    fn episode(&mut self, progress: f64, success: bool, actions: &[f64]) {
        let p = clamp01(progress);
        if p > self.result.progress || self.result.progress_series.is_empty() || success {
            self.result.progress = p.max(self.result.progress);
            self.result.actions = actions.to_vec();
            let s = self.sample(0, self.result.progress, success);
            self.result.progress_series.push(s);
        }
    }

    /// Records an evaluation episode of task `task`.
    fn evaluated(&mut self, task: usize, progress: f64, success: bool, actions: &[f64]) {
        let p = if success { 1.0 } else { clamp01(progress) };
        let s = self.sample(task, p, success);
        self.result.eval_series.push(s);
        let t = &mut self.result.tasks[task];
        if p > t.progress || t.progress_series.is_empty() {
            t.progress = p.max(t.progress);
            t.actions = actions.to_vec();
            t.progress_series.push(s);
        }
        if success && t.solved_at.is_none() {
            t.solved_at = Some(s);
        }
    }

    /// Records the end of a training episode of task `task` in a multitask run.
    fn trained(&mut self, task: usize, success: bool) {
        if success && self.result.tasks[task].train_solved_at.is_none() {
            let s = self.sample(task, 1.0, true);
            self.result.tasks[task].train_solved_at = Some(s);
        }
    }

    /// The multitask summary: the mean over tasks of their best evaluation progress.
    fn mean_progress(&mut self) {
        let n = self.result.tasks.len().max(1) as f64;
        let mean = self.result.tasks.iter().map(|t| t.progress).sum::<f64>() / n;
        if mean > self.result.progress || self.result.progress_series.is_empty() {
            self.result.progress = mean.max(self.result.progress);
            let all = self.all_solved();
            let s = self.sample(0, self.result.progress, all);
            self.result.progress_series.push(s);
        }
    }

    fn all_solved(&self) -> bool {
        self.result.tasks.iter().all(|t| t.solved_at.is_some())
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
fn observation<E: SacEnv>(
    env: &E,
    s: &E::Episode,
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
/// one-thread rayon pool of its own. Stops at the first successful episode, training or
/// evaluation.
pub fn train<E: SacEnv>(
    env: &E,
    settings: &SacSettings,
    budget: &Budget,
) -> Result<SacResult, SacError> {
    on_one_thread(|| train_here(std::slice::from_ref(env), settings, budget, false))
}

/// Trains one SAC policy on all of `envs` (tasks with the same action and observation
/// spaces) within `budget`, on a one-thread rayon pool of its own: each training episode is
/// on a task drawn uniformly from the seeded generator; at the start and every
/// [`SacSettings::eval_every`] environment steps the deterministic policy runs one episode on
/// every task ([`SacResult::tasks`] holds each task's evaluations). Stops when every task has
/// been solved by an evaluation, or on the budget.
pub fn train_multitask<E: SacEnv>(
    envs: &[E],
    settings: &SacSettings,
    budget: &Budget,
) -> Result<SacResult, SacError> {
    if envs.is_empty() {
        return Err(SacError(
            "multitask training needs at least one task".into(),
        ));
    }
    on_one_thread(|| train_here(envs, settings, budget, true))
}

fn on_one_thread<T: Send>(f: impl FnOnce() -> Result<T, SacError> + Send) -> Result<T, SacError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| SacError(format!("cannot start the network thread: {e}")))?;
    pool.install(f)
}

/// The action and observation dimensions and the action bounds shared by `envs`, checked.
fn spaces<E: SacEnv>(envs: &[E]) -> Result<(usize, usize, Vec<f64>, Vec<f64>), SacError> {
    let env = &envs[0];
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
    if let Some(k) = envs.iter().position(|e| {
        e.action_dim() != a_dim
            || e.observation_dim() != o_dim
            || e.action_bounds() != (lo.clone(), hi.clone())
    }) {
        return Err(SacError(format!(
            "task {k} has other action or observation spaces than task 0"
        )));
    }
    Ok((a_dim, o_dim, lo, hi))
}

fn train_here<E: SacEnv>(
    envs: &[E],
    settings: &SacSettings,
    budget: &Budget,
    multitask: bool,
) -> Result<SacResult, SacError> {
    settings.validate()?;
    let (a_dim, o_dim, lo, hi) = spaces(envs)?;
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
        multitask,
        result: SacResult::empty(envs.len()),
    };
    let mut scratch = Vec::new();
    if multitask && evaluate_all(envs, &agent, &mut run, &scale, &mut scratch)? {
        return Ok(run.finish(SacStop::Solved));
    }
    loop {
        // One training episode.
        let task = if envs.len() > 1 {
            rng.random_range(0..envs.len())
        } else {
            0
        };
        let env = &envs[task];
        run.result.episodes += 1;
        let mut state = env.start();
        let mut obs = observation(env, &state, &mut scratch)?;
        let mut executed: Vec<f64> = Vec::new();
        let mut total = 0.0;
        if !multitask {
            if env.success(&state) {
                run.episode(1.0, true, &executed);
                return Ok(run.finish(SacStop::Solved));
            }
            run.episode(env.progress(&state), false, &executed);
        }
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
            if success && !multitask {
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
            {
                let solved = if multitask {
                    evaluate_all(envs, &agent, &mut run, &scale, &mut scratch)?
                } else {
                    evaluate(env, 0, &agent, &mut run, &scale, &mut scratch)?
                };
                if solved {
                    return Ok(run.finish(SacStop::Solved));
                }
            }
        }
        if multitask {
            run.trained(task, env.success(&state));
        } else {
            run.episode(env.progress(&state), false, &executed);
        }
        run.result.returns.push(total);
    }
}

/// One evaluation episode of the deterministic policy on task `task`; true when it solved it.
fn evaluate<E: SacEnv>(
    env: &E,
    task: usize,
    agent: &Agent,
    run: &mut Run<'_>,
    scale: &dyn Fn(&[f32]) -> Vec<f64>,
    scratch: &mut Vec<f64>,
) -> Result<bool, SacError> {
    let mut state = env.start();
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
    run.evaluated(task, p, success, &executed);
    if !run.multitask {
        run.episode(p, success, &executed);
    }
    Ok(success)
}

/// One evaluation episode on every task (stopping early when the budget runs out); true when
/// every task has now been solved by an evaluation.
fn evaluate_all<E: SacEnv>(
    envs: &[E],
    agent: &Agent,
    run: &mut Run<'_>,
    scale: &dyn Fn(&[f32]) -> Vec<f64>,
    scratch: &mut Vec<f64>,
) -> Result<bool, SacError> {
    for (k, env) in envs.iter().enumerate() {
        if run.exhausted().is_some() {
            break;
        }
        evaluate(env, k, agent, run, scale, scratch)?;
    }
    run.mean_progress();
    Ok(run.all_solved())
}
