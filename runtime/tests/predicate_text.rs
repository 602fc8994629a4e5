//! The text form: printing, parsing back, error positions, unknown functions, and binding to a
//! simulator's schema (unknown IDs and variables).

mod predicate_support;

use predicate_support::{Ev, maze, script};
use pylic::NodeKind;
use pylic::predicate::*;

const LISTING_2: &str =
    r#"if_or(filter(input, id == "collision_check" && t >= 0 && t <= 60 && i == 3))"#;

fn listing_2() -> Predicate<f64> {
    if_or(filter(
        input(),
        id("collision_check") & var("t").ge(0) & var("t").le(60) & var("i").eq(3),
    ))
}

fn parse_err(text: &str) -> ParseError {
    match text.parse::<Predicate<f64>>() {
        Ok(p) => panic!("{text:?} parsed as {p}"),
        Err(e) => e,
    }
}

#[test]
fn listing_2_prints_and_parses() {
    assert_eq!(listing_2().to_string(), LISTING_2);
    assert_eq!(LISTING_2.parse::<Predicate<f64>>().unwrap(), listing_2());
}

#[test]
fn chained_comparisons_read_as_conjunctions() {
    let p: Predicate<f64> =
        r#"if_or(filter(input, id == "collision_check" && 0 <= t <= 60 && i == 3))"#
            .parse()
            .unwrap();
    let expected = if_or(filter(
        input(),
        id("collision_check")
            & (NodeValue::from(0).le(var("t")) & var("t").le(60))
            & var("i").eq(3),
    ));
    assert_eq!(p, expected);
    assert_eq!(
        p.to_string(),
        r#"if_or(filter(input, id == "collision_check" && 0 <= t <= 60 && i == 3))"#
    );
}

#[test]
fn printing_uses_few_parentheses_and_keeps_structure() {
    let n = || count(input::<f64>());
    let a = || if_or(filter(input::<f64>(), id("a")));
    let b = || if_or(filter(input::<f64>(), id("b")));
    let cases: Vec<(Predicate<f64>, &str)> = vec![
        (
            !(a() & b()),
            r#"!(if_or(filter(input, id == "a")) && if_or(filter(input, id == "b")))"#,
        ),
        (
            (a() | b()) & a(),
            r#"(if_or(filter(input, id == "a")) || if_or(filter(input, id == "b"))) && if_or(filter(input, id == "a"))"#,
        ),
        (
            a() | (b() | a()),
            r#"if_or(filter(input, id == "a")) || (if_or(filter(input, id == "b")) || if_or(filter(input, id == "a")))"#,
        ),
        (!n().lt(3), "!(count(input) < 3)"),
        (
            (n() - (n() - 1.0)).gt(0),
            "count(input) - (count(input) - 1) > 0",
        ),
        (
            (n() - n() - 1.0).gt(0),
            "count(input) - count(input) - 1 > 0",
        ),
        (
            ((n() + 1.0) * 2.0).gt(-0.5),
            "(count(input) + 1) * 2 > -0.5",
        ),
        ((-constant(3.0)).lt(n()), "-(3) < count(input)"),
        (constant(-3.0).lt(n()), "-3 < count(input)"),
        ((-(-n())).lt(1e20), "--count(input) < 1e20"),
        (constant(1.5e-7).lt(f64::INFINITY), "1.5e-7 < inf"),
        (constant(f64::NEG_INFINITY).lt(-0.0), "-inf < -0"),
        (
            last(input(), "state.pos").gt(first(input(), "v[i]")),
            r#"last(input, state.pos) > first(input, "v[i]")"#,
        ),
        (
            if_or(filter(
                input(),
                !id("a") & kind(NodeKind::If) & !kind(NodeKind::Return),
            )),
            r#"if_or(filter(input, id != "a" && kind == "if" && kind != "return"))"#,
        ),
        (
            if_or(filter(
                input(),
                !(var("x").lt(1) | has("y")) & var("id").eq(var("kind")),
            )),
            r#"if_or(filter(input, !(x < 1 || has(y)) && var("id") == var("kind")))"#,
        ),
        (
            if_or(filter(
                filter(input(), true),
                Filter::from(false) | has("weird name"),
            )),
            r#"if_or(filter(filter(input, true), false || has("weird name")))"#,
        ),
        (
            (constant(0.0).lt(count(input())) & count(input()).le(5)).and(constant(1.0).gt(0)),
            "0 < count(input) <= 5 && 1 > 0",
        ),
        (
            if_or(filter(
                input(),
                (var("t").gt(0) & var("t").lt(var("u"))) & var("u").le(9),
            )),
            "if_or(filter(input, t > 0 && t < u && u <= 9))",
        ),
        (
            if_or(filter(
                input(),
                var("a").lt(var("b")) & (var("b").lt(var("c")) & var("c").lt(1)),
            )),
            "if_or(filter(input, a < b && b < c < 1))",
        ),
        (
            if_or(filter(input(), !(var("a").lt(var("b")) & var("b").lt(1)))),
            "if_or(filter(input, !(a < b < 1)))",
        ),
        (
            if_or(filter(input(), id("say \"hi\"\n"))),
            r#"if_or(filter(input, id == "say \"hi\"\n"))"#,
        ),
    ];
    for (p, text) in cases {
        assert_eq!(p.to_string(), text);
        let back: Predicate<f64> = text.parse().unwrap_or_else(|e| panic!("{text}: {e}"));
        assert_eq!(back, p, "{text}");
    }
}

