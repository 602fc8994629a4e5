//! Typing: the untyped expression tree into Table 1's types (B, T, R, F), resolving function
//! names. Type errors are parse errors, with the position of the offending expression.
//!
//! The recursive functions only handle the structural cases (`!`, `&&`, `||`, arithmetic) and
//! hand everything else to non-inlined helpers, so that their stack frames stay small and deep
//! (but accepted) input does not overflow the stack.

use super::ParseError;
use super::syntax::{Expr, Kind};
use crate::predicate::ast::{
    Aggregate, Comparison, Filter, Name, NodeComparison, NodeValue, Predicate, Real, TraceExpr,
    kind_from_name,
};
use crate::predicate::functions::{BUILTIN_REALS, Functions};

type TResult<T> = Result<T, ParseError>;

const PREDICATE: &str = "a predicate (`if_or(...)`, a comparison of reals, `!`, `&&`, `||`)";
const REAL: &str = "a real-valued expression (a number, arithmetic, count/first/last/min_of/max_of(...) or a user function)";
const TRACE: &str = "a trace (`input` or `filter(trace, filter)`)";
const FILTER: &str = "a filter condition (`id == \"...\"`, a comparison of node values, `has(x)`, `kind == \"if\"`, a user filter `name()`, `true`, `!`, `&&`, `||`)";
const NODE_VALUE: &str =
    "a node value (a variable, `var(\"name\")`, a number, or arithmetic on them)";

pub(super) struct Typer<'a, S> {
    src: &'a str,
    functions: &'a Functions<S>,
}

impl<'a, S> Typer<'a, S> {
    pub(super) fn new(src: &'a str, functions: &'a Functions<S>) -> Self {
        Typer { src, functions }
    }

    #[cold]
    #[inline(never)]
    fn error(&self, e: &Expr, expected: &str, hint: Option<String>) -> ParseError {
        let err = ParseError::new(self.src, e.start, expected, e.describe());
        match hint {
            Some(h) => err.hint(h),
            None => err,
        }
    }

    #[cold]
    #[inline(never)]
    fn error_at(
        &self,
        at: usize,
        expected: String,
        found: String,
        hint: Option<&str>,
    ) -> ParseError {
        let err = ParseError::new(self.src, at, expected, found);
        match hint {
            Some(h) => err.hint(h),
            None => err,
        }
    }

    fn arity(&self, e: &Expr, name: &str, args: &[Expr], n: usize, shape: &str) -> TResult<()> {
        if args.len() == n {
            return Ok(());
        }
        let plural = |k: usize| if k == 1 { "" } else { "s" };
        let at = args.get(n).map_or(e.start, |a| a.start);
        Err(self.error_at(
            at,
            format!("`{name}` with {n} argument{}: {shape}", plural(n)),
            format!("{} argument{}", args.len(), plural(args.len())),
            None,
        ))
    }

    #[cold]
    #[inline(never)]
    fn unknown_function(&self, e: &Expr, name: &str, real: bool) -> ParseError {
        let known: Vec<&str> = if real {
            BUILTIN_REALS
                .iter()
                .copied()
                .chain(self.functions.real_names())
                .collect()
        } else {
            ["has", "var"]
                .into_iter()
                .chain(self.functions.filter_names())
                .collect()
        };
        let what = if real {
            "a real function"
        } else {
            "a filter function"
        };
        self.error_at(
            e.start,
            format!("{what} ({})", known.join(", ")),
            format!("unknown function `{name}`"),
            None,
        )
    }

    /// Table 1's type B.
    pub(super) fn predicate(&self, e: &Expr) -> TResult<Predicate<S>> {
        Ok(match &e.kind {
            Kind::Or(a, b) => {
                Predicate::Or(Box::new(self.predicate(a)?), Box::new(self.predicate(b)?))
            }
            Kind::And(a, b) => {
                Predicate::And(Box::new(self.predicate(a)?), Box::new(self.predicate(b)?))
            }
            Kind::Not(a) => Predicate::Not(Box::new(self.predicate(a)?)),
            _ => self.predicate_atom(e)?,
        })
    }

