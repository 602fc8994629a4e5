//! The abstract syntax of trace predicates: the four types of Table 1.
//!
//! | Table 1 type | Rust type        | what it is                                        |
//! |--------------|------------------|---------------------------------------------------|
//! | B            | [`Predicate`]    | a trace predicate; has a robustness value         |
//! | T            | [`TraceExpr`]    | a trace: `input` or `filter(T, F)`                |
//! | R            | [`Real`]         | a real value computed from traces                 |
//! | F            | [`Filter`]       | a filter predicate F(trace, i) -> bool            |
//!
//! [`NodeValue`] is the real-valued vocabulary inside a filter (a prog_state variable of the
//! node being tested, a constant, arithmetic on those).
//!
//! Equality is structural; user functions compare by their registered name. Constants are kept
//! as `f64` and lifted into the scalar type with [`Scalar::constant`](crate::Scalar::constant)
//! when evaluated (as with `f64`, a NaN constant is not equal to itself).

use super::functions::{UserFilter, UserFn};
use crate::NodeKind;
use std::sync::Arc;

/// A name in a predicate: a node ID or a prog_state variable name. Cheap to clone; compares
/// and hashes as its text.
///
/// Names usually own their text (shared); [`Predicate::bind`] makes node IDs borrow the
/// `&'static str` that the tape records, so that comparing an ID with a node's is a pointer
/// comparison in the common case.
#[derive(Clone)]
pub struct Name(NameRepr);

#[derive(Clone)]
enum NameRepr {
    Static(&'static str),
    Shared(Arc<str>),
}

impl Name {
    /// A name that borrows static text (no allocation).
    pub fn from_static(s: &'static str) -> Self {
        Name(NameRepr::Static(s))
    }

    /// The name's text.
    #[inline]
    pub fn as_str(&self) -> &str {
        match &self.0 {
            NameRepr::Static(s) => s,
            NameRepr::Shared(s) => s,
        }
    }
}

impl std::ops::Deref for Name {
    type Target = str;
    #[inline]
    fn deref(&self) -> &str {
        self.as_str()
    }
}

impl From<&str> for Name {
    fn from(s: &str) -> Self {
        Name(NameRepr::Shared(s.into()))
    }
}

impl From<String> for Name {
    fn from(s: String) -> Self {
        Name(NameRepr::Shared(s.into()))
    }
}

impl PartialEq for Name {
    fn eq(&self, other: &Self) -> bool {
        self.as_str() == other.as_str()
    }
}

impl Eq for Name {}

impl std::hash::Hash for Name {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.as_str().hash(state)
    }
}

impl PartialOrd for Name {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Name {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.as_str().cmp(other.as_str())
    }
}

impl std::borrow::Borrow<str> for Name {
    fn borrow(&self) -> &str {
        self.as_str()
    }
}

impl std::fmt::Debug for Name {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(self.as_str(), f)
    }
}

impl std::fmt::Display for Name {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A trace predicate: Table 1's type B. Its robustness is Appendix B's rho_B.
#[derive(Clone, Debug, PartialEq)]
pub enum Predicate<S> {
    /// `!p`: robustness `-rho(p)`.
    Not(Box<Predicate<S>>),
    /// `p && q`: robustness `min(rho(p), rho(q))`.
    And(Box<Predicate<S>>, Box<Predicate<S>>),
    /// `p || q`: robustness `max(rho(p), rho(q))`.
    Or(Box<Predicate<S>>, Box<Predicate<S>>),
    /// `x < y` (`y - x`), `x > y` (`x - y`), and `<=`, `>=` with the same robustness as the
    /// strict forms.
    Compare(Comparison, Real<S>, Real<S>),
    /// `if_or(e)`: the maximum robustness of the IfNodes of trace `e`.
    IfOr(TraceExpr<S>),
}

/// An order comparison between reals (Table 1's `<`, `>`, plus `<=`, `>=`).
///
/// `x <= y` has exactly the robustness of `x < y` (`y - x`), and `x >= y` that of `x > y`
/// (`x - y`); they differ only in their boolean reading ([`Predicate::holds`]), which is true at
/// a tie `x == y` where the strict form is false. The robustness at a tie is 0, which is not
/// "satisfied" (satisfaction is robustness strictly greater than 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Comparison {
    /// `x < y`.
    Lt,
    /// `x <= y`.
    Le,
    /// `x > y`.
    Gt,
    /// `x >= y`.
    Ge,
}

