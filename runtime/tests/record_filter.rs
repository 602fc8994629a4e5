//! The record filter judges `if`s before they are made and opens loop iterations lazily; what it
//! keeps must be exactly what the whole trace holds of the records its predicates can read (with
//! their enclosing iterations), so that every predicate's robustness is the same bit for bit,
//! and the step limit must count the same records as on the whole trace.
//!
//! `sim` below is the transpiler's output shape for this plain source (`record_if!` for the
//! `if`s, `iteration!` for the loops):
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
use pylic::instrument::Iteration;
use pylic::predicate::{Predicate, TraceExpr};
use pylic::{NodeKind, RecordFilter, Trace, Tracer};

// The loop variable is what the predicates read (`t`), as in the maze's simulator.
#[allow(clippy::needless_range_loop)]
fn sim(xs: &[f64]) -> f64 {
    let tracing = ::pylic::tracing();
    let mut x = 0.0;
    for t in 0..xs.len() {
        let _step = Iteration::begin("sim::for_t", ::pylic::site![tracing; t]);
        x += xs[t];
        for i in 0..3usize {
            // The transpiler's form; the outer loop uses the two-call form of hand-written code.
            let _obstacle = ::pylic::iteration!(tracing; "sim::for_i"; i);
            let v = x - i as f64;
            let c = if !tracing {
                v < 0.0
            } else {
                ::pylic::instrument::traced(|| {
                    ::pylic::record_if!("hit", [v], v < 0.0, ::pylic::lt!(v, 0.0))
                })
            };
            if c {
                x += 0.5;
            }
        }
        // The condition calls an instrumented function: its records are made while the `if`'s
        // site is open.
        x = far(x, tracing);
    }
    ::pylic::ret!("sim::tail", x)
}

/// The records of `whole` a filtered trace must hold for `filter`: those it keeps, with every
/// iteration that encloses one, in order, as (ID, kind, own variables) triples.
fn expected(whole: &Trace<f64>, filter: &RecordFilter<f64>) -> Vec<(String, NodeKind, String)> {
    let mut keep = vec![false; whole.len()];
    for f in filter.tests() {
        let e = TraceExpr::Filter(Box::new(TraceExpr::Input), f.clone());
        for k in e.select(whole) {
            keep[k as usize] = true;
        }
    }
    // Enclosing iterations: their start node and, when something inside is kept, their end.
    let mut stack: Vec<usize> = Vec::new();
    let mut needed = keep.clone();
    let mut has_kept = vec![false; whole.len()];
    for k in 0..whole.len() {
        match whole.node(k).kind() {
            NodeKind::ForIterStart => stack.push(k),
            NodeKind::ForIterEnd => {
                let start = stack.pop().expect("balanced");
                if has_kept[start] || keep[start] || keep[k] {
                    needed[start] = true;
                    if let Some(&outer) = stack.last() {
                        has_kept[outer] = true;
                    }
                }
            }
            _ => {}
        }
        if keep[k]
            && let Some(&open) = stack.last()
        {
            has_kept[open] = true;
        }
    }
    (0..whole.len())
        .filter(|&k| needed[k])
        .map(|k| describe(whole, k))
        .collect()
}

fn describe(t: &Trace<f64>, k: usize) -> (String, NodeKind, String) {
    let n = t.node(k);
    let vars: Vec<String> = n.prog_state().map(|(x, v)| format!("{x}={v:?}")).collect();
    (n.id().to_string(), n.kind(), vars.join(","))
}

#[test]
fn filtered_traces_hold_exactly_the_kept_records_and_their_iterations() {
    let mut whole = Tracer::<f64>::new();
    whole.run(|| sim(&XS));
    let whole = whole.trace();
    for text in PREDICATES {
        let p: Predicate<f64> = text.parse().expect(text);
        let filter = RecordFilter::of([&p]).expect("no user functions");
        let mut tracer = Tracer::new().with_filter(filter.clone());
        let x = tracer.run(|| sim(&XS));
        assert_eq!(x.to_bits(), sim(&XS).to_bits(), "{text}: the run changed");
        let filtered = tracer.trace();
        assert_eq!(
            p.robustness(filtered).to_bits(),
            p.robustness(whole).to_bits(),
            "{text}"
        );
        let got: Vec<_> = (0..filtered.len()).map(|k| describe(filtered, k)).collect();
        let want = expected(whole, &filter);
        // Ends of iterations are kept only when the filter asks for them.
        let want: Vec<_> = want
            .into_iter()
            .filter(|(_, kind, _)| *kind != NodeKind::ForIterEnd || text.contains("for_end"))
            .collect();
        assert_eq!(got, want, "{text}");
        assert!(filtered.len() < whole.len(), "{text}: nothing was filtered");
        // The step limit counts every record made, kept or not.
        assert_eq!(tracer.records(), whole.len(), "{text}");
    }
}

