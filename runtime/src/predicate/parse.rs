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

use super::ast::{
    Aggregate, ArithOp, Comparison, Filter, Name, NodeComparison, NodeValue, Predicate, Real,
    TraceExpr, kind_from_name,
};
use super::functions::{BUILTIN_REALS, Functions};
use std::fmt;

/// Deepest expression tree the parser accepts (deeper input is an error, not a stack overflow).
pub const MAX_DEPTH: usize = 256;

/// A malformed predicate text: where, what was expected there, and what was found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseError {
    offset: usize,
    line: usize,
    column: usize,
    expected: String,
    found: String,
    hint: Option<String>,
    line_text: String,
}

impl ParseError {
    fn new(
        src: &str,
        offset: usize,
        expected: impl Into<String>,
        found: impl Into<String>,
    ) -> Self {
        let mut offset = offset.min(src.len());
        while !src.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &src[..offset];
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let line_end = src[offset..].find('\n').map_or(src.len(), |i| offset + i);
        ParseError {
            offset,
            line: before.matches('\n').count() + 1,
            column: src[line_start..offset].chars().count() + 1,
            expected: expected.into(),
            found: found.into(),
            hint: None,
            line_text: src[line_start..line_end].to_owned(),
        }
    }

    fn hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }

    /// Byte offset of the error in the text.
    pub fn offset(&self) -> usize {
        self.offset
    }

    /// Line of the error, from 1.
    pub fn line(&self) -> usize {
        self.line
    }

    /// Column of the error (in characters), from 1.
    pub fn column(&self) -> usize {
        self.column
    }

    /// What the parser expected at that position.
    pub fn expected(&self) -> &str {
        &self.expected
    }

    /// What it found instead.
    pub fn found(&self) -> &str {
        &self.found
    }
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}: expected {}, found {}",
            self.line, self.column, self.expected, self.found
        )?;
        if let Some(h) = &self.hint {
            write!(f, " ({h})")?;
        }
        write!(
            f,
            "\n  | {}\n  | {}^",
            self.line_text,
            " ".repeat(self.column - 1)
        )
    }
}

impl std::error::Error for ParseError {}

// ---------------------------------------------------------------------------------------------
// Lexer

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    Number(f64),
    Str(String),
    LParen,
    RParen,
    Comma,
    AndAnd,
    OrOr,
    Bang,
    Cmp(NodeComparison),
    Plus,
    Minus,
    Star,
    Slash,
    Eof,
}

#[derive(Clone, Debug)]
struct Token {
    tok: Tok,
    start: usize,
}

fn describe(t: &Tok) -> String {
    match t {
        Tok::Ident(s) => format!("`{s}`"),
        Tok::Number(x) => {
            let mut s = String::new();
            let _ = super::print::write_number(&mut s, *x);
            format!("number `{s}`")
        }
        Tok::Str(s) => {
            let mut q = String::new();
            let _ = super::print::write_string(&mut q, s);
            format!("string {q}")
        }
        Tok::LParen => "`(`".into(),
        Tok::RParen => "`)`".into(),
        Tok::Comma => "`,`".into(),
        Tok::AndAnd => "`&&`".into(),
        Tok::OrOr => "`||`".into(),
        Tok::Bang => "`!`".into(),
        Tok::Cmp(op) => format!("`{}`", op.symbol()),
        Tok::Plus => "`+`".into(),
        Tok::Minus => "`-`".into(),
        Tok::Star => "`*`".into(),
        Tok::Slash => "`/`".into(),
        Tok::Eof => "end of input".into(),
    }
}

fn is_ident_start(c: u8) -> bool {
    c.is_ascii_alphabetic() || c == b'_'
}

