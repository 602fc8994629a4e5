//! What SOLVE optimises: a robustness function of theta, black-box or differentiable, and how a
//! failing evaluation (a panic, NaN or an infinite value) is caught and counted.

use crate::Scalar;
use serde::{Deserialize, Serialize};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicU64, Ordering};

/// A black-box robustness function: `rho(theta) = ρ(φ, tr(S, theta))`, positive when the event
/// happens. Used by CMA-ES; evaluated from several threads at once, hence `Sync`.
///
/// Closures `Fn(&[f64]) -> f64 + Sync` are objectives, so a case study writes
/// `|theta: &[f64]| predicate.robustness(&pylic::trace(|| sim(theta)).1)`.
pub trait Objective: Sync {
    /// The robustness at `theta`.
    fn rho(&self, theta: &[f64]) -> f64;
}

impl<F: Fn(&[f64]) -> f64 + Sync> Objective for F {
    fn rho(&self, theta: &[f64]) -> f64 {
        self(theta)
    }
}

/// A robustness function written once for any scalar, so that it runs on `f64` and on dual
/// numbers (forward-mode automatic differentiation): what gradient ascent needs.
///
/// Simulators generic over `S: RealField + Copy` fit directly:
///
/// ```
/// use pylic::Scalar;
/// use pylic::solve::Differentiable;
///
/// struct Reach { target: f64 }
/// impl Differentiable for Reach {
///     fn eval<S: Scalar + Copy>(&self, theta: &[S]) -> S {
///         // a tiny "simulator": the sum of the actions should exceed the target
///         let x = theta.iter().fold(S::zero(), |a, b| a + *b);
///         x - S::constant(self.target)
///     }
/// }
/// let (rho, grad) = pylic::solve::gradient::<4, _>(&Reach { target: 1.0 }, &[0.5, 0.25], &[0, 1]).unwrap().into_parts();
/// assert_eq!(rho, -0.25);
/// assert_eq!(grad, vec![1.0, 1.0]);
/// ```
pub trait Differentiable: Sync {
    /// The robustness at `theta`, in the scalar type of `theta`.
    fn eval<S: Scalar + Copy>(&self, theta: &[S]) -> S;
}

/// A [`Differentiable`] function used as a black-box [`Objective`] (evaluated on `f64`).
#[derive(Clone, Copy, Debug)]
pub struct AsObjective<'a, D: ?Sized>(pub &'a D);

impl<D: Differentiable + ?Sized> Objective for AsObjective<'_, D> {
    fn rho(&self, theta: &[f64]) -> f64 {
        self.0.eval::<f64>(theta)
    }
}

/// Why an evaluation did not give a usable robustness value.
///
/// Such an evaluation is a failure: the solvers rank it below every finite value, count it by
/// reason, and carry on. `-inf` is counted apart from the others because it is often a legitimate
/// robustness (an `if_or` over an empty filter); it carries no information to climb on either.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Failure {
    /// The simulator or the predicate panicked.
    Panic,
    /// The run was stopped by the tracer's step limit (a simulator looping past
    /// `Tracer::with_limit` records; see [`crate::trace::LimitExceeded`]).
    StepLimit,
    /// The robustness was NaN.
    Nan,
    /// The robustness was `+inf`.
    PosInf,
    /// The robustness was `-inf`.
    NegInf,
}

impl Failure {
    /// Classifies a robustness value: `Ok` when finite.
    pub fn check(rho: f64) -> Result<f64, Failure> {
        if rho.is_finite() {
            Ok(rho)
        } else if rho.is_nan() {
            Err(Failure::Nan)
        } else if rho > 0.0 {
            Err(Failure::PosInf)
        } else {
            Err(Failure::NegInf)
        }
    }
}

/// How many evaluations failed, by reason.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FailureCounts {
    /// Evaluations that panicked.
    pub panics: u64,
    /// Evaluations stopped by the tracer's step limit.
    #[serde(default)]
    pub step_limit: u64,
    /// Evaluations that returned NaN.
    pub nan: u64,
    /// Evaluations that returned `+inf`.
    pub pos_inf: u64,
    /// Evaluations that returned `-inf`.
    pub neg_inf: u64,
    /// Gradient components that were not finite (set to zero; the evaluation itself counted as
    /// good).
    pub nonfinite_gradient: u64,
}

