//! SOLVE by CMA-ES, through the `cmaes` crate (0.2.2): a black-box search for theta with
//! positive robustness, for simulators that are not differentiable.
//!
//! - **Start**: the search distribution's mean is the start theta (the parent node's theta).
//!   The start itself is evaluated first; when it already satisfies the event, that is the answer.
//! - **Bounds**: see [`Bounds`]: CMA-ES searches normalised coordinates and samples are mirrored
//!   into the box, so `sigma0` is a fraction of each bounded coordinate's range.
//! - **Free coordinates**: only those are searched; the others stay at the start theta.
//! - **Parallelism**: each generation's population is evaluated on rayon's pool (the current
//!   pool, so `ThreadPool::install` chooses the threads). Sampling is sequential from a seeded
//!   generator and results are collected in order, so a run is identical for the same seed
//!   whatever the thread count, as long as the budget is in calls (a wall-time budget stops
//!   wherever the clock says).
//! - **Failures**: a candidate whose evaluation panics or is not finite gets
//!   [`FAILURE_PENALTY`] (below every real value), is counted by reason, and the search goes on.
//! - **Stopping**: on success (a robustness above `margin`), on the budget (checked before every
//!   generation, so the call limit is never exceeded), or when the crate's convergence criteria
//!   or stagnation ([`CmaesOptions::patience`]) end a run and no restart is left ([`Criterion`]
//!   says which).
//! - **Restarts** ([`Restarts`]): IPOP and BIPOP schedules as the crate defines them (population
//!   doubled per IPOP run; BIPOP interleaves small-population runs with random smaller step
//!   sizes), except that every run starts from the start theta, because SOLVE is a local search
//!   from the parent's theta. (The crate's own `Restarter` draws each run's mean uniformly from
//!   a range and cannot be stopped within a run, which is why the schedule is re-implemented
//!   here over the crate's `CMAES` state.)

use super::budget::{Budget, Meter};
use super::objective::{Objective, SharedCounts, evaluate};
use super::report::{Criterion, SolveReport, StopReason};
use super::seed::{derive_seed, unit};
use super::start::prepare;
use super::{Bounds, Free, SolveError};
use ::cmaes::{CMAESOptions, DVector, Mode, TerminationReason};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The value CMA-ES ranks a failed evaluation with: below any real robustness. Reports never show
/// it (a failed evaluation has no robustness).
pub const FAILURE_PENALTY: f64 = -1e300;

/// Restart strategy for CMA-ES runs that converge without success. Every run starts from the
/// start theta.
#[derive(Clone, Debug, PartialEq)]
pub enum Restarts {
    /// One run.
    None,
    /// IPOP: up to `max_restarts` more runs, each with the population multiplied by `increase`
    /// (the crate's default is 2) and the initial step size `sigma0`.
    Ipop {
        /// Runs after the first.
        max_restarts: u32,
        /// Population factor per run (at least 1).
        increase: usize,
    },
    /// BIPOP: up to `max_restarts` more runs, alternating an IPOP regime (growing population,
    /// `sigma0`) with a local regime (population `floor(λ0 * (λ_ipop / (2 λ0))^(U²))`, step size
    /// `sigma0 * 10^(-2U)`, `U` uniform, and at most half the evaluations of the last IPOP run),
    /// choosing whichever has used fewer evaluations, as in the `cmaes` crate.
    Bipop {
        /// Runs after the first.
        max_restarts: u32,
    },
}

