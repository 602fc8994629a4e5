//! The simulator's scalar type.
//!
//! Simulators that want gradients are generic over their scalar, so the same code runs on `f64`
//! and on an automatic-differentiation type (for example num-dual's dual numbers). Robustness
//! values and captured numbers on the tape use that same type, so a predicate evaluated on a trace
//! of dual numbers yields a gradient with respect to theta.

use nalgebra::RealField;

/// A real scalar the tape can hold: any `nalgebra::RealField` that can cross threads.
///
/// Blanket-implemented; the two provided methods convert to and from `f64` without the
/// ambiguity of nalgebra's `SupersetOf` methods.
pub trait Scalar: RealField + Send + Sync {
    /// Lifts a constant into the scalar type (zero derivative for AD types).
    #[inline]
    fn constant(x: f64) -> Self {
        nalgebra::convert(x)
    }

    /// The real part, as `f64` (the value of an AD type without its derivative).
    #[inline]
    fn value(&self) -> f64 {
        nalgebra::convert_ref_unchecked::<Self, f64>(self)
    }
}

impl<T: RealField + Send + Sync> Scalar for T {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f64_round_trips() {
        assert_eq!(<f64 as Scalar>::constant(2.5), 2.5);
        assert_eq!(Scalar::value(&-1.25f64), -1.25);
    }

    #[test]
    fn f32_converts() {
        assert_eq!(<f32 as Scalar>::constant(0.5), 0.5f32);
        assert_eq!(Scalar::value(&0.5f32), 0.5);
    }
}
