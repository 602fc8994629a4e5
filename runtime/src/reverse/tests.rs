use super::*;
use nalgebra::{ComplexField, RealField, Vector2};

/// Central finite difference of `f` in coordinate `i` at `x`.
fn fd(f: &dyn Fn(&[f64]) -> f64, x: &[f64], i: usize) -> f64 {
    let h = 1e-6 * x[i].abs().max(1.0);
    let (mut a, mut b) = (x.to_vec(), x.to_vec());
    a[i] += h;
    b[i] -= h;
    (f(&a) - f(&b)) / (2.0 * h)
}

/// Checks the reverse-mode gradient of a function written once for any real against finite
/// differences.
fn check<F>(x: &[f64], f: F)
where
    F: Fn(&[Rev]) -> Rev,
{
    let plain = |y: &[f64]| {
        let r: Vec<Rev> = y.iter().map(|&v| Rev::constant(v)).collect();
        f(&r).value()
    };
    let all: Vec<usize> = (0..x.len()).collect();
    let (y, g, _) = gradient(x, &all, &f);
    assert_eq!(y, plain(x), "value");
    for (i, &gi) in g.iter().enumerate() {
        let want = fd(&plain, x, i);
        assert!(
            (gi - want).abs() <= 1e-6 * want.abs().max(1.0),
            "d/dx{i}: reverse {gi} vs finite differences {want}"
        );
    }
}

#[test]
fn elementary_functions_match_finite_differences() {
    let x = [0.7, -0.3, 1.9];
    check(&x, |v| v[0] * v[1] + v[2] / v[0] - v[1]);
    check(&x, |v| {
        ComplexField::sin(v[0]) * ComplexField::cos(v[1]) + ComplexField::tan(v[1])
    });
    check(&x, |v| {
        ComplexField::exp(v[0]) + ComplexField::ln(v[2]) + ComplexField::sqrt(v[2])
    });
    check(&x, |v| {
        ComplexField::powi(v[2], 3) + ComplexField::powf(v[2], v[0])
    });
    check(&x, |v| {
        RealField::atan2(v[1], v[0]) + ComplexField::hypot(v[0], v[1])
    });
    check(&x, |v| {
        ComplexField::tanh(v[0]) + ComplexField::asinh(v[1]) + ComplexField::atan(v[2])
    });
    check(&x, |v| {
        ComplexField::cbrt(v[2]) + ComplexField::log10(v[2]) + ComplexField::exp2(v[1])
    });
    check(&x, |v| {
        ComplexField::recip(v[2]) - ComplexField::abs(v[1]) + v[2] % v[0]
    });
    check(&x, |v| {
        ComplexField::asin(v[1]) + ComplexField::acos(v[0]) + ComplexField::sinh(v[1])
    });
    check(&[1.5, 0.2], |v| {
        ComplexField::acosh(v[0]) + ComplexField::atanh(v[1])
    });
    check(&x, |v| {
        let a = Vector2::new(v[0], v[1]);
        let b = Vector2::new(v[2], v[0]);
        a.dot(&b) + a.norm() * RealField::max(v[0], v[1])
    });
}

#[test]
fn constants_never_touch_the_tape() {
    // outside any recording, arithmetic on constants is plain arithmetic
    let c = Rev::constant(2.0) * Rev::constant(3.0) + ComplexField::sqrt(Rev::constant(4.0));
    assert_eq!(c.value(), 8.0);
    assert!(c.is_constant());
    let (_, g, entries) = gradient(&[1.0, 2.0], &[0], |v| {
        let k = v[1] * v[1] * Rev::constant(5.0); // constant: coordinate 1 is not free
        v[0] * k
    });
    assert_eq!(g, vec![20.0]);
    // sink + 1 input + one entry for `v[0] * k`
    assert_eq!(entries, 3);
}

#[test]
fn partial_free_sets_give_the_partials_in_order() {
    let f = |v: &[Rev]| v[0] * v[1] * v[1] + v[2] * v[3];
    let x = [1.0, 2.0, 3.0, 4.0];
    let (_, g, _) = gradient(&x, &[3, 1], f);
    assert_eq!(g, vec![3.0, 4.0]);
    let (y, g, _) = gradient(&x, &[], f);
    assert_eq!((y, g), (16.0, vec![]));
}

#[test]
fn selections_keep_the_chosen_operand() {
    let (_, g, _) = gradient(&[1.0, 3.0], &[0, 1], |v| {
        RealField::max(v[0], v[1]) + RealField::clamp(v[0], Rev::constant(0.0), Rev::constant(0.5))
    });
    assert_eq!(g, vec![0.0, 1.0]);
}

#[test]
fn values_outside_their_recording_panic_clearly() {
    let mut kept = None;
    gradient(&[1.0], &[0], |v| {
        kept = Some(v[0]);
        v[0] * v[0]
    });
    let stale = kept.unwrap();
    assert_eq!(stale.value(), 1.0, "reading a value is always allowed");
    let err = std::panic::catch_unwind(|| stale + Rev::constant(1.0)).unwrap_err();
    let msg = err.downcast_ref::<String>().unwrap();
    assert!(msg.contains("outside its recording"), "{msg}");
    // and inside a later recording
    let err = std::panic::catch_unwind(|| gradient(&[2.0], &[0], |v| v[0] * stale)).unwrap_err();
    let msg = err.downcast_ref::<String>().unwrap();
    assert!(msg.contains("used in recording"), "{msg}");
    assert!(!recording());
}

#[test]
fn a_panic_closes_the_recording() {
    let r = std::panic::catch_unwind(|| gradient(&[1.0], &[0], |_| panic!("simulator exploded")));
    assert!(r.is_err());
    assert!(!recording(), "the recording was left open");
    // and the next gradient works
    let (_, g, _) = gradient(&[2.0], &[0], |v| v[0] * v[0]);
    assert_eq!(g, vec![4.0]);
}

#[test]
fn recordings_do_not_nest() {
    let r = std::panic::catch_unwind(|| {
        gradient(&[1.0], &[0], |v| {
            gradient(&[1.0], &[0], |w| w[0]);
            v[0]
        })
    });
    assert!(r.is_err());
    assert!(!recording());
}

#[test]
fn is_a_scalar_of_the_tape() {
    fn takes<S: crate::Scalar + Copy>(x: S) -> S {
        x * S::constant(2.0)
    }
    assert_eq!(crate::Scalar::value(&takes(Rev::constant(1.5))), 3.0);
    assert_eq!(std::mem::size_of::<Rev>(), 16);
}

#[test]
fn adding_a_constant_records_nothing_and_keeps_the_gradient() {
    let x = [0.7, -0.3];
    // `+ c`, `- c` and `* 1` share their operand's entry: only the product is pushed.
    let f = |v: &[Rev]| {
        ((v[0] + Rev::constant(2.0)) - Rev::constant(0.5)) * (v[1] * Rev::constant(1.0))
    };
    let (y, g, entries) = gradient(&x, &[0, 1], f);
    assert_eq!(entries, 1 + 2 + 1, "the sink, two inputs and one product");
    assert_eq!(y, (0.7 + 2.0 - 0.5) * -0.3);
    assert_eq!(g, vec![-0.3, 0.7 + 2.0 - 0.5]);
    check(&x, f);
    // An input plus a constant is still that input's derivative, also as the output itself.
    let (_, g, _) = gradient(&x, &[0, 1], |v| v[1] + Rev::constant(3.0));
    assert_eq!(g, vec![0.0, 1.0]);
}
