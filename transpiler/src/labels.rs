//! `// ID: name` labels, read from the source text (syn drops comments) and attached to the
//! instrumented construct on the same line, or on the line below a comment-only line.
//!
//! A label alone on its line names the first construct on the next line or, when there is none,
//! the one on the previous line: that is where rustfmt moves a comment written after the `{` of
//! `if c { // ID: x`.
//!
//! Syntax: `// ID: <name> [<expr>, <expr>, ...] <free text>`. The name is letters, digits, `_`,
//! `-` and `.`, starting with a letter or `_`. The optional bracketed list names extra
//! expressions to capture into the record's prog_state (for example `[new_state.pos, dist]`);
//! anything after it is a free-text note.

use crate::error::{Error, Position};
use proc_macro2::{TokenStream, TokenTree};
use std::collections::BTreeMap;
use std::path::Path;

/// One `// ID:` label found in a file.
#[derive(Clone, Debug)]
pub(crate) struct Label {
    pub(crate) name: String,
    /// Extra prog_state captures named in the label.
    pub(crate) captures: Vec<syn::Expr>,
    /// Where the comment starts.
    pub(crate) position: Position,
    /// True when nothing but whitespace precedes the comment on its line.
    pub(crate) alone: bool,
}

/// The kinds of instrumented constructs; the order breaks ties between constructs that start at
/// the same place (an `if` that is also a function's tail expression takes the label).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Kind {
    /// `if` with a boolean condition.
    If,
    /// `if let` or a let-chain.
    IfLet,
    /// `while` condition.
    While,
    /// `for` loop.
    For,
    /// Explicit `return`.
    Return,
    /// Tail expression of a function body.
    Tail,
    /// `?` exit.
    Try,
}

impl Kind {
    /// Short name, used in position-based IDs.
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::If => "if",
            Kind::IfLet => "if_let",
            Kind::While => "while",
            Kind::For => "for",
            Kind::Return => "return",
            Kind::Tail => "tail",
            Kind::Try => "try",
        }
    }
}

/// False when `source` cannot hold a label (or a malformed one): every label comment contains
/// `ID:`, so [`scan`] finds nothing in a file without that text.
pub(crate) fn may_have_labels(source: &str) -> bool {
    source.contains("ID:")
}

/// Finds the labels of one file. `tokens` is the file's token stream, used to skip `// ID:`
/// text inside string literals.
pub(crate) fn scan(
    file: &Path,
    source: &str,
    tokens: &TokenStream,
) -> Result<Vec<Label>, Vec<Error>> {
    let mut literals = Vec::new();
    literal_spans(tokens, &mut literals);
    let mut labels = Vec::new();
    let mut errors = Vec::new();
    for (index, line) in source.lines().enumerate() {
        let line_no = index + 1;
        let Some((col, text)) = comment_of(line, line_no, &literals) else {
            continue;
        };
        let position = Position {
            line: line_no,
            column: col + 1,
        };
        let alone = line.chars().take(col).all(char::is_whitespace);
        match parse_label(text) {
            Ok(Some((name, captures))) => labels.push(Label {
                name,
                captures,
                position,
                alone,
            }),
            Ok(None) => {}
            Err(message) => errors.push(Error::source(file, position, message)),
        }
    }
    if errors.is_empty() {
        Ok(labels)
    } else {
        Err(errors)
    }
}

fn literal_spans(tokens: &TokenStream, out: &mut Vec<(Position, Position)>) {
    for tt in tokens.clone() {
        match tt {
            TokenTree::Group(g) => literal_spans(&g.stream(), out),
            TokenTree::Literal(l) => {
                let (s, e) = (l.span().start(), l.span().end());
                out.push((
                    Position {
                        line: s.line,
                        column: s.column,
                    },
                    Position {
                        line: e.line,
                        column: e.column,
                    },
                ));
            }
            _ => {}
        }
    }
}

/// The line comment of a line, if any: its 0-based char column and its text after `//`.
/// Doc comments (`///`, `//!`) and `//` inside string literals are not comments here.
fn comment_of<'l>(
    line: &'l str,
    line_no: usize,
    literals: &[(Position, Position)],
) -> Option<(usize, &'l str)> {
    let mut search = 0;
    while let Some(off) = line[search..].find("//") {
        let byte = search + off;
        let col = line[..byte].chars().count();
        let here = Position {
            line: line_no,
            column: col,
        };
        let in_literal = literals.iter().any(|(s, e)| *s <= here && here < *e);
        if !in_literal {
            let rest = &line[byte + 2..];
            if rest.starts_with('/') || rest.starts_with('!') {
                return None;
            }
            return Some((col, rest));
        }
        search = byte + 2;
    }
    None
}

type Parsed = (String, Vec<syn::Expr>);

