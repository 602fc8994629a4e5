//! Robustness (Appendix B's quantitative semantics) and the boolean reading of predicates.
//!
//! Evaluation is one pass over the nodes per trace expression, linear in the trace length. A
//! filter consumed directly by `if_or` or a built-in aggregate is streamed: the nodes it accepts
//! are visited as they are found, nothing is stored. A trace that must be materialised (the
//! inner trace of a nested filter, the argument of a user function) is written into a buffer of
//! the [`Evaluator`]'s pool, which keeps its buffers between calls: once they have grown,
//! evaluation allocates nothing.

use super::ast::{Aggregate, ArithOp, Comparison, Predicate, Real, TraceExpr};
use super::node_test::{Conjuncts, lookup};
use super::view::TraceView;
use crate::{NodeRef, Scalar, Trace, ValueRef};

/// The result of evaluating a predicate on a trace.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation<S> {
    /// The robustness value rho(p, trace), with derivatives for AD scalars.
    pub robustness: S,
    /// True exactly when the robustness is strictly positive (never when it is NaN).
    pub satisfied: bool,
    /// True when the robustness is NaN: the predicate is unsatisfied because some value it
    /// depends on is undefined (a NaN in the trace, `0 / 0`, `inf - inf`, `last` of an empty
    /// trace, ...).
    pub nan: bool,
}

impl<S: Scalar> Evaluation<S> {
    fn of(robustness: S) -> Self {
        let v = robustness.value();
        Evaluation {
            robustness,
            satisfied: v > 0.0,
            nan: v.is_nan(),
        }
    }
}

/// Evaluates predicates, keeping scratch buffers between calls (one per thread; predicates
/// themselves are shared).
#[derive(Debug, Default)]
pub struct Evaluator {
    pool: Vec<Vec<u32>>,
}

/// `min` that propagates NaN; at a tie the left operand (and its derivative) is kept.
#[inline]
fn min_nan<S: Scalar>(a: S, b: S) -> S {
    let (x, y) = (a.value(), b.value());
    if x.is_nan() || (!y.is_nan() && x <= y) {
        a
    } else {
        b
    }
}

/// `max` that propagates NaN; at a tie the left operand (and its derivative) is kept.
#[inline]
fn max_nan<S: Scalar>(a: S, b: S) -> S {
    let (x, y) = (a.value(), b.value());
    if x.is_nan() || (!y.is_nan() && x >= y) {
        a
    } else {
        b
    }
}

impl Evaluator {
    /// An evaluator with no buffers yet.
    pub fn new() -> Self {
        Evaluator { pool: Vec::new() }
    }

    /// rho(p, trace): the robustness of `p` on `trace` (Appendix B).
    pub fn robustness<S: Scalar>(&mut self, p: &Predicate<S>, trace: &Trace<S>) -> S {
        self.pred(p, trace)
    }

    /// The robustness of `p` on `trace` with its reading: satisfied, or NaN.
    pub fn evaluate<S: Scalar>(&mut self, p: &Predicate<S>, trace: &Trace<S>) -> Evaluation<S> {
        Evaluation::of(self.pred(p, trace))
    }

    /// rho_R(r, trace): the value of a real expression on `trace`.
    pub fn real_value<S: Scalar>(&mut self, r: &Real<S>, trace: &Trace<S>) -> S {
        self.real(r, trace)
    }

    /// The indices (in `trace`) of the nodes of trace expression `e`, appended to `out`.
    pub fn select_into<S: Scalar>(
        &mut self,
        e: &TraceExpr<S>,
        trace: &Trace<S>,
        out: &mut Vec<u32>,
    ) {
        self.visit(e, trace, &mut |n| {
            out.push(n.index() as u32);
            true
        });
    }

    /// The boolean reading of `p` on `trace` (see [`Predicate::holds`]).
    pub fn holds<S: Scalar>(&mut self, p: &Predicate<S>, trace: &Trace<S>) -> bool {
        match p {
            Predicate::Not(a) => !self.holds(a, trace),
            Predicate::And(a, b) => self.holds(a, trace) && self.holds(b, trace),
            Predicate::Or(a, b) => self.holds(a, trace) || self.holds(b, trace),
            Predicate::Compare(op, x, y) => {
                let (x, y) = (self.real(x, trace).value(), self.real(y, trace).value());
                op.holds(x, y)
            }
            Predicate::IfOr(e) => {
                let mut any = false;
                self.visit(e, trace, &mut |n| {
                    any = n.robustness().is_some_and(|r| r.value() > 0.0);
                    !any
                });
                any
            }
        }
    }