fn is_ident_char(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

fn lex(src: &str) -> Result<Vec<Token>, ParseError> {
    let bytes = src.as_bytes();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        let two = |next: u8| bytes.get(i + 1) == Some(&next);
        let (tok, len) = match c {
            b'(' => (Tok::LParen, 1),
            b')' => (Tok::RParen, 1),
            b',' => (Tok::Comma, 1),
            b'+' => (Tok::Plus, 1),
            b'-' => (Tok::Minus, 1),
            b'*' => (Tok::Star, 1),
            b'/' => (Tok::Slash, 1),
            b'&' if two(b'&') => (Tok::AndAnd, 2),
            b'|' if two(b'|') => (Tok::OrOr, 2),
            b'&' => return Err(ParseError::new(src, i, "`&&`", "`&`")),
            b'|' => return Err(ParseError::new(src, i, "`||`", "`|`")),
            b'!' if two(b'=') => (Tok::Cmp(NodeComparison::Ne), 2),
            b'!' => (Tok::Bang, 1),
            b'=' if two(b'=') => (Tok::Cmp(NodeComparison::Eq), 2),
            b'=' => return Err(ParseError::new(src, i, "`==`", "`=`")),
            b'<' if two(b'=') => (Tok::Cmp(NodeComparison::Le), 2),
            b'<' => (Tok::Cmp(NodeComparison::Lt), 1),
            b'>' if two(b'=') => (Tok::Cmp(NodeComparison::Ge), 2),
            b'>' => (Tok::Cmp(NodeComparison::Gt), 1),
            b'"' => lex_string(src, i)?,
            b'0'..=b'9' => lex_number(src, i)?,
            c if is_ident_start(c) => {
                let mut j = i + 1;
                while j < bytes.len() && is_ident_char(bytes[j]) {
                    j += 1;
                }
                while j + 1 < bytes.len() && bytes[j] == b'.' && is_ident_char(bytes[j + 1]) {
                    j += 2;
                    while j < bytes.len() && is_ident_char(bytes[j]) {
                        j += 1;
                    }
                }
                let word = &src[i..j];
                let tok = match word {
                    "inf" => Tok::Number(f64::INFINITY),
                    "nan" => Tok::Number(f64::NAN),
                    _ => Tok::Ident(word.to_owned()),
                };
                (tok, j - i)
            }
            _ => {
                let ch = src[i..].chars().next().unwrap_or('?');
                return Err(ParseError::new(
                    src,
                    i,
                    "a predicate, a name, a number, a string or an operator",
                    format!("`{ch}`"),
                ));
            }
        };
        tokens.push(Token { tok, start });
        i += len;
    }
    tokens.push(Token {
        tok: Tok::Eof,
        start: src.len(),
    });
    Ok(tokens)
}

fn lex_number(src: &str, start: usize) -> Result<(Tok, usize), ParseError> {
    let bytes = src.as_bytes();
    let digits = |mut j: usize| {
        while j < bytes.len() && bytes[j].is_ascii_digit() {
            j += 1;
        }
        j
    };
    let mut j = digits(start);
    if j < bytes.len() && bytes[j] == b'.' {
        let k = digits(j + 1);
        if k == j + 1 {
            return Err(ParseError::new(
                src,
                j + 1,
                "a digit after `.`",
                found_at(src, j + 1),
            ));
        }
        j = k;
    }
    if j < bytes.len() && (bytes[j] == b'e' || bytes[j] == b'E') {
        let mut k = j + 1;
        if k < bytes.len() && (bytes[k] == b'+' || bytes[k] == b'-') {
            k += 1;
        }
        let e = digits(k);
        if e == k {
            return Err(ParseError::new(
                src,
                k,
                "the digits of an exponent",
                found_at(src, k),
            ));
        }
        j = e;
    }
    if j < bytes.len() && is_ident_char(bytes[j]) {
        return Err(ParseError::new(
            src,
            j,
            "an operator or a separator after a number",
            found_at(src, j),
        ));
    }
    let x: f64 = src[start..j]
        .parse()
        .map_err(|_| ParseError::new(src, start, "a number", format!("`{}`", &src[start..j])))?;
    Ok((Tok::Number(x), j - start))
}

fn found_at(src: &str, i: usize) -> String {
    match src.get(i..).and_then(|s| s.chars().next()) {
        Some(c) => format!("`{c}`"),
        None => "end of input".into(),
    }
}