impl Comparison {
    /// The operator as written in the text form.
    pub fn symbol(self) -> &'static str {
        match self {
            Comparison::Lt => "<",
            Comparison::Le => "<=",
            Comparison::Gt => ">",
            Comparison::Ge => ">=",
        }
    }

    /// The boolean reading on two numbers (IEEE: false when either is NaN).
    pub fn holds(self, x: f64, y: f64) -> bool {
        match self {
            Comparison::Lt => x < y,
            Comparison::Le => x <= y,
            Comparison::Gt => x > y,
            Comparison::Ge => x >= y,
        }
    }
}

/// `+ - * /` on reals, both in [`Real`] and in [`NodeValue`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ArithOp {
    /// `x + y`.
    Add,
    /// `x - y`.
    Sub,
    /// `x * y`.
    Mul,
    /// `x / y` (IEEE: `1 / 0` is infinity, `0 / 0` is NaN).
    Div,
}

impl ArithOp {
    /// The operator as written in the text form.
    pub fn symbol(self) -> &'static str {
        match self {
            ArithOp::Add => "+",
            ArithOp::Sub => "-",
            ArithOp::Mul => "*",
            ArithOp::Div => "/",
        }
    }

    /// Applies the operator to two `f64`s.
    pub fn apply_f64(self, x: f64, y: f64) -> f64 {
        match self {
            ArithOp::Add => x + y,
            ArithOp::Sub => x - y,
            ArithOp::Mul => x * y,
            ArithOp::Div => x / y,
        }
    }
}

/// A real-valued expression over traces: Table 1's type R.
#[derive(Clone, Debug, PartialEq)]
pub enum Real<S> {
    /// A constant `c`, lifted into the scalar type (zero derivative).
    Const(f64),
    /// `-x` (the same as `0 - x`).
    Neg(Box<Real<S>>),
    /// `x + y`, `x - y`, `x * y`, `x / y`.
    Arith(ArithOp, Box<Real<S>>, Box<Real<S>>),
    /// A built-in summary of a trace (count of nodes, a variable's first or last value, ...).
    Aggregate(Aggregate, TraceExpr<S>),
    /// A user function mu(trace) -> real, applied to a trace expression.
    User(UserFn<S>, TraceExpr<S>),
}

/// Built-in real functions of a trace: handy user functions mu that need no Rust code.
///
/// The variable forms read a prog_state variable at the nodes of the trace that bind it (nodes
/// without that variable are skipped). A variable bound to a non-numeric (opaque) value gives
/// NaN.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Aggregate {
    /// `count(e)`: the number of nodes of `e`.
    Count,
    /// `first(e, x)`: `x` at the first node of `e` that binds it; NaN when there is none.
    First(Name),
    /// `last(e, x)`: `x` at the last node of `e` that binds it; NaN when there is none (for
    /// example "the marble's position at the end of the trace").
    Last(Name),
    /// `min_of(e, x)`: the smallest value of `x` over `e`; `+inf` when no node binds it.
    Min(Name),
    /// `max_of(e, x)`: the largest value of `x` over `e`; `-inf` when no node binds it.
    Max(Name),
}

impl Aggregate {
    /// The function's name in the text form.
    pub fn function_name(&self) -> &'static str {
        match self {
            Aggregate::Count => "count",
            Aggregate::First(_) => "first",
            Aggregate::Last(_) => "last",
            Aggregate::Min(_) => "min_of",
            Aggregate::Max(_) => "max_of",
        }
    }

    /// The variable the aggregate reads, if any.
    pub fn variable(&self) -> Option<&Name> {
        match self {
            Aggregate::Count => None,
            Aggregate::First(x) | Aggregate::Last(x) | Aggregate::Min(x) | Aggregate::Max(x) => {
                Some(x)
            }
        }
    }
}

