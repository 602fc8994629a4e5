//! Pylic runtime: the tape that instrumented simulators record onto, trace predicates with
//! quantitative semantics, SOLVE and the tree planner of the paper
//! "Pylic: leveraging source code for planning in structured environments".
//!
//! The pieces, one module per concept of the paper:
//! - [`trace`]: records of Grammar 1 and [`trace()`], the paper's `tr(S, theta)`;
//! - [`instrument`]: what the transpiler's output calls (Figure 6);
//! - [`scalar`]: the simulator's scalar type, `f64` or an automatic-differentiation type;
//! - [`predicate`]: trace predicates (Table 1) and their robustness (Appendix B);
//! - [`reverse`]: reverse-mode automatic differentiation ([`reverse::Rev`]);
//! - [`solve`]: SOLVE, by CMA-ES or gradient ascent (Algorithm 2);
//! - [`plan`]: the tree planner (Algorithm 1).

#[macro_use]
mod macros;
pub mod instrument;
pub mod plan;
pub mod predicate;
pub mod reverse;
pub mod scalar;
pub mod solve;
pub mod trace;

pub use instrument::Cond;
pub use scalar::Scalar;
pub use trace::{
    NodeKind, NodeRef, Record, RecordFilter, Trace, Tracer, Value, ValueRef, trace, tracing,
};
