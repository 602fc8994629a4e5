//! nalgebra's (simba 0.10) scalar traits for [`Rev`]: `RealField` and what it builds on, with
//! each elementary function's exact derivative.

use super::Rev;
use nalgebra::{ComplexField, Field, RealField, SimdValue};
use num_traits::Zero;
use simba::scalar::SubsetOf;

impl SimdValue for Rev {
    const LANES: usize = 1;
    type Element = Rev;
    type SimdBool = bool;

    #[inline(always)]
    fn splat(val: Rev) -> Rev {
        val
    }
    #[inline(always)]
    fn extract(&self, _: usize) -> Rev {
        *self
    }
    #[inline(always)]
    unsafe fn extract_unchecked(&self, _: usize) -> Rev {
        *self
    }
    #[inline(always)]
    fn replace(&mut self, _: usize, val: Rev) {
        *self = val;
    }
    #[inline(always)]
    unsafe fn replace_unchecked(&mut self, _: usize, val: Rev) {
        *self = val;
    }
    #[inline(always)]
    fn select(self, cond: bool, other: Rev) -> Rev {
        if cond { self } else { other }
    }
}

impl SubsetOf<Rev> for Rev {
    #[inline(always)]
    fn to_superset(&self) -> Rev {
        *self
    }
    #[inline(always)]
    fn from_superset_unchecked(element: &Rev) -> Rev {
        *element
    }
    #[inline(always)]
    fn is_in_subset(_: &Rev) -> bool {
        true
    }
}

impl SubsetOf<Rev> for f64 {
    #[inline(always)]
    fn to_superset(&self) -> Rev {
        Rev::constant(*self)
    }
    #[inline(always)]
    fn from_superset_unchecked(element: &Rev) -> f64 {
        element.value
    }
    #[inline(always)]
    fn is_in_subset(_: &Rev) -> bool {
        true
    }
}

impl SubsetOf<Rev> for f32 {
    #[inline(always)]
    fn to_superset(&self) -> Rev {
        Rev::constant(*self as f64)
    }
    #[inline(always)]
    fn from_superset_unchecked(element: &Rev) -> f32 {
        element.value as f32
    }
    #[inline(always)]
    fn is_in_subset(_: &Rev) -> bool {
        true
    }
}

impl Field for Rev {}

impl ComplexField for Rev {
    type RealField = Rev;

