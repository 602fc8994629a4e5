//! Errors for input a solver cannot work with.

use std::fmt;

/// Input a solver cannot work with: reported before any simulator call.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SolveError {
    /// The start theta is empty, has the wrong length or holds a non-finite number.
    Start(String),
    /// The bounds are not intervals, or do not match theta.
    Bounds(String),
    /// The free coordinates do not fit theta.
    Free(String),
    /// An option is out of range (step size, population, learning rate, ...).
    Options(String),
}

impl fmt::Display for SolveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SolveError::Start(m) => write!(f, "invalid start theta: {m}"),
            SolveError::Bounds(m) => write!(f, "invalid bounds: {m}"),
            SolveError::Free(m) => write!(f, "invalid free coordinates: {m}"),
            SolveError::Options(m) => write!(f, "invalid solver options: {m}"),
        }
    }
}

impl std::error::Error for SolveError {}
