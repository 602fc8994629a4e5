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

/// A captured value as a trace holds it, borrowed: what [`NodeRef::var`](crate::NodeRef::var),
/// [`NodeRef::prog_state`](crate::NodeRef::prog_state) and
/// [`NodeRef::returned`](crate::NodeRef::returned) give. Reals are borrowed from the trace's
/// arena of scalars (a real of a dual-number trace is hundreds of bytes); everything else is a
/// copy.
#[derive(Debug, PartialEq)]
pub enum ValueRef<'t, S> {
    /// A real number in the tape's scalar type.
    Real(&'t S),
    /// An integer.
    Int(i64),
    /// A boolean.
    Bool(bool),
    /// A value of another type, recorded by its type name.
    Opaque(&'static str),
}

impl<S> Clone for ValueRef<'_, S> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<S> Copy for ValueRef<'_, S> {}

impl<'t, S: Scalar> ValueRef<'t, S> {
    /// The value as the tape's scalar: reals as they are, integers and booleans (0 or 1) lifted;
    /// `None` for opaque values.
    pub fn as_scalar(&self) -> Option<S> {
        match *self {
            ValueRef::Real(x) => Some(x.clone()),
            ValueRef::Int(i) => Some(S::constant(i as f64)),
            ValueRef::Bool(b) => Some(S::constant(if b { 1.0 } else { 0.0 })),
            ValueRef::Opaque(_) => None,
        }
    }

    /// The value as `f64` (the real part for AD scalars); `None` for opaque values.
    pub fn as_f64(&self) -> Option<f64> {
        match *self {
            ValueRef::Real(x) => Some(x.value()),
            ValueRef::Int(i) => Some(i as f64),
            ValueRef::Bool(b) => Some(if b { 1.0 } else { 0.0 }),
            ValueRef::Opaque(_) => None,
        }
    }

    /// The value as an integer, if it is one.
    pub fn as_int(&self) -> Option<i64> {
        match *self {
            ValueRef::Int(i) => Some(i),
            _ => None,
        }
    }

    /// The real, if the value is one.
    pub fn as_real(&self) -> Option<&'t S> {
        match *self {
            ValueRef::Real(x) => Some(x),
            _ => None,
        }
    }

    /// An owned copy.
    pub fn to_value(&self) -> Value<S> {
        match *self {
            ValueRef::Real(x) => Value::Real(x.clone()),
            ValueRef::Int(i) => Value::Int(i),
            ValueRef::Bool(b) => Value::Bool(b),
            ValueRef::Opaque(t) => Value::Opaque(t),
        }
    }
}

impl<S: PartialEq> PartialEq<Value<S>> for ValueRef<'_, S> {
    fn eq(&self, other: &Value<S>) -> bool {
        match (self, other) {
            (ValueRef::Real(a), Value::Real(b)) => *a == b,
            (ValueRef::Int(a), Value::Int(b)) => a == b,
            (ValueRef::Bool(a), Value::Bool(b)) => a == b,
            (ValueRef::Opaque(a), Value::Opaque(b)) => a == b,
            _ => false,
        }
    }
}

impl<S: Scalar> std::fmt::Display for ValueRef<'_, S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ValueRef::Real(x) => write!(f, "{}", x.value()),
            ValueRef::Int(i) => write!(f, "{i}"),
            ValueRef::Bool(b) => write!(f, "{b}"),
            ValueRef::Opaque(t) => write!(f, "<{t}>"),
        }
    }
}

/// How a trace stores a captured value: reals by their index in the trace's arena of scalars,
/// so that records and variables stay small whatever the scalar type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Slot {
    Real(u32),
    Int(i64),
    Bool(bool),
    Opaque(&'static str),
}

impl Slot {
    /// The value this slot stands for in a trace whose scalars are `reals`.
    #[inline]
    pub(crate) fn get<S>(self, reals: &[S]) -> ValueRef<'_, S> {
        match self {
            Slot::Real(k) => ValueRef::Real(&reals[k as usize]),
            Slot::Int(i) => ValueRef::Int(i),
            Slot::Bool(b) => ValueRef::Bool(b),
            Slot::Opaque(t) => ValueRef::Opaque(t),
        }
    }
}