/// Parses a comment's text; `Ok(None)` when it is not a label.
fn parse_label(text: &str) -> Result<Option<Parsed>, String> {
    let Some(rest) = text.trim_start().strip_prefix("ID:") else {
        return Ok(None);
    };
    let rest = rest.trim_start();
    let name: String = rest
        .chars()
        .take_while(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
        .collect();
    let starts_well = name
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_');
    if !starts_well {
        return Err(format!(
            "bad `// ID:` label: expected a name (letters, digits, `_`, `-`, `.`, starting with a letter or `_`), found `{}`",
            rest.trim_end()
        ));
    }
    let after = rest[name.len()..].trim_start();
    let mut captures = Vec::new();
    if let Some(list) = after.strip_prefix('[') {
        let Some(end) = matching_bracket(list) else {
            return Err(format!("`// ID: {name}`: unclosed `[` in the capture list"));
        };
        let inner = &list[..end];
        let parser = syn::punctuated::Punctuated::<syn::Expr, syn::Token![,]>::parse_terminated;
        let parsed = syn::parse::Parser::parse_str(parser, inner)
            .map_err(|e| format!("`// ID: {name}`: bad capture list `[{inner}]`: {e}"))?;
        captures.extend(parsed);
    }
    Ok(Some((name, captures)))
}

fn matching_bracket(s: &str) -> Option<usize> {
    let mut depth = 1usize;
    for (i, c) in s.char_indices() {
        match c {
            '[' => depth += 1,
            ']' => {
                depth -= 1;
                if depth == 0 {
                    return Some(i);
                }
            }
            _ => {}
        }
    }
    None
}

/// A label resolved to the construct it names.
#[derive(Clone, Debug)]
pub(crate) struct Attached {
    pub(crate) name: String,
    pub(crate) captures: Vec<syn::Expr>,
}

/// Attaches labels to constructs: a label names the first construct (by column, then by
/// [`Kind`]) that starts on its line, or, when the comment is alone on its line, the first one on
/// the next line. Every label must attach to exactly one construct.
pub(crate) fn attach(
    file: &Path,
    labels: Vec<Label>,
    constructs: &[(Position, Kind)],
) -> Result<BTreeMap<Position, Attached>, Vec<Error>> {
    let mut by_line: BTreeMap<usize, (Position, Kind)> = BTreeMap::new();
    for &(p, k) in constructs {
        let e = by_line.entry(p.line).or_insert((p, k));
        if (p.column, k) < (e.0.column, e.1) {
            *e = (p, k);
        }
    }
    let mut out: BTreeMap<Position, (Attached, Position)> = BTreeMap::new();
    let mut errors = Vec::new();
    for label in labels {
        let target = by_line
            .get(&label.position.line)
            .filter(|(p, _)| p.column < label.position.column)
            .or_else(|| {
                label
                    .alone
                    .then(|| by_line.get(&(label.position.line + 1)))
                    .flatten()
            });
        let Some(&(pos, _)) = target else {
            errors.push(Error::source(
                file,
                label.position,
                format!(
                    "label `{}` is not attached to anything: put `// ID:` on the line of an `if`, `while`, `for`, `return`, `?` or tail expression, or alone on the line above it",
                    label.name
                ),
            ));
            continue;
        };
        if let Some((prev, at)) = out.get(&pos) {
            errors.push(Error::source(
                file,
                label.position,
                format!(
                    "label `{}` names the same construct as label `{}` at line {}",
                    label.name, prev.name, at.line
                ),
            ));
            continue;
        }
        out.insert(
            pos,
            (
                Attached {
                    name: label.name,
                    captures: label.captures,
                },
                label.position,
            ),
        );
    }
    if errors.is_empty() {
        Ok(out.into_iter().map(|(k, (a, _))| (k, a)).collect())
    } else {
        Err(errors)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(src: &str) -> Vec<Label> {
        let tokens: TokenStream = src.parse().unwrap();
        scan(Path::new("x.rs"), src, &tokens).unwrap()
    }

    #[test]
    fn finds_trailing_and_standalone_labels() {
        let l = labels(
            "fn f() {\n    if x < 0 { // ID: col\n    }\n    // ID: loop [a, b.c] note\n    for i in 0..3 {}\n}\n",
        );
        assert_eq!(l.len(), 2);
        assert_eq!(l[0].name, "col");
        assert!(!l[0].alone);
        assert_eq!(
            l[0].position,
            Position {
                line: 2,
                column: 16
            }
        );
        assert_eq!(l[1].name, "loop");
        assert!(l[1].alone);
        assert_eq!(l[1].captures.len(), 2);
    }

    #[test]
    fn ignores_strings_and_doc_comments() {
        let l = labels("/// ID: doc\nfn f() { let s = \"// ID: no\"; }\n//! ID: inner\n");
        assert!(l.is_empty());
    }

    #[test]
    fn rejects_malformed_labels() {
        let src = "fn f() {} // ID: 3bad\n";
        let tokens: TokenStream = src.parse().unwrap();
        let e = scan(Path::new("x.rs"), src, &tokens).unwrap_err();
        assert_eq!(e.len(), 1);
        assert!(
            e[0].to_string()
                .starts_with("x.rs:1:11: bad `// ID:` label"),
            "{}",
            e[0]
        );
    }
}
