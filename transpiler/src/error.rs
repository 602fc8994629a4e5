//! Errors with a source position: file, line and column, as compilers print them.

use std::fmt;
use std::path::{Path, PathBuf};

/// A position in a source file: 1-based line and column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Position {
    /// 1-based line.
    pub line: usize,
    /// 1-based column (in characters).
    pub column: usize,
}

impl Position {
    /// The start of a token, from proc-macro2's span locations (whose columns are 0-based).
    pub fn of(span: proc_macro2::Span) -> Position {
        let lc = span.start();
        Position {
            line: lc.line,
            column: lc.column + 1,
        }
    }

    /// The end of a span (the position just past its last character).
    pub fn end_of(span: proc_macro2::Span) -> Position {
        let lc = span.end();
        Position {
            line: lc.line,
            column: lc.column + 1,
        }
    }
}

/// Everything that can go wrong while transpiling.
#[derive(Debug)]
pub enum Error {
    /// A problem in the input source (parse error, bad `// ID:` label, ...).
    Source {
        /// The file, as given to the transpiler.
        file: PathBuf,
        /// Where in the file.
        position: Position,
        /// What is wrong.
        message: String,
    },
    /// A problem with the input crate's manifest.
    Manifest {
        /// The manifest file.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A file-system problem.
    Io {
        /// The path involved.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// Several errors (all the problems of one run, so a user fixes them in one go).
    Many(Vec<Error>),
}

impl Error {
    pub(crate) fn source(file: &Path, position: Position, message: impl Into<String>) -> Error {
        Error::Source {
            file: file.to_path_buf(),
            position,
            message: message.into(),
        }
    }

    pub(crate) fn io(path: &Path, source: std::io::Error) -> Error {
        Error::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    pub(crate) fn from_syn(file: &Path, e: &syn::Error) -> Error {
        Error::source(file, Position::of(e.span()), e.to_string())
    }

    /// Joins errors: none is `Ok`, one is itself, more are [`Error::Many`].
    pub(crate) fn collect(mut errors: Vec<Error>) -> Result<(), Error> {
        match errors.len() {
            0 => Ok(()),
            1 => Err(errors.remove(0)),
            _ => Err(Error::Many(errors)),
        }
    }

    /// The individual errors (one, or each of [`Error::Many`]).
    pub fn iter(&self) -> Box<dyn Iterator<Item = &Error> + '_> {
        match self {
            Error::Many(v) => Box::new(v.iter().flat_map(|e| e.iter())),
            e => Box::new(std::iter::once(e)),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Source {
                file,
                position,
                message,
            } => write!(
                f,
                "{}:{}:{}: {message}",
                file.display(),
                position.line,
                position.column
            ),
            Error::Manifest { file, message } => write!(f, "{}: {message}", file.display()),
            Error::Io { path, source } => write!(f, "{}: {source}", path.display()),
            Error::Many(v) => {
                for (i, e) in v.iter().enumerate() {
                    if i > 0 {
                        writeln!(f)?;
                    }
                    write!(f, "{e}")?;
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}
