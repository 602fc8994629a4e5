//! The tracer's step limit: a simulator that never ends under some theta is stopped with a
//! `LimitExceeded` payload. The functions below are the transpiler's output for the plain
//! sources in their doc comments (`pylic-transpile --file`), pasted as generated.

use pylic::trace::LimitExceeded;
use pylic::{NodeKind, Tracer};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// ```ignore
/// fn spin(mut x: f64) -> f64 {
///     loop {
///         if x > 0.0 {
///             x += 1.0;
///         }
///     }
/// }
/// ```
fn spin(mut x: f64) -> f64 {
    loop {
        let __pylic_c = if ::pylic::tracing() {
            ::pylic::site![x].record_if("spin::if@3:9", ::pylic::gt!(x, 0.0))
        } else {
            x > 0.0
        };
        if __pylic_c {
            x += 1.0;
        }
    }
}

/// ```ignore
/// fn count(n: u64) -> u64 {
///     let mut s = 0;
///     for i in 0..n {
///         s += i;
///     }
///     s
/// }
/// ```
fn count(n: u64) -> u64 {
    let mut s = 0;
    for i in 0..n {
        let __pylic_iter =
            ::pylic::instrument::Iteration::begin("count::for@3:5", ::pylic::site![i]);
        s += i;
    }
    let __pylic_v: u64 = s;
    ::pylic::ret!("count::tail@6:5", __pylic_v)
}

#[test]
fn an_endless_loop_is_stopped_with_a_limit_exceeded_payload() {
    let mut tracer = Tracer::<f64>::new().with_limit(1000);
    assert_eq!(tracer.limit(), Some(1000));
    let payload = catch_unwind(AssertUnwindSafe(|| tracer.run(|| spin(1.0))))
        .expect_err("the endless loop must be stopped");
    assert_eq!(
        LimitExceeded::from_panic(&*payload),
        Some(&LimitExceeded { limit: 1000 })
    );
    // The trace keeps the records made before the limit.
    assert_eq!(tracer.trace().len(), 1000);
    assert!(tracer.trace().nodes().all(|n| n.kind() == NodeKind::If));
    // The tape is detached again: nothing records after the run.
    assert!(!pylic::tracing());
}

#[test]
fn run_limited_reports_the_limit_as_an_error() {
    let mut tracer = Tracer::<f64>::new().with_limit(50);
    assert_eq!(
        tracer.run_limited(|| spin(1.0)),
        Err(LimitExceeded { limit: 50 })
    );
    // The same tracer runs a terminating simulator normally afterwards.
    assert_eq!(tracer.run_limited(|| count(10)), Ok(45));
    assert_eq!(tracer.trace().len(), 21);
}

#[test]
fn loop_ends_count_toward_the_limit_and_exactly_the_limit_is_allowed() {
    // count(10) makes 21 records: 10 starts, 10 ends and a return.
    let mut tracer = Tracer::<f64>::new().with_limit(21);
    assert_eq!(tracer.run_limited(|| count(10)), Ok(45));
    tracer.set_limit(Some(20));
    assert_eq!(
        tracer.run_limited(|| count(10)),
        Err(LimitExceeded { limit: 20 })
    );
    tracer.set_limit(None);
    assert_eq!(tracer.run_limited(|| count(1000)), Ok(499_500));
}

#[test]
fn other_panics_pass_through_run_limited() {
    let mut tracer = Tracer::<f64>::new().with_limit(10);
    let payload = catch_unwind(AssertUnwindSafe(|| {
        tracer.run_limited(|| -> u64 { panic!("simulator bug") })
    }))
    .expect_err("the panic must propagate");
    assert!(LimitExceeded::from_panic(&*payload).is_none());
    assert_eq!(payload.downcast_ref::<&str>(), Some(&"simulator bug"));
}

#[test]
fn a_simulator_that_catches_the_stop_keeps_being_stopped() {
    let mut tracer = Tracer::<f64>::new().with_limit(5);
    let caught = tracer.run(|| {
        let mut stops = 0;
        for _ in 0..3 {
            if catch_unwind(|| spin(1.0)).is_err() {
                stops += 1;
            }
        }
        stops
    });
    assert_eq!(caught, 3);
    assert_eq!(tracer.trace().len(), 5);
}

#[test]
fn the_error_says_what_happened() {
    assert_eq!(
        LimitExceeded { limit: 7 }.to_string(),
        "the run exceeded the step limit of 7 trace records"
    );
}
