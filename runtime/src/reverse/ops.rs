//! Arithmetic, comparison, formatting and the `num-traits`/`approx` traits of [`Rev`].

use super::Rev;
use num_traits::{Bounded, FromPrimitive, Num, One, Signed, ToPrimitive, Zero};
use std::cmp::Ordering;
use std::fmt;
use std::ops::{
    Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Rem, RemAssign, Sub, SubAssign,
};

impl Add for Rev {
    type Output = Rev;
    #[inline(always)]
    fn add(self, o: Rev) -> Rev {
        self.zip(o, self.value + o.value, 1.0, 1.0)
    }
}

impl Sub for Rev {
    type Output = Rev;
    #[inline(always)]
    fn sub(self, o: Rev) -> Rev {
        self.zip(o, self.value - o.value, 1.0, -1.0)
    }
}

impl Mul for Rev {
    type Output = Rev;
    #[inline(always)]
    fn mul(self, o: Rev) -> Rev {
        self.zip(o, self.value * o.value, o.value, self.value)
    }
}

impl Div for Rev {
    type Output = Rev;
    #[inline(always)]
    fn div(self, o: Rev) -> Rev {
        let q = self.value / o.value;
        self.zip(o, q, 1.0 / o.value, -q / o.value)
    }
}

/// `a % b = a - trunc(a / b) * b`: derivative 1 in `a`, `-trunc(a / b)` in `b`.
impl Rem for Rev {
    type Output = Rev;
    #[inline]
    fn rem(self, o: Rev) -> Rev {
        self.zip(
            o,
            self.value % o.value,
            1.0,
            -(self.value / o.value).trunc(),
        )
    }
}

impl Neg for Rev {
    type Output = Rev;
    #[inline(always)]
    fn neg(self) -> Rev {
        self.map(-self.value, -1.0)
    }
}

macro_rules! assign_ops {
    ($($tr:ident $f:ident $op:ident),*) => {$(
        impl $tr for Rev {
            #[inline(always)]
            fn $f(&mut self, o: Rev) {
                *self = (*self).$op(o);
            }
        }
    )*};
}
assign_ops!(AddAssign add_assign add, SubAssign sub_assign sub, MulAssign mul_assign mul,
    DivAssign div_assign div, RemAssign rem_assign rem);

/// Compares values only (derivatives play no part), as `f64` does.
impl PartialEq for Rev {
    #[inline(always)]
    fn eq(&self, o: &Rev) -> bool {
        self.value == o.value
    }
}

impl PartialOrd for Rev {
    #[inline(always)]
    fn partial_cmp(&self, o: &Rev) -> Option<Ordering> {
        self.value.partial_cmp(&o.value)
    }
}

impl Default for Rev {
    fn default() -> Rev {
        Rev::constant(0.0)
    }
}

impl fmt::Debug for Rev {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_constant() {
            write!(f, "Rev({:?})", self.value)
        } else {
            write!(
                f,
                "Rev({:?} @{}#{})",
                self.value, self.index, self.generation
            )
        }
    }
}

/// The value, formatted as an `f64`.
impl fmt::Display for Rev {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&self.value, f)
    }
}

impl From<f64> for Rev {
    fn from(x: f64) -> Rev {
        Rev::constant(x)
    }
}

impl Zero for Rev {
    #[inline(always)]
    fn zero() -> Rev {
        Rev::constant(0.0)
    }
    #[inline(always)]
    fn is_zero(&self) -> bool {
        self.value == 0.0
    }
}

impl One for Rev {
    #[inline(always)]
    fn one() -> Rev {
        Rev::constant(1.0)
    }
}

impl Num for Rev {
    type FromStrRadixErr = <f64 as Num>::FromStrRadixErr;
    fn from_str_radix(s: &str, radix: u32) -> Result<Rev, Self::FromStrRadixErr> {
        f64::from_str_radix(s, radix).map(Rev::constant)
    }
}

impl Signed for Rev {
    #[inline]
    fn abs(&self) -> Rev {
        if self.value < 0.0 { -*self } else { *self }
    }
    fn abs_sub(&self, o: &Rev) -> Rev {
        if self.value <= o.value {
            Rev::constant(0.0)
        } else {
            *self - *o
        }
    }
    fn signum(&self) -> Rev {
        Rev::constant(self.value.signum())
    }
    fn is_positive(&self) -> bool {
        self.value > 0.0
    }
    fn is_negative(&self) -> bool {
        self.value < 0.0
    }
}

impl Bounded for Rev {
    fn min_value() -> Rev {
        Rev::constant(f64::MIN)
    }
    fn max_value() -> Rev {
        Rev::constant(f64::MAX)
    }
}

impl FromPrimitive for Rev {
    fn from_i64(n: i64) -> Option<Rev> {
        Some(Rev::constant(n as f64))
    }
    fn from_u64(n: u64) -> Option<Rev> {
        Some(Rev::constant(n as f64))
    }
    fn from_f64(n: f64) -> Option<Rev> {
        Some(Rev::constant(n))
    }
    fn from_f32(n: f32) -> Option<Rev> {
        Some(Rev::constant(n as f64))
    }
}

impl ToPrimitive for Rev {
    fn to_i64(&self) -> Option<i64> {
        self.value.to_i64()
    }
    fn to_u64(&self) -> Option<u64> {
        self.value.to_u64()
    }
    fn to_f64(&self) -> Option<f64> {
        Some(self.value)
    }
}

impl approx::AbsDiffEq for Rev {
    type Epsilon = Rev;
    fn default_epsilon() -> Rev {
        Rev::constant(f64::EPSILON)
    }
    fn abs_diff_eq(&self, o: &Rev, epsilon: Rev) -> bool {
        self.value.abs_diff_eq(&o.value, epsilon.value)
    }
}

impl approx::RelativeEq for Rev {
    fn default_max_relative() -> Rev {
        Rev::constant(f64::default_max_relative())
    }
    fn relative_eq(&self, o: &Rev, epsilon: Rev, max_relative: Rev) -> bool {
        self.value
            .relative_eq(&o.value, epsilon.value, max_relative.value)
    }
}

impl approx::UlpsEq for Rev {
    fn default_max_ulps() -> u32 {
        f64::default_max_ulps()
    }
    fn ulps_eq(&self, o: &Rev, epsilon: Rev, max_ulps: u32) -> bool {
        self.value.ulps_eq(&o.value, epsilon.value, max_ulps)
    }
}
