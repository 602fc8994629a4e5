//! Checking a solver's input and preparing the start point.

use super::{Bounds, Free, SolveError};

/// A validated start: theta projected into the bounds, the free coordinates, the bounds.
pub(crate) struct Prepared {
    pub(crate) theta0: Vec<f64>,
    pub(crate) free: Vec<usize>,
    pub(crate) bounds: Bounds,
}

/// Validates `start` against `bounds` (unbounded when `None`) and resolves `free`.
pub(crate) fn prepare(
    start: &[f64],
    bounds: Option<&Bounds>,
    free: &Free,
) -> Result<Prepared, SolveError> {
    if start.is_empty() {
        return Err(SolveError::Start("theta is empty".into()));
    }
    if let Some(i) = start.iter().position(|x| !x.is_finite()) {
        return Err(SolveError::Start(format!("coordinate {i} is {}", start[i])));
    }
    let bounds = match bounds {
        Some(b) if b.dim() != start.len() => {
            return Err(SolveError::Bounds(format!(
                "bounds have {} coordinates, theta has {}",
                b.dim(),
                start.len()
            )));
        }
        Some(b) => b.clone(),
        None => Bounds::unbounded(start.len()),
    };
    let mut theta0 = start.to_vec();
    bounds.project(&mut theta0);
    let free = free.resolve(start.len())?;
    Ok(Prepared {
        theta0,
        free,
        bounds,
    })
}
