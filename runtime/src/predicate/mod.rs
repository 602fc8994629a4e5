//! Trace predicates: Table 1 of the paper with the quantitative semantics of Appendix B.
//!
//! A trace predicate describes a meaningful event as a property of an execution trace, for
//! example the paper's Listing 2, "the marble collides with obstacle 3 while `0 <= t <= 60`". In
//! Rust:
//!
//! ```
//! use pylic::predicate::*;
//!
//! let p: Predicate<f64> = if_or(filter(
//!     input(),
//!     id("collision_check") & var("t").ge(0) & var("t").le(60) & var("i").eq(3),
//! ));
//! ```
//!
//! and as text (for config files and command lines), which [`Display`](std::fmt::Display)
//! prints and [`parse`] reads:
//!
//! ```
//! # use pylic::predicate::*;
//! # let p: Predicate<f64> = if_or(filter(
//! #     input(),
//! #     id("collision_check") & var("t").ge(0) & var("t").le(60) & var("i").eq(3),
//! # ));
//! let text = r#"if_or(filter(input, id == "collision_check" && t >= 0 && t <= 60 && i == 3))"#;
//! assert_eq!(p.to_string(), text);
//! assert_eq!(text.parse::<Predicate<f64>>().unwrap(), p);
//! ```
//!
//! Inside `filter(...)` bare names are prog_state variables of the node being tested
//! (`var("name")` for names that are not identifiers), and comparisons may be chained as in the
//! paper (`0 <= t <= 60` reads as `0 <= t && t <= 60`, and prints back as a chain). The grammar,
//! precedence and error reporting are in [`parse`](parse()).
//!
//! # User functions, and binding to a simulator
//!
//! User functions mu(trace) -> real and user filters F(trace, i) -> bool are Rust closures,
//! registered by name in [`Functions`] so that text can call them. A [`Schema`] lists the
//! simulator's node IDs and the variables available at each (built from a probe trace);
//! [`Predicate::check`] and [`Predicate::bind`] turn unknown IDs and variables into errors that
//! say what is available, instead of a robustness that silently never changes.
//!
//! ```
//! use pylic::predicate::*;
//! # use pylic::instrument::Iteration;
//! # fn simulate(goal: f64) -> f64 {
//! #     let mut x = 0.0f64;
//! #     for t in 0..3i64 {
//! #         let _it = Iteration::begin("step", ::pylic::site![t]);
//! #         x += 1.0;
//! #         let v = (goal - x).abs() - 0.5;
//! #         let _ = ::pylic::site![v].record_if("collision_check", ::pylic::lt!(v, 0.0));
//! #     }
//! #     ::pylic::ret!("done", x, ::pylic::site![x])
//! # }
//! let (_, probe) = pylic::trace::<f64, _>(|| simulate(2.0));
//! let schema = Schema::from_trace(&probe);
//!
//! let mut fns = Functions::<f64>::new();
//! fns.real("dist_to_goal", |t: TraceView<'_, f64>| {
//!     let x = t.last_var("x").and_then(|x| x.as_f64()).unwrap_or(f64::NAN);
//!     (3.0 - x).abs()
//! })
//! .unwrap();
//!
//! let p = Predicate::parse_bound(
//!     r#"if_or(filter(input, id == "collision_check" && t <= 1)) && dist_to_goal(input) < 0.5"#,
//!     &fns,
//!     &schema,
//! )
//! .unwrap();
//! let e = p.evaluate(&probe);
//! assert!(e.satisfied && !e.nan);
//!
//! let typo = Predicate::parse_bound(r#"if_or(filter(input, tt <= 1))"#, &fns, &schema);
//! assert!(typo.unwrap_err().to_string().contains("unknown variable `tt`"));
//! ```
//!
//! # The language (Table 1)
//!
//! | Table 1     | Rust                                   | text                               |
//! |-------------|----------------------------------------|------------------------------------|
//! | `input`     | [`input()`]                            | `input`                            |
//! | `not`       | `!p`                                   | `!p`                               |
//! | `and`, `or` | `p & q`, `p \| q` (or `.and`, `.or`)   | `p && q`, `p \|\| q`               |
//! | `if_or`     | [`if_or(e)`](if_or)                    | `if_or(e)`                         |
//! | `filter`    | [`filter(e, f)`](filter())             | `filter(e, f)`                     |
//! | `<`, `>`    | `x.lt(y)`, `x.gt(y)` (`.le`, `.ge`)    | `x < y`, `x > y` (`<=`, `>=`)      |
//! | `+ - * /`   | `x + y`, ... (also with `f64`)         | `x + y`, ...                       |
//! | mu          | [`UserFn`]: `mu.of(e)`                 | `mu(e)`, registered in [`Functions`] |
//! | F           | built-in [`Filter`]s, [`UserFilter`]   | `id == "x"`, `t <= 60`, `near()`   |
//! | c           | [`constant(c)`](constant), `f64`s      | `3`, `-0.5`, `1e-3`, `inf`         |
//!
//! Built-in filters: `id == "x"` ([`id`]), `kind == "if"` ([`kind`]), `has(x)` ([`has`]),
//! comparisons of node values (`var("t").le(60)`; `==`, `!=` too, since filters are crisp),
//! `true`, `false`, `!`, `&&`, `||`. Built-in real functions (handy mu's): `count(e)`,
//! `first(e, x)`, `last(e, x)` (e.g. the position at the end of the trace), `min_of(e, x)`,
//! `max_of(e, x)`; see [`Aggregate`].
//!
//! # Semantics (Appendix B), and the cases the paper leaves open
//!
//! `rho(!p) = -rho(p)`, `rho(p && q) = min`, `rho(p || q) = max`, `rho(x < y) = y - x`,
//! `rho(x > y) = x - y`, `rho(if_or(e))` = the maximum truth value of the IfNodes of `e`,
//! `filter(e, F)` keeps the nodes `n_i` of `e` with `F(e, i)`, `input` is the trace, arithmetic
//! is as written, constants are lifted with [`Scalar::constant`](crate::Scalar::constant).
//! Values are of the trace's scalar type `S`: on a trace of dual numbers the robustness carries
//! the derivative with respect to the simulator's inputs.
//!
//! - **Ties.** `x <= y` has the robustness of `x < y` (`y - x`), `x >= y` that of `x > y`; they
//!   differ only in their boolean reading ([`Predicate::holds`]) at `x == y`. A robustness of
//!   exactly 0 is not satisfied: [`Evaluation::satisfied`] is `robustness > 0`.
//! - **`if_or` without IfNodes** (an empty filter, or one that keeps only loop or return nodes):
//!   `-inf`, the maximum of the empty set; so `!if_or(e)` is `+inf`.
//! - **Division** follows IEEE: `x / 0` is `±inf` and `0 / 0` is NaN.
//! - **NaN** is never silently positive. `min` and `max` propagate NaN (they do not drop it),
//!   arithmetic propagates it, and [`Predicate::evaluate`] reports it:
//!   `Evaluation { robustness: NaN, satisfied: false, nan: true }`. Inside filters, which are
//!   crisp, a comparison involving NaN is false (the node is not selected).
//! - **Missing variables** inside a filter: a comparison reading a variable the node does not
//!   bind (or binds to a non-number) is false. [`Predicate::check`] against a [`Schema`]
//!   rejects variables that no selectable node binds.
//! - `min`/`max` at equal values keep the left operand (and its derivative).
//!
//! # Evaluation cost
//!
//! Linear in the trace length. `if_or(filter(input, F))` and the built-in aggregates over a
//! filter are one pass with no allocation (`last(e, x)` scans from the end and usually stops at
//! once); nested filters and user functions of filtered traces materialise the filtered trace as
//! indices in a buffer of an [`Evaluator`], which keeps its buffers between calls (keep one per
//! thread). The benchmark `cargo bench -p pylic --bench predicate` measures the cost per node
//! on a trace shaped like the marble maze's.

