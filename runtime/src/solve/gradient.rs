//! SOLVE by gradient ascent on the robustness (Algorithm 2), differentiating through the
//! simulator with automatic differentiation: reverse mode, or forward mode for very few free
//! coordinates, chosen by the solver ([`Ad`]; see [`gradient_reverse`](super::gradient_reverse)
//! and [`gradient`](super::gradient)).
//!
//! From the start theta (projected into the bounds), repeat: evaluate `ρ` and `∇ρ` over the free
//! coordinates; stop if `ρ > margin`; otherwise step and project onto the bounds (clip).
//!
//! - **Steps** ([`Step`]): `Adam` (the default; per-coordinate steps of about `lr` in theta's
//!   units, robust to the scale of `ρ`) or `Plain` (`θ ← θ + lr ∇ρ`, Algorithm 2 as written).
//! - **Convergence** ([`Criterion`]): the largest partial below `tol_grad` (a plateau, typical of
//!   discontinuous simulators: the search cannot leave it); no improvement of the best `ρ` by
//!   `tol_improve` for `patience` steps; or a projected step smaller than `tol_step`.
//! - **Budget**: checked before every gradient (one call in reverse mode, `ceil(free / N)` in
//!   forward mode with chunk `N`), so the call
//!   limit is never exceeded; also `max_steps`.
//! - **Failures**: when an iterate fails to evaluate (panic, NaN, `±inf`), the solver steps back
//!   to the last good iterate and halves the learning rate (the step is then shorter); when the
//!   rate has been halved below `tol_step / lr` it stops ([`Criterion::SmallStep`]). A start that
//!   fails stops with [`StopReason::NoValidPoint`]. Non-finite partial derivatives are zeroed and
//!   counted.
//! - **Determinism**: no randomness; passes are independent and collected in order, so results do
//!   not depend on the thread count (only a wall-time budget makes a run depend on the clock).

use super::autodiff::{Ad, DEFAULT_CHUNK};
use super::budget::{Budget, Meter};
use super::objective::{Differentiable, FailureCounts};
use super::report::{Criterion, SolveReport, StopReason};
use super::start::prepare;
use super::{Bounds, Free, SolveError};

/// The update rule of gradient ascent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Step {
    /// Adam (Kingma & Ba) on `-ρ`: `θ ← θ + lr m̂ / (sqrt(v̂) + epsilon)`.
    Adam {
        /// Learning rate, roughly the step per coordinate in theta's units.
        lr: f64,
        /// Decay of the first moment (0.9).
        beta1: f64,
        /// Decay of the second moment (0.999).
        beta2: f64,
        /// Denominator guard (1e-8).
        epsilon: f64,
    },
    /// Plain gradient ascent, `θ ← θ + lr ∇ρ` (Algorithm 2).
    Plain {
        /// Learning rate λ.
        lr: f64,
    },
}

impl Step {
    /// Adam with learning rate `lr` and the usual constants.
    pub fn adam(lr: f64) -> Step {
        Step::Adam {
            lr,
            beta1: 0.9,
            beta2: 0.999,
            epsilon: 1e-8,
        }
    }

    fn lr(&self) -> f64 {
        match *self {
            Step::Adam { lr, .. } | Step::Plain { lr } => lr,
        }
    }
}

/// Options of [`GradientAscent`].
#[derive(Clone, Debug, PartialEq)]
pub struct GradientOptions {
    /// The update rule; default `Step::adam(0.05)`.
    pub step: Step,
    /// Gradient steps at most (default 500).
    pub max_steps: u64,
    /// Success means `ρ > margin` (default 0).
    pub margin: f64,
    /// Budget of one SOLVE call (intersected with the caller's). Default unlimited.
    pub budget: Budget,
    /// Converged when every partial is below this in absolute value (default 1e-12).
    pub tol_grad: f64,
    /// Converged when the best `ρ` has not improved by `tol_improve` in this many steps
    /// (default 100).
    pub patience: u64,
    /// See `patience` (default 1e-9).
    pub tol_improve: f64,
    /// Converged when the largest change of a coordinate in one step is below this
    /// (default 1e-12).
    pub tol_step: f64,
    /// How gradients are computed: [`Ad::Auto`] (the default) lets the solver choose by the
    /// size of the free set; the others force a mode, for comparisons.
    pub ad: Ad,
}

impl Default for GradientOptions {
    fn default() -> Self {
        GradientOptions {
            step: Step::adam(0.05),
            max_steps: 500,
            margin: 0.0,
            budget: Budget::UNLIMITED,
            tol_grad: 1e-12,
            patience: 100,
            tol_improve: 1e-9,
            tol_step: 1e-12,
            ad: Ad::Auto,
        }
    }
}

/// SOLVE by gradient ascent (see the module documentation); `N` is the chunk of forward mode
/// when [`GradientOptions::ad`] forces it. `GradientAscent::new` uses [`DEFAULT_CHUNK`];
/// `GradientAscent::<16>::with_chunk` another chunk.
#[derive(Clone, Debug, Default)]
pub struct GradientAscent<const N: usize = DEFAULT_CHUNK> {
    options: GradientOptions,
    bounds: Option<Bounds>,
}

impl GradientAscent {
    /// Gradient ascent with these options, no bounds, and the default chunk.
    pub fn new(options: GradientOptions) -> GradientAscent {
        GradientAscent {
            options,
            bounds: None,
        }
    }
}

impl<const N: usize> GradientAscent<N> {
    /// Gradient ascent with these options, no bounds, and chunk `N`.
    pub fn with_chunk(options: GradientOptions) -> GradientAscent<N> {
        GradientAscent {
            options,
            bounds: None,
        }
    }

