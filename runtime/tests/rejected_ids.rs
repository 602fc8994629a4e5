//! Records whose ID the record filter rejects outright are judged at the site, from a
//! thread-local note the tape made the first time it rejected the ID in the run: they are still
//! counted against the step limit, and a note never outlives its run, nor leaks into a nested
//! run with another filter or back out of it.

mod common;

use common::{PREDICATES, XS, bump};
use pylic::predicate::Predicate;
use pylic::{RecordFilter, Tracer};

/// Calls `bump` on every input: an `if` labelled `inner` and a return per call.
fn bumps() -> f64 {
    XS.iter().map(|&x| bump(x)).sum()
}

/// A tracer keeping only what `text` reads.
fn filtered(text: &str) -> Tracer<f64> {
    let p: Predicate<f64> = text.parse().expect(text);
    Tracer::new().with_filter(RecordFilter::of([&p]).expect("no user functions"))
}

/// The IDs of a trace, in order.
fn ids(t: &Tracer<f64>) -> Vec<String> {
    (0..t.trace().len())
        .map(|k| t.trace().node(k).id().to_string())
        .collect()
}

#[test]
fn rejected_records_are_counted() {
    let mut whole = Tracer::<f64>::new();
    whole.run(bumps);
    let mut only_ifs = filtered(r#"if_or(filter(input, id == "inner"))"#);
    only_ifs.run(bumps);
    // Every return was rejected (most of them at the site), and counted all the same.
    assert!(ids(&only_ifs).iter().all(|id| id == "inner"));
    assert_eq!(only_ifs.trace().len(), XS.len());
    assert_eq!(only_ifs.records(), whole.records());
    // Whatever the filter rejects, at the site or on the tape, every record is counted.
    for text in PREDICATES {
        let mut t = filtered(text);
        t.run(bumps);
        assert_eq!(t.records(), whole.records(), "{text}");
    }
    // The step limit counts them too: the run stops on the same record as without the filter.
    for limit in 0..whole.records() {
        let mut limited = filtered(r#"if_or(filter(input, id == "inner"))"#).with_limit(limit);
        assert!(limited.run_limited(bumps).is_err(), "limit {limit}");
        assert_eq!(limited.records(), limit + 1, "limit {limit}");
    }
}

#[test]
fn a_rejected_id_is_recorded_again_by_the_next_run_and_around_a_nested_one() {
    let text = r#"last(filter(input, id == "bump::tail"), value) > 0"#;
    let mut returns = filtered(text);
    let mut only_ifs = filtered(r#"if_or(filter(input, id == "inner"))"#);
    let mut everything = Tracer::<f64>::new();
    // A run that rejects the returns, then one that keeps everything.
    only_ifs.run(bumps);
    everything.run(bumps);
    assert!(ids(&everything).iter().any(|id| id == "bump::tail"));
    // The outer run keeps the returns; a nested run in the middle rejects them.
    let (before, after) = returns.run(|| {
        let before = bump(0.5);
        only_ifs.run(bumps);
        let after = bump(0.25);
        (before, after)
    });
    assert!(ids(&only_ifs).iter().all(|id| id == "inner"));
    let tails = ids(&returns)
        .iter()
        .filter(|id| *id == "bump::tail")
        .count();
    assert_eq!(tails, 2, "{:?} ({before}, {after})", ids(&returns));
    // And the other way round: the outer run rejects, the nested one keeps.
    only_ifs.run(|| {
        bump(0.5);
        returns.run(bumps);
        bump(0.25);
    });
    assert!(ids(&only_ifs).iter().all(|id| id == "inner"));
    assert_eq!(
        ids(&returns)
            .iter()
            .filter(|id| *id == "bump::tail")
            .count(),
        XS.iter().filter(|&&x| x <= 1.0).count()
    );
}