/// Options of [`Cmaes`].
#[derive(Clone, Debug, PartialEq)]
pub struct CmaesOptions {
    /// Initial step size: a fraction of the range for bounded coordinates, in theta's units for
    /// unbounded ones. Default 0.2.
    pub sigma0: f64,
    /// Population size λ; default the crate's `4 + floor(3 ln d)` for `d` free coordinates.
    pub population: Option<usize>,
    /// Seed of the run (and of its restarts).
    pub seed: u64,
    /// What to do when a run converges without success. Default [`Restarts::None`].
    pub restarts: Restarts,
    /// Generations per run at most; default unlimited.
    pub max_generations: Option<usize>,
    /// Success means a robustness `> margin` (default 0: the paper's `ρ > 0`). A positive margin
    /// asks for a robust solution.
    pub margin: f64,
    /// Budget of one SOLVE call (intersected with the caller's). Default unlimited.
    pub budget: Budget,
    /// Evaluate the population on rayon's pool (default `true`).
    pub parallel: bool,
    /// Override of the crate's `tol_fun` (default 1e-12).
    pub tol_fun: Option<f64>,
    /// Override of the crate's `tol_x` (default `1e-12 * sigma0`).
    pub tol_x: Option<f64>,
    /// Stagnation: end a run after this many generations in a row in which the run's best
    /// robustness did not rise by more than [`CmaesOptions::tol_improve`] (then the next
    /// restart, if any, begins; the stop is [`Criterion::NoImprovement`]). Default `None`: only
    /// the crate's criteria end a run.
    pub patience: Option<u64>,
    /// The rise of a run's best robustness that counts as an improvement for
    /// [`CmaesOptions::patience`]. Default 0 (any rise).
    pub tol_improve: f64,
}

impl Default for CmaesOptions {
    fn default() -> Self {
        CmaesOptions {
            sigma0: 0.2,
            population: None,
            seed: 0,
            restarts: Restarts::None,
            max_generations: None,
            margin: 0.0,
            budget: Budget::UNLIMITED,
            parallel: true,
            tol_fun: None,
            tol_x: None,
            patience: None,
            tol_improve: 0.0,
        }
    }
}

/// SOLVE by CMA-ES (see the module documentation).
#[derive(Clone, Debug, Default)]
pub struct Cmaes {
    options: CmaesOptions,
    bounds: Option<Bounds>,
}

/// One run of a restart schedule.
#[derive(Clone, Copy, Debug)]
struct Run {
    lambda: usize,
    sigma: f64,
    seed: u64,
    max_evals: Option<u64>,
    ipop: bool,
}

/// The IPOP/BIPOP schedule of runs.
struct Schedule {
    restarts: Restarts,
    lambda0: usize,
    sigma0: f64,
    seed: u64,
    runs: u32,
    ipop_mult: usize,
    last_ipop_mult: usize,
    last_ipop_evals: u64,
    ipop_evals: u64,
    local_evals: u64,
    ipop_runs: u32,
}

impl Schedule {
    fn new(restarts: Restarts, lambda0: usize, sigma0: f64, seed: u64) -> Schedule {
        Schedule {
            restarts,
            lambda0,
            sigma0,
            seed,
            runs: 0,
            ipop_mult: 1,
            last_ipop_mult: 1,
            last_ipop_evals: 0,
            ipop_evals: 0,
            local_evals: 0,
            ipop_runs: 0,
        }
    }

    fn next(&mut self) -> Option<Run> {
        let max_runs = match self.restarts {
            Restarts::None => 1,
            Restarts::Ipop { max_restarts, .. } | Restarts::Bipop { max_restarts } => {
                max_restarts.saturating_add(1)
            }
        };
        if self.runs >= max_runs {
            return None;
        }
        let seed = derive_seed(self.seed, &[self.runs as u64]);
        self.runs += 1;
        let ipop = Run {
            lambda: self.lambda0.saturating_mul(self.ipop_mult).min(1 << 20),
            sigma: self.sigma0,
            seed,
            max_evals: None,
            ipop: true,
        };
        Some(match self.restarts {
            Restarts::None | Restarts::Ipop { .. } => ipop,
            Restarts::Bipop { .. } => {
                if self.ipop_runs > 0 && self.local_evals < self.ipop_evals {
                    let u = unit(seed ^ 0x5EED);
                    let mult = (self.last_ipop_mult as f64 / 2.0).powf(u * u).max(1.0);
                    Run {
                        lambda: ((self.lambda0 as f64 * mult).floor() as usize).max(2),
                        sigma: self.sigma0 * 10f64.powf(-2.0 * unit(seed ^ 0x51_6A)),
                        seed,
                        max_evals: Some((self.last_ipop_evals / 2).max(1)),
                        ipop: false,
                    }
                } else {
                    ipop
                }
            }
        })
    }

