//! Iterations a record filter keeps nothing of run untraced (`Iteration::begin_skipping`):
//! every predicate's robustness stays the same bit for bit, the filtered trace holds the same
//! records as without skipping, and only the records of skipped iterations go uncounted.
//!
//! `sim` is the transpiler's output shape, with skipping, for this plain source (the summaries
//! are what the crate index gives it: every ID and bound name the records inside may have):
//!
//! ```ignore
//! fn sim(xs: &[f64]) -> f64 {
//!     let mut x = 0.0;
//!     for t in 0..xs.len() {
//!         x += xs[t];
//!         for i in 0..3usize {
//!             let v = x - i as f64;
//!             if v < 0.0 { // ID: hit
//!                 x += 0.5;
//!             }
//!         }
//!         if bump(x) > 2.0 { // ID: far
//!             x = 2.0;
//!         }
//!     }
//!     x
//! }
//!
//! fn bump(x: f64) -> f64 {
//!     if x > 1.0 { // ID: inner
//!         return x + 0.25;
//!     }
//!     x
//! }
//! ```

mod common;

use common::{PREDICATES, XS, far};
use pylic::predicate::Predicate;
use pylic::{RecordFilter, Trace, Tracer};

fn plain_bump(x: f64) -> f64 {
    if x > 1.0 { x + 0.25 } else { x }
}

/// The plain body of the inner loop, and the instrumented one (the source's body).
fn step_i(x: &mut f64, i: usize, tracing: bool) {
    let v = *x - i as f64;
    let c = if !tracing {
        v < 0.0
    } else {
        ::pylic::instrument::traced(|| {
            ::pylic::record_if!("hit", [v], v < 0.0, ::pylic::lt!(v, 0.0))
        })
    };
    if c {
        *x += 0.5;
    }
}

/// The outer body's summary: every ID its records may have and every name they may bind.
static OUTER: pylic::instrument::Body = pylic::instrument::Body {
    ids: &[
        "sim::for_i",
        "hit",
        "far",
        "inner",
        "bump::return",
        "bump::tail",
    ],
    names: &["i", "v", "x"],
};

/// The same, as if the body also bound `t` (no iteration may then be skipped on `t`).
static OUTER_BINDING_T: pylic::instrument::Body = pylic::instrument::Body {
    ids: &[
        "sim::for_i",
        "hit",
        "far",
        "inner",
        "bump::return",
        "bump::tail",
    ],
    names: &["i", "v", "x", "t"],
};

/// An iteration of the inner loop: the source's body, untraced, when the iteration `skips`.
fn inner_step(x: &mut f64, i: usize, skips: bool, tracing: bool) {
    if skips {
        let _untraced = pylic::instrument::untraced();
        step_i(x, i, pylic::tracing());
    } else {
        step_i(x, i, tracing);
    }
}

/// The outer loop's body as the source has it, run untraced for a skipped iteration.
fn skipped_step(mut x: f64, input: f64) -> f64 {
    assert!(!pylic::tracing(), "a skipped body runs untraced");
    x += input;
    for i in 0..3usize {
        step_i(&mut x, i, false);
    }
    if plain_bump(x) > 2.0 { 2.0 } else { x }
}

/// `sim` with skipping; `outer` is the outer loop's body summary.
#[allow(clippy::needless_range_loop)]
fn sim_with(xs: &[f64], outer: &'static pylic::instrument::Body) -> f64 {
    let tracing = ::pylic::tracing();
    let mut x = 0.0;
    for t in 0..xs.len() {
        let step = if tracing {
            pylic::__use_capture!();
            pylic::instrument::Iteration::begin_skipping("sim::for_t", &pylic::__vars![t], outer)
        } else {
            pylic::instrument::Iteration::inactive("sim::for_t")
        };
        if step.skips() {
            let _untraced = pylic::instrument::untraced();
            x = skipped_step(x, xs[t]);
        } else {
            x += xs[t];
            for i in 0..3usize {
                let it =
                    ::pylic::iteration!(tracing; "sim::for_i"; i; skip ids ["hit"] names ["v"]);
                inner_step(&mut x, i, it.skips(), tracing);
            }
            x = far(x, tracing);
        }
    }
    ::pylic::ret!("sim::tail", x)
}

