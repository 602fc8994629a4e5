//! SOLVE for the marble run: CMA-ES on the one platform that the next hit depends on, started
//! near where the marble is when that platform appears.

use super::domain::MarbleRun;
use super::event::RunEvent;
use pylic::plan::{Domain, NodeSolver};
use pylic::solve::{
    Budget, Cmaes, CmaesOptions, Free, Restarts, SolveError, SolveReport, StopReason, splitmix64,
};
use serde::Serialize;
use std::time::Instant;

/// Settings of [`RunSolver`]; the defaults are the ones the benchmark measured.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolveSettings {
    /// Random platforms near the marble tried before CMA-ES starts; the best becomes CMA-ES's
    /// initial mean (0: start CMA-ES at the guess below the marble).
    pub probes: usize,
    /// How far (metres) a probe's first endpoint may be from the marble.
    pub near: f64,
    /// CMA-ES's initial step size, as a fraction of the scene's width and height.
    pub sigma0: f64,
    /// CMA-ES population (`None`: the crate's `4 + 3 ln 4 = 8`).
    pub population: Option<usize>,
    /// IPOP restarts after the first run.
    pub restarts: u32,
    /// Simulator calls one SOLVE call may spend, probes included.
    pub calls: u64,
    /// A hit is solved in stages of growing windows: first "hit the box within this fraction
    /// of the steps left after the parent's last hit", each earlier stage with a quarter of
    /// [`SolveSettings::calls`], then with no deadline (the event itself) on what is left. The
    /// first stage that succeeds ends SOLVE, so a solved node leaves its successors time (the
    /// marble maze solves its hits the same way). Empty: the event alone.
    pub stages: Vec<f64>,
}

impl Default for SolveSettings {
    fn default() -> Self {
        SolveSettings {
            probes: 16,
            near: 2.0,
            sigma0: 0.05,
            population: None,
            restarts: 2,
            calls: 600,
            stages: vec![0.25, 0.5],
        }
    }
}

/// SOLVE: probes, then CMA-ES (`pylic::solve::Cmaes`, bounded to the scene) on the free
/// platform.
///
/// The domain frees only platform `k` (the one placed at the `k`-th hit). Its value in the
/// start theta is a parked placeholder, so CMA-ES is not started there: the solver first
/// evaluates [`SolveSettings::probes`] random platforms whose first endpoint lies within
/// [`SolveSettings::near`] metres of the marble's position when platform `k` appears (read off
/// a traced run of the start), drawn from the attempt's seed, and starts CMA-ES at the best of
/// them. Re-solving a node (as score CHOOSE does) therefore explores other platforms.
#[derive(Clone, Debug)]
pub struct RunSolver {
    settings: SolveSettings,
    cmaes: Cmaes,
}

impl RunSolver {
    /// A solver for `domain` with `settings`.
    pub fn new(domain: &MarbleRun, settings: SolveSettings) -> RunSolver {
        let cmaes = Cmaes::new(CmaesOptions {
            sigma0: settings.sigma0,
            population: settings.population,
            restarts: Restarts::Ipop {
                max_restarts: settings.restarts,
                increase: 2,
            },
            budget: Budget::calls(settings.calls),
            ..Default::default()
        })
        .with_bounds(domain.bounds());
        RunSolver { settings, cmaes }
    }

    /// The settings.
    pub fn settings(&self) -> &SolveSettings {
        &self.settings
    }
}

/// A deterministic stream of numbers in `[0, 1)`.
struct Stream(u64);

