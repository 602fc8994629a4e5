//! The paper's baseline for the marble run: CMA-ES on the whole theta at once, maximising the
//! number of boxes hit (with a smooth tie-break), restarted from a new random theta whenever a
//! run converges without solving the task, until the budget runs out.
//!
//! That is the paper's rule (Section 4.3: "If pure CMA-ES converged prematurely without solving
//! a task, we restart the optimization process until the timeout"): a plain restart with the
//! same population and step size, not IPOP or BIPOP, which the paper does not name. The
//! bench gives it the planner's budget, threads and seed.

use marble_run::{Task, simulate};
use pylic::solve::{
    Budget, Cmaes, CmaesOptions, Exhausted, Free, Restarts, StopReason, splitmix64,
};
use serde::{Deserialize, Serialize};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// The objective the baseline maximises, positive exactly when every box is hit:
/// `hits - boxes + 1/2 + 1/2 * 1 / (1 + d)`, where `d` is the smallest distance the marble came
/// to a box it did not hit (`d >= CONTACT_TOLERANCE > 0`, so the last term is below 1/2 unless
/// every box is hit, when it is 1/2).
pub fn surrogate(task: &Task, theta: &[f64]) -> f64 {
    surrogate_and_hits(task, theta).0
}

/// [`surrogate`] and the number of boxes hit, from one simulator run.
pub fn surrogate_and_hits(task: &Task, theta: &[f64]) -> (f64, usize) {
    let o = simulate(task, theta);
    let closest_missed = o
        .closest
        .iter()
        .zip(&o.hit)
        .filter(|&(_, &h)| !h)
        .map(|(&d, _)| d)
        .fold(f64::INFINITY, f64::min);
    let shaping = if closest_missed.is_finite() {
        1.0 / (1.0 + closest_missed.max(0.0))
    } else {
        1.0
    };
    (
        o.hits() as f64 - task.boxes.len() as f64 + 0.5 + 0.5 * shaping,
        o.hits(),
    )
}

/// What the baseline found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BaselineResult {
    /// Whether some theta hit every box.
    pub solved: bool,
    /// Simulator calls spent.
    pub calls: u64,
    /// Wall time, in seconds.
    pub elapsed_s: f64,
    /// CMA-ES runs started (each from a new random theta).
    pub runs: u32,
    /// Boxes hit by the best theta (the surrogate orders thetas by boxes hit first).
    pub best_hits: usize,
    /// The best theta found.
    pub theta: Vec<f64>,
    /// Most boxes hit by any theta evaluated, over time: `(seconds, hits / boxes)` at the start
    /// and whenever it grows.
    #[serde(default)]
    pub progress_series: Vec<(f64, f64)>,
}

/// Settings of the baseline.
#[derive(Clone, Debug, PartialEq)]
pub struct BaselineSettings {
    /// Initial step size as a fraction of the scene (CMA-ES searches normalised coordinates).
    pub sigma0: f64,
    /// Seed of the random starts and of CMA-ES.
    pub seed: u64,
}

impl Default for BaselineSettings {
    fn default() -> Self {
        BaselineSettings {
            sigma0: 0.2,
            seed: 0,
        }
    }
}

/// A random theta: every platform coordinate uniform in the scene.
fn random_theta(task: &Task, seed: u64) -> Vec<f64> {
    let b = task.bounds;
    let mut state = seed;
    (0..task.theta_len())
        .map(|i| {
            state = splitmix64(state);
            let u = (state >> 11) as f64 / (1u64 << 53) as f64;
            if i % 2 == 0 {
                b.x_min + u * (b.x_max - b.x_min)
            } else {
                b.y_min + u * (b.y_max - b.y_min)
            }
        })
        .collect()
}

/// Runs plain CMA-ES with random restarts on `task` within `budget` (on the current rayon pool).
pub fn plain_cmaes(task: &Task, budget: Budget, settings: &BaselineSettings) -> BaselineResult {
    let b = task.bounds;
    let bounds =
        super::domain::platform_bounds([b.x_min, b.y_min, b.x_max, b.y_max], task.boxes.len() + 1);
    let started = Instant::now();
    let boxes = task.boxes.len().max(1) as f64;
    let most_hits = AtomicUsize::new(0);
    let series = Mutex::new(vec![(0.0, 0.0)]);
    let objective = |theta: &[f64]| {
        let (value, hits) = surrogate_and_hits(task, theta);
        if hits > most_hits.fetch_max(hits, Ordering::Relaxed)
            && let Ok(mut s) = series.lock()
        {
            let p = hits as f64 / boxes;
            if s.last().is_none_or(|&(_, q)| p > q) {
                s.push((started.elapsed().as_secs_f64(), p));
            }
        }
        value
    };
    let mut result = BaselineResult {
        solved: false,
        calls: 0,
        elapsed_s: 0.0,
        runs: 0,
        best_hits: 0,
        theta: Vec::new(),
        progress_series: Vec::new(),
    };
    let mut best_rho = f64::NEG_INFINITY;
    loop {
        let remaining = budget.remaining(result.calls, started.elapsed());
        if remaining.max_calls == Some(0) || remaining.max_time.is_some_and(|t| t.is_zero()) {
            break;
        }
        let run_seed = splitmix64(settings.seed ^ splitmix64(u64::from(result.runs)));
        result.runs += 1;
        let solver = Cmaes::new(CmaesOptions {
            sigma0: settings.sigma0,
            seed: run_seed,
            restarts: Restarts::None,
            ..Default::default()
        })
        .with_bounds(bounds.clone());
        let start = random_theta(task, run_seed);
        let Ok(report) = solver.solve_in(&objective, &start, &Free::All, &remaining) else {
            break;
        };
        result.calls += report.calls;
        if let Some(rho) = report.best_rho
            && rho > best_rho
        {
            best_rho = rho;
            result.theta = report.best_theta.clone();
            result.best_hits = simulate(task, &result.theta).hits();
        }
        if report.stop == StopReason::Success {
            result.solved = true;
            break;
        }
        if matches!(
            report.stop,
            StopReason::Budget(Exhausted::Calls | Exhausted::Time)
        ) {
            break;
        }
    }
    result.elapsed_s = started.elapsed().as_secs_f64();
    result.progress_series = series.into_inner().unwrap_or_default();
    result
}