impl FailureCounts {
    /// Failed evaluations of all reasons (not counting non-finite gradient components).
    pub fn total(&self) -> u64 {
        self.panics + self.step_limit + self.nan + self.pos_inf + self.neg_inf
    }

    /// Counts one failure.
    pub fn add(&mut self, f: Failure) {
        match f {
            Failure::Panic => self.panics += 1,
            Failure::StepLimit => self.step_limit += 1,
            Failure::Nan => self.nan += 1,
            Failure::PosInf => self.pos_inf += 1,
            Failure::NegInf => self.neg_inf += 1,
        }
    }

    /// Adds another set of counts to this one.
    pub fn merge(&mut self, o: &FailureCounts) {
        self.panics += o.panics;
        self.step_limit += o.step_limit;
        self.nan += o.nan;
        self.pos_inf += o.pos_inf;
        self.neg_inf += o.neg_inf;
        self.nonfinite_gradient += o.nonfinite_gradient;
    }
}

/// [`FailureCounts`] that several threads add to (sums do not depend on the order).
#[derive(Debug, Default)]
pub(crate) struct SharedCounts {
    panics: AtomicU64,
    step_limit: AtomicU64,
    nan: AtomicU64,
    pos_inf: AtomicU64,
    neg_inf: AtomicU64,
}

impl SharedCounts {
    pub(crate) fn add(&self, f: Failure) {
        let c = match f {
            Failure::Panic => &self.panics,
            Failure::StepLimit => &self.step_limit,
            Failure::Nan => &self.nan,
            Failure::PosInf => &self.pos_inf,
            Failure::NegInf => &self.neg_inf,
        };
        c.fetch_add(1, Ordering::Relaxed);
    }

    pub(crate) fn snapshot(&self) -> FailureCounts {
        FailureCounts {
            panics: self.panics.load(Ordering::Relaxed),
            step_limit: self.step_limit.load(Ordering::Relaxed),
            nan: self.nan.load(Ordering::Relaxed),
            pos_inf: self.pos_inf.load(Ordering::Relaxed),
            neg_inf: self.neg_inf.load(Ordering::Relaxed),
            nonfinite_gradient: 0,
        }
    }
}

/// Runs `f`, turning a panic into [`Failure::Panic`], or [`Failure::StepLimit`] when the payload
/// is the tracer's [`LimitExceeded`](crate::trace::LimitExceeded).
///
/// The process's panic hook still runs for ordinary panics (by default it prints the message to
/// stderr); the step limit unwinds without it.
pub(crate) fn guarded<R>(f: impl FnOnce() -> R) -> Result<R, Failure> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|payload| {
        if crate::trace::LimitExceeded::from_panic(&*payload).is_some() {
            Failure::StepLimit
        } else {
            Failure::Panic
        }
    })
}

/// Evaluates `objective` at `theta`: a finite robustness, or the reason it failed.
pub fn evaluate<O: Objective + ?Sized>(objective: &O, theta: &[f64]) -> Result<f64, Failure> {
    guarded(|| objective.rho(theta)).and_then(Failure::check)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classifies_failures() {
        assert_eq!(evaluate(&|t: &[f64]| t[0], &[1.5]), Ok(1.5));
        assert_eq!(evaluate(&|_: &[f64]| f64::NAN, &[0.0]), Err(Failure::Nan));
        assert_eq!(
            evaluate(&|_: &[f64]| f64::INFINITY, &[0.0]),
            Err(Failure::PosInf)
        );
        assert_eq!(
            evaluate(&|_: &[f64]| f64::NEG_INFINITY, &[0.0]),
            Err(Failure::NegInf)
        );
        let panicking = |_: &[f64]| -> f64 { panic!("simulator exploded") };
        assert_eq!(evaluate(&panicking, &[0.0]), Err(Failure::Panic));
        let endless = |_: &[f64]| -> f64 {
            let mut tracer = crate::Tracer::<f64>::new().with_limit(10);
            tracer.run(|| {
                loop {
                    crate::site![].record_if("spin", crate::Cond::from_bool(true));
                }
            })
        };
        assert_eq!(evaluate(&endless, &[0.0]), Err(Failure::StepLimit));
        let mut c = FailureCounts::default();
        c.add(Failure::Nan);
        c.add(Failure::Panic);
        assert_eq!(c.total(), 2);
    }
}