#[test]
fn user_functions_and_filters_are_called_by_name() {
    let mut fns = Functions::<f64>::new();
    let dist = fns
        .real("dist_to_goal", |t: TraceView<'_, f64>| t.len() as f64)
        .unwrap();
    let near = fns
        .filter("near", |_t: TraceView<'_, f64>, i| i < 2)
        .unwrap();
    let p = dist
        .of(filter(input(), Filter::from(near.clone()) & id("a")))
        .lt(0.5);
    let text = r#"dist_to_goal(filter(input, near() && id == "a")) < 0.5"#;
    assert_eq!(p.to_string(), text);
    assert_eq!(Predicate::parse(text, &fns).unwrap(), p);
    let t = script(&[
        Ev::If("a", 1.0, 0.0),
        Ev::If("a", 1.0, 0.0),
        Ev::If("a", 1.0, 0.0),
    ]);
    assert_eq!(p.robustness(&t), 0.5 - 2.0);
    assert_eq!(fns.real_names().collect::<Vec<_>>(), vec!["dist_to_goal"]);
    assert_eq!(fns.filter_names().collect::<Vec<_>>(), vec!["near"]);
}

#[test]
fn registering_bad_names_is_an_error() {
    let mut fns = Functions::<f64>::new();
    assert!(matches!(
        fns.real("count", |_| 0.0),
        Err(NameError::Reserved(_))
    ));
    assert!(matches!(
        fns.real("my fn", |_| 0.0),
        Err(NameError::NotAnIdentifier(_))
    ));
    assert!(matches!(
        fns.real("9lives", |_| 0.0),
        Err(NameError::NotAnIdentifier(_))
    ));
    fns.real("mu", |_| 0.0).unwrap();
    assert!(matches!(
        fns.filter("mu", |_, _| true),
        Err(NameError::Duplicate(_))
    ));
    assert!(
        fns.filter("input", |_, _| true)
            .unwrap_err()
            .to_string()
            .contains("input")
    );
}

#[test]
fn unknown_functions_are_parse_errors_that_list_the_known_ones() {
    let mut fns = Functions::<f64>::new();
    fns.real("dist", |_| 0.0).unwrap();
    fns.filter("near", |_, _| true).unwrap();
    let e = Predicate::parse("distance(input) < 1", &fns).unwrap_err();
    assert_eq!((e.offset(), e.line(), e.column()), (0, 1, 1));
    assert_eq!(e.found(), "unknown function `distance`");
    assert!(
        e.expected().contains("count") && e.expected().contains("dist"),
        "{e}"
    );

    let e = Predicate::parse("if_or(filter(input, nearby()))", &fns).unwrap_err();
    assert_eq!(e.column(), 21);
    assert_eq!(e.found(), "unknown function `nearby`");
    assert!(e.expected().contains("near"), "{e}");

    // a filter where a real is expected, and the other way round
    let e = Predicate::parse("near(input) < 1", &fns).unwrap_err();
    assert!(e.to_string().contains("user filter"), "{e}");
    let e = Predicate::parse("if_or(filter(input, dist(input) > 0))", &fns).unwrap_err();
    assert!(e.to_string().contains("whole traces"), "{e}");
}

#[test]
fn malformed_text_reports_position_and_expectation() {
    // (text, byte offset, line, column, expected contains, found)
    let cases: &[(&str, usize, usize, usize, &str, &str)] = &[
        (
            "if_or(filter(input, id == \"a\")",
            30,
            1,
            31,
            "`,` or `)`",
            "end of input",
        ),
        ("if_or(filter(input, id = \"a\"))", 23, 1, 24, "`==`", "`=`"),
        (
            "if_or(filter(input, t > 1 & i == 2))",
            26,
            1,
            27,
            "`&&`",
            "`&`",
        ),
        (
            "if_or(input) &&",
            15,
            1,
            16,
            "a predicate or a value",
            "end of input",
        ),
        ("if_or(input))", 12, 1, 13, "end of the predicate", "`)`"),
        (
            "if_or(input) if_or(input)",
            13,
            1,
            14,
            "an operator",
            "`if_or`",
        ),
        ("count(input) < 1.", 17, 1, 18, "a digit", "end of input"),
        ("count(input) < 1e+", 18, 1, 19, "exponent", "end of input"),
        ("count(input) < 3x", 16, 1, 17, "after a number", "`x`"),
        (
            "if_or(filter(input, id == \"a))",
            30,
            1,
            31,
            "`\"` closing the string",
            "end of input",
        ),
        (
            "if_or(filter(input, id == \"a\\q\"))",
            28,
            1,
            29,
            "an escape",
            "`\\q`",
        ),
        ("count(input) # 3", 13, 1, 14, "an operator", "`#`"),
        (
            "if_or(\n  filter(input,\n    t >= 0 &&\n  )\n)",
            39,
            4,
            3,
            "a predicate or a value",
            "`)`",
        ),
        (
            "if_or(filter(input, id == \"é\" && t >= #))",
            39,
            1,
            39,
            "a predicate, a name",
            "`#`",
        ),
        // typing errors
        (
            "count(input) == 3",
            13,
            1,
            14,
            "`<`, `<=`, `>` or `>=`",
            "`==`",
        ),
        (
            "if_or(input) < 3",
            0,
            1,
            1,
            "a real-valued expression",
            "`if_or(...)`",
        ),
        ("t > 3", 0, 1, 1, "a real-valued expression", "`t`"),
        ("input", 0, 1, 1, "a predicate", "`input`"),
        (
            "if_or(filter(input))",
            6,
            1,
            7,
            "`filter` with 2 arguments",
            "1 argument",
        ),
        (
            "if_or(input, input)",
            13,
            1,
            14,
            "`if_or` with 1 argument",
            "2 arguments",
        ),
        ("if_or(filter(t, true))", 13, 1, 14, "a trace", "`t`"),
        (
            "if_or(filter(input, id == 3))",
            26,
            1,
            27,
            "a node ID as a string",
            "number `3`",
        ),
        (
            "if_or(filter(input, id < \"a\"))",
            23,
            1,
            24,
            "`==` or `!=` after `id`",
            "`<`",
        ),
        (
            "if_or(filter(input, kind == \"loop\"))",
            28,
            1,
            29,
            "a node kind",
            "string \"loop\"",
        ),
        (
            "if_or(filter(input, t))",
            20,
            1,
            21,
            "a filter condition",
            "`t`",
        ),
        (
            "if_or(filter(input, t > true))",
            24,
            1,
            25,
            "a node value",
            "`true`",
        ),
        (
            "last(input, 3) > 0",
            12,
            1,
            13,
            "a variable name",
            "number `3`",
        ),
        ("", 0, 1, 1, "a predicate or a value", "end of input"),
    ];
    for &(text, offset, line, column, expected, found) in cases {
        let e = parse_err(text);
        assert_eq!(
            (e.offset(), e.line(), e.column()),
            (offset, line, column),
            "{text:?}: {e}"
        );
        assert!(
            e.expected().contains(expected),
            "{text:?}: expected {:?} in {e}",
            expected
        );
        assert_eq!(e.found(), found, "{text:?}: {e}");
    }
}

#[test]
fn error_messages_show_the_line_and_a_caret() {
    let e = parse_err("if_or(filter(input, id = \"a\"))");
    assert_eq!(
        e.to_string(),
        "1:24: expected `==`, found `=`\n  | if_or(filter(input, id = \"a\"))\n  |                        ^"
    );
    let e = parse_err("count(input) == 3");
    assert!(e.to_string().contains("inside filter(...)"), "{e}");
}

#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    let deep = format!(
        "{}count(input) < 1{}",
        "(".repeat(10_000),
        ")".repeat(10_000)
    );
    let e = parse_err(&deep);
    assert!(e.expected().contains("at most"), "{e}");
    let bangs = format!("{}if_or(input)", "!".repeat(10_000));
    assert!(parse_err(&bangs).expected().contains("at most"));
    let minus = format!("{}count(input) < 1", "-".repeat(10_000));
    assert!(parse_err(&minus).expected().contains("at most"));
    let long = vec!["if_or(input)"; 10_000].join(" && ");
    assert!(parse_err(&long).expected().contains("at most"));
    // the error shows the part of the line around the error only
    assert!(e.to_string().lines().all(|l| l.len() < 120), "{e}");
    // as deep as allowed: parses, prints, parses back, evaluates, checks, drops
    for text in [
        vec!["if_or(input)"; MAX_DEPTH - 1].join(" && "),
        format!("{}count(input) < 1", "-".repeat(MAX_DEPTH - 4)),
        format!(
            "if_or({}input{})",
            "filter(".repeat(MAX_DEPTH - 8),
            ", !(t < 1))".repeat(MAX_DEPTH - 8)
        ),
        format!("{}if_or(input){}", "(".repeat(400), ")".repeat(400)),
    ] {
        let p: Predicate<f64> = text.parse().unwrap_or_else(|e| panic!("{e}"));
        let back: Predicate<f64> = p.to_string().parse().unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back, p);
        let _ = p.robustness(&predicate_support::script(&[Ev::If("a", 1.0, 0.0)]));
        let _ = p.check(&Schema::new());
    }
}

