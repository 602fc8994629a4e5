//! The tape API as instrumented code uses it, on hand-instrumented functions shaped like the
//! transpiler's output.

use nalgebra::RealField;
use num_dual::Dual64;
use pylic::{NodeKind, Record, Value, trace, tracing};

/// Listing 3 (`relu`), instrumented as the transpiler does.
fn relu<S: RealField + Copy>(x: S) -> S {
    let c = if ::pylic::tracing() {
        ::pylic::site![x].record_if("col", ::pylic::lt!(x, S::zero()))
    } else {
        x < S::zero()
    };
    if c {
        let v: S = S::zero();
        return ::pylic::ret!("relu_ret0", v);
    }
    let v: S = x;
    ::pylic::ret!("relu_ret1", v, ::pylic::site![x])
}

fn sum_positive(v: &[f64]) -> f64 {
    let mut total = 0.0;
    for (i, x) in v.iter().enumerate() {
        let _it = ::pylic::instrument::Iteration::begin("loop", ::pylic::site![i, x]);
        let c = if ::pylic::tracing() {
            ::pylic::site![i, v].record_if("guard", {
                let a = ::pylic::lt!(i, v.len());
                if a.taken() {
                    a.and(::pylic::gt!(v[i], 0.0))
                } else {
                    a
                }
            })
        } else {
            i < v.len() && v[i] > 0.0
        };
        if c {
            total += *x;
        } else {
            continue;
        }
    }
    total
}

#[test]
fn no_tape_records_nothing_and_runs_the_same() {
    assert!(!tracing());
    assert_eq!(relu(-2.0), 0.0);
    assert_eq!(relu(3.0), 3.0);
}

#[test]
fn relu_trace_matches_listing_4() {
    let (r, tr) = trace::<f64, _>(|| relu(-2.0));
    assert_eq!(r, 0.0);
    assert_eq!(tr.len(), 2);
    let n = tr.node(0);
    assert_eq!(n.id(), "col");
    assert_eq!(n.kind(), NodeKind::If);
    assert_eq!(*n.robustness().unwrap(), 2.0);
    assert_eq!(n.var("x").map(|v| v.to_value()), Some(Value::Real(-2.0)));
    assert_eq!(tr.node(1).id(), "relu_ret0");
    assert_eq!(
        tr.node(1).returned().map(|v| v.to_value()),
        Some(Value::Real(0.0))
    );

    let (_, tr) = trace::<f64, _>(|| relu(0.0));
    // a tie of a strict comparison: not taken, negative margin
    assert!(*tr.node(0).robustness().unwrap() < 0.0);
    assert_eq!(tr.node(1).id(), "relu_ret1");
}

#[test]
fn loops_record_begin_and_end_with_scope() {
    let (r, tr) = trace::<f64, _>(|| sum_positive(&[1.0, -2.0, 3.0]));
    assert_eq!(r, 4.0);
    let kinds: Vec<_> = tr.nodes().map(|n| n.kind()).collect();
    use NodeKind::*;
    assert_eq!(
        kinds,
        vec![
            ForIterStart,
            If,
            ForIterEnd,
            ForIterStart,
            If,
            ForIterEnd,
            ForIterStart,
            If,
            ForIterEnd
        ]
    );
    let guard = tr.node(4);
    assert_eq!(guard.var("i").map(|v| v.to_value()), Some(Value::Int(1)));
    assert!(*guard.robustness().unwrap() < 0.0);
    // `x` is only captured by the loop node and reached through the scope chain
    assert_eq!(
        guard.var("x").map(|v| v.to_value()),
        Some(Value::Real(-2.0))
    );
    assert_eq!(
        guard.var("v").map(|v| v.to_value()),
        Some(Value::Opaque("&[f64]"))
    );
    assert!(matches!(tr.node(3).record(), Record::ForIterStart));
}

#[test]
fn robustness_carries_derivatives() {
    let x = Dual64::from_re(-2.0).derivative();
    let (_, tr) = trace::<Dual64, _>(|| relu(x));
    let rob = tr.node(0).robustness().unwrap();
    assert_eq!(rob.re, 2.0);
    assert_eq!(rob.eps, -1.0);
}

#[test]
fn f64_simulator_on_dual_tape_lifts_values() {
    let (_, tr) = trace::<Dual64, _>(|| relu(-2.0f64));
    let rob = tr.node(0).robustness().unwrap();
    assert_eq!(rob.re, 2.0);
    assert_eq!(rob.eps, 0.0);
}

#[test]
fn nested_traces_restore_the_outer_tape() {
    let (_, outer) = trace::<f64, _>(|| {
        relu(1.0);
        let (_, inner) = trace::<f64, _>(|| relu(-1.0));
        assert_eq!(inner.len(), 2);
        relu(2.0);
    });
    assert_eq!(outer.len(), 4);
    assert!(!tracing());
}

#[test]
fn a_panic_inside_a_trace_restores_the_thread_state() {
    let r = std::panic::catch_unwind(|| {
        trace::<f64, _>(|| {
            relu(1.0);
            panic!("boom");
        })
    });
    assert!(r.is_err());
    assert!(!tracing());
}

/// The form generated code takes since functions read `tracing()` once at entry.
fn clamp_flagged(x: f64, hi: f64) -> f64 {
    let __pylic_tracing = ::pylic::tracing();
    let c = if __pylic_tracing {
        ::pylic::site![x, hi].record_if("clamp", ::pylic::gt!(x, hi))
    } else {
        x > hi
    };
    if c {
        let __pylic_v: f64 = hi;
        ::pylic::returned!(__pylic_tracing, "clamp_ret", __pylic_v);
        return __pylic_v;
    }
    let __pylic_site = ::pylic::site![__pylic_tracing; hi];
    let __pylic_v: f64 = x;
    ::pylic::returned!(site __pylic_site, "clamp_tail", __pylic_v);
    __pylic_v
}

#[test]
fn flagged_forms_record_only_with_a_tape() {
    assert_eq!(clamp_flagged(3.0, 1.0), 1.0);
    let (r, tr) = trace::<f64, _>(|| clamp_flagged(0.5, 1.0));
    assert_eq!(r, 0.5);
    assert_eq!(tr.len(), 2);
    assert_eq!(tr.node(1).id(), "clamp_tail");
    assert_eq!(
        tr.node(1).returned().map(|v| v.to_value()),
        Some(Value::Real(0.5))
    );
    assert_eq!(
        tr.node(1).var("hi").map(|v| v.to_value()),
        Some(Value::Real(1.0))
    );
    let (_, tr) = trace::<f64, _>(|| clamp_flagged(2.0, 1.0));
    assert_eq!(tr.node(1).id(), "clamp_ret");
}

#[test]
fn a_tape_is_active_only_on_its_own_thread_and_only_while_it_records() {
    assert!(!tracing());
    let ((inside, other), _) = trace::<f64, _>(|| {
        let other = std::thread::spawn(tracing).join().unwrap();
        (tracing(), other)
    });
    assert!(inside);
    assert!(!other, "another thread has no tape, whatever this one does");
    assert!(!tracing(), "the trace ended");
    // Nested and unwound traces leave nothing active behind.
    let caught = std::panic::catch_unwind(|| {
        trace::<f64, _>(|| {
            let (_, _) = trace::<f64, _>(|| assert!(tracing()));
            assert!(tracing());
            panic!("inside a trace")
        })
    });
    assert!(caught.is_err());
    assert!(!tracing());
    assert!(!std::thread::spawn(tracing).join().unwrap());
}