fn sim(xs: &[f64]) -> f64 {
    sim_with(xs, &OUTER)
}

/// `sim` as the transpiler emits it: each summarised loop runs from a `Loop` made before it
/// (`for_loop!`), which judges most iterations without the tape.
#[allow(clippy::needless_range_loop)]
fn sim_loops(xs: &[f64]) -> f64 {
    let tracing = ::pylic::tracing();
    let mut x = 0.0;
    {
        let outer = ::pylic::for_loop!(
            tracing; "sim::for_t"; t;
            skip ids ["sim::for_i", "hit", "far", "inner", "bump::return", "bump::tail"]
            names ["i", "v", "x"]
        );
        for t in 0..xs.len() {
            let step = ::pylic::iteration!(tracing; "sim::for_t"; t; loop outer);
            if step.skips() {
                let _untraced = pylic::instrument::untraced();
                x = skipped_step(x, xs[t]);
            } else {
                x += xs[t];
                {
                    let inner =
                        ::pylic::for_loop!(tracing; "sim::for_i"; i; skip ids ["hit"] names ["v"]);
                    for i in 0..3usize {
                        let it = ::pylic::iteration!(tracing; "sim::for_i"; i; loop inner);
                        inner_step(&mut x, i, it.skips(), tracing);
                    }
                }
                x = far(x, tracing);
            }
        }
    }
    ::pylic::ret!("sim::tail", x)
}

fn describe(t: &Trace<f64>) -> Vec<(String, String)> {
    (0..t.len())
        .map(|k| {
            let n = t.node(k);
            let vars: Vec<String> = n.prog_state().map(|(x, v)| format!("{x}={v:?}")).collect();
            (format!("{} {:?}", n.id(), n.kind()), vars.join(","))
        })
        .collect()
}

#[test]
fn skipped_iterations_change_no_robustness_and_no_kept_record() {
    let mut whole = Tracer::<f64>::new();
    whole.run(|| sim(&XS));
    let whole = whole.trace().clone();
    let mut skipped_somewhere = 0;
    for text in PREDICATES {
        let p: Predicate<f64> = text.parse().expect(text);
        let filter = RecordFilter::of([&p]).expect("no user functions");
        let mut skipping = Tracer::new().with_filter(filter.clone());
        let x = skipping.run(|| sim(&XS));
        assert_eq!(x.to_bits(), sim(&XS).to_bits(), "{text}: the run changed");
        let mut reference = Tracer::new().with_filter(filter).with_skipping(false);
        reference.run(|| sim(&XS));
        assert_eq!(
            p.robustness(skipping.trace()).to_bits(),
            p.robustness(&whole).to_bits(),
            "{text}"
        );
        assert_eq!(
            describe(skipping.trace()),
            describe(reference.trace()),
            "{text}"
        );
        // Without skipping every record is counted; skipped iterations' records are not made.
        assert_eq!(reference.records(), whole.len(), "{text}");
        assert!(skipping.records() <= whole.len(), "{text}");
        if skipping.records() < whole.len() {
            skipped_somewhere += 1;
        }
    }
    // Guards on `t`, on `i` and IDs absent from a body all skip; `v` and bare IDs do not.
    assert!(
        skipped_somewhere >= 8,
        "{skipped_somewhere} predicates skipped"
    );
}