    #[inline(always)]
    fn from_real(re: Rev) -> Rev {
        re
    }
    #[inline(always)]
    fn real(self) -> Rev {
        self
    }
    #[inline(always)]
    fn imaginary(self) -> Rev {
        Rev::zero()
    }
    #[inline]
    fn modulus(self) -> Rev {
        ComplexField::abs(self)
    }
    #[inline]
    fn modulus_squared(self) -> Rev {
        self * self
    }
    #[inline]
    fn argument(self) -> Rev {
        if self.value >= 0.0 {
            Rev::zero()
        } else {
            Rev::constant(std::f64::consts::PI)
        }
    }
    #[inline]
    fn norm1(self) -> Rev {
        ComplexField::abs(self)
    }
    #[inline]
    fn scale(self, factor: Rev) -> Rev {
        self * factor
    }
    #[inline]
    fn unscale(self, factor: Rev) -> Rev {
        self / factor
    }
    #[inline]
    fn floor(self) -> Rev {
        Rev::constant(self.value.floor())
    }
    #[inline]
    fn ceil(self) -> Rev {
        Rev::constant(self.value.ceil())
    }
    #[inline]
    fn round(self) -> Rev {
        Rev::constant(self.value.round())
    }
    #[inline]
    fn trunc(self) -> Rev {
        Rev::constant(self.value.trunc())
    }
    #[inline]
    fn fract(self) -> Rev {
        self.map(self.value.fract(), 1.0)
    }
    #[inline]
    fn mul_add(self, a: Rev, b: Rev) -> Rev {
        self * a + b
    }
    #[inline]
    fn abs(self) -> Rev {
        num_traits::Signed::abs(&self)
    }
    #[inline]
    fn hypot(self, other: Rev) -> Rev {
        let h = self.value.hypot(other.value);
        if h == 0.0 {
            return self.zip(other, 0.0, 0.0, 0.0);
        }
        self.zip(other, h, self.value / h, other.value / h)
    }
    #[inline]
    fn recip(self) -> Rev {
        let r = 1.0 / self.value;
        self.map(r, -r * r)
    }
    #[inline(always)]
    fn conjugate(self) -> Rev {
        self
    }
    #[inline]
    fn sin(self) -> Rev {
        let (s, c) = self.value.sin_cos();
        self.map(s, c)
    }
    #[inline]
    fn cos(self) -> Rev {
        let (s, c) = self.value.sin_cos();
        self.map(c, -s)
    }
    #[inline]
    fn sin_cos(self) -> (Rev, Rev) {
        let (s, c) = self.value.sin_cos();
        (self.map(s, c), self.map(c, -s))
    }
    #[inline]
    fn tan(self) -> Rev {
        let t = self.value.tan();
        self.map(t, 1.0 + t * t)
    }
    #[inline]
    fn asin(self) -> Rev {
        let x = self.value;
        self.map(x.asin(), 1.0 / (1.0 - x * x).sqrt())
    }
    #[inline]
    fn acos(self) -> Rev {
        let x = self.value;
        self.map(x.acos(), -1.0 / (1.0 - x * x).sqrt())
    }
    #[inline]
    fn atan(self) -> Rev {
        let x = self.value;
        self.map(x.atan(), 1.0 / (1.0 + x * x))
    }
    #[inline]
    fn sinh(self) -> Rev {
        let x = self.value;
        self.map(x.sinh(), x.cosh())
    }
    #[inline]
    fn cosh(self) -> Rev {
        let x = self.value;
        self.map(x.cosh(), x.sinh())
    }
    #[inline]
    fn tanh(self) -> Rev {
        let t = self.value.tanh();
        self.map(t, 1.0 - t * t)
    }
    #[inline]
    fn asinh(self) -> Rev {
        let x = self.value;
        self.map(x.asinh(), 1.0 / (x * x + 1.0).sqrt())
    }
    #[inline]
    fn acosh(self) -> Rev {
        let x = self.value;
        self.map(x.acosh(), 1.0 / (x * x - 1.0).sqrt())
    }
    #[inline]
    fn atanh(self) -> Rev {
        let x = self.value;
        self.map(x.atanh(), 1.0 / (1.0 - x * x))
    }
    #[inline]
    fn log(self, base: Rev) -> Rev {
        ComplexField::ln(self) / ComplexField::ln(base)
    }
    #[inline]
    fn log2(self) -> Rev {
        let x = self.value;
        self.map(x.log2(), 1.0 / (x * std::f64::consts::LN_2))
    }
    #[inline]
    fn log10(self) -> Rev {
        let x = self.value;
        self.map(x.log10(), 1.0 / (x * std::f64::consts::LN_10))
    }
    #[inline]
    fn ln(self) -> Rev {
        let x = self.value;
        self.map(x.ln(), 1.0 / x)
    }
    #[inline]
    fn ln_1p(self) -> Rev {
        let x = self.value;
        self.map(x.ln_1p(), 1.0 / (1.0 + x))
    }
    #[inline]
    fn sqrt(self) -> Rev {
        let s = self.value.sqrt();
        self.map(s, 0.5 / s)
    }
    #[inline]
    fn exp(self) -> Rev {
        let e = self.value.exp();
        self.map(e, e)
    }
    #[inline]
    fn exp2(self) -> Rev {
        let e = self.value.exp2();
        self.map(e, e * std::f64::consts::LN_2)
    }
    #[inline]
    fn exp_m1(self) -> Rev {
        let x = self.value;
        self.map(x.exp_m1(), x.exp())
    }
    #[inline]
    fn powi(self, n: i32) -> Rev {
        let x = self.value;
        let d = if n == 0 {
            0.0
        } else {
            n as f64 * x.powi(n - 1)
        };
        self.map(x.powi(n), d)
    }
    /// `x^n` with `∂/∂x = n x^(n-1)` and `∂/∂n = x^n ln x` (taken as 0 where `x^n` is 0).
    #[inline]
    fn powf(self, n: Rev) -> Rev {
        let (x, p) = (self.value, n.value);
        let y = x.powf(p);
        let dx = if p == 0.0 { 0.0 } else { p * x.powf(p - 1.0) };
        let dn = if y == 0.0 { 0.0 } else { y * x.ln() };
        self.zip(n, y, dx, dn)
    }
    #[inline]
    fn powc(self, n: Rev) -> Rev {
        self.powf(n)
    }
    #[inline]
    fn cbrt(self) -> Rev {
        let c = self.value.cbrt();
        self.map(c, 1.0 / (3.0 * c * c))
    }
    #[inline(always)]
    fn is_finite(&self) -> bool {
        self.value.is_finite()
    }
    #[inline]
    fn try_sqrt(self) -> Option<Rev> {
        (self.value >= 0.0).then(|| ComplexField::sqrt(self))
    }
    #[inline]
    fn signum(self) -> Rev {
        Rev::constant(self.value.signum())
    }
}

