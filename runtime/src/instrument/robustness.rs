//! Robustness of `if` conditions: Figure 6's boolean rules, as called by instrumented code.
//!
//! A condition is evaluated into a [`Cond`]: the original boolean (the branch is always taken on
//! it) and its robustness. The rule table, which the transpiler's documentation repeats:
//!
//! | condition   | robustness                         | when the operands tie (`a == b`) |
//! |-------------|------------------------------------|----------------------------------|
//! | `a < b`     | `b - a`                            | `-TIE_MARGIN`                    |
//! | `a <= b`    | `b - a`                            | `+TIE_MARGIN`                    |
//! | `a > b`     | `a - b`                            | `-TIE_MARGIN`                    |
//! | `a >= b`    | `a - b`                            | `+TIE_MARGIN`                    |
//! | `a == b`    | `-abs(a - b)`                      | `+TIE_MARGIN`                    |
//! | `a != b`    | `abs(a - b)`                       | `-TIE_MARGIN`                    |
//! | `p && q`    | `min(p, q)`; `p` if `q` was skipped |                                 |
//! | `p \|\| q`  | `max(p, q)`; `p` if `q` was skipped |                                 |
//! | `!p`        | `-p`                               |                                  |
//! | other `bool`| `+BOOL_MAGNITUDE` or `-BOOL_MAGNITUDE` |                              |
//!
//! Operands are compared in their own type: real types (`nalgebra::RealField`: f32, f64, dual
//! numbers) keep their type, so a robustness of dual numbers carries the derivative; primitive
//! integers are compared as `f64`; any other `PartialOrd`/`PartialEq` type (strings, enums)
//! gives a fixed magnitude of the right sign. At a tie the margin is added to the difference
//! (keeping its derivative), so that every atom's robustness is non-zero and its sign agrees with
//! the original boolean; `min`, `max` and negation then preserve that agreement for the whole
//! condition. When rounding makes an integer difference disagree with the boolean (huge values),
//! the margin of the right sign replaces it. NaN operands give NaN, which no predicate counts as
//! satisfied.

use crate::trace::tape::{ErasedReal, Held, with_tape};
use nalgebra::RealField;

/// Robustness magnitude at ties of the operands, with the sign of the comparison's outcome.
pub const TIE_MARGIN: f64 = 1e-9;

/// Robustness magnitude of a boolean condition that is not a numeric comparison.
pub const BOOL_MAGNITUDE: f64 = 1.0;

/// A condition's outcome and robustness, as built by instrumented code.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cond {
    taken: bool,
    value: f64,
    held: Held,
}

impl Cond {
    /// A condition that is not a numeric comparison: robustness `±BOOL_MAGNITUDE`.
    #[inline]
    pub fn from_bool(taken: bool) -> Cond {
        let value = if taken {
            BOOL_MAGNITUDE
        } else {
            -BOOL_MAGNITUDE
        };
        Cond {
            taken,
            value,
            held: Held::Const(value),
        }
    }

    /// The original boolean: whether the branch is taken.
    #[inline]
    pub fn taken(&self) -> bool {
        self.taken
    }

    /// The robustness as `f64` (the real part for AD scalars).
    #[inline]
    pub fn robustness(&self) -> f64 {
        self.value
    }

    pub(crate) fn held(&self) -> Held {
        self.held
    }

    /// RBSTAND: `min` of the two robustness values; the conjunction of the outcomes.
    #[inline]
    pub fn and(self, rhs: Cond) -> Cond {
        let taken = self.taken && rhs.taken;
        // `min` by value; NaN wins so that it is never silently dropped.
        let pick_rhs = rhs.value.is_nan() || (!self.value.is_nan() && rhs.value < self.value);
        let chosen = if pick_rhs { rhs } else { self };
        Cond { taken, ..chosen }
    }

    /// RBSTOR: `max` of the two robustness values; the disjunction of the outcomes.
    #[inline]
    pub fn or(self, rhs: Cond) -> Cond {
        let taken = self.taken || rhs.taken;
        let pick_rhs = rhs.value.is_nan() || (!self.value.is_nan() && rhs.value > self.value);
        let chosen = if pick_rhs { rhs } else { self };
        Cond { taken, ..chosen }
    }

