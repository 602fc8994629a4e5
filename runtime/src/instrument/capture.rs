//! Capturing program values into prog_state, for any type.
//!
//! Instrumented code calls `(&&&&Probe(&x)).captured()` (through the `site!` and `ret!`
//! macros). Method resolution picks the most specific of the traits below that the type
//! implements (autoref specialisation), so the same generated code compiles for any type: reals
//! keep their type, integers and booleans are stored as such, anything else by its type name.

pub(crate) use crate::trace::tape::Captured;
use crate::trace::tape::{ErasedReal, Plain};
use nalgebra::RealField;

/// A value to capture, for the autoref-specialised capture methods.
#[doc(hidden)]
pub struct Probe<'a, T: ?Sized>(pub &'a T);

/// A captured value, ready for the tape (opaque to instrumented code).
#[doc(hidden)]
pub struct Capture<'a>(pub(crate) Captured<'a>);

#[inline]
fn real<T: RealField>(x: &T) -> Capture<'_> {
    let re = nalgebra::convert_ref_unchecked::<T, f64>(x);
    Capture(Captured::Real(ErasedReal::new(x), re))
}

/// Highest priority: a real value.
#[doc(hidden)]
pub trait CaptureReal {
    fn captured(&self) -> Capture<'_>;
}
impl<T: RealField> CaptureReal for &&&&Probe<'_, T> {
    #[inline]
    fn captured(&self) -> Capture<'_> {
        real(self.0)
    }
}

/// Second priority: a reference to a real value.
#[doc(hidden)]
pub trait CaptureRealRef {
    fn captured(&self) -> Capture<'_>;
}
impl<T: RealField> CaptureRealRef for &&&Probe<'_, &T> {
    #[inline]
    fn captured(&self) -> Capture<'_> {
        real(*self.0)
    }
}
impl<T: RealField> CaptureRealRef for &&&Probe<'_, &mut T> {
    #[inline]
    fn captured(&self) -> Capture<'_> {
        real(&**self.0)
    }
}

/// Third priority: integers and booleans (and references to them).
#[doc(hidden)]
pub trait CapturePlain {
    fn captured(&self) -> Capture<'_>;
}

#[inline]
fn int<T: TryInto<i64> + PartialOrd + Default + Copy>(x: T) -> Capture<'static> {
    let v = x
        .try_into()
        .unwrap_or(if x > T::default() { i64::MAX } else { i64::MIN });
    Capture(Captured::Plain(Plain::Int(v)))
}

macro_rules! int_impls {
    ($($t:ty),*) => {$(
        impl CapturePlain for &&Probe<'_, $t> {
            #[inline]
            fn captured(&self) -> Capture<'_> {
                int(*self.0)
            }
        }
        impl CapturePlain for &&Probe<'_, &$t> {
            #[inline]
            fn captured(&self) -> Capture<'_> {
                int(**self.0)
            }
        }
    )*};
}
int_impls!(
    i8, i16, i32, i64, i128, isize, u8, u16, u32, u64, u128, usize
);
impl CapturePlain for &&Probe<'_, bool> {
    #[inline]
    fn captured(&self) -> Capture<'_> {
        Capture(Captured::Plain(Plain::Bool(*self.0)))
    }
}
impl CapturePlain for &&Probe<'_, &bool> {
    #[inline]
    fn captured(&self) -> Capture<'_> {
        Capture(Captured::Plain(Plain::Bool(**self.0)))
    }
}

/// Lowest priority: any type, recorded by its type name.
#[doc(hidden)]
pub trait CaptureAny {
    fn captured(&self) -> Capture<'_>;
}
impl<T: ?Sized> CaptureAny for &Probe<'_, T> {
    #[inline]
    fn captured(&self) -> Capture<'_> {
        Capture(Captured::Plain(Plain::Opaque(std::any::type_name::<T>())))
    }
}
