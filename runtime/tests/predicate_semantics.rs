//! Appendix B, one rule at a time, on small hand-built traces against values computed by hand;
//! plus the answers the paper leaves open (empty if_or, division by zero, NaN, ties).

mod predicate_support;

use predicate_support::{Ev, maze, script};
use pylic::NodeKind;
use pylic::predicate::*;

/// Nodes:
/// 0 If "a"  rob  2   x=1 v=-2
/// 1 If "b"  rob -3   x=5 v=3
/// 2 ForIterStart "loop"  k=0
/// 3 If "a"  rob -1   x=7 v=1  (and k=0 through the loop)
/// 4 ForIterEnd "loop"    k=0
/// 5 Return "ret" 4       x=4
fn small() -> pylic::Trace<f64> {
    script(&[
        Ev::If("a", 2.0, 1.0),
        Ev::If("b", -3.0, 5.0),
        Ev::Loop(0, vec![Ev::If("a", -1.0, 7.0)]),
        Ev::Ret(4.0),
    ])
}

fn rho(p: &Predicate<f64>) -> f64 {
    p.robustness(&small())
}

fn only(name: &str) -> TraceExpr<f64> {
    filter(input(), id(name))
}

#[test]
fn the_small_trace_is_as_documented() {
    let t = small();
    let kinds: Vec<_> = t.nodes().map(|n| n.kind()).collect();
    use NodeKind::*;
    assert_eq!(kinds, vec![If, If, ForIterStart, If, ForIterEnd, Return]);
    assert_eq!(t.node(3).var("k").and_then(|v| v.as_int()), Some(0));
    assert_eq!(*t.node(1).robustness().unwrap(), -3.0);
}

#[test]
fn input_is_the_whole_trace() {
    let t = small();
    assert_eq!(input::<f64>().select(&t), vec![0, 1, 2, 3, 4, 5]);
    assert_eq!(count(input::<f64>()).value(&t), 6.0);
}

#[test]
fn if_or_is_the_max_truth_value_of_the_ifnodes() {
    assert_eq!(rho(&if_or(input())), 2.0);
    assert_eq!(rho(&if_or(only("b"))), -3.0);
    assert_eq!(rho(&if_or(only("a"))), 2.0);
    // non-If nodes (loop, return) do not take part
    assert_eq!(rho(&if_or(filter(input(), has("k")))), -1.0);
}

#[test]
fn if_or_without_ifnodes_is_minus_infinity() {
    let none = if_or(filter(input(), kind(NodeKind::Return)));
    assert_eq!(rho(&none), f64::NEG_INFINITY);
    let e = none.evaluate(&small());
    assert!(!e.satisfied && !e.nan);
    assert_eq!(rho(&!none.clone()), f64::INFINITY);
    assert_eq!(rho(&if_or(filter(input(), false))), f64::NEG_INFINITY);
    assert_eq!(
        if_or(input()).robustness(&pylic::Trace::<f64>::new()),
        f64::NEG_INFINITY
    );
}

#[test]
fn not_negates() {
    assert_eq!(rho(&!if_or(only("b"))), 3.0);
    assert_eq!(rho(&!!if_or(only("b"))), -3.0);
}

#[test]
fn and_is_min() {
    assert_eq!(rho(&(if_or(only("a")) & if_or(only("b")))), -3.0);
    assert_eq!(rho(&if_or(only("b")).and(!if_or(only("b")))), -3.0);
}

#[test]
fn or_is_max() {
    assert_eq!(rho(&(if_or(only("a")) | if_or(only("b")))), 2.0);
    assert_eq!(rho(&(!if_or(only("a")) | if_or(only("b")))), -2.0);
}

#[test]
fn less_than_is_y_minus_x() {
    // last x is 4 (the return node)
    assert_eq!(rho(&last(input(), "x").lt(5.0)), 1.0);
    assert_eq!(rho(&last(input(), "x").lt(3.0)), -1.0);
}