    /// The same solver, projecting onto `bounds`.
    pub fn with_bounds(mut self, bounds: Bounds) -> Self {
        self.bounds = Some(bounds);
        self
    }

    /// The options.
    pub fn options(&self) -> &GradientOptions {
        &self.options
    }

    /// The bounds, if any.
    pub fn bounds(&self) -> Option<&Bounds> {
        self.bounds.as_ref()
    }

    /// Maximises `f` from `start` over all coordinates, within the options' budget.
    pub fn solve<D: Differentiable + ?Sized>(
        &self,
        f: &D,
        start: &[f64],
    ) -> Result<SolveReport, SolveError> {
        self.solve_in(f, start, &Free::All, &Budget::UNLIMITED)
    }

    /// Maximises `f` from `start` over the `free` coordinates, within the options' budget and
    /// `limit` (the tighter of both).
    pub fn solve_in<D: Differentiable + ?Sized>(
        &self,
        f: &D,
        start: &[f64],
        free: &Free,
        limit: &Budget,
    ) -> Result<SolveReport, SolveError> {
        let o = &self.options;
        let lr = o.step.lr();
        if !(lr.is_finite() && lr > 0.0) {
            return Err(SolveError::Options(format!(
                "learning rate must be positive, got {lr}"
            )));
        }
        if let Step::Adam {
            beta1,
            beta2,
            epsilon,
            ..
        } = o.step
            && !((0.0..1.0).contains(&beta1) && (0.0..1.0).contains(&beta2) && epsilon > 0.0)
        {
            return Err(SolveError::Options(
                "Adam needs 0 <= beta1, beta2 < 1 and epsilon > 0".into(),
            ));
        }
        if o.margin.is_nan() {
            return Err(SolveError::Options("margin is NaN".into()));
        }
        let p = prepare(start, self.bounds.as_ref(), free)?;
        let mut meter = Meter::start(o.budget.min(limit));
        let cost = o.ad.calls(p.free.len(), N);
        let mut failures = FailureCounts::default();
        let mut theta = p.theta0.clone();
        let mut good: Option<Vec<f64>> = None; // last iterate that evaluated
        let mut best: Option<(f64, Vec<f64>)> = None;
        let mut best_step = 0u64;
        let mut scale = 1.0; // learning-rate factor, halved on failures
        let n = p.free.len();
        let (mut m, mut v) = (vec![0.0; n], vec![0.0; n]);
        let mut evaluations = 0u64;
        let mut steps = 0u64;

        let stop = loop {
            if steps >= o.max_steps {
                break StopReason::IterationLimit;
            }
            if let Err(e) = meter.allows(cost) {
                break StopReason::Budget(e);
            }
            meter.spend(cost);
            evaluations += 1;
            let g = match o.ad.gradient::<N, D>(f, &theta, &p.free) {
                Ok(g) => g,
                Err(e) => {
                    failures.add(e);
                    match good.take() {
                        None => break StopReason::NoValidPoint,
                        Some(prev) => {
                            theta = prev;
                            scale *= 0.5;
                            if lr * scale < o.tol_step {
                                break StopReason::Converged(Criterion::SmallStep);
                            }
                            // re-evaluate the good iterate next round (costs a gradient)
                            steps += 1;
                            continue;
                        }
                    }
                }
            };
            failures.nonfinite_gradient += g.nonfinite as u64;
            good = Some(theta.clone());
            if best
                .as_ref()
                .is_none_or(|(b, _)| g.rho > *b + o.tol_improve)
            {
                best_step = steps;
            }
            if best.as_ref().is_none_or(|(b, _)| g.rho > *b) {
                best = Some((g.rho, theta.clone()));
            }
            if g.rho > o.margin {
                break StopReason::Success;
            }
            if n == 0 {
                break StopReason::Converged(Criterion::NothingFree);
            }
            if g.grad.iter().all(|d| d.abs() < o.tol_grad) {
                break StopReason::Converged(Criterion::SmallGradient);
            }
            if steps - best_step >= o.patience {
                break StopReason::Converged(Criterion::NoImprovement);
            }
            steps += 1;
            let mut moved = 0.0f64;
            for (k, &i) in p.free.iter().enumerate() {
                let d = match o.step {
                    Step::Plain { lr } => lr * scale * g.grad[k],
                    Step::Adam {
                        lr,
                        beta1,
                        beta2,
                        epsilon,
                    } => {
                        m[k] = beta1 * m[k] + (1.0 - beta1) * g.grad[k];
                        v[k] = beta2 * v[k] + (1.0 - beta2) * g.grad[k] * g.grad[k];
                        let mh = m[k] / (1.0 - beta1.powi(steps.min(i32::MAX as u64) as i32));
                        let vh = v[k] / (1.0 - beta2.powi(steps.min(i32::MAX as u64) as i32));
                        lr * scale * mh / (vh.sqrt() + epsilon)
                    }
                };
                let old = theta[i];
                let lo = p.bounds.lower()[i];
                let hi = p.bounds.upper()[i];
                let new = (old + d).max(lo).min(hi);
                theta[i] = if new.is_finite() { new } else { old };
                moved = moved.max((theta[i] - old).abs());
            }
            if moved < o.tol_step {
                break StopReason::Converged(Criterion::SmallStep);
            }
        };
        let (best_rho, best_theta) = match best {
            Some((r, t)) => (Some(r), t),
            None => (None, p.theta0.clone()),
        };
        Ok(SolveReport {
            stop,
            best_rho,
            best_theta,
            calls: meter.calls(),
            evaluations,
            iterations: steps,
            runs: 1,
            failures,
            elapsed_s: meter.elapsed().as_secs_f64(),
        })
    }
}