mod ast;
mod builder;
mod eval;
mod functions;
pub(crate) mod node_test;
mod parse;
mod print;
mod schema;
mod view;

pub use ast::{
    Aggregate, ArithOp, Comparison, Filter, Name, NodeComparison, NodeValue, Predicate, Real,
    TraceExpr, kind_from_name, kind_name,
};
pub use builder::{
    constant, count, filter, first, has, id, if_or, input, kind, last, max_of, min_of, var,
};
pub use eval::{Evaluation, Evaluator};
pub use functions::{BUILTIN_REALS, Functions, NameError, RESERVED, UserFilter, UserFn};
pub use parse::{MAX_DEPTH, ParseError, parse, parse_real, parse_trace};
pub use schema::{BindError, Schema};
pub use view::TraceView;

/// A predicate could not be read or does not fit the simulator.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Error {
    /// Malformed text, or an unknown function.
    Parse(ParseError),
    /// An unknown node ID or variable.
    Bind(BindError),
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Error::Parse(e) => e.fmt(f),
            Error::Bind(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for Error {}

impl From<ParseError> for Error {
    fn from(e: ParseError) -> Self {
        Error::Parse(e)
    }
}

impl From<BindError> for Error {
    fn from(e: BindError) -> Self {
        Error::Bind(e)
    }
}

impl<S> Predicate<S> {
    /// Parses `text` with `functions` and binds it to `schema`: what a planner does with a
    /// predicate from its command line.
    pub fn parse_bound(
        text: &str,
        functions: &Functions<S>,
        schema: &Schema,
    ) -> Result<Self, Error> {
        Ok(Predicate::parse(text, functions)?.bind(schema)?)
    }
}