    #[inline(never)]
    fn predicate_atom(&self, e: &Expr) -> TResult<Predicate<S>> {
        match &e.kind {
            Kind::Cmp(op, at, a, b) => {
                let op = match op {
                    NodeComparison::Lt => Comparison::Lt,
                    NodeComparison::Le => Comparison::Le,
                    NodeComparison::Gt => Comparison::Gt,
                    NodeComparison::Ge => Comparison::Ge,
                    NodeComparison::Eq | NodeComparison::Ne => {
                        return Err(self.error_at(
                            *at,
                            "`<`, `<=`, `>` or `>=` between reals".into(),
                            format!("`{}`", op.symbol()),
                            Some("`==` and `!=` compare node values inside filter(...); Appendix B gives no robustness for equality of reals"),
                        ));
                    }
                };
                Ok(Predicate::Compare(op, self.real(a)?, self.real(b)?))
            }
            Kind::Call(name, args) if name == "if_or" => {
                self.arity(e, name, args, 1, "if_or(trace)")?;
                Ok(Predicate::IfOr(self.trace(&args[0])?))
            }
            Kind::Ident(name) | Kind::Call(name, _) if name == "input" || name == "filter" => {
                Err(self.error(
                    e,
                    PREDICATE,
                    Some("a trace is not a predicate; wrap it in if_or(...)".into()),
                ))
            }
            _ => Err(self.error(e, PREDICATE, None)),
        }
    }

    /// Table 1's type R.
    pub(super) fn real(&self, e: &Expr) -> TResult<Real<S>> {
        Ok(match &e.kind {
            Kind::Num(x) => Real::Const(*x),
            Kind::Neg(a) => Real::Neg(Box::new(self.real(a)?)),
            Kind::Arith(op, a, b) => {
                Real::Arith(*op, Box::new(self.real(a)?), Box::new(self.real(b)?))
            }
            _ => self.real_atom(e)?,
        })
    }

    #[inline(never)]
    fn real_atom(&self, e: &Expr) -> TResult<Real<S>> {
        match &e.kind {
            Kind::Call(name, _) if name == "if_or" || name == "filter" => Err(self.error(
                e,
                REAL,
                Some(format!("`{name}(...)` is a {}, not a real", if name == "filter" { "trace" } else { "predicate" })),
            )),
            Kind::Call(name, args) if BUILTIN_REALS.contains(&name.as_str()) => {
                let agg = if name == "count" {
                    self.arity(e, name, args, 1, "count(trace)")?;
                    Aggregate::Count
                } else {
                    self.arity(e, name, args, 2, &format!("{name}(trace, variable)"))?;
                    let x = self.name_argument(&args[1])?;
                    match name.as_str() {
                        "first" => Aggregate::First(x),
                        "last" => Aggregate::Last(x),
                        "min_of" => Aggregate::Min(x),
                        _ => Aggregate::Max(x),
                    }
                };
                Ok(Real::Aggregate(agg, self.trace(&args[0])?))
            }
            Kind::Call(name, args) => {
                if let Some(f) = self.functions.get_real(name) {
                    self.arity(e, name, args, 1, &format!("{name}(trace)"))?;
                    Ok(Real::User(f.clone(), self.trace(&args[0])?))
                } else if self.functions.get_filter(name).is_some() {
                    Err(self.error(
                        e,
                        REAL,
                        Some(format!("`{name}` is a user filter: use it inside filter(trace, {name}())")),
                    ))
                } else {
                    Err(self.unknown_function(e, name, true))
                }
            }
            Kind::Ident(name) if name != "input" => Err(self.error(
                e,
                REAL,
                Some(format!(
                    "bare names are prog_state variables only inside filter(...); for a variable's value use last(input, {name}) or first/min_of/max_of"
                )),
            )),
            Kind::Or(..) | Kind::And(..) | Kind::Not(_) | Kind::Cmp(..) => {
                Err(self.error(e, REAL, Some("a predicate is not a real".into())))
            }
            _ => Err(self.error(e, REAL, None)),
        }
    }

    /// Table 1's type T.
    pub(super) fn trace(&self, e: &Expr) -> TResult<TraceExpr<S>> {
        match &e.kind {
            Kind::Ident(name) if name == "input" => Ok(TraceExpr::Input),
            Kind::Call(name, args) if name == "filter" => {
                self.arity(e, name, args, 2, "filter(trace, filter)")?;
                let inner = self.trace(&args[0])?;
                Ok(TraceExpr::Filter(Box::new(inner), self.filter(&args[1])?))
            }
            _ => Err(self.error(e, TRACE, None)),
        }
    }

    fn name_argument(&self, e: &Expr) -> TResult<Name> {
        match &e.kind {
            Kind::Ident(s) | Kind::Str(s) => Ok(s.as_str().into()),
            _ => Err(self.error(e, "a variable name (bare, or as a string)", None)),
        }
    }

    fn string(&self, e: &Expr, what: &str) -> TResult<String> {
        match &e.kind {
            Kind::Str(s) => Ok(s.clone()),
            _ => Err(self.error(e, &format!("{what} as a string"), None)),
        }
    }

    /// Table 1's type F.
    fn filter(&self, e: &Expr) -> TResult<Filter<S>> {
        Ok(match &e.kind {
            Kind::Or(a, b) => Filter::Or(Box::new(self.filter(a)?), Box::new(self.filter(b)?)),
            Kind::And(a, b) => Filter::And(Box::new(self.filter(a)?), Box::new(self.filter(b)?)),
            Kind::Not(a) => Filter::Not(Box::new(self.filter(a)?)),
            _ => self.filter_atom(e)?,
        })
    }

