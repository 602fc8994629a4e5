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

use pylic::instrument::Iteration;
use pylic::predicate::{Predicate, TraceExpr};
use pylic::{NodeKind, RecordFilter, Trace, Tracer};

fn bump(x: f64) -> f64 {
    let tracing = ::pylic::tracing();
    let c = if !tracing {
        x > 1.0
    } else {
        ::pylic::instrument::traced(|| {
            ::pylic::record_if!("inner", [x], x > 1.0, ::pylic::gt!(x, 1.0))
        })
    };
    if c {
        return ::pylic::ret!("bump::return", x + 0.25);
    }
    ::pylic::ret!("bump::tail", x)
}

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
        let c = if !tracing {
            bump(x) > 2.0
        } else {
            ::pylic::instrument::traced(|| {
                ::pylic::record_if!("far", [x], bump(x) > 2.0, ::pylic::gt!(bump(x), 2.0))
            })
        };
        if c {
            x = 2.0;
        }
    }
    ::pylic::ret!("sim::tail", x)
}

const XS: [f64; 12] = [
    -0.7, 0.4, 0.9, -1.3, 0.2, 0.6, -0.1, 1.4, -2.0, 0.3, 0.8, -0.5,
];

/// Predicates of every shape the filter treats differently: flat conjunctions judged before the
/// record is made (IDs, kinds, loop and own variables), disjunctions and negations that need
/// the record, iteration nodes, returns, and aggregates.
const PREDICATES: [&str; 12] = [
    r#"if_or(filter(input, id == "hit" && t >= 3 && t <= 7 && i == 1))"#,
    r#"if_or(filter(input, id == "hit" && i == 2)) && if_or(filter(input, id == "far" && t == 5))"#,
    r#"if_or(filter(input, id == "hit" && v < -0.5))"#,
    r#"if_or(filter(input, id == "inner" && t == 9))"#,
    r#"if_or(filter(input, (id == "hit" || id == "far") && t == 4))"#,
    r#"if_or(filter(input, id == "hit" && !(i == 0)))"#,
    r#"count(filter(input, kind == "for_start" && i == 2)) > 3"#,
    r#"count(filter(input, kind == "for_end" && t == 2)) >= 1"#,
    r#"last(filter(input, id == "sim::tail"), value) > 0"#,
    r#"max_of(filter(input, id == "bump::return" && t >= 2), value) > 1.5"#,
    r#"if_or(filter(input, id == "hit" && t == 6)) || if_or(filter(input, id == "far"))"#,
    r#"count(filter(input, id == "hit")) > 10"#,
];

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