#[test]
fn greater_than_is_x_minus_y() {
    assert_eq!(rho(&last(input(), "x").gt(5.0)), -1.0);
    assert_eq!(rho(&last(input(), "x").gt(3.0)), 1.0);
}

#[test]
fn non_strict_comparisons_have_the_strict_robustness_and_differ_at_ties_in_holds() {
    let t = small();
    let n = || count(input::<f64>());
    for (strict, loose) in [(n().lt(6), n().le(6)), (n().gt(6), n().ge(6))] {
        assert_eq!(strict.robustness(&t), 0.0);
        assert_eq!(loose.robustness(&t), 0.0);
        assert!(!strict.holds(&t));
        assert!(loose.holds(&t));
        assert!(
            !loose.evaluate(&t).satisfied,
            "a robustness of 0 is not satisfied"
        );
    }
    assert_eq!(n().le(7).robustness(&t), n().lt(7).robustness(&t));
    assert_eq!(n().ge(2).robustness(&t), n().gt(2).robustness(&t));
}

#[test]
fn filter_keeps_the_nodes_f_accepts() {
    let t = small();
    assert_eq!(only("a").select(&t), vec![0, 3]);
    assert_eq!(
        filter(input::<f64>(), kind(NodeKind::Return)).select(&t),
        vec![5]
    );
    assert_eq!(
        filter(input::<f64>(), !kind(NodeKind::If)).select(&t),
        vec![2, 4, 5]
    );
    assert_eq!(
        filter(input::<f64>(), var("x").gt(4)).select(&t),
        vec![1, 3]
    );
    assert_eq!(
        filter(input::<f64>(), var("x").gt(4) | id("a")).select(&t),
        vec![0, 1, 3]
    );
    assert_eq!(
        filter(input::<f64>(), true).select(&t),
        vec![0, 1, 2, 3, 4, 5]
    );
    // nested filters: the outer filter sees the inner's nodes
    assert_eq!(filter(only("a"), var("x").lt(5)).select(&t), vec![0]);
}

#[test]
fn filter_comparisons_on_unbound_variables_are_false() {
    let t = small();
    assert_eq!(
        filter(input::<f64>(), var("k").eq(0)).select(&t),
        vec![2, 3, 4]
    );
    // documented: the negation of a comparison on an unbound variable is true
    assert_eq!(
        filter(input::<f64>(), !var("k").eq(0)).select(&t),
        vec![0, 1, 5]
    );
    assert_eq!(filter(input::<f64>(), has("k")).select(&t), vec![2, 3, 4]);
    assert_eq!(
        filter(input::<f64>(), var("k").ne(1)).select(&t),
        vec![2, 3, 4]
    );
}

#[test]
fn filter_values_do_arithmetic() {
    let t = small();
    // x - v: node 0: 1 - -2 = 3; node 1: 5 - 3 = 2; node 3: 7 - 1 = 6; node 5 has no v
    assert_eq!(
        filter(input::<f64>(), (var("x") - var("v")).ge(3)).select(&t),
        vec![0, 3]
    );
    assert_eq!(
        filter(input::<f64>(), (var("x") * 2.0 / var("x")).eq(2)).select(&t),
        vec![0, 1, 3, 5]
    );
    assert_eq!(
        filter(input::<f64>(), (-var("x")).lt(-6)).select(&t),
        vec![3]
    );
}

#[test]
fn user_filters_see_the_trace_they_filter_and_the_index_in_it() {
    let t = small();
    let every_other = UserFilter::new("every_other", |view: TraceView<'_, f64>, i| {
        assert_eq!(view.len(), 3, "the IfNodes of the small trace");
        i % 2 == 0
    });
    let e = filter(filter(input(), kind(NodeKind::If)), every_other);
    assert_eq!(e.select(&t), vec![0, 3]);
    assert_eq!(if_or(e).robustness(&t), 2.0);
}

