//! Values captured into a record's prog_state.

use crate::Scalar;

/// One captured program value.
///
/// Numbers keep their numeric type: a float of the simulator's scalar type is stored as that type
/// (so gradients flow through it), other floats are lifted into it. Values of types the runtime
/// does not understand are recorded by their type name, which compiles for any type.
#[derive(Clone, Debug, PartialEq)]
pub enum Value<S> {
    /// A real number in the tape's scalar type.
    Real(S),
    /// An integer (all primitive integer types; values beyond `i64` saturate).
    Int(i64),
    /// A boolean.
    Bool(bool),
    /// A value of another type, recorded by its type name.
    Opaque(&'static str),
}

impl<S: Scalar> Value<S> {
    /// The value as the tape's scalar: reals as they are, integers and booleans (0 or 1) lifted;
    /// `None` for opaque values.
    pub fn as_scalar(&self) -> Option<S> {
        match self {
            Value::Real(x) => Some(x.clone()),
            Value::Int(i) => Some(S::constant(*i as f64)),
            Value::Bool(b) => Some(S::constant(if *b { 1.0 } else { 0.0 })),
            Value::Opaque(_) => None,
        }
    }

    /// The value as `f64` (the real part for AD scalars); `None` for opaque values.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Real(x) => Some(x.value()),
            Value::Int(i) => Some(*i as f64),
            Value::Bool(b) => Some(if *b { 1.0 } else { 0.0 }),
            Value::Opaque(_) => None,
        }
    }

    /// The value as an integer, if it is one.
    pub fn as_int(&self) -> Option<i64> {
        match self {
            Value::Int(i) => Some(*i),
            _ => None,
        }
    }
}

impl<S: Scalar> std::fmt::Display for Value<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Real(x) => write!(f, "{}", x.value()),
            Value::Int(i) => write!(f, "{i}"),
            Value::Bool(b) => write!(f, "{b}"),
            Value::Opaque(t) => write!(f, "<{t}>"),
        }
    }
}
