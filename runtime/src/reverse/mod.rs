//! Reverse-mode automatic differentiation: [`Rev`], a 16-byte `Copy` real that records the
//! operations depending on an input onto a per-thread tape, and [`gradient`], one forward run
//! and one backward sweep for the whole gradient.
//!
//! Why our own type and not a crate: measured on the marble maze (400 free thrusts, one thread,
//! `cargo bench --bench solve -- gradient`; numbers in BENCHMARKS.md), one gradient through the
//! traced simulator and the predicate costs about 13 plain runs with this type, against about 45
//! with echidna 0.15's `Reverse<f64>` (which records operations on constants too) and 400 to
//! 3000 with num-dual's chunked forward mode. `ad_trait` implements the traits of an older
//! nalgebra. The type implements nalgebra 0.35's `RealField`, so simulators generic over
//! `S: RealField + Copy` take it unchanged, and so do the tape, the captures and the predicates.
//!
//! # Rules
//! - A value is either a constant (made by `Rev::constant`, `nalgebra::convert`, `S::zero()`,
//!   ...) or recorded (an input of the open recording, or the result of an operation on one).
//!   Operations on constants only give constants and never touch the tape, so they are as cheap
//!   as `f64` ones and are allowed anywhere.
//! - Recorded values live as long as their recording: an operation on a recorded value after
//!   its recording ended, or inside another one, panics with a message saying so. Reading a
//!   value (`Scalar::value`, comparisons, `Display`) is always allowed.
//! - One recording per thread at a time ([`gradient`] opens it and closes it, also when the
//!   function panics).
//! - `min`, `max`, `clamp`, `abs` and comparisons select one operand as it is (its derivative
//!   is that operand's), as num-dual does; `floor`, `ceil`, `round`, `trunc` and `signum` are
//!   constants (zero derivative).

mod ops;
mod real;
mod tape;

pub use tape::recording;

use tape::Recording;

/// A real number for reverse-mode automatic differentiation: its value, and where on this
/// thread's tape the operation that made it is (nowhere, for a constant).
#[derive(Clone, Copy)]
pub struct Rev {
    value: f64,
    /// Tape entry of the operation that made it (meaningless for a constant).
    index: u32,
    /// The recording it belongs to; 0 for a constant.
    generation: u32,
}

impl Rev {
    /// A constant (zero derivative with respect to every input).
    #[inline(always)]
    pub const fn constant(value: f64) -> Rev {
        Rev {
            value,
            index: 0,
            generation: 0,
        }
    }

    /// The value (without its derivative).
    #[inline(always)]
    pub const fn value(self) -> f64 {
        self.value
    }

    /// True for a constant, false for a value that depends on an input of a recording.
    #[inline(always)]
    pub const fn is_constant(self) -> bool {
        self.generation == 0
    }

    /// `f(self)` with derivative `d`: a constant when `self` is one.
    #[inline(always)]
    pub(crate) fn map(self, value: f64, d: f64) -> Rev {
        if self.generation == 0 {
            Rev::constant(value)
        } else {
            tape::with(self.generation, |t| t.unary(self, value, d))
        }
    }

    /// `f(self, other)` with partials `dx`, `dy`: a constant when both are.
    #[inline(always)]
    pub(crate) fn zip(self, other: Rev, value: f64, dx: f64, dy: f64) -> Rev {
        if (self.generation | other.generation) == 0 {
            Rev::constant(value)
        } else if other.generation == 0 {
            tape::with(self.generation, |t| t.unary(self, value, dx))
        } else if self.generation == 0 {
            tape::with(other.generation, |t| t.unary(other, value, dy))
        } else {
            tape::with(self.generation, |t| t.binary(self, other, value, dx, dy))
        }
    }
}

/// The value of `f` at `x` and its gradient with respect to the coordinates `free` of `x` (the
/// others are constants), by one recorded run of `f` and one backward sweep.
///
/// Also returns the number of tape entries the run recorded. A panic in `f` propagates after
/// the recording is closed.
///
/// ```
/// use pylic::reverse::{Rev, gradient};
/// let (y, g, _) = gradient(&[3.0, 2.0], &[0, 1], |x: &[Rev]| x[0] * x[0] * x[1]);
/// assert_eq!(y, 18.0);
/// assert_eq!(g, vec![12.0, 9.0]);
/// ```
///
/// # Panics
/// When a recording is already open on this thread, or `f` panics.
pub fn gradient(
    x: &[f64],
    free: &[usize],
    f: impl FnOnce(&[Rev]) -> Rev,
) -> (f64, Vec<f64>, usize) {
    let free_values: Vec<f64> = free.iter().map(|&i| x[i]).collect();
    let (mut recording, inputs) = Recording::open(&free_values);
    let mut args: Vec<Rev> = x.iter().map(|&v| Rev::constant(v)).collect();
    for (k, &i) in free.iter().enumerate() {
        args[i] = inputs[k];
    }
    let y = f(&args);
    let entries = recording.len();
    let grad = recording.adjoints(y, free.len());
    (y.value, grad, entries)
}

#[cfg(test)]
mod tests;