    /// RBSTNOT: negated robustness, negated outcome.
    #[inline]
    #[allow(clippy::should_implement_trait)]
    pub fn not(self) -> Cond {
        let held = match self.held {
            Held::Const(c) => Held::Const(-c),
            Held::Slot { slot, negated } => Held::Slot {
                slot,
                negated: !negated,
            },
        };
        Cond {
            taken: !self.taken,
            value: -self.value,
            held,
        }
    }
}

/// How an atom's raw difference is adjusted so that its sign agrees with the outcome.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Adjust {
    Keep,
    AddMargin(f64),
    Replace(f64),
}

#[inline]
fn adjustment(taken: bool, v: f64) -> Adjust {
    let want = if taken { TIE_MARGIN } else { -TIE_MARGIN };
    if v.is_nan() || ((v > 0.0) == taken && v != 0.0) {
        Adjust::Keep
    } else if v == 0.0 {
        Adjust::AddMargin(want)
    } else {
        Adjust::Replace(want)
    }
}

/// An atom whose robustness is an `f64` (integer comparisons).
#[inline]
pub(crate) fn atom_f64(taken: bool, v: f64) -> Cond {
    let value = match adjustment(taken, v) {
        Adjust::Keep => v,
        Adjust::AddMargin(m) => v + m,
        Adjust::Replace(m) => m,
    };
    Cond {
        taken,
        value,
        held: Held::Const(value),
    }
}

/// An atom whose robustness is a real of the instrumented code's type `T`, kept on the tape in
/// the tape's scalar type when `T` is that type.
#[inline]
pub(crate) fn atom_real<T: RealField>(taken: bool, d: T) -> Cond {
    let v = nalgebra::convert_ref_unchecked::<T, f64>(&d);
    let (d, value) = match adjustment(taken, v) {
        Adjust::Keep => (d, v),
        Adjust::AddMargin(m) => (d + nalgebra::convert::<f64, T>(m), v + m),
        Adjust::Replace(m) => (nalgebra::convert::<f64, T>(m), m),
    };
    let held = with_tape(|t| t.push_atom(ErasedReal::new(&d), value))
        .map(|slot| Held::Slot {
            slot,
            negated: false,
        })
        .unwrap_or(Held::Const(value));
    Cond { taken, value, held }
}

/// The operands of a comparison, for the autoref-specialised robustness methods.
#[doc(hidden)]
pub struct Cmp<'a, L: ?Sized, R: ?Sized>(pub &'a L, pub &'a R);

macro_rules! comparison_methods {
    (|$l:ident, $r:ident| $diff:expr, |$dl:ident, $dr:ident| $abs:expr, $atom:path) => {
        #[inline]
        fn lt(&self, taken: bool) -> Cond {
            let ($l, $r) = (self.1, self.0);
            $atom(taken, $diff)
        }
        #[inline]
        fn le(&self, taken: bool) -> Cond {
            let ($l, $r) = (self.1, self.0);
            $atom(taken, $diff)
        }
        #[inline]
        fn gt(&self, taken: bool) -> Cond {
            let ($l, $r) = (self.0, self.1);
            $atom(taken, $diff)
        }
        #[inline]
        fn ge(&self, taken: bool) -> Cond {
            let ($l, $r) = (self.0, self.1);
            $atom(taken, $diff)
        }
        #[inline]
        fn eq(&self, taken: bool) -> Cond {
            let ($dl, $dr) = (self.0, self.1);
            let a = $abs;
            $atom(taken, -a)
        }
        #[inline]
        fn ne(&self, taken: bool) -> Cond {
            let ($dl, $dr) = (self.0, self.1);
            $atom(taken, $abs)
        }
    };
}

/// Highest priority: both operands of one real type.
#[doc(hidden)]
pub trait ViaReal {
    fn lt(&self, taken: bool) -> Cond;
    fn le(&self, taken: bool) -> Cond;
    fn gt(&self, taken: bool) -> Cond;
    fn ge(&self, taken: bool) -> Cond;
    fn eq(&self, taken: bool) -> Cond;
    fn ne(&self, taken: bool) -> Cond;
}

impl<T: RealField> ViaReal for &&&&Cmp<'_, T, T> {
    comparison_methods!(
        |l, r| l.clone() - r.clone(),
        |a, b| (a.clone() - b.clone()).abs(),
        atom_real
    );
}