fn lex_string(src: &str, start: usize) -> Result<(Tok, usize), ParseError> {
    let mut out = String::new();
    let mut chars = src[start + 1..].char_indices();
    while let Some((k, c)) = chars.next() {
        let at = start + 1 + k;
        match c {
            '"' => return Ok((Tok::Str(out), at + 1 - start)),
            '\\' => match chars.next() {
                Some((_, '"')) => out.push('"'),
                Some((_, '\\')) => out.push('\\'),
                Some((_, 'n')) => out.push('\n'),
                Some((_, 't')) => out.push('\t'),
                Some((_, 'r')) => out.push('\r'),
                Some((_, 'u')) => {
                    let rest = &src[at + 2..];
                    let close = rest.find('}');
                    let code = match (rest.strip_prefix('{'), close) {
                        (Some(_), Some(close)) => u32::from_str_radix(&rest[1..close], 16)
                            .ok()
                            .and_then(char::from_u32),
                        _ => None,
                    };
                    match (code, close) {
                        (Some(ch), Some(close)) => {
                            out.push(ch);
                            // skip `{hex}`
                            for _ in 0..close + 1 {
                                chars.next();
                            }
                        }
                        _ => {
                            return Err(ParseError::new(
                                src,
                                at,
                                "a unicode escape `\\u{hex}`",
                                "a malformed escape",
                            ));
                        }
                    }
                }
                Some((_, other)) => {
                    return Err(ParseError::new(
                        src,
                        at,
                        "an escape (\\\" \\\\ \\n \\t \\r \\u{hex})",
                        format!("`\\{other}`"),
                    ));
                }
                None => break,
            },
            c => out.push(c),
        }
    }
    Err(
        ParseError::new(src, src.len(), "`\"` closing the string", "end of input")
            .hint(format!("the string opened at byte {start} is not closed")),
    )
}

// ---------------------------------------------------------------------------------------------
// Untyped expressions

#[derive(Clone, Debug)]
struct Expr {
    kind: Kind,
    start: usize,
    depth: usize,
}

#[derive(Clone, Debug)]
enum Kind {
    Or(Box<Expr>, Box<Expr>),
    And(Box<Expr>, Box<Expr>),
    Not(Box<Expr>),
    /// A comparison, with the offset of its operator.
    Cmp(NodeComparison, usize, Box<Expr>, Box<Expr>),
    Arith(ArithOp, Box<Expr>, Box<Expr>),
    Neg(Box<Expr>),
    Num(f64),
    Str(String),
    Ident(String),
    Call(String, Vec<Expr>),
}

impl Expr {
    fn describe(&self) -> String {
        match &self.kind {
            Kind::Or(..) => "a `||` expression".into(),
            Kind::And(..) => "a `&&` expression".into(),
            Kind::Not(_) => "a `!` expression".into(),
            Kind::Cmp(op, ..) => format!("a comparison `{}`", op.symbol()),
            Kind::Arith(op, ..) => format!("an arithmetic expression `{}`", op.symbol()),
            Kind::Neg(_) => "a negation `-`".into(),
            Kind::Num(x) => describe(&Tok::Number(*x)),
            Kind::Str(s) => describe(&Tok::Str(s.clone())),
            Kind::Ident(s) => format!("`{s}`"),
            Kind::Call(name, _) => format!("`{name}(...)`"),
        }
    }
}

struct Parser<'a> {
    src: &'a str,
    tokens: Vec<Token>,
    pos: usize,
    depth: usize,
}

impl<'a> Parser<'a> {
    fn peek(&self) -> &Tok {
        &self.tokens[self.pos].tok
    }

    fn here(&self) -> usize {
        self.tokens[self.pos].start
    }

    fn bump(&mut self) -> Token {
        let t = self.tokens[self.pos].clone();
        if self.pos + 1 < self.tokens.len() {
            self.pos += 1;
        }
        t
    }

    fn error(&self, expected: impl Into<String>) -> ParseError {
        ParseError::new(self.src, self.here(), expected, describe(self.peek()))
    }

    fn expect(&mut self, tok: Tok, expected: &str) -> Result<Token, ParseError> {
        if *self.peek() == tok {
            Ok(self.bump())
        } else {
            Err(self.error(expected))
        }
    }

    fn mk(&self, kind: Kind, start: usize) -> Result<Expr, ParseError> {
        let depth = 1 + match &kind {
            Kind::Or(a, b) | Kind::And(a, b) | Kind::Cmp(_, _, a, b) | Kind::Arith(_, a, b) => {
                a.depth.max(b.depth)
            }
            Kind::Not(a) | Kind::Neg(a) => a.depth,
            Kind::Call(_, args) => args.iter().map(|a| a.depth).max().unwrap_or(0),
            Kind::Num(_) | Kind::Str(_) | Kind::Ident(_) => 0,
        };
        if depth > MAX_DEPTH {
            return Err(ParseError::new(
                self.src,
                start,
                format!("an expression nested at most {MAX_DEPTH} deep"),
                "a deeper expression",
            ));
        }
        Ok(Expr { kind, start, depth })
    }

