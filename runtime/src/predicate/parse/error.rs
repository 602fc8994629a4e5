//! [`ParseError`]: where the text is wrong, what was expected and what was found.

use std::fmt;

/// A malformed predicate text: where, what was expected there, and what was found.
///
/// One pointer wide (the details are boxed), so that results carrying it stay small.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseError(Box<Details>);

#[derive(Clone, Debug, PartialEq, Eq)]
struct Details {
    offset: usize,
    line: usize,
    column: usize,
    expected: String,
    found: String,
    hint: Option<String>,
    /// The erroneous line (or the part of it around the error), and the caret's position in it.
    snippet: String,
    caret: usize,
}

impl ParseError {
    pub(super) fn new(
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
        let column = src[line_start..offset].chars().count() + 1;
        // At most SHOWN_BEFORE characters before the error and SHOWN_AFTER after it.
        const SHOWN_BEFORE: usize = 60;
        const SHOWN_AFTER: usize = 40;
        let line: Vec<char> = src[line_start..line_end].chars().collect();
        let from = (column - 1).saturating_sub(SHOWN_BEFORE);
        let to = (column - 1 + SHOWN_AFTER).min(line.len());
        let mut snippet: String = line[from..to].iter().collect();
        let mut caret = column - 1 - from;
        if from > 0 {
            snippet.insert_str(0, "...");
            caret += 3;
        }
        if to < line.len() {
            snippet.push_str("...");
        }
        ParseError(Box::new(Details {
            offset,
            line: before.matches('\n').count() + 1,
            column,
            expected: expected.into(),
            found: found.into(),
            hint: None,
            snippet,
            caret,
        }))
    }

    pub(super) fn hint(mut self, hint: impl Into<String>) -> Self {
        self.0.hint = Some(hint.into());
        self
    }

    /// Byte offset of the error in the text.
    pub fn offset(&self) -> usize {
        self.0.offset
    }

    /// Line of the error, from 1.
    pub fn line(&self) -> usize {
        self.0.line
    }

    /// Column of the error (in characters), from 1.
    pub fn column(&self) -> usize {
        self.0.column
    }

    /// What the parser expected at that position.
    pub fn expected(&self) -> &str {
        &self.0.expected
    }

    /// What it found instead.
    pub fn found(&self) -> &str {
        &self.0.found
    }
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let d = &self.0;
        write!(
            f,
            "{}:{}: expected {}, found {}",
            d.line, d.column, d.expected, d.found
        )?;
        if let Some(h) = &d.hint {
            write!(f, " ({h})")?;
        }
        write!(f, "\n  | {}\n  | {}^", d.snippet, " ".repeat(d.caret))
    }
}

impl std::error::Error for ParseError {}