#[test]
fn parse_real_and_parse_trace_read_sub_expressions() {
    let fns = Functions::<f64>::new();
    assert_eq!(
        parse_real("last(input, x) - 2", &fns).unwrap(),
        last(input(), "x") - 2.0
    );
    assert_eq!(
        parse_trace("filter(input, has(x))", &fns).unwrap(),
        filter(input(), has("x"))
    );
    assert!(parse_trace("input && input", &fns).is_err());
}

#[test]
fn schema_from_a_probe_trace_lists_ids_and_variables() {
    let tr = maze(3, 2, |_, _| 1.0);
    let s = Schema::from_trace(&tr);
    assert_eq!(
        s.ids().collect::<Vec<_>>(),
        vec!["collision_check", "maze_ret", "obstacle", "step"]
    );
    assert_eq!(
        s.vars("collision_check").unwrap().collect::<Vec<_>>(),
        vec!["i", "t", "v"]
    );
    assert_eq!(s.vars("step").unwrap().collect::<Vec<_>>(), vec!["t"]);
    assert_eq!(s.vars("maze_ret").unwrap().collect::<Vec<_>>(), vec!["x"]);
    assert!(s.vars("nope").is_none());
    let by_hand = Schema::new()
        .with_id("collision_check", ["v", "i", "t"])
        .with_id("maze_ret", ["x"])
        .with_id("obstacle", ["i", "t"])
        .with_id("step", ["t"]);
    assert_eq!(by_hand, s);
}

