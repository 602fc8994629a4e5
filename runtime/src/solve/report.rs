//! What a SOLVE run found and why it stopped.

use super::budget::Exhausted;
use super::objective::FailureCounts;
use serde::{Deserialize, Serialize};

/// Why a solver stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum StopReason {
    /// A theta with robustness above the margin was found.
    Success,
    /// The search converged without success (see the criterion).
    Converged(Criterion),
    /// A limit of the budget was reached.
    Budget(Exhausted),
    /// The iteration limit (gradient steps, or CMA-ES generations in the last run) was reached.
    IterationLimit,
    /// Gradient ascent only: the start theta itself failed to evaluate, so there is no point to
    /// step from.
    NoValidPoint,
}

/// How a search converged.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Criterion {
    /// No coordinate is free: the start theta was evaluated and that is all.
    NothingFree,
    /// Gradient ascent: the largest partial derivative is below `tol_grad` (a plateau or an
    /// optimum).
    SmallGradient,
    /// Gradient ascent: the best robustness did not improve by `tol_improve` in `patience` steps;
    /// CMA-ES: a run's best robustness did not rise by `tol_improve` in `patience` generations.
    NoImprovement,
    /// Gradient ascent: the step (after projection onto the bounds, or after repeated failures)
    /// became smaller than `tol_step`.
    SmallStep,
    /// CMA-ES (the `cmaes` crate's criteria, see `cmaes::TerminationReason`): function values of
    /// the recent generations and the current one are all within `tol_fun`.
    TolFun,
    /// CMA-ES: the best values of the recent generations are all within `tol_fun_hist`.
    TolFunHist,
    /// CMA-ES: relative function value tolerance reached.
    TolFunRel,
    /// CMA-ES: the distribution's standard deviations fell below `tol_x`.
    TolX,
    /// CMA-ES: the best and median values stopped improving.
    TolStagnation,
    /// CMA-ES: the step size grew by more than `tol_x_up` (divergence).
    TolXUp,
    /// CMA-ES: a principal axis of the distribution has no effect.
    NoEffectAxis,
    /// CMA-ES: a coordinate axis of the distribution has no effect.
    NoEffectCoord,
    /// CMA-ES: the covariance matrix is too ill-conditioned.
    TolConditionCov,
    /// CMA-ES: the covariance matrix lost positive definiteness, or the crate failed numerically.
    Numerical,
}

impl Criterion {
    /// The criterion for a termination reason of the `cmaes` crate (`None` for reasons that are
    /// budgets or targets, which the solver handles itself).
    pub(crate) fn from_cmaes(r: ::cmaes::TerminationReason) -> Option<Criterion> {
        use ::cmaes::TerminationReason as T;
        Some(match r {
            T::TolFun => Criterion::TolFun,
            T::TolFunHist => Criterion::TolFunHist,
            T::TolFunRel => Criterion::TolFunRel,
            T::TolX => Criterion::TolX,
            T::TolStagnation => Criterion::TolStagnation,
            T::TolXUp => Criterion::TolXUp,
            T::NoEffectAxis => Criterion::NoEffectAxis,
            T::NoEffectCoord => Criterion::NoEffectCoord,
            T::TolConditionCov => Criterion::TolConditionCov,
            T::PosDefCov | T::InvalidFunctionValue => Criterion::Numerical,
            T::MaxFunctionEvals | T::MaxGenerations | T::MaxTime | T::FunTarget => return None,
        })
    }
}

/// The outcome of one SOLVE call.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolveReport {
    /// Why the solver stopped.
    pub stop: StopReason,
    /// The best robustness found; `None` when no evaluation succeeded.
    pub best_rho: Option<f64>,
    /// The theta of `best_rho` (the start theta, projected into the bounds, when there is none).
    pub best_theta: Vec<f64>,
    /// Simulator calls spent (a gradient pass is a call).
    pub calls: u64,
    /// Points of theta evaluated (a gradient, whatever its passes, is one point).
    pub evaluations: u64,
    /// CMA-ES generations, or gradient steps.
    pub iterations: u64,
    /// CMA-ES runs (1 + restarts); 1 for gradient ascent.
    pub runs: u32,
    /// Failed evaluations by reason.
    pub failures: FailureCounts,
    /// Wall time, in seconds.
    pub elapsed_s: f64,
}

impl SolveReport {
    /// The report of a SOLVE that made one simulator call at one point, `best_theta`, and stopped
    /// for `stop` with `best_rho` (no CMA-ES generation or gradient step, one run, no failure,
    /// no time): what a solver that checks a single candidate returns, and a test's fixture.
    pub fn one_call(stop: StopReason, best_rho: Option<f64>, best_theta: Vec<f64>) -> SolveReport {
        SolveReport {
            stop,
            best_rho,
            best_theta,
            calls: 1,
            evaluations: 1,
            iterations: 0,
            runs: 1,
            failures: FailureCounts::default(),
            elapsed_s: 0.0,
        }
    }

    /// True when the best robustness is positive: the event happens at `best_theta` (the paper's
    /// test `ρ(φ, tr(S, θ)) > 0`, whatever the solver's margin).
    pub fn solved(&self) -> bool {
        self.best_rho.is_some_and(|r| r > 0.0)
    }

    /// This report followed by `next`, a later stage of the same SOLVE started from this one's
    /// result: `next`'s stop and best point, the costs of both added up, the wall time `next`'s
    /// (the caller sets the whole SOLVE's).
    pub fn followed_by(mut self, next: SolveReport) -> SolveReport {
        self.stop = next.stop;
        self.best_rho = next.best_rho;
        self.best_theta = next.best_theta;
        self.calls += next.calls;
        self.evaluations += next.evaluations;
        self.iterations += next.iterations;
        self.runs += next.runs;
        self.failures.merge(&next.failures);
        self.elapsed_s = next.elapsed_s;
        self
    }
}