    fn finished(&mut self, run: &Run, evals: u64) {
        if run.ipop {
            self.ipop_runs += 1;
            self.ipop_evals += evals;
            self.last_ipop_evals = evals;
            self.last_ipop_mult = self.ipop_mult;
            let factor = match self.restarts {
                Restarts::Ipop { increase, .. } => increase.max(1),
                _ => 2,
            };
            self.ipop_mult = self.ipop_mult.saturating_mul(factor);
        } else {
            self.local_evals += evals;
        }
    }
}

impl Cmaes {
    /// A CMA-ES solver with these options and no bounds.
    pub fn new(options: CmaesOptions) -> Cmaes {
        Cmaes {
            options,
            bounds: None,
        }
    }

    /// The same solver, searching inside `bounds`.
    pub fn with_bounds(mut self, bounds: Bounds) -> Cmaes {
        self.bounds = Some(bounds);
        self
    }

    /// A copy of this solver with another seed.
    pub fn with_seed(&self, seed: u64) -> Cmaes {
        let mut c = self.clone();
        c.options.seed = seed;
        c
    }

    /// The options.
    pub fn options(&self) -> &CmaesOptions {
        &self.options
    }

    /// The bounds, if any.
    pub fn bounds(&self) -> Option<&Bounds> {
        self.bounds.as_ref()
    }

    /// Maximises `objective` from `start` over all coordinates, within the options' budget.
    pub fn solve<O: Objective + ?Sized>(
        &self,
        objective: &O,
        start: &[f64],
    ) -> Result<SolveReport, SolveError> {
        self.solve_in(objective, start, &Free::All, &Budget::UNLIMITED)
    }