#[test]
fn unknown_ids_are_bind_errors_that_list_the_ids() {
    let schema = Schema::from_trace(&maze(2, 2, |_, _| 1.0));
    assert!(listing_2().check(&schema).is_ok());
    let p: Predicate<f64> = r#"if_or(filter(input, id == "colision_check"))"#.parse().unwrap();
    let e = p.check(&schema).unwrap_err();
    assert_eq!(
        e,
        BindError::UnknownId {
            id: "colision_check".into(),
            available: vec![
                "collision_check".into(),
                "maze_ret".into(),
                "obstacle".into(),
                "step".into()
            ],
        }
    );
    assert_eq!(
        e.to_string(),
        "unknown node ID \"colision_check\"; the simulator has: collision_check, maze_ret, obstacle, step"
    );
    let e = Predicate::<f64>::parse_bound(
        r#"if_or(filter(input, id == "colision_check"))"#,
        &Functions::new(),
        &schema,
    )
    .unwrap_err();
    assert!(matches!(e, Error::Bind(BindError::UnknownId { .. })));
}

#[test]
fn unknown_variables_are_bind_errors_that_list_what_is_available_there() {
    let schema = Schema::from_trace(&maze(2, 2, |_, _| 1.0));
    let p: Predicate<f64> = r#"if_or(filter(input, id == "collision_check" && tt <= 60))"#
        .parse()
        .unwrap();
    let e = p.check(&schema).unwrap_err();
    assert_eq!(
        e.to_string(),
        "unknown variable `tt` in `tt <= 60`: nodes with ID \"collision_check\" do not bind it; variables available there: i, t, v"
    );
    // `x` exists, but not at collision_check
    let p: Predicate<f64> = r#"if_or(filter(input, id == "collision_check" && x > 1))"#
        .parse()
        .unwrap();
    assert!(matches!(
        p.check(&schema),
        Err(BindError::UnknownVariable { .. })
    ));
    // without an ID, any node binding it will do
    let p: Predicate<f64> = "if_or(filter(input, x > 1))".parse().unwrap();
    assert!(p.check(&schema).is_ok());
    let p: Predicate<f64> = "if_or(filter(input, y > 1))".parse().unwrap();
    assert!(
        p.check(&schema)
            .unwrap_err()
            .to_string()
            .contains("no node binds it; variables available: i, t, v, x")
    );
    // disjunctions narrow each side separately
    let p: Predicate<f64> =
        r#"if_or(filter(input, id == "maze_ret" && x > 1 || id == "collision_check" && v < 0))"#
            .parse()
            .unwrap();
    assert!(p.check(&schema).is_ok());
    let p: Predicate<f64> =
        r#"if_or(filter(input, id == "maze_ret" && v > 1 || id == "collision_check" && x < 0))"#
            .parse()
            .unwrap();
    assert!(p.check(&schema).is_err());
    // nested filters narrow too
    let p: Predicate<f64> = r#"if_or(filter(filter(input, id == "step"), i == 3))"#
        .parse()
        .unwrap();
    assert!(matches!(
        p.check(&schema),
        Err(BindError::UnknownVariable { .. })
    ));
    // aggregates and has(...)
    let p: Predicate<f64> = r#"last(filter(input, id == "maze_ret"), x) > 3"#.parse().unwrap();
    assert!(p.check(&schema).is_ok());
    let p: Predicate<f64> = r#"last(filter(input, id == "maze_ret"), t) > 3"#.parse().unwrap();
    assert!(
        p.check(&schema)
            .unwrap_err()
            .to_string()
            .contains("last(filter(input, id == \"maze_ret\"), t)")
    );
    let p: Predicate<f64> = "if_or(filter(input, has(q)))".parse().unwrap();
    assert!(p.check(&schema).is_err());
    // contradictory IDs
    let p: Predicate<f64> = r#"if_or(filter(input, id == "step" && id == "maze_ret"))"#
        .parse()
        .unwrap();
    assert!(matches!(
        p.check(&schema),
        Err(BindError::NoMatchingId { .. })
    ));
}

#[test]
fn binding_makes_ids_point_at_the_trace_and_keeps_the_value() {
    let tr = maze(100, 10, |t, i| {
        (t - 40).abs() as f64 * 0.1 + (i - 3).abs() as f64 - 0.5
    });
    let schema = Schema::from_trace(&tr);
    let p = listing_2();
    let bound = p.clone().bind(&schema).unwrap();
    assert_eq!(bound, p);
    assert_eq!(bound.to_string(), LISTING_2);
    assert_eq!(bound.robustness(&tr), p.robustness(&tr));
    assert_eq!(bound.robustness(&tr), 0.5);
    let parsed = Predicate::parse_bound(LISTING_2, &Functions::new(), &schema).unwrap();
    assert_eq!(parsed, p);
}