#[test]
fn an_iteration_is_skipped_only_on_what_its_body_cannot_rebind() {
    let p: Predicate<f64> = PREDICATES[0].parse().unwrap();
    let filter = RecordFilter::of([&p]).unwrap();
    let count = |outer: &'static pylic::instrument::Body| {
        let mut tracer = Tracer::<f64>::new().with_filter(filter.clone());
        tracer.run(|| sim_with(&XS, outer));
        tracer.records()
    };
    let mut whole = Tracer::<f64>::new();
    whole.run(|| sim(&XS));
    // `t` is tested: when the outer body may bind `t`, its iterations all run traced (only the
    // inner loop skips, on `i`); when it may not, those with `t` outside 3..=7 are skipped.
    let t_bound = count(&OUTER_BINDING_T);
    let t_free = count(&OUTER);
    assert!(t_free < t_bound, "{t_free} vs {t_bound}");
    assert!(t_bound < whole.trace().len());
}

#[test]
fn without_a_filter_nothing_is_skipped() {
    let mut whole = Tracer::<f64>::new();
    let x = whole.run(|| sim(&XS));
    assert_eq!(x.to_bits(), sim(&XS).to_bits());
    let mut reference = Tracer::<f64>::new().with_skipping(false);
    reference.run(|| sim(&XS));
    assert_eq!(describe(whole.trace()), describe(reference.trace()));
    assert_eq!(whole.records(), whole.trace().len());
}

#[test]
fn tracing_resumes_after_a_panic_in_a_skipped_body() {
    let p: Predicate<f64> = r#"if_or(filter(input, id == "hit" && i == 7))"#.parse().unwrap();
    let mut tracer = Tracer::<f64>::new().with_filter(RecordFilter::of([&p]).unwrap());
    let after = tracer.run(|| {
        let caught = std::panic::catch_unwind(|| {
            for i in 0..3usize {
                let it = ::pylic::iteration!(true; "loop"; i; skip ids ["hit"] names []);
                assert!(it.skips(), "no `i == 7`");
                let _untraced = pylic::instrument::untraced();
                assert!(!pylic::tracing());
                if i == 1 {
                    panic!("inside a skipped body");
                }
            }
        });
        assert!(caught.is_err());
        pylic::tracing()
    });
    assert!(after, "the tape is active again after the unwind");
    assert!(!pylic::tracing());
}

/// One summary for two loops (identical summaries may share an address): the plan made at the
/// first loop remembers where `i` sits among its own variables; the second loop captures them
/// in another order.
static SHARED: pylic::instrument::Body = pylic::instrument::Body {
    ids: &["hit"],
    names: &["v"],
};

/// Two loops with the same summary, capturing `(a, i)` and `(i, a)`; `a = 10 + i`.
fn two_loops(skip: bool) -> f64 {
    let mut x = 0.0;
    for order in 0..2 {
        for i in 0..3usize {
            let a = 10 + i;
            pylic::__use_capture!();
            let it = if order == 0 {
                pylic::instrument::Iteration::begin_skipping("a_i", &pylic::__vars![a, i], &SHARED)
            } else {
                pylic::instrument::Iteration::begin_skipping("i_a", &pylic::__vars![i, a], &SHARED)
            };
            assert!(skip || !it.skips());
            if it.skips() {
                let _untraced = pylic::instrument::untraced();
                step_i(&mut x, i, false);
            } else {
                step_i(&mut x, i, true);
            }
        }
    }
    x
}

#[test]
fn loops_sharing_a_summary_judge_their_own_variables() {
    let p: Predicate<f64> = r#"if_or(filter(input, id == "hit" && i == 1))"#.parse().unwrap();
    let filter = RecordFilter::of([&p]).unwrap();
    let mut skipping = Tracer::<f64>::new().with_filter(filter.clone());
    skipping.run(|| two_loops(true));
    let mut reference = Tracer::<f64>::new()
        .with_filter(filter)
        .with_skipping(false);
    reference.run(|| two_loops(false));
    // Both loops keep their `i == 1` iteration (reading `a == 11` there would skip it) and
    // skip the others.
    assert_eq!(describe(skipping.trace()), describe(reference.trace()));
    let hits = describe(skipping.trace())
        .iter()
        .filter(|(id, _)| id.starts_with("hit"))
        .count();
    assert_eq!(hits, 2);
    assert_eq!(
        p.robustness(skipping.trace()).to_bits(),
        p.robustness(reference.trace()).to_bits()
    );
    assert!(skipping.records() < reference.records());
}

