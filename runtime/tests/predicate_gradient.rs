//! On a dual-number trace, a predicate's robustness carries its derivative with respect to the
//! simulator's inputs; it matches central finite differences of the `f64` robustness.

use nalgebra::RealField;
use num_dual::Dual64;
use pylic::instrument::Iteration;
use pylic::predicate::*;
use pylic::{Scalar, trace, tracing};

/// A marble pushed by `theta` (one acceleration per step, cycling), past three obstacles at
/// x = 0.5, 1.5, 2.5: `v < 0` when it is within 0.2 of one. Hand-instrumented like the
/// transpiler's output.
fn sim<S: RealField + Copy>(theta: &[S]) -> S {
    let c = |x: f64| -> S { nalgebra::convert(x) };
    let (mut x, mut vel) = (S::zero(), S::zero());
    for t in 0..20i64 {
        let _step = Iteration::begin("step", ::pylic::site![t]);
        let a = theta[t as usize % theta.len()];
        vel = vel + a * c(0.1) - vel * vel * c(0.01);
        x += vel * c(0.1);
        for i in 0..3i64 {
            let _obstacle = Iteration::begin("obstacle", ::pylic::site![i]);
            let centre = c(0.5 + i as f64);
            let v = (x - centre) * (x - centre) - c(0.04);
            let _hit = if tracing() {
                ::pylic::site![v, x].record_if("collision_check", ::pylic::lt!(v, S::zero()))
            } else {
                v < S::zero()
            };
        }
    }
    ::pylic::ret!("sim_ret", x, ::pylic::site![x])
}

/// A user function written once for any scalar: the mean of `v` over the trace.
fn mean_v<S: Scalar>(t: TraceView<'_, S>) -> S {
    let mut sum = S::constant(0.0);
    let mut n = 0.0;
    for node in t.nodes() {
        if let Some(v) = node.var("v").and_then(|v| v.as_scalar()) {
            sum += v;
            n += 1.0;
        }
    }
    sum / S::constant(n)
}

/// The predicates under test, for any scalar.
fn predicates<S: Scalar>() -> Vec<Predicate<S>> {
    let mut fns = Functions::<S>::new();
    fns.real("mean_v", mean_v::<S>).unwrap();
    [
        // Listing 2's shape: hit obstacle 1 from step 5 on
        r#"if_or(filter(input, id == "collision_check" && i == 1 && t >= 5))"#,
        // the position at the end of the trace
        "last(input, x) > 2",
        r#"last(filter(input, kind == "return"), x) * last(input, x) - 1 < 7.5"#,
        // and / or / not mixing both
        r#"if_or(filter(input, id == "collision_check" && i == 2)) && !(last(input, x) > 3) || max_of(input, x) / 2 > 5"#,
        // a user function of a filtered (materialised) trace
        r#"mean_v(filter(filter(input, id == "collision_check"), t < 10)) < -0.1"#,
        "min_of(filter(input, i == 0), v) + first(input, x) > -1",
    ]
    .iter()
    .map(|text| Predicate::parse(text, &fns).unwrap_or_else(|e| panic!("{e}")))
    .collect()
}

fn robustness_f64(p: &Predicate<f64>, theta: &[f64]) -> f64 {
    let (_, tr) = trace::<f64, _>(|| sim(theta));
    p.robustness(&tr)
}

fn derivative_dual(p: &Predicate<Dual64>, theta: &[f64], k: usize) -> (f64, f64) {
    let theta: Vec<Dual64> = theta
        .iter()
        .enumerate()
        .map(|(j, &t)| {
            if j == k {
                Dual64::from_re(t).derivative()
            } else {
                Dual64::from_re(t)
            }
        })
        .collect();
    let (_, tr) = trace::<Dual64, _>(|| sim(&theta));
    let r = p.robustness(&tr);
    (r.re, r.eps)
}

#[test]
fn dual_number_derivatives_match_central_differences() {
    let fs = predicates::<f64>();
    let ds = predicates::<Dual64>();
    let h = 1e-6;
    let mut nonzero = 0;
    for theta in [[1.0, 0.5], [2.0, -0.3], [0.7, 1.1], [1.6, 0.9]] {
        for (pf, pd) in fs.iter().zip(&ds) {
            assert_eq!(pf.to_string(), pd.to_string());
            for k in 0..theta.len() {
                let (value, d) = derivative_dual(pd, &theta, k);
                assert!((value - robustness_f64(pf, &theta)).abs() < 1e-12, "{pf}");
                let (mut up, mut down) = (theta, theta);
                up[k] += h;
                down[k] -= h;
                let fd = (robustness_f64(pf, &up) - robustness_f64(pf, &down)) / (2.0 * h);
                assert!(
                    (d - fd).abs() <= 1e-5 * d.abs().max(1.0),
                    "{pf} at theta = {theta:?}, d/dtheta[{k}]: dual {d}, finite differences {fd}"
                );
                if d.abs() > 1e-3 {
                    nonzero += 1;
                }
            }
        }
    }
    assert!(
        nonzero >= 30,
        "the test should exercise real derivatives ({nonzero})"
    );
}

#[test]
fn constants_and_counts_have_zero_derivative() {
    let p: Predicate<Dual64> = "count(input) > 3 && 2 < 5".parse().unwrap();
    let (_, d) = derivative_dual(&p, &[1.0, 0.5], 0);
    assert_eq!(d, 0.0);
}