impl Stream {
    fn unit(&mut self) -> f64 {
        self.0 = splitmix64(self.0);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// A random platform whose first endpoint is within `near` of `at` (mostly below it), in any
/// direction, between 0.5 m and `max_length` long.
fn platform_near(at: [f64; 2], near: f64, max_length: f64, rng: &mut Stream) -> [f64; 4] {
    let x = at[0] + rng.range(-near, near);
    let y = at[1] + rng.range(-near, 0.25 * near);
    let angle = rng.range(0.0, std::f64::consts::PI);
    let length = rng.range(0.5, max_length);
    [x, y, x + length * angle.cos(), y + length * angle.sin()]
}

impl RunSolver {
    /// SOLVE of a hit with no deadline in the stages of [`SolveSettings::stages`].
    fn solve_staged(
        &self,
        domain: &MarbleRun,
        b: usize,
        start: &[f64],
        free: &Free,
        limit: &Budget,
        seed: u64,
    ) -> Result<SolveReport, SolveError> {
        let started = Instant::now();
        let steps = domain.task().max_steps;
        let last = domain.observe(start).hits.last().map_or(0, |&(s, _)| s);
        let left = steps.saturating_sub(last);
        let mut deadlines: Vec<Option<usize>> = self
            .settings
            .stages
            .iter()
            .map(|f| last + (f * left as f64).ceil() as usize)
            .filter(|&by| by + 1 < steps)
            .map(Some)
            .collect();
        deadlines.dedup();
        deadlines.push(None);
        let budget = self.cmaes.options().budget.min(limit);
        let stage_calls = (self.settings.calls / 4).max(1);
        let mut total: Option<SolveReport> = None;
        for (k, &by) in deadlines.iter().enumerate() {
            let last_stage = k + 1 == deadlines.len();
            let spent = total.as_ref().map_or(0, |t| t.calls);
            let mut left = budget.remaining(spent, started.elapsed());
            if !last_stage {
                left = left.min(&Budget::calls(stage_calls));
            }
            let event = RunEvent::HitBox { b, by };
            let report = self.solve_once(domain, &event, start, free, &left, seed)?;
            let solved = report.solved();
            let after = budget.remaining(spent + report.calls, started.elapsed());
            let out_of_budget =
                after.max_calls == Some(0) || after.max_time.is_some_and(|t| t.is_zero());
            total = Some(match total {
                None => report,
                Some(t) => t.followed_by(report),
            });
            if solved || out_of_budget {
                break;
            }
        }
        let mut total = total.expect("at least one stage");
        total.elapsed_s = started.elapsed().as_secs_f64();
        Ok(total)
    }

    /// One SOLVE of `event`: probes near the marble, then CMA-ES.
    fn solve_once(
        &self,
        domain: &MarbleRun,
        event: &RunEvent,
        start: &[f64],
        free: &Free,
        limit: &Budget,
        seed: u64,
    ) -> Result<SolveReport, SolveError> {
        let started = Instant::now();
        let indices = free.resolve(start.len())?;
        let one_platform =
            indices.len() == 4 && indices[0] % 4 == 0 && indices[3] == indices[0] + 3;
        let mut theta = start.to_vec();
        let budget = self.cmaes.options().budget.min(limit);
        let mut spent = 0u64;
        let mut best: Option<(f64, [f64; 4])> = None;
        if one_platform && self.settings.probes > 0 {
            let k = indices[0] / 4;
            let at = domain
                .placement(start, k)
                .unwrap_or(domain.task().marble_start);
            let mut rng = Stream(seed ^ 0x6D61_7262_6C65);
            let max_length = domain.task().max_platform_length;
            for _ in 0..self.settings.probes {
                if budget.max_calls.is_some_and(|m| spent >= m)
                    || budget.max_time.is_some_and(|t| started.elapsed() >= t)
                {
                    break;
                }
                let platform = platform_near(at, self.settings.near, max_length, &mut rng);
                theta[4 * k..4 * k + 4].copy_from_slice(&platform);
                spent += 1;
                let rho = domain.robustness(event, &theta);
                if rho.is_finite() && best.is_none_or(|(r, _)| rho > r) {
                    best = Some((rho, platform));
                }
                if rho > 0.0 {
                    return Ok(SolveReport {
                        stop: StopReason::Success,
                        best_rho: Some(rho),
                        best_theta: theta,
                        calls: spent,
                        evaluations: spent,
                        iterations: 0,
                        runs: 0,
                        failures: Default::default(),
                        elapsed_s: started.elapsed().as_secs_f64(),
                    });
                }
            }
            if let Some((_, platform)) = best {
                theta[4 * k..4 * k + 4].copy_from_slice(&platform);
            }
        }
        let rest = budget.remaining(spent, started.elapsed());
        let mut report = NodeSolver::<MarbleRun>::solve_node(
            &self.cmaes,
            domain,
            event,
            &theta,
            free,
            &rest,
            seed,
        )?;
        report.calls += spent;
        report.evaluations += spent;
        report.elapsed_s = started.elapsed().as_secs_f64();
        if let Some((rho, platform)) = best
            && report.best_rho.is_none_or(|r| rho > r)
        {
            // Keep the best point seen, probes included (CMA-ES starts at it, so only a failed
            // first evaluation could make its report worse).
            report.best_rho = Some(rho);
            let k = indices[0] / 4;
            report.best_theta[4 * k..4 * k + 4].copy_from_slice(&platform);
        }
        Ok(report)
    }
}

impl NodeSolver<MarbleRun> for RunSolver {
    fn solve_node(
        &self,
        domain: &MarbleRun,
        event: &RunEvent,
        start: &[f64],
        free: &Free,
        limit: &Budget,
        seed: u64,
    ) -> Result<SolveReport, SolveError> {
        match *event {
            RunEvent::HitBox { b, by: None } if !self.settings.stages.is_empty() => {
                self.solve_staged(domain, b, start, free, limit, seed)
            }
            _ => self.solve_once(domain, event, start, free, limit, seed),
        }
    }

    fn own_budget(&self) -> Budget {
        self.cmaes.options().budget
    }
}
