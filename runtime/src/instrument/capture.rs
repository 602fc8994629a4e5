//! Capturing program values into prog_state, for any type.
//!
//! Instrumented code calls `(&&&&Probe(&x)).capture("x")` (through the `site!` macro). Method
//! resolution picks the most specific of the traits below that the type implements (autoref
//! specialisation), so the same generated code compiles for any type: reals keep their type,
//! integers and booleans are stored as such, anything else by its type name.

use crate::trace::tape::{Plain, with_tape};
use nalgebra::RealField;
use std::any::Any;

/// A value to capture, for the autoref-specialised capture methods.
#[doc(hidden)]
pub struct Probe<'a, T: ?Sized>(pub &'a T);

/// Where a captured value goes: a variable of the current site, or the value of a return.
#[doc(hidden)]
#[derive(Clone, Copy, Debug)]
pub enum Sink {
    /// A prog_state variable with this name.
    Var(&'static str),
    /// The returned value of a `ReturnNode` with this ID and these captured variables.
    Return(&'static str, (u32, u32)),
}

#[inline]
fn real<T: RealField>(sink: Sink, x: &T) {
    let re = nalgebra::convert_ref_unchecked::<T, f64>(x);
    with_tape(|t| match sink {
        Sink::Var(name) => t.push_var_real(name, x as &dyn Any, re),
        Sink::Return(id, vars) => t.record_return_real(id, vars, x as &dyn Any, re),
    });
}

#[inline]
fn plain(sink: Sink, v: Plain) {
    with_tape(|t| match sink {
        Sink::Var(name) => t.push_var(name, v),
        Sink::Return(id, vars) => t.record_return(id, vars, v),
    });
}

/// Highest priority: a real value.
#[doc(hidden)]
pub trait CaptureReal {
    fn capture_into(&self, sink: Sink);
}
impl<T: RealField> CaptureReal for &&&&Probe<'_, T> {
    #[inline]
    fn capture_into(&self, sink: Sink) {
        real(sink, self.0)
    }
}

/// Second priority: a reference to a real value.
#[doc(hidden)]
pub trait CaptureRealRef {
    fn capture_into(&self, sink: Sink);
}
impl<T: RealField> CaptureRealRef for &&&Probe<'_, &T> {
    #[inline]
    fn capture_into(&self, sink: Sink) {
        real(sink, *self.0)
    }
}

/// Third priority: integers and booleans (and references to them).
#[doc(hidden)]
pub trait CapturePlain {
    fn capture_into(&self, sink: Sink);
}
macro_rules! int_impls {
    ($($t:ty),*) => {$(
        impl CapturePlain for &&Probe<'_, $t> {
            #[inline]
            fn capture_into(&self, sink: Sink) {
                plain(sink, Plain::Int(i64::try_from(*self.0).unwrap_or(if *self.0 > (0 as $t) { i64::MAX } else { i64::MIN })))
            }
        }
        impl CapturePlain for &&Probe<'_, &$t> {
            #[inline]
            fn capture_into(&self, sink: Sink) {
                plain(sink, Plain::Int(i64::try_from(**self.0).unwrap_or(if **self.0 > (0 as $t) { i64::MAX } else { i64::MIN })))
            }
        }
    )*};
}
int_impls!(
    i8, i16, i32, i64, i128, isize, u8, u16, u32, u64, u128, usize
);
impl CapturePlain for &&Probe<'_, bool> {
    #[inline]
    fn capture_into(&self, sink: Sink) {
        plain(sink, Plain::Bool(*self.0))
    }
}
impl CapturePlain for &&Probe<'_, &bool> {
    #[inline]
    fn capture_into(&self, sink: Sink) {
        plain(sink, Plain::Bool(**self.0))
    }
}

/// Lowest priority: any type, recorded by its type name.
#[doc(hidden)]
pub trait CaptureAny {
    fn capture_into(&self, sink: Sink);
}
impl<T: ?Sized> CaptureAny for &Probe<'_, T> {
    #[inline]
    fn capture_into(&self, sink: Sink) {
        plain(sink, Plain::Opaque(std::any::type_name::<T>()))
    }
}
