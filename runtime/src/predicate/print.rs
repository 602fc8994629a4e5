//! The text form of predicates: `Display` prints what [`parse`](super::parse) reads back, with
//! as few parentheses as the precedence allows.
//!
//! Precedence, loosest first: `||`, `&&`, `!`, comparisons, `+ -`, `* /`, unary `-`, atoms.
//! Binary operators associate to the left. Conjunctions of comparisons that share their middle
//! operand print as chains (`0 <= t <= 60`), which is how the parser reads chains back.

use super::ast::{
    Aggregate, ArithOp, Filter, NodeComparison, NodeValue, Predicate, Real, TraceExpr, kind_name,
};
use super::functions::is_identifier;
use std::fmt::{self, Display, Formatter, Write};

const OR: u8 = 1;
const AND: u8 = 2;
const NOT: u8 = 3;
const CMP: u8 = 4;
const SUM: u8 = 5;
const PRODUCT: u8 = 6;
const UNARY: u8 = 7;
const ATOM: u8 = 8;

/// Words a variable cannot be written as bare inside a filter (they mean something else there).
const FILTER_WORDS: &[&str] = &["id", "kind", "true", "false", "inf", "nan"];

/// Writes a number so that parsing gives back the same `f64` (`inf`, `-inf`, `nan` included).
pub(crate) fn write_number(f: &mut impl Write, x: f64) -> fmt::Result {
    if x.is_nan() {
        f.write_str("nan")
    } else if x.is_infinite() {
        f.write_str(if x > 0.0 { "inf" } else { "-inf" })
    } else if x != 0.0 && (x.abs() >= 1e16 || x.abs() < 1e-5) {
        write!(f, "{x:e}")
    } else if x == 0.0 && x.is_sign_negative() {
        f.write_str("-0")
    } else {
        write!(f, "{x}")
    }
}

/// Writes `s` as a double-quoted string literal.
pub(crate) fn write_string(f: &mut impl Write, s: &str) -> fmt::Result {
    f.write_char('"')?;
    for c in s.chars() {
        match c {
            '"' => f.write_str("\\\"")?,
            '\\' => f.write_str("\\\\")?,
            '\n' => f.write_str("\\n")?,
            '\t' => f.write_str("\\t")?,
            '\r' => f.write_str("\\r")?,
            c if c.is_control() => write!(f, "\\u{{{:x}}}", c as u32)?,
            c => f.write_char(c)?,
        }
    }
    f.write_char('"')
}