/// Second priority: references to one real type.
#[doc(hidden)]
pub trait ViaRealRef {
    fn lt(&self, taken: bool) -> Cond;
    fn le(&self, taken: bool) -> Cond;
    fn gt(&self, taken: bool) -> Cond;
    fn ge(&self, taken: bool) -> Cond;
    fn eq(&self, taken: bool) -> Cond;
    fn ne(&self, taken: bool) -> Cond;
}

impl<T: RealField> ViaRealRef for &&&Cmp<'_, &T, &T> {
    comparison_methods!(
        |l, r| (*l).clone() - (*r).clone(),
        |a, b| ((*a).clone() - (*b).clone()).abs(),
        atom_real
    );
}

/// Third priority: primitive integers (and references to them), compared as `f64`.
#[doc(hidden)]
pub trait ViaInt {
    fn lt(&self, taken: bool) -> Cond;
    fn le(&self, taken: bool) -> Cond;
    fn gt(&self, taken: bool) -> Cond;
    fn ge(&self, taken: bool) -> Cond;
    fn eq(&self, taken: bool) -> Cond;
    fn ne(&self, taken: bool) -> Cond;
}

macro_rules! int_impls {
    ($($t:ty),*) => {$(
        impl ViaInt for &&Cmp<'_, $t, $t> {
            comparison_methods!(
                |l, r| *l as f64 - *r as f64,
                |a, b| (*a as f64 - *b as f64).abs(),
                atom_f64
            );
        }
        impl ViaInt for &&Cmp<'_, &$t, &$t> {
            comparison_methods!(
                |l, r| **l as f64 - **r as f64,
                |a, b| (**a as f64 - **b as f64).abs(),
                atom_f64
            );
        }
    )*};
}
int_impls!(
    i8, i16, i32, i64, i128, isize, u8, u16, u32, u64, u128, usize
);

/// Lowest priority: any other operand types; robustness of fixed magnitude.
#[doc(hidden)]
pub trait ViaAny {
    fn lt(&self, taken: bool) -> Cond;
    fn le(&self, taken: bool) -> Cond;
    fn gt(&self, taken: bool) -> Cond;
    fn ge(&self, taken: bool) -> Cond;
    fn eq(&self, taken: bool) -> Cond;
    fn ne(&self, taken: bool) -> Cond;
}

impl<L: ?Sized, R: ?Sized> ViaAny for &Cmp<'_, L, R> {
    fn lt(&self, taken: bool) -> Cond {
        Cond::from_bool(taken)
    }
    fn le(&self, taken: bool) -> Cond {
        Cond::from_bool(taken)
    }
    fn gt(&self, taken: bool) -> Cond {
        Cond::from_bool(taken)
    }
    fn ge(&self, taken: bool) -> Cond {
        Cond::from_bool(taken)
    }
    fn eq(&self, taken: bool) -> Cond {
        Cond::from_bool(taken)
    }
    fn ne(&self, taken: bool) -> Cond {
        Cond::from_bool(taken)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adjustment_keeps_agreeing_values() {
        assert_eq!(adjustment(true, 2.0), Adjust::Keep);
        assert_eq!(adjustment(false, -2.0), Adjust::Keep);
        assert_eq!(adjustment(true, 0.0), Adjust::AddMargin(TIE_MARGIN));
        assert_eq!(adjustment(false, 0.0), Adjust::AddMargin(-TIE_MARGIN));
        assert_eq!(adjustment(true, -1.0), Adjust::Replace(TIE_MARGIN));
        assert_eq!(adjustment(false, 1.0), Adjust::Replace(-TIE_MARGIN));
        assert_eq!(adjustment(false, f64::NAN), Adjust::Keep);
    }

    #[test]
    fn and_or_not_select_by_value() {
        let a = atom_f64(true, 3.0);
        let b = atom_f64(false, -2.0);
        assert_eq!(a.and(b).robustness(), -2.0);
        assert!(!a.and(b).taken());
        assert_eq!(a.or(b).robustness(), 3.0);
        assert!(a.or(b).taken());
        assert_eq!(a.not().robustness(), -3.0);
        assert!(!a.not().taken());
    }
}