#[test]
fn a_filtered_run_is_stopped_by_the_step_limit_at_the_same_record() {
    let mut whole = Tracer::<f64>::new();
    whole.run(|| sim(&XS));
    let n = whole.trace().len();
    let p: Predicate<f64> = PREDICATES[0].parse().unwrap();
    for limit in [n - 1, n / 2, 7] {
        let mut plain = Tracer::<f64>::new().with_limit(limit);
        let mut filtered = Tracer::<f64>::new()
            .with_limit(limit)
            .with_filter(RecordFilter::of([&p]).unwrap());
        assert!(plain.run_limited(|| sim(&XS)).is_err());
        assert!(filtered.run_limited(|| sim(&XS)).is_err(), "limit {limit}");
        assert_eq!(filtered.records(), plain.records(), "limit {limit}");
        // and the next run on the same tracer starts clean
        filtered.set_limit(None);
        filtered.run(|| sim(&XS));
        assert_eq!(filtered.records(), n);
    }
    assert!(
        Tracer::<f64>::new()
            .with_limit(n)
            .run_limited(|| sim(&XS))
            .is_ok()
    );
}

#[test]
fn one_tracer_gives_each_new_filter_its_own_records() {
    // The tape caches each filter's verdict per ID; a new filter must not see the old one's.
    let mut whole = Tracer::<f64>::new();
    whole.run(|| sim(&XS));
    let whole = whole.trace().clone();
    let mut tracer = Tracer::<f64>::new();
    for text in PREDICATES.iter().chain(PREDICATES.iter().rev()) {
        let p: Predicate<f64> = text.parse().expect(text);
        let filter = RecordFilter::of([&p]).expect("no user functions");
        tracer.set_filter(Some(filter.clone()));
        tracer.run(|| sim(&XS));
        let mut fresh = Tracer::new().with_filter(filter);
        fresh.run(|| sim(&XS));
        let got: Vec<_> = (0..tracer.trace().len())
            .map(|k| describe(tracer.trace(), k))
            .collect();
        let want: Vec<_> = (0..fresh.trace().len())
            .map(|k| describe(fresh.trace(), k))
            .collect();
        assert_eq!(got, want, "{text}");
        assert_eq!(
            p.robustness(tracer.trace()).to_bits(),
            p.robustness(&whole).to_bits(),
            "{text}"
        );
    }
}

#[test]
fn a_filter_of_more_tests_than_a_mask_holds_keeps_the_same_records() {
    // 70 tests: more than the 64 bits of the per-ID mask, so the tape judges each record
    // against every test's text.
    let text = (0..70)
        .map(|k| {
            format!(
                r#"if_or(filter(input, id == "hit" && t == {} && i == {}))"#,
                k % 12,
                k % 3
            )
        })
        .collect::<Vec<_>>()
        .join(" || ");
    let p: Predicate<f64> = text.parse().expect("70 disjuncts");
    let filter = RecordFilter::of([&p]).expect("no user functions");
    assert!(filter.tests().len() > 64, "{} tests", filter.tests().len());
    let mut whole = Tracer::<f64>::new();
    whole.run(|| sim(&XS));
    let mut tracer = Tracer::new().with_filter(filter.clone());
    tracer.run(|| sim(&XS));
    assert_eq!(
        p.robustness(tracer.trace()).to_bits(),
        p.robustness(whole.trace()).to_bits()
    );
    let got: Vec<_> = (0..tracer.trace().len())
        .map(|k| describe(tracer.trace(), k))
        .collect();
    let want: Vec<_> = expected(whole.trace(), &filter)
        .into_iter()
        .filter(|(_, kind, _)| *kind != NodeKind::ForIterEnd)
        .collect();
    assert_eq!(got, want);
}