    fn pred<S: Scalar>(&mut self, p: &Predicate<S>, trace: &Trace<S>) -> S {
        match p {
            Predicate::Not(a) => -self.pred(a, trace),
            Predicate::And(a, b) => {
                let a = self.pred(a, trace);
                min_nan(a, self.pred(b, trace))
            }
            Predicate::Or(a, b) => {
                let a = self.pred(a, trace);
                max_nan(a, self.pred(b, trace))
            }
            Predicate::Compare(op, x, y) => {
                let x = self.real(x, trace);
                let y = self.real(y, trace);
                match op {
                    Comparison::Lt | Comparison::Le => y - x,
                    Comparison::Gt | Comparison::Ge => x - y,
                }
            }
            Predicate::IfOr(e) => self.if_or(e, trace),
        }
    }

    /// max over the IfNodes of `e` of their robustness; `-inf` when `e` has no IfNode; NaN as
    /// soon as one of them is NaN. Only the winner's value is cloned.
    fn if_or<S: Scalar>(&mut self, e: &TraceExpr<S>, trace: &Trace<S>) -> S {
        let mut best: Option<&S> = None;
        let mut best_value = f64::NEG_INFINITY;
        self.visit(e, trace, &mut |n| {
            if let Some(r) = n.robustness() {
                let v = r.value();
                if v.is_nan() {
                    best = Some(r);
                    return false;
                }
                if best.is_none() || v > best_value {
                    best = Some(r);
                    best_value = v;
                }
            }
            true
        });
        match best {
            Some(r) => r.clone(),
            None => S::constant(f64::NEG_INFINITY),
        }
    }

    fn real<S: Scalar>(&mut self, r: &Real<S>, trace: &Trace<S>) -> S {
        match r {
            Real::Const(c) => S::constant(*c),
            Real::Neg(a) => -self.real(a, trace),
            Real::Arith(op, a, b) => {
                let a = self.real(a, trace);
                let b = self.real(b, trace);
                match op {
                    ArithOp::Add => a + b,
                    ArithOp::Sub => a - b,
                    ArithOp::Mul => a * b,
                    ArithOp::Div => a / b,
                }
            }
            Real::Aggregate(agg, e) => self.aggregate(agg, e, trace),
            Real::User(f, e) => {
                let selection = self.select(e, trace);
                let v = f.call(TraceView::new(trace, selection.as_deref()));
                self.recycle(selection);
                v
            }
        }
    }

    fn aggregate<S: Scalar>(&mut self, agg: &Aggregate, e: &TraceExpr<S>, trace: &Trace<S>) -> S {
        fn number<S: Scalar>(v: ValueRef<'_, S>) -> S {
            v.as_scalar().unwrap_or_else(|| S::constant(f64::NAN))
        }
        match agg {
            Aggregate::Count => {
                let mut n = 0usize;
                self.visit(e, trace, &mut |_| {
                    n += 1;
                    true
                });
                S::constant(n as f64)
            }
            Aggregate::First(x) => {
                let mut found = None;
                self.visit(e, trace, &mut |n| {
                    found = lookup(trace, n.index(), x);
                    found.is_none()
                });
                found.map_or_else(|| S::constant(f64::NAN), number)
            }
            Aggregate::Last(x) => {
                // from the end: usually the last node binds it (a return, the last step)
                let mut found = None;
                self.visit_in(e, trace, true, &mut |n| {
                    found = lookup(trace, n.index(), x);
                    found.is_none()
                });
                found.map_or_else(|| S::constant(f64::NAN), number)
            }
            Aggregate::Min(x) | Aggregate::Max(x) => {
                let is_max = matches!(agg, Aggregate::Max(_));
                let mut best: Option<ValueRef<'_, S>> = None;
                let mut best_value = 0.0;
                self.visit(e, trace, &mut |n| {
                    if let Some(v) = lookup(trace, n.index(), x) {
                        let f = v.as_f64().unwrap_or(f64::NAN);
                        if f.is_nan() {
                            best = Some(v);
                            return false;
                        }
                        let better = if is_max {
                            f > best_value
                        } else {
                            f < best_value
                        };
                        if best.is_none() || better {
                            best = Some(v);
                            best_value = f;
                        }
                    }
                    true
                });
                match best {
                    Some(v) => number(v),
                    None if is_max => S::constant(f64::NEG_INFINITY),
                    None => S::constant(f64::INFINITY),
                }
            }
        }
    }

