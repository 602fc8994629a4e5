//! Tokens of the text form.

use super::ParseError;
use crate::predicate::ast::NodeComparison;
use crate::predicate::print;

#[derive(Clone, Debug, PartialEq)]
pub(super) enum Tok {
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
pub(super) struct Token {
    pub(super) tok: Tok,
    pub(super) start: usize,
}

pub(super) fn describe(t: &Tok) -> String {
    match t {
        Tok::Ident(s) => format!("`{s}`"),
        Tok::Number(x) => {
            let mut s = String::new();
            let _ = print::write_number(&mut s, *x);
            format!("number `{s}`")
        }
        Tok::Str(s) => {
            let mut q = String::new();
            let _ = print::write_string(&mut q, s);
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

pub(super) fn lex(src: &str) -> Result<Vec<Token>, ParseError> {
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
