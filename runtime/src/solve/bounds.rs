//! Box bounds on theta (the actions' limits), and the two ways the solvers respect them.
//!
//! - **Gradient ascent projects**: after every step each coordinate is clipped into
//!   `[lower, upper]` (projected gradient ascent).
//! - **CMA-ES searches an unbounded space and mirrors it into the box** (the `cmaes` crate has no
//!   bounds). A coordinate bounded on both sides is searched in normalised units
//!   `u = (x - lower) / (upper - lower)`, and a sample `u` is mapped back by reflection at the
//!   faces, `x = lower + (upper - lower) * tri(u)` with `tri` the period-2 triangle wave
//!   (`tri(u) = u` on `[0, 1]`). The map is continuous, the identity inside the box, and every
//!   sample lands inside, so the simulator is never called outside its bounds. Because of the
//!   normalisation CMA-ES's step size is a fraction of each coordinate's range. A coordinate
//!   bounded on one side only is reflected at that face (in its own units); an unbounded one is
//!   passed through.

use super::SolveError;

/// Per-coordinate lower and upper bounds; infinite values mean "unbounded on that side".
#[derive(Clone, Debug, PartialEq)]
pub struct Bounds {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl Bounds {
    /// Bounds from per-coordinate limits. Errors when the lengths differ, a limit is NaN, or
    /// `lower > upper` somewhere.
    pub fn new(lower: Vec<f64>, upper: Vec<f64>) -> Result<Bounds, SolveError> {
        if lower.len() != upper.len() {
            return Err(SolveError::Bounds(format!(
                "{} lower bounds but {} upper bounds",
                lower.len(),
                upper.len()
            )));
        }
        for (i, (l, u)) in lower.iter().zip(&upper).enumerate() {
            if l.is_nan() || u.is_nan() || l > u {
                return Err(SolveError::Bounds(format!(
                    "coordinate {i}: [{l}, {u}] is not an interval"
                )));
            }
        }
        Ok(Bounds { lower, upper })
    }

    /// The same interval `[lo, hi]` for all `dim` coordinates.
    pub fn uniform(dim: usize, lo: f64, hi: f64) -> Result<Bounds, SolveError> {
        Bounds::new(vec![lo; dim], vec![hi; dim])
    }

    /// No bounds on `dim` coordinates.
    pub fn unbounded(dim: usize) -> Bounds {
        Bounds {
            lower: vec![f64::NEG_INFINITY; dim],
            upper: vec![f64::INFINITY; dim],
        }
    }

    /// Number of coordinates.
    pub fn dim(&self) -> usize {
        self.lower.len()
    }

    /// The lower bounds.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// The upper bounds.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }

    /// Clips every coordinate of `theta` into its interval (coordinates beyond `dim` are left
    /// alone).
    pub fn project(&self, theta: &mut [f64]) {
        for (i, x) in theta.iter_mut().enumerate().take(self.dim()) {
            *x = self.clip(i, *x);
        }
    }

    /// True when every coordinate lies inside its interval.
    pub fn contains(&self, theta: &[f64]) -> bool {
        theta.len() == self.dim()
            && theta
                .iter()
                .enumerate()
                .all(|(i, x)| *x >= self.lower[i] && *x <= self.upper[i])
    }

    fn clip(&self, i: usize, x: f64) -> f64 {
        x.max(self.lower[i]).min(self.upper[i])
    }

    /// Coordinate `i` of a point in the box, in CMA-ES's search units (see the module docs).
    pub(crate) fn box_to_search(&self, i: usize, x: f64) -> f64 {
        let (lo, hi) = (self.lower[i], self.upper[i]);
        let x = self.clip(i, x);
        match (lo.is_finite(), hi.is_finite()) {
            (true, true) if hi > lo => (x - lo) / (hi - lo),
            (true, true) => 0.0,
            _ => x,
        }
    }

    /// Maps coordinate `i` of a CMA-ES sample into the box by reflection (see the module docs).
    pub(crate) fn search_to_box(&self, i: usize, u: f64) -> f64 {
        let (lo, hi) = (self.lower[i], self.upper[i]);
        if !u.is_finite() {
            // A diverged search distribution: stay inside the box.
            return if lo.is_finite() {
                lo
            } else if hi.is_finite() {
                hi
            } else {
                0.0
            };
        }
        let x = match (lo.is_finite(), hi.is_finite()) {
            (true, true) => {
                let r = u.rem_euclid(2.0);
                let t = if r <= 1.0 { r } else { 2.0 - r };
                lo + (hi - lo) * t
            }
            (true, false) if u < lo => 2.0 * lo - u,
            (false, true) if u > hi => 2.0 * hi - u,
            _ => u,
        };
        self.clip(i, x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_intervals() {
        assert!(Bounds::new(vec![0.0], vec![1.0, 2.0]).is_err());
        assert!(Bounds::new(vec![1.0], vec![0.0]).is_err());
        assert!(Bounds::new(vec![f64::NAN], vec![0.0]).is_err());
    }

    #[test]
    fn search_map_is_identity_inside_and_reflects_outside() {
        let b = Bounds::new(
            vec![-1.0, 0.0, f64::NEG_INFINITY, -2.0],
            vec![1.0, f64::INFINITY, 3.0, -2.0],
        )
        .unwrap();
        for x in [-1.0, -0.3, 0.0, 0.7, 1.0] {
            let u = b.box_to_search(0, x);
            assert!((b.search_to_box(0, u) - x).abs() < 1e-12);
        }
        // reflection at the faces, periodic
        assert!((b.search_to_box(0, 1.25) - 0.5).abs() < 1e-12);
        assert!((b.search_to_box(0, -0.25) - -0.5).abs() < 1e-12);
        assert!((b.search_to_box(0, 2.25) - -0.5).abs() < 1e-12);
        assert_eq!(b.search_to_box(1, -3.0), 3.0);
        assert_eq!(b.search_to_box(2, 4.0), 2.0);
        assert_eq!(b.search_to_box(3, 17.0), -2.0);
        assert_eq!(b.search_to_box(0, f64::NAN), -1.0);
        for u in [-1e9, -3.3, 0.1, 5.5, 1e12] {
            let x = b.search_to_box(0, u);
            assert!((-1.0..=1.0).contains(&x));
        }
    }

    #[test]
    fn projection_clips() {
        let b = Bounds::uniform(2, -1.0, 1.0).unwrap();
        let mut t = [3.0, -0.5];
        b.project(&mut t);
        assert_eq!(t, [1.0, -0.5]);
        assert!(b.contains(&t));
    }
}
