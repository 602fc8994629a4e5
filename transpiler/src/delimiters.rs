//! A better message than the lexer's for the most common parse error: an unclosed or mismatched
//! delimiter. syn reports those at the end of the file ("cannot parse string into token
//! stream"); this scanner finds the delimiter at fault, skipping comments and literals.

use crate::error::Position;

/// The position and description of the first delimiter problem in `src`, if any.
pub(crate) fn find_problem(src: &str) -> Option<(Position, String)> {
    let chars: Vec<char> = src.chars().collect();
    let mut stack: Vec<(char, Position)> = Vec::new();
    let (mut i, mut line, mut col) = (0usize, 1usize, 1usize);
    let advance = |i: &mut usize, line: &mut usize, col: &mut usize, n: usize| {
        for _ in 0..n {
            if *i < chars.len() {
                if chars[*i] == '\n' {
                    *line += 1;
                    *col = 1;
                } else {
                    *col += 1;
                }
                *i += 1;
            }
        }
    };
    while i < chars.len() {
        let c = chars[i];
        let next = chars.get(i + 1).copied();
        let here = Position { line, column: col };
        match c {
            '/' if next == Some('/') => {
                while i < chars.len() && chars[i] != '\n' {
                    advance(&mut i, &mut line, &mut col, 1);
                }
            }
            '/' if next == Some('*') => {
                let mut depth = 0usize;
                loop {
                    if i >= chars.len() {
                        return Some((here, "unterminated block comment".to_string()));
                    }
                    if chars[i] == '/' && chars.get(i + 1) == Some(&'*') {
                        depth += 1;
                        advance(&mut i, &mut line, &mut col, 2);
                    } else if chars[i] == '*' && chars.get(i + 1) == Some(&'/') {
                        depth -= 1;
                        advance(&mut i, &mut line, &mut col, 2);
                        if depth == 0 {
                            break;
                        }
                    } else {
                        advance(&mut i, &mut line, &mut col, 1);
                    }
                }
            }
            'r' | 'b' | 'c' if is_raw_string_start(&chars, i) => {
                // r"..", r#".."#, br#".."#, cr".."
                let mut j = i;
                while chars[j] != 'r' {
                    j += 1;
                }
                j += 1;
                let mut hashes = 0;
                while chars.get(j) == Some(&'#') {
                    hashes += 1;
                    j += 1;
                }
                let n = j + 1 - i;
                advance(&mut i, &mut line, &mut col, n);
                loop {
                    if i >= chars.len() {
                        return Some((here, "unterminated raw string".to_string()));
                    }
                    if chars[i] == '"' && (1..=hashes).all(|k| chars.get(i + k) == Some(&'#')) {
                        advance(&mut i, &mut line, &mut col, 1 + hashes);
                        break;
                    }
                    advance(&mut i, &mut line, &mut col, 1);
                }
            }
            '"' => {
                advance(&mut i, &mut line, &mut col, 1);
                loop {
                    if i >= chars.len() {
                        return Some((here, "unterminated string literal".to_string()));
                    }
                    match chars[i] {
                        '\\' => advance(&mut i, &mut line, &mut col, 2),
                        '"' => {
                            advance(&mut i, &mut line, &mut col, 1);
                            break;
                        }
                        _ => advance(&mut i, &mut line, &mut col, 1),
                    }
                }
            }
            '\'' => {
                // a char literal ('x', '\n', '\u{..}') or a lifetime ('a)
                let close = if next == Some('\\') {
                    (i + 2..chars.len().min(i + 12)).find(|&k| chars[k] == '\'')
                } else if chars.get(i + 2) == Some(&'\'') {
                    Some(i + 2)
                } else {
                    None
                };
                let n = close.map(|k| k + 1 - i).unwrap_or(1);
                advance(&mut i, &mut line, &mut col, n);
            }
            '(' | '[' | '{' => {
                stack.push((c, here));
                advance(&mut i, &mut line, &mut col, 1);
            }
            ')' | ']' | '}' => {
                let open = match c {
                    ')' => '(',
                    ']' => '[',
                    _ => '{',
                };
                match stack.pop() {
                    Some((o, _)) if o == open => {}
                    Some((o, at)) => {
                        return Some((
                            here,
                            format!(
                                "mismatched closing delimiter `{c}`: the `{o}` opened at line {}, column {} is still open",
                                at.line, at.column
                            ),
                        ));
                    }
                    None => return Some((here, format!("unexpected closing delimiter `{c}`"))),
                }
                advance(&mut i, &mut line, &mut col, 1);
            }
            _ => advance(&mut i, &mut line, &mut col, 1),
        }
    }
    stack
        .pop()
        .map(|(o, at)| (at, format!("unclosed delimiter `{o}`")))
}

fn is_raw_string_start(chars: &[char], i: usize) -> bool {
    if i > 0 && (chars[i - 1].is_alphanumeric() || chars[i - 1] == '_') {
        return false;
    }
    let mut j = i;
    if matches!(chars[j], 'b' | 'c') {
        j += 1;
    }
    if chars.get(j) != Some(&'r') {
        return false;
    }
    j += 1;
    while chars.get(j) == Some(&'#') {
        j += 1;
    }
    chars.get(j) == Some(&'"')
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(src: &str) -> Option<(usize, usize, String)> {
        find_problem(src).map(|(p, m)| (p.line, p.column, m))
    }

    #[test]
    fn finds_unclosed_and_mismatched_delimiters() {
        assert_eq!(at("fn f() {\n    let x = (1.0;\n}\n").unwrap().0, 3);
        assert_eq!(at("fn f() {\n    g(\n").unwrap().0, 2);
        let (l, c, m) = at("fn f() {\n    let x = (1.0;\n    x\n}\n").unwrap();
        assert_eq!((l, c), (4, 1), "{m}");
        assert!(m.contains("opened at line 2, column 13"), "{m}");
        assert_eq!(at("fn f() { g(); }"), None);
        assert_eq!(
            at("fn f() { let s = \"(\"; let c = '('; let r = r#\"{\"#; } // (\n/* ( */"),
            None
        );
        assert_eq!(at("fn f<'a>(x: &'a str) -> char { '{' }"), None);
        assert_eq!(
            at("fn f() { } }").unwrap().2,
            "unexpected closing delimiter `}`"
        );
    }
}
