//! Which coordinates of theta a solver may change; the others stay at the start theta.
//!
//! Case studies optimise a part of theta at a time, for example the marble run's next platform
//! only, or the actions after the last meaningful event.

use super::SolveError;
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// The coordinates of theta a solver optimises.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Free {
    /// All coordinates.
    #[default]
    All,
    /// The coordinates in this range.
    Range(Range<usize>),
    /// These coordinates (any order; duplicates are ignored).
    Indices(Vec<usize>),
}

impl Free {
    /// The free coordinates of a `dim`-dimensional theta, sorted. Errors when one is out of range.
    pub fn resolve(&self, dim: usize) -> Result<Vec<usize>, SolveError> {
        let idx: Vec<usize> = match self {
            Free::All => (0..dim).collect(),
            Free::Range(r) => {
                if r.end > dim {
                    return Err(SolveError::Free(format!(
                        "range {r:?} exceeds dimension {dim}"
                    )));
                }
                r.clone().collect()
            }
            Free::Indices(v) => {
                let mut v = v.clone();
                v.sort_unstable();
                v.dedup();
                if let Some(&i) = v.iter().find(|&&i| i >= dim) {
                    return Err(SolveError::Free(format!(
                        "index {i} exceeds dimension {dim}"
                    )));
                }
                v
            }
        };
        Ok(idx)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolves_and_checks() {
        assert_eq!(Free::All.resolve(3).unwrap(), vec![0, 1, 2]);
        assert_eq!(Free::Range(1..3).resolve(3).unwrap(), vec![1, 2]);
        assert!(Free::Range(1..4).resolve(3).is_err());
        assert_eq!(Free::Indices(vec![2, 0, 2]).resolve(3).unwrap(), vec![0, 2]);
        assert!(Free::Indices(vec![3]).resolve(3).is_err());
    }
}