    fn or(&mut self) -> Result<Expr, ParseError> {
        let mut a = self.and()?;
        while *self.peek() == Tok::OrOr {
            self.bump();
            let b = self.and()?;
            let start = a.start;
            a = self.mk(Kind::Or(Box::new(a), Box::new(b)), start)?;
        }
        Ok(a)
    }

    fn and(&mut self) -> Result<Expr, ParseError> {
        let mut a = self.not()?;
        while *self.peek() == Tok::AndAnd {
            self.bump();
            let b = self.not()?;
            let start = a.start;
            a = self.mk(Kind::And(Box::new(a), Box::new(b)), start)?;
        }
        Ok(a)
    }

    /// Counts one level of parser recursion; deeper than [`MAX_DEPTH`] is an error.
    fn descend(&mut self) -> Result<(), ParseError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(self.error(format!("an expression nested at most {MAX_DEPTH} deep")));
        }
        Ok(())
    }

    fn not(&mut self) -> Result<Expr, ParseError> {
        self.descend()?;
        let r = self.not_inner();
        self.depth -= 1;
        r
    }

    fn not_inner(&mut self) -> Result<Expr, ParseError> {
        if *self.peek() == Tok::Bang {
            let start = self.bump().start;
            let a = self.not()?;
            return self.mk(Kind::Not(Box::new(a)), start);
        }
        self.comparison()
    }

    /// `a op b [op c ...]`, chains read as conjunctions.
    fn comparison(&mut self) -> Result<Expr, ParseError> {
        let left = self.sum()?;
        let Tok::Cmp(op) = *self.peek() else {
            return Ok(left);
        };
        let (mut result, mut next) = self.one_comparison(left, op)?;
        while let Some(left) = next {
            let Tok::Cmp(op) = *self.peek() else { break };
            let (cmp, n) = self.one_comparison(left, op)?;
            let start = result.start;
            result = self.mk(Kind::And(Box::new(result), Box::new(cmp)), start)?;
            next = n;
        }
        Ok(result)
    }

    /// `left op right` (the operator is the current token); also returns `right` when another
    /// comparison follows it, as the left operand of the chain's next link.
    fn one_comparison(
        &mut self,
        left: Expr,
        op: NodeComparison,
    ) -> Result<(Expr, Option<Expr>), ParseError> {
        let at = self.bump().start;
        let right = self.sum()?;
        let next = matches!(self.peek(), Tok::Cmp(_)).then(|| right.clone());
        let start = left.start;
        let cmp = self.mk(Kind::Cmp(op, at, Box::new(left), Box::new(right)), start)?;
        Ok((cmp, next))
    }

    fn sum(&mut self) -> Result<Expr, ParseError> {
        let mut a = self.product()?;
        loop {
            let op = match self.peek() {
                Tok::Plus => ArithOp::Add,
                Tok::Minus => ArithOp::Sub,
                _ => return Ok(a),
            };
            self.bump();
            let b = self.product()?;
            let start = a.start;
            a = self.mk(Kind::Arith(op, Box::new(a), Box::new(b)), start)?;
        }
    }

    fn product(&mut self) -> Result<Expr, ParseError> {
        let mut a = self.unary()?;
        loop {
            let op = match self.peek() {
                Tok::Star => ArithOp::Mul,
                Tok::Slash => ArithOp::Div,
                _ => return Ok(a),
            };
            self.bump();
            let b = self.unary()?;
            let start = a.start;
            a = self.mk(Kind::Arith(op, Box::new(a), Box::new(b)), start)?;
        }
    }

    fn unary(&mut self) -> Result<Expr, ParseError> {
        self.descend()?;
        let r = self.unary_inner();
        self.depth -= 1;
        r
    }

    fn unary_inner(&mut self) -> Result<Expr, ParseError> {
        if *self.peek() == Tok::Minus {
            let start = self.bump().start;
            if let Tok::Number(x) = *self.peek() {
                self.bump();
                return self.mk(Kind::Num(-x), start);
            }
            let a = self.unary()?;
            return self.mk(Kind::Neg(Box::new(a)), start);
        }
        self.primary()
    }

    fn primary(&mut self) -> Result<Expr, ParseError> {
        let start = self.here();
        match self.peek().clone() {
            Tok::Number(x) => {
                self.bump();
                self.mk(Kind::Num(x), start)
            }
            Tok::Str(s) => {
                self.bump();
                self.mk(Kind::Str(s), start)
            }
            Tok::Ident(name) => {
                self.bump();
                if *self.peek() != Tok::LParen {
                    return self.mk(Kind::Ident(name), start);
                }
                self.bump();
                let mut args = Vec::new();
                if *self.peek() != Tok::RParen {
                    loop {
                        args.push(self.or()?);
                        if *self.peek() == Tok::Comma {
                            self.bump();
                        } else {
                            break;
                        }
                    }
                }
                self.expect(Tok::RParen, "`,` or `)`")?;
                self.mk(Kind::Call(name, args), start)
            }
            Tok::LParen => {
                self.bump();
                let e = self.or()?;
                self.expect(Tok::RParen, "`)`")?;
                Ok(e)
            }
            _ => Err(self.error(
                "a predicate or a value (`if_or(...)`, `!`, a number, a name, a call or `(`)",
            )),
        }
    }
}