#[test]
fn user_functions_get_the_filtered_trace() {
    let t = small();
    let sum_x = UserFn::new("sum_x", |view: TraceView<'_, f64>| {
        view.nodes().filter_map(|n| n.var("x")?.as_f64()).sum()
    });
    assert_eq!(sum_x.of(only("a")).value(&t), 8.0);
    assert_eq!(sum_x.of(input()).value(&t), 1.0 + 5.0 + 7.0 + 4.0);
    assert_eq!(rho(&sum_x.of(only("a")).gt(10.0)), -2.0);
}

#[test]
fn arithmetic_is_as_written() {
    let t = small();
    let n = || count(input::<f64>());
    assert_eq!(((n() + 2.0) * 3.0 / 4.0 - 1.0).value(&t), 5.0);
    assert_eq!((10.0 - n()).value(&t), 4.0);
    assert_eq!((-n()).value(&t), -6.0);
    assert_eq!((n() * n() / n()).value(&t), 6.0);
    assert_eq!(rho(&((n() + 2.0) * 3.0 / 4.0 - 1.0).gt(4.5)), 0.5);
}

#[test]
fn constants_are_lifted() {
    let t = small();
    assert_eq!(constant::<f64>(2.5).value(&t), 2.5);
    assert_eq!(rho(&constant(1.0).lt(constant(3.5))), 2.5);
    assert_eq!(rho(&constant(1.0).lt(3)), 2.0);
}

#[test]
fn aggregates_read_variables() {
    let t = small();
    assert_eq!(first(input::<f64>(), "x").value(&t), 1.0);
    assert_eq!(last(input::<f64>(), "x").value(&t), 4.0);
    assert_eq!(min_of(input::<f64>(), "x").value(&t), 1.0);
    assert_eq!(max_of(input::<f64>(), "x").value(&t), 7.0);
    assert_eq!(first(input::<f64>(), "k").value(&t), 0.0);
    assert_eq!(last(only("a"), "v").value(&t), 1.0);
    assert_eq!(count(only("a")).value(&t), 2.0);
    let empty = || filter(input::<f64>(), false);
    assert!(first(empty(), "x").value(&t).is_nan());
    assert!(last(empty(), "x").value(&t).is_nan());
    assert_eq!(min_of(empty(), "x").value(&t), f64::INFINITY);
    assert_eq!(max_of(empty(), "x").value(&t), f64::NEG_INFINITY);
    assert_eq!(count(empty()).value(&t), 0.0);
}

#[test]
fn division_by_zero_follows_ieee() {
    let t = small();
    let n = || count(input::<f64>());
    assert_eq!((n() / 0.0).value(&t), f64::INFINITY);
    assert_eq!((-n() / 0.0).value(&t), f64::NEG_INFINITY);
    let e = (n() / 0.0).gt(0).evaluate(&t);
    assert!(e.satisfied && !e.nan);
    let e = (constant(0.0) / 0.0).gt(-1.0).evaluate(&t);
    assert!(e.robustness.is_nan() && e.nan && !e.satisfied);
}

#[test]
fn nan_propagates_through_min_max_and_negation_and_is_never_satisfied() {
    let t = small();
    let nan = || (constant::<f64>(0.0) / 0.0).gt(1.0);
    let pos = || if_or(input::<f64>()); // 2
    let neg = || if_or(only("b")); // -3
    for p in [
        nan() & pos(),
        pos() & nan(),
        nan() | pos(),
        neg() | nan(),
        nan() & neg(),
        !nan(),
        !(nan() & neg()),
    ] {
        let e = p.evaluate(&t);
        assert!(e.robustness.is_nan(), "{p}");
        assert!(e.nan && !e.satisfied, "{p}");
    }
}

