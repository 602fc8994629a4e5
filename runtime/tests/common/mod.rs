//! What the record-filter tests share: the instrumented helper `bump` (the transpiler's output
//! shape), the input of their simulators and the predicates of every shape the filter treats
//! differently.

// Each test crate that includes this module uses only some of it.
#![allow(dead_code)]

/// The transpiler's output for
///
/// ```ignore
/// fn bump(x: f64) -> f64 {
///     if x > 1.0 { // ID: inner
///         return x + 0.25;
///     }
///     x
/// }
/// ```
pub fn bump(x: f64) -> f64 {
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

/// The transpiler's output for the simulators' last check of a step, `if bump(x) > 2.0 { x =
/// 2.0 }` (`// ID: far`): its condition calls an instrumented function, whose records are made
/// while the `if`'s site is open. Gives the new `x`.
pub fn far(x: f64, tracing: bool) -> f64 {
    let c = if !tracing {
        bump(x) > 2.0
    } else {
        ::pylic::instrument::traced(|| {
            ::pylic::record_if!("far", [x], bump(x) > 2.0, ::pylic::gt!(bump(x), 2.0))
        })
    };
    if c { 2.0 } else { x }
}

/// The simulators' input.
pub const XS: [f64; 12] = [
    -0.7, 0.4, 0.9, -1.3, 0.2, 0.6, -0.1, 1.4, -2.0, 0.3, 0.8, -0.5,
];

/// Predicates of every shape the filter treats differently: flat conjunctions judged before the
/// record is made (IDs, kinds, loop and own variables), disjunctions and negations that need
/// the record, iteration nodes, returns, and aggregates.
pub const PREDICATES: [&str; 12] = [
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