fn parse_expr(src: &str) -> Result<Expr, ParseError> {
    let tokens = lex(src)?;
    let mut p = Parser {
        src,
        tokens,
        pos: 0,
        depth: 0,
    };
    let e = p.or()?;
    if *p.peek() != Tok::Eof {
        return Err(p.error("an operator or the end of the predicate"));
    }
    Ok(e)
}

// ---------------------------------------------------------------------------------------------
// Typing: untyped expressions to Table 1's types

struct Typer<'a, S> {
    src: &'a str,
    functions: &'a Functions<S>,
}

impl<S> Typer<'_, S> {
    fn error(&self, e: &Expr, expected: impl Into<String>) -> ParseError {
        ParseError::new(self.src, e.start, expected, e.describe())
    }

    fn arity(
        &self,
        e: &Expr,
        name: &str,
        args: &[Expr],
        n: usize,
        shape: &str,
    ) -> Result<(), ParseError> {
        if args.len() == n {
            return Ok(());
        }
        let at = args.get(n).map_or(e.start, |a| a.start);
        Err(ParseError::new(
            self.src,
            at,
            format!(
                "`{name}` with {n} argument{}: {shape}",
                if n == 1 { "" } else { "s" }
            ),
            format!(
                "{} argument{}",
                args.len(),
                if args.len() == 1 { "" } else { "s" }
            ),
        ))
    }

    fn predicate(&self, e: &Expr) -> Result<Predicate<S>, ParseError> {
        let expected = "a predicate (`if_or(...)`, a comparison of reals, `!`, `&&`, `||`)";
        Ok(match &e.kind {
            Kind::Or(a, b) => {
                Predicate::Or(Box::new(self.predicate(a)?), Box::new(self.predicate(b)?))
            }
            Kind::And(a, b) => {
                Predicate::And(Box::new(self.predicate(a)?), Box::new(self.predicate(b)?))
            }
            Kind::Not(a) => Predicate::Not(Box::new(self.predicate(a)?)),
            Kind::Cmp(op, at, a, b) => {
                let op = match op {
                    NodeComparison::Lt => Comparison::Lt,
                    NodeComparison::Le => Comparison::Le,
                    NodeComparison::Gt => Comparison::Gt,
                    NodeComparison::Ge => Comparison::Ge,
                    NodeComparison::Eq | NodeComparison::Ne => {
                        return Err(ParseError::new(
                            self.src,
                            *at,
                            "`<`, `<=`, `>` or `>=` between reals",
                            format!("`{}`", op.symbol()),
                        )
                        .hint("`==` and `!=` compare node values inside filter(...); Appendix B gives no robustness for equality of reals"));
                    }
                };
                Predicate::Compare(op, self.real(a)?, self.real(b)?)
            }
            Kind::Call(name, args) if name == "if_or" => {
                self.arity(e, name, args, 1, "if_or(trace)")?;
                Predicate::IfOr(self.trace(&args[0])?)
            }
            Kind::Ident(name) | Kind::Call(name, _) if name == "input" || name == "filter" => {
                return Err(self
                    .error(e, expected)
                    .hint("a trace is not a predicate; wrap it in if_or(...)"));
            }
            _ => return Err(self.error(e, expected)),
        })
    }

    fn real(&self, e: &Expr) -> Result<Real<S>, ParseError> {
        let expected = "a real-valued expression (a number, arithmetic, count/first/last/min_of/max_of(...) or a user function)";
        Ok(match &e.kind {
            Kind::Num(x) => Real::Const(*x),
            Kind::Neg(a) => Real::Neg(Box::new(self.real(a)?)),
            Kind::Arith(op, a, b) => {
                Real::Arith(*op, Box::new(self.real(a)?), Box::new(self.real(b)?))
            }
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
                Real::Aggregate(agg, self.trace(&args[0])?)
            }
            Kind::Call(name, args) => {
                if let Some(f) = self.functions.get_real(name) {
                    self.arity(e, name, args, 1, &format!("{name}(trace)"))?;
                    Real::User(f.clone(), self.trace(&args[0])?)
                } else if self.functions.get_filter(name).is_some() {
                    return Err(self.error(e, expected).hint(format!(
                        "`{name}` is a user filter: use it inside filter(trace, {name}())"
                    )));
                } else {
                    return Err(self.unknown_function(e, name, true));
                }
            }
            Kind::Ident(name) if name != "input" => {
                return Err(self.error(e, expected).hint(format!(
                    "bare names are prog_state variables only inside filter(...); for a variable's value use last(input, {name}) or first/min_of/max_of"
                )));
            }
            Kind::Or(..) | Kind::And(..) | Kind::Not(_) | Kind::Cmp(..) => {
                return Err(self.error(e, expected).hint("a predicate is not a real"));
            }
            _ => return Err(self.error(e, expected)),
        })
    }

    fn unknown_function(&self, e: &Expr, name: &str, real: bool) -> ParseError {
        let mut known: Vec<String> = if real {
            BUILTIN_REALS.iter().map(|s| s.to_string()).collect()
        } else {
            vec!["has".into(), "var".into()]
        };
        if real {
            known.extend(self.functions.real_names().map(str::to_owned));
        } else {
            known.extend(self.functions.filter_names().map(str::to_owned));
        }
        let what = if real {
            "a real function"
        } else {
            "a filter function"
        };
        ParseError::new(
            self.src,
            e.start,
            format!("{what} ({})", known.join(", ")),
            format!("unknown function `{name}`"),
        )
    }

    fn trace(&self, e: &Expr) -> Result<TraceExpr<S>, ParseError> {
        match &e.kind {
            Kind::Ident(name) if name == "input" => Ok(TraceExpr::Input),
            Kind::Call(name, args) if name == "filter" => {
                self.arity(e, name, args, 2, "filter(trace, filter)")?;
                Ok(TraceExpr::Filter(
                    Box::new(self.trace(&args[0])?),
                    self.filter(&args[1])?,
                ))
            }
            _ => Err(self.error(e, "a trace (`input` or `filter(trace, filter)`)")),
        }
    }

    fn name_argument(&self, e: &Expr) -> Result<Name, ParseError> {
        match &e.kind {
            Kind::Ident(s) | Kind::Str(s) => Ok(s.as_str().into()),
            _ => Err(self.error(e, "a variable name (bare, or as a string)")),
        }
    }

    fn string(&self, e: &Expr, what: &str) -> Result<String, ParseError> {
        match &e.kind {
            Kind::Str(s) => Ok(s.clone()),
            _ => Err(self.error(e, format!("{what} as a string"))),
        }
    }

    fn filter(&self, e: &Expr) -> Result<Filter<S>, ParseError> {
        let expected = "a filter condition (`id == \"...\"`, a comparison of node values, `has(x)`, `kind == \"if\"`, a user filter `name()`, `true`, `!`, `&&`, `||`)";
        Ok(match &e.kind {
            Kind::Or(a, b) => Filter::Or(Box::new(self.filter(a)?), Box::new(self.filter(b)?)),
            Kind::And(a, b) => Filter::And(Box::new(self.filter(a)?), Box::new(self.filter(b)?)),
            Kind::Not(a) => Filter::Not(Box::new(self.filter(a)?)),
            Kind::Ident(w) if w == "true" => Filter::Const(true),
            Kind::Ident(w) if w == "false" => Filter::Const(false),
            Kind::Cmp(op, at, a, b) => {
                let word = |x: &Expr| match &x.kind {
                    Kind::Ident(w) if w == "id" || w == "kind" => Some(w.clone()),
                    _ => None,
                };
                let (w, other) = match (word(a), word(b)) {
                    (Some(w), _) => (Some(w), b),
                    (None, Some(w)) => (Some(w), a),
                    (None, None) => (None, a),
                };
                match w {
                    Some(w) => {
                        let negated = match op {
                            NodeComparison::Eq => false,
                            NodeComparison::Ne => true,
                            _ => {
                                return Err(ParseError::new(
                                    self.src,
                                    *at,
                                    format!("`==` or `!=` after `{w}`"),
                                    format!("`{}`", op.symbol()),
                                ));
                            }
                        };
                        let atom = if w == "id" {
                            Filter::Id(self.string(other, "a node ID")?.into())
                        } else {
                            let k = self.string(other, "a node kind")?;
                            match kind_from_name(&k) {
                                Some(k) => Filter::Kind(k),
                                None => {
                                    return Err(ParseError::new(
                                        self.src,
                                        other.start,
                                        "a node kind (\"if\", \"for_start\", \"for_end\", \"return\")",
                                        other.describe(),
                                    ));
                                }
                            }
                        };
                        if negated {
                            Filter::Not(Box::new(atom))
                        } else {
                            atom
                        }
                    }
                    None => Filter::Compare(*op, self.node_value(a)?, self.node_value(b)?),
                }
            }
            Kind::Call(name, args) if name == "has" => {
                self.arity(e, name, args, 1, "has(variable)")?;
                Filter::Has(self.name_argument(&args[0])?)
            }
            Kind::Call(name, args) => {
                if let Some(f) = self.functions.get_filter(name) {
                    self.arity(e, name, args, 0, &format!("{name}()"))?;
                    Filter::User(f.clone())
                } else if self.functions.get_real(name).is_some()
                    || BUILTIN_REALS.contains(&name.as_str())
                    || name == "if_or"
                    || name == "filter"
                {
                    return Err(self.error(e, expected).hint(format!(
                        "`{name}` works on whole traces; a filter looks at one node at a time"
                    )));
                } else if name == "var" {
                    return Err(self.error(e, expected).hint("compare it: var(\"x\") > 0"));
                } else {
                    return Err(self.unknown_function(e, name, false));
                }
            }
            Kind::Ident(name) => {
                return Err(self.error(e, expected).hint(format!(
                    "`{name}` is a prog_state variable; compare it, e.g. {name} > 0, or test has({name})"
                )));
            }
            _ => return Err(self.error(e, expected)),
        })
    }

    fn node_value(&self, e: &Expr) -> Result<NodeValue, ParseError> {
        let expected =
            "a node value (a variable, `var(\"name\")`, a number, or arithmetic on them)";
        Ok(match &e.kind {
            Kind::Num(x) => NodeValue::Const(*x),
            Kind::Neg(a) => NodeValue::Neg(Box::new(self.node_value(a)?)),
            Kind::Arith(op, a, b) => NodeValue::Arith(
                *op,
                Box::new(self.node_value(a)?),
                Box::new(self.node_value(b)?),
            ),
            Kind::Ident(w) if matches!(w.as_str(), "true" | "false") => {
                return Err(self
                    .error(e, expected)
                    .hint("write 1 or 0 to compare with a boolean"));
            }
            Kind::Ident(name) => NodeValue::Var(name.as_str().into()),
            Kind::Call(name, args) if name == "var" => {
                self.arity(e, name, args, 1, "var(\"name\")")?;
                NodeValue::Var(self.string(&args[0], "a variable name")?.into())
            }
            _ => return Err(self.error(e, expected)),
        })
    }
}

/// Parses the text form of a predicate, resolving user functions and filters in `functions`.
///
/// Unknown function names are errors here; unknown node IDs and variables are errors of
/// [`Predicate::check`] against a [`Schema`](super::Schema).
pub fn parse<S>(text: &str, functions: &Functions<S>) -> Result<Predicate<S>, ParseError> {
    let e = parse_expr(text)?;
    Typer {
        src: text,
        functions,
    }
    .predicate(&e)
}

/// Parses the text form of a real expression (e.g. a planner's objective), as [`parse`] does.
pub fn parse_real<S>(text: &str, functions: &Functions<S>) -> Result<Real<S>, ParseError> {
    let e = parse_expr(text)?;
    Typer {
        src: text,
        functions,
    }
    .real(&e)
}

/// Parses the text form of a trace expression (`input`, `filter(...)`), as [`parse`] does.
pub fn parse_trace<S>(text: &str, functions: &Functions<S>) -> Result<TraceExpr<S>, ParseError> {
    let e = parse_expr(text)?;
    Typer {
        src: text,
        functions,
    }
    .trace(&e)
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
