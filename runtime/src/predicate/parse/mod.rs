//! Reading the text form of predicates.
//!
//! ```text
//! predicate  := predicate "||" predicate | predicate "&&" predicate | "!" predicate
//!             | real cmp real [cmp real ...]        (chains: a <= b <= c is a <= b && b <= c)
//!             | "if_or" "(" trace ")" | "(" predicate ")"
//! cmp        := "<" | "<=" | ">" | ">="
//! real       := real ("+" | "-" | "*" | "/") real | "-" real | number | "(" real ")"
//!             | "count" "(" trace ")" | ("first" | "last" | "min_of" | "max_of") "(" trace "," name ")"
//!             | user_function "(" trace ")"
//! trace      := "input" | "filter" "(" trace "," filter ")"
//! filter     := filter "||" filter | filter "&&" filter | "!" filter | "(" filter ")"
//!             | "true" | "false" | "id" ("==" | "!=") string | "kind" ("==" | "!=") string
//!             | "has" "(" name ")" | user_filter "(" ")"
//!             | value ("==" | "!=" | "<" | "<=" | ">" | ">=") value [...]
//! value      := variable | "var" "(" string ")" | number | "-" value | "(" value ")"
//!             | value ("+" | "-" | "*" | "/") value
//! name       := variable | string
//! variable   := identifier ("." segment)*          (bare identifiers in a filter are prog_state variables)
//! number     := digits ["." digits] [("e" | "E") ["+" | "-"] digits] | "inf" | "nan"
//! string     := '"' ... '"'                         (escapes: \" \\ \n \t \r \u{hex})
//! ```
//!
//! Precedence, loosest first: `||`, `&&`, `!`, comparisons, `+ -`, `* /`, unary `-`. A `-`
//! directly before a number is part of the number (`-3` is the constant -3; `-(3)` negates 3).
//! Errors give the byte offset, line and column, what was expected and what was found.

mod error;
mod lex;
mod syntax;
mod typing;

pub use error::ParseError;

use super::ast::{Predicate, Real, TraceExpr};
use super::functions::Functions;
use typing::Typer;

/// Deepest expression tree the parser accepts (deeper input is an error, not a stack overflow;
/// long `&&` chains count one level per operand).
pub const MAX_DEPTH: usize = 256;

/// Parses the text form of a predicate, resolving user functions and filters in `functions`.
///
/// Unknown function names are errors here; unknown node IDs and variables are errors of
/// [`Predicate::check`] against a [`Schema`](super::Schema).
pub fn parse<S>(text: &str, functions: &Functions<S>) -> Result<Predicate<S>, ParseError> {
    let e = syntax::parse_expr(text)?;
    Typer::new(text, functions).predicate(&e)
}

/// Parses the text form of a real expression (e.g. a planner's objective), as [`parse`] does.
pub fn parse_real<S>(text: &str, functions: &Functions<S>) -> Result<Real<S>, ParseError> {
    let e = syntax::parse_expr(text)?;
    Typer::new(text, functions).real(&e)
}

/// Parses the text form of a trace expression (`input`, `filter(...)`), as [`parse`] does.
pub fn parse_trace<S>(text: &str, functions: &Functions<S>) -> Result<TraceExpr<S>, ParseError> {
    let e = syntax::parse_expr(text)?;
    Typer::new(text, functions).trace(&e)
}

impl<S> Predicate<S> {
    /// Parses the text form (see [the module docs](super)), with user functions from `functions`.
    pub fn parse(text: &str, functions: &Functions<S>) -> Result<Self, ParseError> {
        parse(text, functions)
    }
}

impl<S> std::str::FromStr for Predicate<S> {
    type Err = ParseError;

    /// Parses a predicate that uses built-ins only.
    fn from_str(text: &str) -> Result<Self, ParseError> {
        parse(text, &Functions::new())
    }
}
