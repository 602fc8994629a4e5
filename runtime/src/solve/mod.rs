//! SOLVE: find theta with positive robustness, `ρ(φ, tr(S, θ)) > 0`, by maximising `ρ`
//! (Section 3.2 of the paper).
//!
//! Two solvers, both starting from the parent node's theta and reporting why they stopped
//! ([`StopReason`]), the best robustness and theta, and the simulator calls spent
//! ([`SolveReport`]):
//!
//! - [`Cmaes`]: CMA-ES through the `cmaes` crate, for black-box simulators ([`Objective`]);
//! - [`GradientAscent`]: Algorithm 2 with Adam or plain steps, for simulators written generically
//!   over their scalar ([`Differentiable`]), with gradients by reverse-mode automatic
//!   differentiation ([`gradient_reverse`]), or chunked forward mode ([`gradient`]) for very few
//!   free coordinates.
//!
//! Both respect box [`Bounds`], may optimise only some coordinates ([`Free`]), spend a
//! [`Budget`] of calls and wall time, and treat an evaluation that panics or is not finite as a
//! failure ([`Failure`]) that is counted and survived.
//!
//! ```
//! use pylic::solve::{Bounds, Cmaes, CmaesOptions};
//! // "the sum of the two actions exceeds 1.5", actions in [-1, 1]
//! let rho = |theta: &[f64]| theta[0] + theta[1] - 1.5;
//! let solver = Cmaes::new(CmaesOptions { seed: 7, ..Default::default() })
//!     .with_bounds(Bounds::uniform(2, -1.0, 1.0).unwrap());
//! let report = solver.solve(&rho, &[0.0, 0.0]).unwrap();
//! assert!(report.solved());
//! assert!(report.best_theta.iter().all(|x| (-1.0..=1.0).contains(x)));
//! ```

mod autodiff;
mod bounds;
mod budget;
mod cmaes;
mod error;
mod free;
mod gradient;
mod objective;
mod report;
mod seed;
mod start;

pub use autodiff::{
    Ad, DEFAULT_CHUNK, FORWARD_MAX_FREE, Gradient, gradient, gradient_reverse, passes,
};
pub use bounds::Bounds;
pub use budget::{Budget, Exhausted, Meter};
pub use cmaes::{Cmaes, CmaesOptions, FAILURE_PENALTY, Restarts};
pub use error::SolveError;
pub use free::Free;
pub use gradient::{GradientAscent, GradientOptions, Step};
pub use objective::{AsObjective, Differentiable, Failure, FailureCounts, Objective, evaluate};
pub use report::{Criterion, SolveReport, StopReason};
pub use seed::{derive_seed, splitmix64};
