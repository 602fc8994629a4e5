//! Building predicates in Rust: free functions named after Table 1's constructs, comparison
//! methods, and operators (`!`, `&`, `|` on predicates and filters; `+ - * /` and unary `-` on
//! reals and node values).
//!
//! `&` and `|` are the conjunction and disjunction (Rust's `&&` and `||` cannot be overloaded);
//! their precedence (`&` binds tighter than `|`) matches the text form's `&&` and `||`.

use super::ast::{
    Aggregate, ArithOp, Comparison, Filter, NodeComparison, NodeValue, Predicate, Real, TraceExpr,
};
use super::functions::UserFilter;
use crate::NodeKind;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// `input`: the complete execution trace.
pub fn input<S>() -> TraceExpr<S> {
    TraceExpr::Input
}

/// `filter(e, f)`: the nodes of `e` that `f` accepts.
pub fn filter<S>(e: TraceExpr<S>, f: impl Into<Filter<S>>) -> TraceExpr<S> {
    TraceExpr::Filter(Box::new(e), f.into())
}

/// `if_or(e)`: true iff trace `e` has a true IfNode; robustness is the maximum robustness of
/// the IfNodes of `e`.
pub fn if_or<S>(e: TraceExpr<S>) -> Predicate<S> {
    Predicate::IfOr(e)
}

/// The filter `id == name`: the node's ID is `name`.
pub fn id<S>(name: &str) -> Filter<S> {
    Filter::Id(name.into())
}

/// The filter `kind == k`: the node is of kind `k`.
pub fn kind<S>(k: NodeKind) -> Filter<S> {
    Filter::Kind(k)
}

/// The filter `has(x)`: the node's prog_state binds `x`.
pub fn has<S>(x: &str) -> Filter<S> {
    Filter::Has(x.into())
}

/// The prog_state variable `x` of the node being filtered, to compare inside a filter:
/// `var("t").le(60)`.
pub fn var(x: &str) -> NodeValue {
    NodeValue::Var(x.into())
}

/// The constant `c` as a real expression (also available as `Real::from(c)`).
pub fn constant<S>(c: f64) -> Real<S> {
    Real::Const(c)
}

/// `count(e)`: the number of nodes of `e`.
pub fn count<S>(e: TraceExpr<S>) -> Real<S> {
    Real::Aggregate(Aggregate::Count, e)
}

/// `first(e, x)`: `x` at the first node of `e` that binds it (NaN when none does).
pub fn first<S>(e: TraceExpr<S>, x: &str) -> Real<S> {
    Real::Aggregate(Aggregate::First(x.into()), e)
}

/// `last(e, x)`: `x` at the last node of `e` that binds it (NaN when none does).
pub fn last<S>(e: TraceExpr<S>, x: &str) -> Real<S> {
    Real::Aggregate(Aggregate::Last(x.into()), e)
}

/// `min_of(e, x)`: the smallest value of `x` over `e` (`+inf` when no node binds it).
pub fn min_of<S>(e: TraceExpr<S>, x: &str) -> Real<S> {
    Real::Aggregate(Aggregate::Min(x.into()), e)
}

/// `max_of(e, x)`: the largest value of `x` over `e` (`-inf` when no node binds it).
pub fn max_of<S>(e: TraceExpr<S>, x: &str) -> Real<S> {
    Real::Aggregate(Aggregate::Max(x.into()), e)
}

impl<S> Predicate<S> {
    /// `p && q`, also written `p & q`.
    pub fn and(self, q: Predicate<S>) -> Predicate<S> {
        Predicate::And(Box::new(self), Box::new(q))
    }

    /// `p || q`, also written `p | q`.
    pub fn or(self, q: Predicate<S>) -> Predicate<S> {
        Predicate::Or(Box::new(self), Box::new(q))
    }
}

impl<S> Real<S> {
    fn compare(self, op: Comparison, y: impl Into<Real<S>>) -> Predicate<S> {
        Predicate::Compare(op, self, y.into())
    }

    /// `self < y`: robustness `y - self`.
    pub fn lt(self, y: impl Into<Real<S>>) -> Predicate<S> {
        self.compare(Comparison::Lt, y)
    }

    /// `self <= y`: robustness `y - self`, as `<` (true at a tie only in the boolean reading).
    pub fn le(self, y: impl Into<Real<S>>) -> Predicate<S> {
        self.compare(Comparison::Le, y)
    }

    /// `self > y`: robustness `self - y`.
    pub fn gt(self, y: impl Into<Real<S>>) -> Predicate<S> {
        self.compare(Comparison::Gt, y)
    }

    /// `self >= y`: robustness `self - y`, as `>` (true at a tie only in the boolean reading).
    pub fn ge(self, y: impl Into<Real<S>>) -> Predicate<S> {
        self.compare(Comparison::Ge, y)
    }
}

impl<S> From<f64> for Real<S> {
    fn from(c: f64) -> Self {
        Real::Const(c)
    }
}

impl<S> From<i32> for Real<S> {
    fn from(c: i32) -> Self {
        Real::Const(c.into())
    }
}