    #[inline(never)]
    fn filter_atom(&self, e: &Expr) -> TResult<Filter<S>> {
        match &e.kind {
            Kind::Ident(w) if w == "true" => Ok(Filter::Const(true)),
            Kind::Ident(w) if w == "false" => Ok(Filter::Const(false)),
            Kind::Cmp(op, at, a, b) => {
                let word = |x: &Expr| match &x.kind {
                    Kind::Ident(w) if w == "id" || w == "kind" => Some(w.as_str() == "id"),
                    _ => None,
                };
                let (is_id, other) = match (word(a), word(b)) {
                    (Some(w), _) => (w, &**b),
                    (None, Some(w)) => (w, &**a),
                    (None, None) => {
                        return Ok(Filter::Compare(*op, self.node_value(a)?, self.node_value(b)?));
                    }
                };
                let negated = match op {
                    NodeComparison::Eq => false,
                    NodeComparison::Ne => true,
                    _ => {
                        return Err(self.error_at(
                            *at,
                            format!("`==` or `!=` after `{}`", if is_id { "id" } else { "kind" }),
                            format!("`{}`", op.symbol()),
                            None,
                        ));
                    }
                };
                let atom = if is_id {
                    Filter::Id(self.string(other, "a node ID")?.into())
                } else {
                    let k = self.string(other, "a node kind")?;
                    match kind_from_name(&k) {
                        Some(k) => Filter::Kind(k),
                        None => {
                            return Err(self.error(
                                other,
                                "a node kind (\"if\", \"for_start\", \"for_end\", \"return\")",
                                None,
                            ));
                        }
                    }
                };
                Ok(if negated { Filter::Not(Box::new(atom)) } else { atom })
            }
            Kind::Call(name, args) if name == "has" => {
                self.arity(e, name, args, 1, "has(variable)")?;
                Ok(Filter::Has(self.name_argument(&args[0])?))
            }
            Kind::Call(name, args) => {
                if let Some(f) = self.functions.get_filter(name) {
                    self.arity(e, name, args, 0, &format!("{name}()"))?;
                    Ok(Filter::User(f.clone()))
                } else if self.is_trace_function(name) || name == "if_or" || name == "filter" {
                    Err(self.error(e, FILTER, Some(whole_traces(name))))
                } else if name == "var" {
                    Err(self.error(e, FILTER, Some("compare it: var(\"x\") > 0".into())))
                } else {
                    Err(self.unknown_function(e, name, false))
                }
            }
            Kind::Ident(name) => Err(self.error(
                e,
                FILTER,
                Some(format!(
                    "`{name}` is a prog_state variable; compare it, e.g. {name} > 0, or test has({name})"
                )),
            )),
            _ => Err(self.error(e, FILTER, None)),
        }
    }

    fn is_trace_function(&self, name: &str) -> bool {
        self.functions.get_real(name).is_some() || BUILTIN_REALS.contains(&name)
    }

    /// A real value at one node, inside a filter.
    fn node_value(&self, e: &Expr) -> TResult<NodeValue> {
        Ok(match &e.kind {
            Kind::Num(x) => NodeValue::Const(*x),
            Kind::Neg(a) => NodeValue::Neg(Box::new(self.node_value(a)?)),
            Kind::Arith(op, a, b) => NodeValue::Arith(
                *op,
                Box::new(self.node_value(a)?),
                Box::new(self.node_value(b)?),
            ),
            _ => self.node_value_atom(e)?,
        })
    }

    #[inline(never)]
    fn node_value_atom(&self, e: &Expr) -> TResult<NodeValue> {
        match &e.kind {
            Kind::Ident(w) if matches!(w.as_str(), "true" | "false") => Err(self.error(
                e,
                NODE_VALUE,
                Some("write 1 or 0 to compare with a boolean".into()),
            )),
            Kind::Ident(name) => Ok(NodeValue::Var(name.as_str().into())),
            Kind::Call(name, args) if name == "var" => {
                self.arity(e, name, args, 1, "var(\"name\")")?;
                Ok(NodeValue::Var(
                    self.string(&args[0], "a variable name")?.into(),
                ))
            }
            Kind::Call(name, _) if self.is_trace_function(name) => {
                Err(self.error(e, NODE_VALUE, Some(whole_traces(name))))
            }
            _ => Err(self.error(e, NODE_VALUE, None)),
        }
    }
}

fn whole_traces(name: &str) -> String {
    format!("`{name}` works on whole traces; a filter looks at one node at a time")
}