/// True when `name` can be written bare: identifier segments joined by dots (`state.pos`,
/// `s.0`), the first one not starting with a digit.
pub(crate) fn is_path(name: &str) -> bool {
    let mut segments = name.split('.');
    segments.next().is_some_and(is_identifier)
        && segments
            .all(|s| !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'))
}

/// Writes a variable name as an argument of `has`, `first`, `last`, ...: bare when it is a path,
/// else quoted.
fn write_name_argument(f: &mut impl Write, name: &str) -> fmt::Result {
    if is_path(name) && !FILTER_WORDS.contains(&name) {
        f.write_str(name)
    } else {
        write_string(f, name)
    }
}

/// Writes `inner` in parentheses when its precedence is below `min`.
fn wrap(
    f: &mut Formatter<'_>,
    prec: u8,
    min: u8,
    inner: impl FnOnce(&mut Formatter<'_>) -> fmt::Result,
) -> fmt::Result {
    if prec < min {
        f.write_char('(')?;
        inner(f)?;
        f.write_char(')')
    } else {
        inner(f)
    }
}

/// If `p` is a comparison chain as the parser reads `a < b <= c` (`a < b && b <= c`, the
/// links sharing their middle operands), the chain's last operand.
fn pred_chain_end<S: PartialEq>(p: &Predicate<S>) -> Option<&Real<S>> {
    match p {
        Predicate::Compare(_, _, y) => Some(y),
        Predicate::And(l, r) => match &**r {
            Predicate::Compare(_, x, y) if pred_chain_end(l) == Some(x) => Some(y),
            _ => None,
        },
        _ => None,
    }
}

fn is_pred_chain<S: PartialEq>(p: &Predicate<S>) -> bool {
    matches!(p, Predicate::And(..)) && pred_chain_end(p).is_some()
}

/// Writes a comparison chain `a op b op c ...`.
fn write_pred_chain<S: PartialEq>(f: &mut Formatter<'_>, p: &Predicate<S>) -> fmt::Result {
    match p {
        Predicate::And(l, r) => {
            write_pred_chain(f, l)?;
            if let Predicate::Compare(op, _, y) = &**r {
                write!(f, " {} ", op.symbol())?;
                write_real(f, y, SUM)?;
            }
            Ok(())
        }
        Predicate::Compare(op, x, y) => {
            write_real(f, x, SUM)?;
            write!(f, " {} ", op.symbol())?;
            write_real(f, y, SUM)
        }
        _ => Ok(()),
    }
}

fn pred_prec<S: PartialEq>(p: &Predicate<S>) -> u8 {
    match p {
        Predicate::Or(..) => OR,
        Predicate::And(..) if is_pred_chain(p) => CMP,
        Predicate::And(..) => AND,
        Predicate::Not(_) => NOT,
        Predicate::Compare(..) => CMP,
        Predicate::IfOr(_) => ATOM,
    }
}

fn write_pred<S: PartialEq>(f: &mut Formatter<'_>, p: &Predicate<S>, min: u8) -> fmt::Result {
    wrap(f, pred_prec(p), min, |f| match p {
        Predicate::And(..) if is_pred_chain(p) => write_pred_chain(f, p),
        Predicate::Or(a, b) => {
            write_pred(f, a, OR)?;
            f.write_str(" || ")?;
            write_pred(f, b, OR + 1)
        }
        Predicate::And(a, b) => {
            write_pred(f, a, AND)?;
            f.write_str(" && ")?;
            write_pred(f, b, AND + 1)
        }
        // `!` is printed before atoms and negations only: `!(x < y)`, never `!x < y`.
        Predicate::Not(a) => {
            f.write_char('!')?;
            let min = if matches!(**a, Predicate::Not(_)) {
                NOT
            } else {
                ATOM
            };
            write_pred(f, a, min)
        }
        Predicate::Compare(op, x, y) => {
            write_real(f, x, SUM)?;
            write!(f, " {} ", op.symbol())?;
            write_real(f, y, SUM)
        }
        Predicate::IfOr(e) => write!(f, "if_or({e})"),
    })
}

fn real_prec<S>(r: &Real<S>) -> u8 {
    match r {
        Real::Arith(ArithOp::Add | ArithOp::Sub, ..) => SUM,
        Real::Arith(ArithOp::Mul | ArithOp::Div, ..) => PRODUCT,
        Real::Neg(_) => UNARY,
        Real::Const(c) if c.is_sign_negative() && !c.is_nan() => UNARY,
        Real::Const(_) | Real::Aggregate(..) | Real::User(..) => ATOM,
    }
}

fn arith_min(op: ArithOp) -> (u8, u8) {
    match op {
        ArithOp::Add | ArithOp::Sub => (SUM, SUM + 1),
        ArithOp::Mul | ArithOp::Div => (PRODUCT, PRODUCT + 1),
    }
}

fn write_real<S>(f: &mut Formatter<'_>, r: &Real<S>, min: u8) -> fmt::Result {
    wrap(f, real_prec(r), min, |f| match r {
        Real::Const(c) => write_number(f, *c),
        // `-(3)`, not `-3`, which reads back as the constant -3; `--x` for nested negations.
        Real::Neg(a) => {
            f.write_char('-')?;
            let min = if matches!(**a, Real::Const(_)) {
                ATOM + 1
            } else {
                UNARY
            };
            write_real(f, a, min)
        }
        Real::Arith(op, a, b) => {
            let (l, r) = arith_min(*op);
            write_real(f, a, l)?;
            write!(f, " {} ", op.symbol())?;
            write_real(f, b, r)
        }
        Real::Aggregate(agg, e) => {
            write!(f, "{}({e}", agg.function_name())?;
            if let Some(x) = agg.variable() {
                f.write_str(", ")?;
                write_name_argument(f, x)?;
            }
            f.write_char(')')
        }
        Real::User(u, e) => write!(f, "{}({e})", u.name()),
    })
}

/// If `g` is a comparison chain (`0 <= t <= 60`), its last operand; see [`pred_chain_end`].
fn filter_chain_end<S>(g: &Filter<S>) -> Option<&NodeValue> {
    match g {
        Filter::Compare(_, _, b) => Some(b),
        Filter::And(l, r) => match &**r {
            Filter::Compare(_, a, b) if filter_chain_end(l) == Some(a) => Some(b),
            _ => None,
        },
        _ => None,
    }
}

fn is_filter_chain<S>(g: &Filter<S>) -> bool {
    matches!(g, Filter::And(..)) && filter_chain_end(g).is_some()
}

fn write_filter_chain<S>(f: &mut Formatter<'_>, g: &Filter<S>) -> fmt::Result {
    match g {
        Filter::And(l, r) => {
            write_filter_chain(f, l)?;
            if let Filter::Compare(op, _, b) = &**r {
                write!(f, " {} ", op.symbol())?;
                write_node_value(f, b, SUM)?;
            }
            Ok(())
        }
        Filter::Compare(op, a, b) => {
            write_node_value(f, a, SUM)?;
            write!(f, " {} ", op.symbol())?;
            write_node_value(f, b, SUM)
        }
        _ => Ok(()),
    }
}

fn filter_prec<S>(g: &Filter<S>) -> u8 {
    match g {
        Filter::Or(..) => OR,
        Filter::And(..) if is_filter_chain(g) => CMP,
        Filter::And(..) => AND,
        Filter::Not(inner) if matches!(**inner, Filter::Id(_) | Filter::Kind(_)) => CMP,
        Filter::Not(_) => NOT,
        Filter::Compare(..) | Filter::Id(_) | Filter::Kind(_) => CMP,
        Filter::Const(_) | Filter::Has(_) | Filter::User(_) => ATOM,
    }
}

fn write_filter<S>(f: &mut Formatter<'_>, g: &Filter<S>, min: u8) -> fmt::Result {
    wrap(f, filter_prec(g), min, |f| match g {
        Filter::And(..) if is_filter_chain(g) => write_filter_chain(f, g),
        Filter::Or(a, b) => {
            write_filter(f, a, OR)?;
            f.write_str(" || ")?;
            write_filter(f, b, OR + 1)
        }
        Filter::And(a, b) => {
            write_filter(f, a, AND)?;
            f.write_str(" && ")?;
            write_filter(f, b, AND + 1)
        }
        Filter::Not(inner) => match &**inner {
            Filter::Id(id) => {
                f.write_str("id != ")?;
                write_string(f, id)
            }
            Filter::Kind(k) => {
                f.write_str("kind != ")?;
                write_string(f, kind_name(*k))
            }
            inner => {
                f.write_char('!')?;
                let min = if filter_prec(inner) == NOT { NOT } else { ATOM };
                write_filter(f, inner, min)
            }
        },
        Filter::Const(b) => write!(f, "{b}"),
        Filter::Id(id) => {
            f.write_str("id == ")?;
            write_string(f, id)
        }
        Filter::Kind(k) => {
            f.write_str("kind == ")?;
            write_string(f, kind_name(*k))
        }
        Filter::Has(x) => {
            f.write_str("has(")?;
            write_name_argument(f, x)?;
            f.write_char(')')
        }
        Filter::Compare(op, a, b) => {
            write_node_value(f, a, SUM)?;
            write!(f, " {} ", op.symbol())?;
            write_node_value(f, b, SUM)
        }
        Filter::User(u) => write!(f, "{}()", u.name()),
    })
}

fn node_value_prec(v: &NodeValue) -> u8 {
    match v {
        NodeValue::Arith(ArithOp::Add | ArithOp::Sub, ..) => SUM,
        NodeValue::Arith(ArithOp::Mul | ArithOp::Div, ..) => PRODUCT,
        NodeValue::Neg(_) => UNARY,
        NodeValue::Const(c) if c.is_sign_negative() && !c.is_nan() => UNARY,
        NodeValue::Const(_) | NodeValue::Var(_) => ATOM,
    }
}

fn write_node_value(f: &mut Formatter<'_>, v: &NodeValue, min: u8) -> fmt::Result {
    wrap(f, node_value_prec(v), min, |f| match v {
        NodeValue::Const(c) => write_number(f, *c),
        NodeValue::Var(x) => {
            if is_path(x) && !FILTER_WORDS.contains(&&**x) {
                f.write_str(x)
            } else {
                f.write_str("var(")?;
                write_string(f, x)?;
                f.write_char(')')
            }
        }
        NodeValue::Neg(a) => {
            f.write_char('-')?;
            let min = if matches!(**a, NodeValue::Const(_)) {
                ATOM + 1
            } else {
                UNARY
            };
            write_node_value(f, a, min)
        }
        NodeValue::Arith(op, a, b) => {
            let (l, r) = arith_min(*op);
            write_node_value(f, a, l)?;
            write!(f, " {} ", op.symbol())?;
            write_node_value(f, b, r)
        }
    })
}

impl<S: PartialEq> Display for Predicate<S> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        write_pred(f, self, OR)
    }
}

impl<S> Display for Real<S> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        write_real(f, self, SUM)
    }
}

impl<S> Display for TraceExpr<S> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        match self {
            TraceExpr::Input => f.write_str("input"),
            TraceExpr::Filter(e, g) => {
                write!(f, "filter({e}, ")?;
                write_filter(f, g, OR)?;
                f.write_char(')')
            }
        }
    }
}

impl<S> Display for Filter<S> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        write_filter(f, self, OR)
    }
}

impl Display for NodeValue {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        write_node_value(f, self, SUM)
    }
}

impl Display for NodeComparison {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        f.write_str(self.symbol())
    }
}

impl Display for Aggregate {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        f.write_str(self.function_name())
    }
}