#[test]
fn loops_judge_iterations_as_the_tape_does() {
    let mut whole = Tracer::<f64>::new();
    whole.run(|| sim_loops(&XS));
    let whole = whole.trace().clone();
    let mut reference_whole = Tracer::<f64>::new();
    reference_whole.run(|| sim(&XS));
    assert_eq!(describe(&whole), describe(reference_whole.trace()));
    for text in PREDICATES {
        let p: Predicate<f64> = text.parse().expect(text);
        let filter = RecordFilter::of([&p]).expect("no user functions");
        let mut looped = Tracer::new().with_filter(filter.clone());
        let x = looped.run(|| sim_loops(&XS));
        assert_eq!(x.to_bits(), sim(&XS).to_bits(), "{text}: the run changed");
        // The tape judging every iteration: the same records kept, the same records counted.
        let mut taped = Tracer::new().with_filter(filter);
        taped.run(|| sim(&XS));
        assert_eq!(describe(looped.trace()), describe(taped.trace()), "{text}");
        assert_eq!(looped.records(), taped.records(), "{text}");
        assert_eq!(
            p.robustness(looped.trace()).to_bits(),
            p.robustness(&whole).to_bits(),
            "{text}"
        );
    }
}

#[test]
fn loops_stop_at_the_step_limit_where_the_tape_does() {
    // Every limit up to the whole run's count: the run stops at the same record, with the
    // same records kept, whether the tape or the `Loop` counted the skipped iterations.
    for text in [PREDICATES[0], PREDICATES[1], PREDICATES[3]] {
        let p: Predicate<f64> = text.parse().expect(text);
        let filter = RecordFilter::of([&p]).expect("no user functions");
        let mut unlimited = Tracer::new().with_filter(filter.clone());
        unlimited.run(|| sim(&XS));
        let total = unlimited.records();
        let mut stopped = 0;
        for limit in 0..=total + 1 {
            let mut looped = Tracer::new().with_filter(filter.clone()).with_limit(limit);
            let a = looped.run_limited(|| sim_loops(&XS));
            let mut taped = Tracer::new().with_filter(filter.clone()).with_limit(limit);
            let b = taped.run_limited(|| sim(&XS));
            assert_eq!(a.is_ok(), b.is_ok(), "{text}, limit {limit}");
            assert_eq!(a.is_ok(), limit >= total, "{text}, limit {limit}");
            assert_eq!(looped.records(), taped.records(), "{text}, limit {limit}");
            assert_eq!(
                describe(looped.trace()),
                describe(taped.trace()),
                "{text}, limit {limit}"
            );
            stopped += usize::from(a.is_err());
        }
        assert_eq!(stopped, total, "{text}");
    }
}

#[test]
fn loops_with_more_guards_than_fit_inline_ask_the_tape() {
    // Four tests, each guarded on `i`: more than a `Loop` holds inline (three tests).
    let text = r#"if_or(filter(input, id == "hit" && i == 0 && t == 1)) && if_or(filter(input, id == "hit" && i == 1 && t == 2)) && if_or(filter(input, id == "hit" && i == 2 && t == 3)) && if_or(filter(input, id == "hit" && i == 2 && t == 4))"#;
    let p: Predicate<f64> = text.parse().unwrap();
    let filter = RecordFilter::of([&p]).unwrap();
    let mut looped = Tracer::new().with_filter(filter.clone());
    looped.run(|| sim_loops(&XS));
    let mut taped = Tracer::new().with_filter(filter);
    taped.run(|| sim(&XS));
    assert_eq!(describe(looped.trace()), describe(taped.trace()));
    assert_eq!(looped.records(), taped.records());
    let mut whole = Tracer::<f64>::new();
    whole.run(|| sim(&XS));
    assert_eq!(
        p.robustness(looped.trace()).to_bits(),
        p.robustness(whole.trace()).to_bits()
    );
    assert!(looped.records() < whole.records());
}