    /// Calls `f` on each node of `e` in order, until it returns `false`.
    fn visit<'t, S: Scalar>(
        &mut self,
        e: &TraceExpr<S>,
        trace: &'t Trace<S>,
        f: &mut dyn FnMut(NodeRef<'t, S>) -> bool,
    ) {
        self.visit_in(e, trace, false, f)
    }

    /// Calls `f` on each node of `e`, in order or (`backward`) from the last node to the first,
    /// until it returns `false`.
    fn visit_in<'t, S: Scalar>(
        &mut self,
        e: &TraceExpr<S>,
        trace: &'t Trace<S>,
        backward: bool,
        f: &mut dyn FnMut(NodeRef<'t, S>) -> bool,
    ) {
        match e {
            TraceExpr::Input => {
                let mut nodes = trace.nodes();
                if backward {
                    nodes.rev().try_for_each(|n| f(n).then_some(()));
                } else {
                    nodes.try_for_each(|n| f(n).then_some(()));
                }
            }
            TraceExpr::Filter(inner, filter) => {
                let selection = self.select(inner, trace);
                let view = TraceView::new(trace, selection.as_deref());
                let mut test = Conjuncts::of(filter);
                // one loop per order and selection, each with the test inlined
                macro_rules! run {
                    ($positions:expr) => {
                        for (i, index) in $positions {
                            let n = trace.node(index);
                            if test.accepts(view, i, n) && !f(n) {
                                break;
                            }
                        }
                    };
                }
                match (selection.as_deref(), backward) {
                    (None, false) => run!((0..trace.len()).map(|i| (i, i))),
                    (None, true) => run!((0..trace.len()).rev().map(|i| (i, i))),
                    (Some(indices), false) => {
                        run!(indices.iter().enumerate().map(|(i, &k)| (i, k as usize)))
                    }
                    (Some(indices), true) => {
                        run!(
                            indices
                                .iter()
                                .enumerate()
                                .rev()
                                .map(|(i, &k)| (i, k as usize))
                        )
                    }
                }
                self.recycle(selection);
            }
        }
    }

    /// The nodes of `e` as a list of indices into `trace` (a pooled buffer), or `None` when `e`
    /// is the whole trace.
    fn select<S: Scalar>(&mut self, e: &TraceExpr<S>, trace: &Trace<S>) -> Option<Vec<u32>> {
        match e {
            TraceExpr::Input => None,
            TraceExpr::Filter(..) => {
                let mut out = self.pool.pop().unwrap_or_default();
                out.clear();
                self.visit(e, trace, &mut |n| {
                    out.push(n.index() as u32);
                    true
                });
                Some(out)
            }
        }
    }

    fn recycle(&mut self, selection: Option<Vec<u32>>) {
        if let Some(buffer) = selection {
            self.pool.push(buffer);
        }
    }
}

impl<S: Scalar> Predicate<S> {
    /// rho(p, trace): the robustness of this predicate on `trace` (Appendix B).
    ///
    /// Uses a fresh [`Evaluator`]; keep one and call [`Evaluator::robustness`] to reuse its
    /// buffers when the predicate nests filters or calls user functions on filtered traces.
    pub fn robustness(&self, trace: &Trace<S>) -> S {
        Evaluator::new().robustness(self, trace)
    }

    /// The robustness with its reading: `satisfied` (robustness > 0) and `nan`.
    pub fn evaluate(&self, trace: &Trace<S>) -> Evaluation<S> {
        Evaluator::new().evaluate(self, trace)
    }

    /// The ordinary boolean reading of the predicate: `!`, `&&`, `||` as booleans, comparisons
    /// as written (`<=` is true at a tie, `<` is not; false when either side is NaN), and
    /// `if_or(e)` true iff some IfNode of `e` has robustness > 0 (was taken).
    ///
    /// Away from ties and NaN it agrees with the robustness: `holds` is true exactly when
    /// `robustness > 0`.
    pub fn holds(&self, trace: &Trace<S>) -> bool {
        Evaluator::new().holds(self, trace)
    }
}

impl<S: Scalar> Real<S> {
    /// rho_R(r, trace): the value of this real expression on `trace`.
    pub fn value(&self, trace: &Trace<S>) -> S {
        Evaluator::new().real_value(self, trace)
    }
}

impl<S: Scalar> TraceExpr<S> {
    /// rho_T(e, trace): the indices in `trace` of the nodes this trace expression keeps.
    pub fn select(&self, trace: &Trace<S>) -> Vec<u32> {
        let mut out = Vec::new();
        Evaluator::new().select_into(self, trace, &mut out);
        out
    }
}