#[test]
fn a_nan_ifnode_makes_if_or_nan() {
    let t = script(&[
        Ev::If("a", 5.0, 0.0),
        Ev::If("a", f64::NAN, 0.0),
        Ev::If("a", 9.0, 0.0),
    ]);
    let e = if_or(filter(input(), id("a"))).evaluate(&t);
    assert!(e.nan && !e.satisfied);
    // a filter comparison with NaN is false: the node is not selected
    let t = script(&[Ev::If("a", 5.0, f64::NAN), Ev::If("a", -1.0, 2.0)]);
    assert_eq!(filter(input::<f64>(), var("x").ne(3)).select(&t), vec![1]);
    // a NaN variable read by an aggregate is NaN
    assert!(max_of(input::<f64>(), "x").value(&t).is_nan());
}

#[test]
fn listing_2_on_a_maze_shaped_trace() {
    // robustness of collision_check is 0 - v = -dist
    let tr = maze(200, 10, |t, i| {
        if t == 100 && i == 3 {
            -5.0 // a deep collision outside 0 <= t <= 60: must not count
        } else if i == 4 {
            -2.0 // another obstacle: must not count
        } else {
            (t as f64 - 40.0).abs() * 0.1 + (i - 3).abs() as f64 - 0.5
        }
    });
    assert_eq!(tr.len(), 1 + 200 * (2 + 10 * 3));
    let p: Predicate<f64> = if_or(filter(
        input(),
        id("collision_check") & var("t").ge(0) & var("t").le(60) & var("i").eq(3),
    ));
    assert_eq!(p.robustness(&tr), 0.5);
    let text = r#"if_or(filter(input, id == "collision_check" && t >= 0 && t <= 60 && i == 3))"#;
    assert_eq!(text.parse::<Predicate<f64>>().unwrap().robustness(&tr), 0.5);
    let chained: Predicate<f64> =
        r#"if_or(filter(input, id == "collision_check" && 0 <= t <= 60 && i == 3))"#
            .parse()
            .unwrap();
    assert_eq!(chained.robustness(&tr), 0.5);
    let bound = p.clone().bind(&Schema::from_trace(&tr)).unwrap();
    assert_eq!(bound, p);
    assert_eq!(bound.robustness(&tr), 0.5);
    // the event as the paper reads it: satisfied
    assert!(p.evaluate(&tr).satisfied);
    assert!(p.holds(&tr));
    // "reach the goal": the returned x at the end of the trace
    let x_end = last(filter(input(), kind(NodeKind::Return)), "x");
    assert_eq!(
        x_end.value(&tr),
        200.0 * 0.5
            - 0.25
                * tr.if_nodes()
                    .filter(|n| *n.robustness().unwrap() > 0.0)
                    .count() as f64
    );
}

#[test]
fn an_evaluator_gives_the_same_answers_when_reused() {
    let t = small();
    let mut ev = Evaluator::new();
    let nested = if_or(filter(
        filter(filter(input(), kind(NodeKind::If)), id("a")),
        var("x").gt(3),
    ));
    let sum = UserFn::new("n", |v: TraceView<'_, f64>| v.len() as f64);
    let user = sum.of(filter(only("a"), true)).gt(1.5);
    for _ in 0..3 {
        assert_eq!(ev.robustness(&nested, &t), -1.0);
        assert_eq!(ev.robustness(&user, &t), 0.5);
        assert_eq!(ev.evaluate(&if_or(input()), &t).robustness, 2.0);
    }
}

#[test]
fn predicates_are_clone_send_sync_debug_and_shared_across_threads() {
    fn check<T: Clone + Send + Sync + std::fmt::Debug>() {}
    check::<Predicate<f64>>();
    check::<Predicate<num_dual::Dual64>>();
    check::<Functions<f64>>();
    let p = if_or(filter(input(), id("a"))) & last(input(), "x").lt(5.0);
    let t = small();
    let results: Vec<f64> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..4).map(|_| s.spawn(|| p.robustness(&t))).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(results, vec![1.0; 4]);
    assert!(format!("{p:?}").contains("IfOr"));
}