/// A trace expression: Table 1's type T.
#[derive(Clone, Debug, PartialEq)]
pub enum TraceExpr<S> {
    /// `input`: the complete execution trace.
    Input,
    /// `filter(e, F)`: the nodes `n_i` of `e` for which `F(e, i)` holds, in order.
    Filter(Box<TraceExpr<S>>, Filter<S>),
}

/// A filter predicate F(trace, i) -> bool: Table 1's type F.
///
/// Filters are crisp (boolean): they select nodes, they have no robustness. Built-in filters look
/// at the node `trace[i]` only; [`Filter::User`] sees the whole trace being filtered and the
/// index.
#[derive(Clone, Debug, PartialEq)]
pub enum Filter<S> {
    /// `true` or `false`: accepts every node or none.
    Const(bool),
    /// `id == "name"`: the node's ID is `name`.
    Id(Name),
    /// `kind == "if"` (`"for_start"`, `"for_end"`, `"return"`): the node is of this kind.
    Kind(NodeKind),
    /// `has(x)`: the node's prog_state binds variable `x`.
    Has(Name),
    /// A comparison of node values, e.g. `t <= 60` or `i == 3`. False when a variable it reads is
    /// not bound at the node, is not a number, or when either side is NaN.
    Compare(NodeComparison, NodeValue, NodeValue),
    /// `!f`.
    Not(Box<Filter<S>>),
    /// `f && g` (short-circuit: `g` is not evaluated when `f` rejects the node).
    And(Box<Filter<S>>, Box<Filter<S>>),
    /// `f || g` (short-circuit).
    Or(Box<Filter<S>>, Box<Filter<S>>),
    /// A user filter predicate F(trace, i), registered by name.
    User(UserFilter<S>),
}

/// A comparison inside a filter (crisp, on `f64` values).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NodeComparison {
    /// `a < b`.
    Lt,
    /// `a <= b`.
    Le,
    /// `a > b`.
    Gt,
    /// `a >= b`.
    Ge,
    /// `a == b` (exact; integers are compared as `f64`).
    Eq,
    /// `a != b`.
    Ne,
}

impl NodeComparison {
    /// The operator as written in the text form.
    pub fn symbol(self) -> &'static str {
        match self {
            NodeComparison::Lt => "<",
            NodeComparison::Le => "<=",
            NodeComparison::Gt => ">",
            NodeComparison::Ge => ">=",
            NodeComparison::Eq => "==",
            NodeComparison::Ne => "!=",
        }
    }

    /// The comparison on two numbers. NaN compares false, also for `!=`, so that a filter never
    /// accepts a node because of a NaN.
    pub fn holds(self, a: f64, b: f64) -> bool {
        if a.is_nan() || b.is_nan() {
            return false;
        }
        match self {
            NodeComparison::Lt => a < b,
            NodeComparison::Le => a <= b,
            NodeComparison::Gt => a > b,
            NodeComparison::Ge => a >= b,
            NodeComparison::Eq => a == b,
            NodeComparison::Ne => a != b,
        }
    }
}

/// A real value at one node, inside a filter: a prog_state variable, a constant, or arithmetic.
#[derive(Clone, Debug, PartialEq)]
pub enum NodeValue {
    /// A constant.
    Const(f64),
    /// The value of a prog_state variable at the node (own variables first, then those of the
    /// enclosing loop iterations), as `f64`.
    Var(Name),
    /// `-a`.
    Neg(Box<NodeValue>),
    /// `a + b`, `a - b`, `a * b`, `a / b`.
    Arith(ArithOp, Box<NodeValue>, Box<NodeValue>),
}

/// The text-form name of a node kind (`kind == "if"`).
pub fn kind_name(kind: NodeKind) -> &'static str {
    match kind {
        NodeKind::If => "if",
        NodeKind::ForIterStart => "for_start",
        NodeKind::ForIterEnd => "for_end",
        NodeKind::Return => "return",
    }
}

/// The node kind of a text-form name, the inverse of [`kind_name`].
pub fn kind_from_name(name: &str) -> Option<NodeKind> {
    Some(match name {
        "if" => NodeKind::If,
        "for_start" => NodeKind::ForIterStart,
        "for_end" => NodeKind::ForIterEnd,
        "return" => NodeKind::Return,
        _ => return None,
    })
}
