//! The untyped expression tree of the text form, by precedence climbing; typing into Table 1's
//! types is [`typing`](super::typing)'s job.

use super::lex::{Tok, Token, describe, lex};
use super::{MAX_DEPTH, ParseError};
use crate::predicate::ast::{ArithOp, NodeComparison};

#[derive(Clone, Debug)]
pub(super) struct Expr {
    pub(super) kind: Kind,
    pub(super) start: usize,
    depth: usize,
}

#[derive(Clone, Debug)]
pub(super) enum Kind {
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
    pub(super) fn describe(&self) -> String {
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

/// Parser results.
type PResult<T> = Result<T, ParseError>;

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

    #[cold]
    #[inline(never)]
    fn error(&self, expected: impl Into<String>) -> ParseError {
        ParseError::new(self.src, self.here(), expected, describe(self.peek()))
    }

    fn expect(&mut self, tok: Tok, expected: &str) -> PResult<Token> {
        if *self.peek() == tok {
            Ok(self.bump())
        } else {
            Err(self.error(expected))
        }
    }

    fn mk(&self, kind: Kind, start: usize) -> PResult<Expr> {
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

    /// Counts one level of parser recursion (parentheses, calls, prefix operators). The bound,
    /// four levels per level of the expression tree, is more than the printed form of any tree
    /// of at most [`MAX_DEPTH`] levels needs, so that what the parser accepted prints to text
    /// it accepts again.
    fn descend(&mut self) -> PResult<()> {
        self.depth += 1;
        if self.depth > 4 * MAX_DEPTH {
            return Err(self.error(format!(
                "an expression with at most {} levels of parentheses, calls and prefix operators",
                4 * MAX_DEPTH
            )));
        }
        Ok(())
    }

    /// An expression whose binary operators all bind at least as tightly as `min`
    /// (precedence climbing; binary operators associate to the left).
    fn binary(&mut self, min: u8) -> PResult<Expr> {
        self.descend()?;
        let r = self.binary_inner(min);
        self.depth -= 1;
        r
    }

    fn binary_inner(&mut self, min: u8) -> PResult<Expr> {
        let mut left = self.prefix(min <= NOT)?;
        loop {
            let prec = match self.peek() {
                Tok::OrOr => OR,
                Tok::AndAnd => AND,
                Tok::Cmp(_) => CMP,
                Tok::Plus | Tok::Minus => SUM,
                Tok::Star | Tok::Slash => PRODUCT,
                _ => return Ok(left),
            };
            if prec < min {
                return Ok(left);
            }
            let op = self.bump();
            left = match op.tok {
                Tok::Cmp(cmp) => self.comparison_chain(left, cmp, op.start)?,
                tok => {
                    let right = self.binary(prec + 1)?;
                    self.combine(&tok, left, right)?
                }
            };
        }
    }

    /// `left op right` for a logical or arithmetic operator token.
    fn combine(&self, op: &Tok, left: Expr, right: Expr) -> PResult<Expr> {
        let start = left.start;
        let (a, b) = (Box::new(left), Box::new(right));
        let kind = match op {
            Tok::OrOr => Kind::Or(a, b),
            Tok::AndAnd => Kind::And(a, b),
            Tok::Plus => Kind::Arith(ArithOp::Add, a, b),
            Tok::Minus => Kind::Arith(ArithOp::Sub, a, b),
            Tok::Star => Kind::Arith(ArithOp::Mul, a, b),
            _ => Kind::Arith(ArithOp::Div, a, b),
        };
        self.mk(kind, start)
    }

    /// `left op right [op next ...]` after the first operator; chains read as conjunctions
    /// (`a <= b <= c` is `a <= b && b <= c`).
    fn comparison_chain(&mut self, left: Expr, op: NodeComparison, at: usize) -> PResult<Expr> {
        let start = left.start;
        let mut right = self.binary(CMP + 1)?;
        let mut result = self.mk(
            Kind::Cmp(op, at, Box::new(left), Box::new(right.clone())),
            start,
        )?;
        while let Tok::Cmp(op) = *self.peek() {
            let at = self.bump().start;
            let next = self.binary(CMP + 1)?;
            let link_start = right.start;
            let link = self.mk(
                Kind::Cmp(op, at, Box::new(right), Box::new(next.clone())),
                link_start,
            )?;
            result = self.mk(Kind::And(Box::new(result), Box::new(link)), start)?;
            right = next;
        }
        Ok(result)
    }

    /// A prefix operator (`!` when `bang` is allowed, `-`) and its operand, or an atom.
    fn prefix(&mut self, bang: bool) -> PResult<Expr> {
        self.descend()?;
        let r = self.prefix_inner(bang);
        self.depth -= 1;
        r
    }

    fn prefix_inner(&mut self, bang: bool) -> PResult<Expr> {
        match self.peek() {
            Tok::Bang if bang => self.not_expr(),
            Tok::Minus => self.negation(),
            Tok::LParen => self.parenthesised(),
            Tok::Ident(_) => self.name_or_call(),
            _ => self.literal(),
        }
    }

    /// `! operand`: `!` takes a negation, or a comparison or tighter (`!a < b` is `!(a < b)`).
    fn not_expr(&mut self) -> PResult<Expr> {
        let start = self.bump().start;
        let a = if *self.peek() == Tok::Bang {
            self.prefix(true)?
        } else {
            self.binary(CMP)?
        };
        self.mk(Kind::Not(Box::new(a)), start)
    }

    /// `- operand`; a `-` directly before a number is part of the number.
    fn negation(&mut self) -> PResult<Expr> {
        let start = self.bump().start;
        if let Tok::Number(x) = *self.peek() {
            self.bump();
            return self.mk(Kind::Num(-x), start);
        }
        let a = self.prefix(false)?;
        self.mk(Kind::Neg(Box::new(a)), start)
    }

    fn parenthesised(&mut self) -> PResult<Expr> {
        self.bump();
        let e = self.binary(OR)?;
        self.expect(Tok::RParen, "`)`")?;
        Ok(e)
    }

    /// A name, or a call `name(args...)`.
    fn name_or_call(&mut self) -> PResult<Expr> {
        let token = self.bump();
        let Tok::Ident(name) = token.tok else {
            return Err(self.error("a name"));
        };
        if *self.peek() != Tok::LParen {
            return self.mk(Kind::Ident(name), token.start);
        }
        self.bump();
        let mut args = Vec::new();
        if *self.peek() != Tok::RParen {
            loop {
                args.push(self.binary(OR)?);
                if *self.peek() == Tok::Comma {
                    self.bump();
                } else {
                    break;
                }
            }
        }
        self.expect(Tok::RParen, "`,` or `)`")?;
        self.mk(Kind::Call(name, args), token.start)
    }

    fn literal(&mut self) -> PResult<Expr> {
        let start = self.here();
        let kind = match self.peek() {
            Tok::Number(x) => Kind::Num(*x),
            Tok::Str(s) => Kind::Str(s.clone()),
            _ => {
                return Err(self.error(
                    "a predicate or a value (`if_or(...)`, `!`, a number, a name, a call or `(`)",
                ));
            }
        };
        self.bump();
        self.mk(kind, start)
    }
}

const OR: u8 = 1;
const AND: u8 = 2;
const NOT: u8 = 3;
const CMP: u8 = 4;
const SUM: u8 = 5;
const PRODUCT: u8 = 6;

pub(super) fn parse_expr(src: &str) -> Result<Expr, ParseError> {
    let tokens = lex(src)?;
    let mut p = Parser {
        src,
        tokens,
        pos: 0,
        depth: 0,
    };
    let e = p.binary(OR)?;
    if *p.peek() != Tok::Eof {
        return Err(p.error("an operator or the end of the predicate"));
    }
    Ok(e)
}
