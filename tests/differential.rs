//! Differential test of invariants 1 and 2 (docs/design.md): sample programs run original and
//! instrumented (with and without a tape) on thousands of random inputs give identical results
//! and identical panics, and on every IfNode the robustness sign agrees with the branch taken.
//!
//! The samples (`tests/samples/*.rs`) log every branch outcome, in order, so the IfNodes of a
//! trace can be checked against the log (`while` tests log `true` per iteration and `false` on
//! exit, and `if let` logs whether it matched).

use proptest::prelude::*;
use pylic::{NodeKind, trace};
use std::panic::{AssertUnwindSafe, catch_unwind};

// The samples are written to exercise the transpiler, not to please clippy.
#[allow(clippy::all)]
mod original {
    pub mod guards {
        include!("samples/guards.rs");
    }
    pub mod early {
        include!("samples/early.rs");
    }
    pub mod panics {
        include!("samples/panics.rs");
    }
    pub mod generic {
        include!("samples/generic.rs");
    }
}

#[allow(clippy::all)]
mod instrumented {
    pub mod guards {
        include!(concat!(env!("OUT_DIR"), "/samples/guards.rs"));
    }
    pub mod early {
        include!(concat!(env!("OUT_DIR"), "/samples/early.rs"));
    }
    pub mod panics {
        include!(concat!(env!("OUT_DIR"), "/samples/panics.rs"));
    }
    pub mod generic {
        include!(concat!(env!("OUT_DIR"), "/samples/generic.rs"));
    }
}

/// What one run produced: its value (or panic message) and its branch log.
type Outcome<T> = (Result<T, String>, Vec<bool>);

fn run<T>(f: impl FnOnce(&mut Vec<bool>) -> T) -> Outcome<T> {
    let mut log = Vec::new();
    let r = catch_unwind(AssertUnwindSafe(|| f(&mut log))).map_err(|e| {
        e.downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default()
    });
    (r, log)
}

/// Runs `plain` and `traced` (the same program, original and instrumented) without and with a
/// tape; asserts identical outcomes and that the IfNodes agree in number and sign with the log.
fn differential<T: PartialEq + std::fmt::Debug>(
    plain: impl Fn(&mut Vec<bool>) -> T,
    traced: impl Fn(&mut Vec<bool>) -> T,
) {
    let expected = run(&plain);
    let untraced = run(&traced);
    assert_eq!(
        untraced, expected,
        "instrumented code without a tape differs"
    );
    let (with_tape, tr) = trace::<f64, _>(|| run(&traced));
    assert_eq!(with_tape, expected, "instrumented code with a tape differs");
    let ifs: Vec<f64> = tr.if_nodes().map(|n| *n.robustness().unwrap()).collect();
    let log = &expected.1;
    assert_eq!(
        ifs.len(),
        log.len(),
        "one IfNode per logged branch; log {log:?}, robustness {ifs:?}"
    );
    for (k, (rho, taken)) in ifs.iter().zip(log).enumerate() {
        assert_eq!(
            *rho > 0.0,
            *taken,
            "IfNode {k}: robustness {rho} but branch taken = {taken}"
        );
        assert!(*rho != 0.0, "IfNode {k}: zero robustness");
    }
    let starts = tr
        .nodes()
        .filter(|n| n.kind() == NodeKind::ForIterStart)
        .count();
    let ends = tr
        .nodes()
        .filter(|n| n.kind() == NodeKind::ForIterEnd)
        .count();
    if expected.0.is_ok() {
        assert_eq!(starts, ends, "every iteration that starts ends");
    }
}

fn small_f64() -> impl Strategy<Value = f64> {
    // few distinct values, so that ties are frequent
    prop_oneof![(-3i32..=3).prop_map(f64::from), -5.0f64..5.0]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn guards_sum(v in prop::collection::vec(small_f64(), 0..6), idx in prop::collection::vec(0usize..8, 0..6)) {
        differential(
            |log| original::guards::guarded_sum(&v, &idx, log),
            |log| instrumented::guards::guarded_sum(&v, &idx, log),
        );
    }

    #[test]
    fn guards_classify(a in -12i64..12, b in -12i64..12, c: bool) {
        differential(
            |log| original::guards::classify(a, b, c, log),
            |log| instrumented::guards::classify(a, b, c, log),
        );
    }

    #[test]
    fn guards_compare(x in small_f64(), y in small_f64()) {
        differential(
            |log| original::guards::compare(x, y, log),
            |log| instrumented::guards::compare(x, y, log),
        );
    }

    #[test]
    fn guards_side_effects(limit in 0u32..10) {
        differential(
            |log| original::guards::side_effects(limit, log),
            |log| instrumented::guards::side_effects(limit, log),
        );
    }

    #[test]
    fn early_find(rows in prop::collection::vec(prop::collection::vec(-3i32..8, 0..4), 0..4), limit in 0i32..8) {
        differential(
            |log| original::early::find(&rows, limit, log),
            |log| instrumented::early::find(&rows, limit, log),
        );
    }

    #[test]
    fn early_parse(parts in prop::collection::vec(prop_oneof![Just("x".to_string()), (-5i64..50).prop_map(|x| x.to_string())], 1..5)) {
        let s = parts.join(",");
        differential(
            |log| original::early::parse_all(&s, log),
            |log| instrumented::early::parse_all(&s, log),
        );
    }

    #[test]
    fn early_countdown(n in 0u32..12, o in prop::option::of(0u32..5)) {
        differential(
            |log| original::early::countdown(n, o, log),
            |log| instrumented::early::countdown(n, o, log),
        );
    }

    #[test]
    fn panics_risky(v in prop::collection::vec(-60i32..120, 0..4), i in 0usize..5, d in -2i32..3) {
        differential(
            |log| original::panics::risky(&v, i, d, log),
            |log| instrumented::panics::risky(&v, i, d, log),
        );
    }

    #[test]
    fn generic_ball(thrust in prop::collection::vec(-2.0f64..2.0, 0..30), width in 1.0f64..5.0) {
        differential(
            |log| { let b = original::generic::simulate(&thrust, width, log); (b.x, b.v) },
            |log| { let b = instrumented::generic::simulate(&thrust, width, log); (b.x, b.v) },
        );
    }
}

/// The `?` exit of `parse_all` is recorded as a ReturnNode.
#[test]
fn try_exit_is_recorded() {
    let (r, tr) = trace::<f64, _>(|| instrumented::early::parse_all("1,x", &mut Vec::new()));
    assert!(r.is_err());
    let last = tr.node(tr.len() - 1);
    assert_eq!(last.kind(), NodeKind::Return);
    assert!(last.id().contains("try@"), "{}", last.id());
    let (r, tr) = trace::<f64, _>(|| instrumented::early::parse_all("1,2", &mut Vec::new()));
    assert_eq!(r, Ok(3));
    let returns: Vec<_> = tr
        .nodes()
        .filter(|n| n.kind() == NodeKind::Return)
        .collect();
    assert_eq!(
        returns.len(),
        1,
        "only the tail return, no spurious `?` record"
    );
    assert!(returns[0].id().contains("tail@"));
}