impl RealField for Rev {
    #[inline(always)]
    fn is_sign_positive(&self) -> bool {
        self.value.is_sign_positive()
    }
    #[inline(always)]
    fn is_sign_negative(&self) -> bool {
        self.value.is_sign_negative()
    }
    #[inline]
    fn copysign(self, sign: Rev) -> Rev {
        let a = ComplexField::abs(self);
        if sign.value.is_sign_positive() { a } else { -a }
    }
    /// Selects one operand as it is (ties give `self`).
    #[inline(always)]
    fn max(self, other: Rev) -> Rev {
        if other.value > self.value {
            other
        } else {
            self
        }
    }
    /// Selects one operand as it is (ties give `self`).
    #[inline(always)]
    fn min(self, other: Rev) -> Rev {
        if other.value < self.value {
            other
        } else {
            self
        }
    }
    #[inline(always)]
    fn clamp(self, min: Rev, max: Rev) -> Rev {
        if self.value < min.value {
            min
        } else if self.value > max.value {
            max
        } else {
            self
        }
    }
    #[inline]
    fn atan2(self, other: Rev) -> Rev {
        let (y, x) = (self.value, other.value);
        let r2 = x * x + y * y;
        if r2 == 0.0 {
            return self.zip(other, y.atan2(x), 0.0, 0.0);
        }
        self.zip(other, y.atan2(x), x / r2, -y / r2)
    }
    fn min_value() -> Option<Rev> {
        Some(Rev::constant(f64::MIN))
    }
    fn max_value() -> Option<Rev> {
        Some(Rev::constant(f64::MAX))
    }
    fn pi() -> Rev {
        Rev::constant(std::f64::consts::PI)
    }
    fn two_pi() -> Rev {
        Rev::constant(std::f64::consts::TAU)
    }
    fn frac_pi_2() -> Rev {
        Rev::constant(std::f64::consts::FRAC_PI_2)
    }
    fn frac_pi_3() -> Rev {
        Rev::constant(std::f64::consts::FRAC_PI_3)
    }
    fn frac_pi_4() -> Rev {
        Rev::constant(std::f64::consts::FRAC_PI_4)
    }
    fn frac_pi_6() -> Rev {
        Rev::constant(std::f64::consts::FRAC_PI_6)
    }
    fn frac_pi_8() -> Rev {
        Rev::constant(std::f64::consts::FRAC_PI_8)
    }
    fn frac_1_pi() -> Rev {
        Rev::constant(std::f64::consts::FRAC_1_PI)
    }
    fn frac_2_pi() -> Rev {
        Rev::constant(std::f64::consts::FRAC_2_PI)
    }
    fn frac_2_sqrt_pi() -> Rev {
        Rev::constant(std::f64::consts::FRAC_2_SQRT_PI)
    }
    fn e() -> Rev {
        Rev::constant(std::f64::consts::E)
    }
    fn log2_e() -> Rev {
        Rev::constant(std::f64::consts::LOG2_E)
    }
    fn log10_e() -> Rev {
        Rev::constant(std::f64::consts::LOG10_E)
    }
    fn ln_2() -> Rev {
        Rev::constant(std::f64::consts::LN_2)
    }
    fn ln_10() -> Rev {
        Rev::constant(std::f64::consts::LN_10)
    }
}