    /// Maximises `objective` from `start` over the `free` coordinates, within the options'
    /// budget and `limit` (the tighter of both).
    pub fn solve_in<O: Objective + ?Sized>(
        &self,
        objective: &O,
        start: &[f64],
        free: &Free,
        limit: &Budget,
    ) -> Result<SolveReport, SolveError> {
        let o = &self.options;
        if !(o.sigma0.is_normal() && o.sigma0 > 0.0) {
            return Err(SolveError::Options(format!(
                "sigma0 must be positive, got {}",
                o.sigma0
            )));
        }
        if o.population.is_some_and(|p| p < 2) {
            return Err(SolveError::Options("population must be at least 2".into()));
        }
        if o.margin.is_nan() {
            return Err(SolveError::Options("margin is NaN".into()));
        }
        let p = prepare(start, self.bounds.as_ref(), free)?;
        let mut meter = Meter::start(o.budget.min(limit));
        let counts = SharedCounts::default();
        let mut report = SolveReport {
            stop: StopReason::Budget(super::Exhausted::Calls),
            best_rho: None,
            best_theta: p.theta0.clone(),
            calls: 0,
            evaluations: 0,
            iterations: 0,
            runs: 0,
            failures: Default::default(),
            elapsed_s: 0.0,
        };
        let finish =
            |mut r: SolveReport, stop: StopReason, meter: &Meter, counts: &SharedCounts| {
                r.stop = stop;
                r.calls = meter.calls();
                r.evaluations = meter.calls();
                r.failures = counts.snapshot();
                r.elapsed_s = meter.elapsed().as_secs_f64();
                r
            };

        // The start theta first: it may already satisfy the event.
        if let Err(e) = meter.allows(1) {
            return Ok(finish(report, StopReason::Budget(e), &meter, &counts));
        }
        meter.spend(1);
        match evaluate(objective, &p.theta0) {
            Ok(rho) => report.best_rho = Some(rho),
            Err(f) => counts.add(f),
        }
        if report.best_rho.is_some_and(|r| r > o.margin) {
            return Ok(finish(report, StopReason::Success, &meter, &counts));
        }
        if p.free.is_empty() {
            let stop = StopReason::Converged(Criterion::NothingFree);
            return Ok(finish(report, stop, &meter, &counts));
        }

        let theta_of = |u: &[f64]| -> Vec<f64> {
            let mut t = p.theta0.clone();
            for (k, &i) in p.free.iter().enumerate() {
                t[i] = p.bounds.search_to_box(i, u[k]);
            }
            t
        };
        let f = |u: &DVector<f64>| -> f64 {
            match evaluate(objective, &theta_of(u.as_slice())) {
                Ok(rho) => rho,
                Err(e) => {
                    counts.add(e);
                    FAILURE_PENALTY
                }
            }
        };
        let u0: Vec<f64> = p
            .free
            .iter()
            .map(|&i| p.bounds.box_to_search(i, p.theta0[i]))
            .collect();
        let dim = u0.len();
        let lambda0 = o
            .population
            .unwrap_or(4 + (3.0 * (dim as f64).ln()).floor() as usize);
        let mut schedule = Schedule::new(o.restarts.clone(), lambda0, o.sigma0, o.seed);
        let mut last_end = StopReason::IterationLimit;

        while let Some(run) = schedule.next() {
            report.runs += 1;
            let mut opts = CMAESOptions::new(u0.clone(), run.sigma)
                .mode(Mode::Maximize)
                .population_size(run.lambda)
                .seed(run.seed);
            opts.max_generations = o.max_generations;
            if let Some(t) = o.tol_fun {
                opts = opts.tol_fun(t);
            }
            if let Some(t) = o.tol_x {
                opts = opts.tol_x(t);
            }
            let mut cma = opts
                .build(&f)
                .map_err(|e| SolveError::Options(format!("cmaes rejected the options: {e:?}")))?;
            let mut run_evals = 0u64;
            let mut run_best: Option<f64> = None;
            let mut stale = 0u64;
            let lambda = run.lambda as u64;
            let end = loop {
                if let Err(e) = meter.allows(lambda) {
                    break Some(StopReason::Budget(e));
                }
                if run.max_evals.is_some_and(|m| run_evals + lambda > m) {
                    break None;
                }
                let step = catch_unwind(AssertUnwindSafe(|| {
                    if o.parallel {
                        cma.next_parallel()
                    } else {
                        cma.next()
                    }
                }));
                meter.spend(lambda);
                run_evals += lambda;
                report.iterations += 1;
                let term = match step {
                    Ok(t) => t,
                    Err(_) => {
                        last_end = StopReason::Converged(Criterion::Numerical);
                        break None;
                    }
                };
                if let Some(best) = cma.current_best_individual()
                    && best.value > FAILURE_PENALTY
                    && report.best_rho.is_none_or(|r| best.value > r)
                {
                    report.best_rho = Some(best.value);
                    report.best_theta = theta_of(best.point.as_slice());
                }
                if report.best_rho.is_some_and(|r| r > o.margin) {
                    break Some(StopReason::Success);
                }
                let generation_best = cma
                    .current_best_individual()
                    .map(|b| b.value)
                    .filter(|&v| v > FAILURE_PENALTY);
                match (generation_best, run_best) {
                    (Some(v), Some(b)) if v <= b + o.tol_improve => stale += 1,
                    (Some(v), _) => {
                        run_best = Some(run_best.map_or(v, |b| b.max(v)));
                        stale = 0;
                    }
                    (None, _) => stale += 1,
                }
                if o.patience.is_some_and(|p| stale >= p) {
                    last_end = StopReason::Converged(Criterion::NoImprovement);
                    break None;
                }
                if let Some(t) = term {
                    last_end = if t.reasons.contains(&TerminationReason::MaxGenerations) {
                        StopReason::IterationLimit
                    } else {
                        let c = t.reasons.iter().find_map(|r| Criterion::from_cmaes(*r));
                        StopReason::Converged(c.unwrap_or(Criterion::Numerical))
                    };
                    break None;
                }
            };
            schedule.finished(&run, run_evals);
            if let Some(stop) = end {
                return Ok(finish(report, stop, &meter, &counts));
            }
        }
        Ok(finish(report, last_end, &meter, &counts))
    }
}