impl NodeValue {
    fn compare<S>(self, op: NodeComparison, b: impl Into<NodeValue>) -> Filter<S> {
        Filter::Compare(op, self, b.into())
    }

    /// The filter `self < b`.
    pub fn lt<S>(self, b: impl Into<NodeValue>) -> Filter<S> {
        self.compare(NodeComparison::Lt, b)
    }

    /// The filter `self <= b`.
    pub fn le<S>(self, b: impl Into<NodeValue>) -> Filter<S> {
        self.compare(NodeComparison::Le, b)
    }

    /// The filter `self > b`.
    pub fn gt<S>(self, b: impl Into<NodeValue>) -> Filter<S> {
        self.compare(NodeComparison::Gt, b)
    }

    /// The filter `self >= b`.
    pub fn ge<S>(self, b: impl Into<NodeValue>) -> Filter<S> {
        self.compare(NodeComparison::Ge, b)
    }

    /// The filter `self == b` (a filter, not a `bool`: this is not `PartialEq::eq`).
    #[allow(clippy::should_implement_trait)]
    pub fn eq<S>(self, b: impl Into<NodeValue>) -> Filter<S> {
        self.compare(NodeComparison::Eq, b)
    }

    /// The filter `self != b` (a filter, not a `bool`: this is not `PartialEq::ne`).
    #[allow(clippy::should_implement_trait)]
    pub fn ne<S>(self, b: impl Into<NodeValue>) -> Filter<S> {
        self.compare(NodeComparison::Ne, b)
    }
}

impl From<f64> for NodeValue {
    fn from(c: f64) -> Self {
        NodeValue::Const(c)
    }
}

impl From<i32> for NodeValue {
    fn from(c: i32) -> Self {
        NodeValue::Const(c.into())
    }
}

impl From<i64> for NodeValue {
    fn from(c: i64) -> Self {
        NodeValue::Const(c as f64)
    }
}

impl<S> From<UserFilter<S>> for Filter<S> {
    fn from(f: UserFilter<S>) -> Self {
        Filter::User(f)
    }
}

impl<S> From<bool> for Filter<S> {
    fn from(b: bool) -> Self {
        Filter::Const(b)
    }
}

impl<S> Not for Predicate<S> {
    type Output = Predicate<S>;
    fn not(self) -> Predicate<S> {
        Predicate::Not(Box::new(self))
    }
}

impl<S> BitAnd for Predicate<S> {
    type Output = Predicate<S>;
    fn bitand(self, q: Predicate<S>) -> Predicate<S> {
        self.and(q)
    }
}

impl<S> BitOr for Predicate<S> {
    type Output = Predicate<S>;
    fn bitor(self, q: Predicate<S>) -> Predicate<S> {
        self.or(q)
    }
}

impl<S> Not for Filter<S> {
    type Output = Filter<S>;
    fn not(self) -> Filter<S> {
        Filter::Not(Box::new(self))
    }
}

impl<S, R: Into<Filter<S>>> BitAnd<R> for Filter<S> {
    type Output = Filter<S>;
    fn bitand(self, g: R) -> Filter<S> {
        Filter::And(Box::new(self), Box::new(g.into()))
    }
}

impl<S, R: Into<Filter<S>>> BitOr<R> for Filter<S> {
    type Output = Filter<S>;
    fn bitor(self, g: R) -> Filter<S> {
        Filter::Or(Box::new(self), Box::new(g.into()))
    }
}

impl<S> Neg for Real<S> {
    type Output = Real<S>;
    fn neg(self) -> Real<S> {
        Real::Neg(Box::new(self))
    }
}

impl Neg for NodeValue {
    type Output = NodeValue;
    fn neg(self) -> NodeValue {
        NodeValue::Neg(Box::new(self))
    }
}

macro_rules! arith_ops {
    ($($trait:ident $method:ident $op:ident),*) => {$(
        impl<S, R: Into<Real<S>>> $trait<R> for Real<S> {
            type Output = Real<S>;
            fn $method(self, y: R) -> Real<S> {
                Real::Arith(ArithOp::$op, Box::new(self), Box::new(y.into()))
            }
        }
        impl<S> $trait<Real<S>> for f64 {
            type Output = Real<S>;
            fn $method(self, y: Real<S>) -> Real<S> {
                Real::Arith(ArithOp::$op, Box::new(Real::Const(self)), Box::new(y))
            }
        }
        impl<R: Into<NodeValue>> $trait<R> for NodeValue {
            type Output = NodeValue;
            fn $method(self, b: R) -> NodeValue {
                NodeValue::Arith(ArithOp::$op, Box::new(self), Box::new(b.into()))
            }
        }
        impl $trait<NodeValue> for f64 {
            type Output = NodeValue;
            fn $method(self, b: NodeValue) -> NodeValue {
                NodeValue::Arith(ArithOp::$op, Box::new(NodeValue::Const(self)), Box::new(b))
            }
        }
    )*};
}

arith_ops!(Add add Add, Sub sub Sub, Mul mul Mul, Div div Div);
