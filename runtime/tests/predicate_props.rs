//! Properties over random predicates and random traces:
//! - away from ties and NaN, robustness > 0 exactly when the ordinary boolean semantics say true
//!   (checked against a small boolean evaluator written here, on the test's own model of the
//!   trace it recorded);
//! - printing a predicate and parsing the text gives the same predicate.

mod predicate_support;

use predicate_support::{Ev, script};
use proptest::prelude::*;
use pylic::NodeKind;
use pylic::predicate::*;

const IDS: &[&str] = &["a", "b", "c"];
const VARS: &[&str] = &["x", "v", "k"];

// ---------------------------------------------------------------------------------------------
// The test's own model of a trace and of predicates

/// A recorded run, as the test built it.
#[derive(Clone, Debug)]
struct Script {
    top: Vec<(usize, f64, f64)>,
    loops: Vec<Vec<(usize, f64, f64)>>,
    ret: f64,
}

/// One record as the test expects it: ID, kind, robustness, full prog_state.
#[derive(Clone, Debug)]
struct ModelNode {
    id: &'static str,
    kind: NodeKind,
    rob: Option<f64>,
    vars: Vec<(&'static str, f64)>,
}

impl Script {
    fn events(&self) -> Vec<Ev> {
        let mut evs: Vec<Ev> = self
            .top
            .iter()
            .map(|&(i, r, x)| Ev::If(IDS[i], r, x))
            .collect();
        for (k, body) in self.loops.iter().enumerate() {
            let body = body.iter().map(|&(i, r, x)| Ev::If(IDS[i], r, x)).collect();
            evs.push(Ev::Loop(k as i64, body));
        }
        evs.push(Ev::Ret(self.ret));
        evs
    }

    fn model(&self) -> Vec<ModelNode> {
        let mut nodes = Vec::new();
        let if_node = |i: usize, r: f64, x: f64, k: Option<usize>| {
            let mut vars = vec![("x", x), ("v", -r)];
            vars.extend(k.map(|k| ("k", k as f64)));
            ModelNode {
                id: IDS[i],
                kind: NodeKind::If,
                rob: Some(r),
                vars,
            }
        };
        for &(i, r, x) in &self.top {
            nodes.push(if_node(i, r, x, None));
        }
        for (k, body) in self.loops.iter().enumerate() {
            let loop_node = |kind| ModelNode {
                id: "loop",
                kind,
                rob: None,
                vars: vec![("k", k as f64)],
            };
            nodes.push(loop_node(NodeKind::ForIterStart));
            for &(i, r, x) in body {
                nodes.push(if_node(i, r, x, Some(k)));
            }
            nodes.push(loop_node(NodeKind::ForIterEnd));
        }
        nodes.push(ModelNode {
            id: "ret",
            kind: NodeKind::Return,
            rob: None,
            vars: vec![("x", self.ret)],
        });
        nodes
    }
}

#[derive(Clone, Debug)]
enum B {
    Not(Box<B>),
    And(Box<B>, Box<B>),
    Or(Box<B>, Box<B>),
    Cmp(Comparison, R, R),
    IfOr(T),
}

#[derive(Clone, Debug)]
enum R {
    Const(f64),
    Neg(Box<R>),
    Arith(ArithOp, Box<R>, Box<R>),
    Count(T),
    First(T, &'static str),
    Last(T, &'static str),
    Min(T, &'static str),
    Max(T, &'static str),
}

#[derive(Clone, Debug)]
enum T {
    Input,
    Filter(Box<T>, F),
}

#[derive(Clone, Debug)]
enum F {
    True,
    Id(&'static str),
    Kind(NodeKind),
    Has(&'static str),
    Cmp(NodeComparison, V, V),
    Not(Box<F>),
    And(Box<F>, Box<F>),
    Or(Box<F>, Box<F>),
    /// A user filter: even positions of the trace being filtered.
    Even,
}

#[derive(Clone, Debug)]
enum V {
    Var(&'static str),
    Const(f64),
}

// ---------------------------------------------------------------------------------------------
// Translation to the library

fn even() -> UserFilter<f64> {
    UserFilter::new("even", |_t: TraceView<'_, f64>, i| i % 2 == 0)
}

fn to_pred(b: &B) -> Predicate<f64> {
    match b {
        B::Not(a) => !to_pred(a),
        B::And(a, c) => to_pred(a) & to_pred(c),
        B::Or(a, c) => to_pred(a) | to_pred(c),
        B::Cmp(op, x, y) => Predicate::Compare(*op, to_real(x), to_real(y)),
        B::IfOr(t) => if_or(to_trace(t)),
    }
}

fn to_real(r: &R) -> Real<f64> {
    match r {
        R::Const(c) => constant(*c),
        R::Neg(a) => -to_real(a),
        R::Arith(op, a, c) => Real::Arith(*op, Box::new(to_real(a)), Box::new(to_real(c))),
        R::Count(t) => count(to_trace(t)),
        R::First(t, x) => first(to_trace(t), x),
        R::Last(t, x) => last(to_trace(t), x),
        R::Min(t, x) => min_of(to_trace(t), x),
        R::Max(t, x) => max_of(to_trace(t), x),
    }
}

fn to_trace(t: &T) -> TraceExpr<f64> {
    match t {
        T::Input => input(),
        T::Filter(e, f) => filter(to_trace(e), to_filter(f)),
    }
}

fn to_filter(f: &F) -> Filter<f64> {
    match f {
        F::True => Filter::Const(true),
        F::Id(s) => id(s),
        F::Kind(k) => kind(*k),
        F::Has(x) => has(x),
        F::Cmp(op, a, b) => Filter::Compare(*op, to_value(a), to_value(b)),
        F::Not(g) => !to_filter(g),
        F::And(g, h) => to_filter(g) & to_filter(h),
        F::Or(g, h) => to_filter(g) | to_filter(h),
        F::Even => even().into(),
    }
}

fn to_value(v: &V) -> NodeValue {
    match v {
        V::Var(x) => var(x),
        V::Const(c) => NodeValue::Const(*c),
    }
}

// ---------------------------------------------------------------------------------------------
// The ordinary boolean semantics, on the model. `None`: a tie or an undefined value (NaN), where
// the quantitative and boolean readings need not agree.

fn holds(b: &B, m: &[ModelNode]) -> Option<bool> {
    Some(match b {
        B::Not(a) => !holds(a, m)?,
        B::And(a, c) => {
            let (a, c) = (holds(a, m)?, holds(c, m)?);
            a && c
        }
        B::Or(a, c) => {
            let (a, c) = (holds(a, m)?, holds(c, m)?);
            a || c
        }
        B::Cmp(op, x, y) => {
            let (x, y) = (real(x, m)?, real(y, m)?);
            if x == y {
                return None;
            }
            match op {
                Comparison::Lt | Comparison::Le => x < y,
                Comparison::Gt | Comparison::Ge => x > y,
            }
        }
        B::IfOr(t) => select(t, m)
            .iter()
            .any(|&i| m[i].rob.is_some_and(|r| r > 0.0)),
    })
}

fn lookup(n: &ModelNode, x: &str) -> Option<f64> {
    n.vars.iter().find(|(k, _)| *k == x).map(|(_, v)| *v)
}

fn real(r: &R, m: &[ModelNode]) -> Option<f64> {
    let bound = |t: &T, x: &str| -> Vec<f64> {
        select(t, m)
            .iter()
            .filter_map(|&i| lookup(&m[i], x))
            .collect()
    };
    let v = match r {
        R::Const(c) => *c,
        R::Neg(a) => -real(a, m)?,
        R::Arith(op, a, c) => op.apply_f64(real(a, m)?, real(c, m)?),
        R::Count(t) => select(t, m).len() as f64,
        R::First(t, x) => *bound(t, x).first()?,
        R::Last(t, x) => *bound(t, x).last()?,
        R::Min(t, x) => bound(t, x).into_iter().fold(f64::INFINITY, f64::min),
        R::Max(t, x) => bound(t, x).into_iter().fold(f64::NEG_INFINITY, f64::max),
    };
    (!v.is_nan()).then_some(v)
}

fn select(t: &T, m: &[ModelNode]) -> Vec<usize> {
    match t {
        T::Input => (0..m.len()).collect(),
        T::Filter(e, f) => {
            let inner = select(e, m);
            (0..inner.len())
                .filter(|&pos| accepts(f, &m[inner[pos]], pos))
                .map(|pos| inner[pos])
                .collect()
        }
    }
}

fn accepts(f: &F, n: &ModelNode, pos: usize) -> bool {
    match f {
        F::True => true,
        F::Id(s) => n.id == *s,
        F::Kind(k) => n.kind == *k,
        F::Has(x) => lookup(n, x).is_some(),
        F::Cmp(op, a, b) => {
            let value = |v: &V| match v {
                V::Var(x) => lookup(n, x),
                V::Const(c) => Some(*c),
            };
            match (value(a), value(b)) {
                (Some(a), Some(b)) => match op {
                    NodeComparison::Lt => a < b,
                    NodeComparison::Le => a <= b,
                    NodeComparison::Gt => a > b,
                    NodeComparison::Ge => a >= b,
                    NodeComparison::Eq => a == b,
                    NodeComparison::Ne => a != b,
                },
                _ => false,
            }
        }
        F::Not(g) => !accepts(g, n, pos),
        F::And(g, h) => accepts(g, n, pos) && accepts(h, n, pos),
        F::Or(g, h) => accepts(g, n, pos) || accepts(h, n, pos),
        F::Even => pos.is_multiple_of(2),
    }
}

// ---------------------------------------------------------------------------------------------
// Strategies

fn nonzero() -> impl Strategy<Value = f64> + Clone {
    (0.1f64..5.0, any::<bool>()).prop_map(|(m, neg)| if neg { -m } else { m })
}

fn small() -> impl Strategy<Value = f64> + Clone {
    -5.0f64..5.0
}

fn script_strategy() -> impl Strategy<Value = Script> {
    let if_node = (0..IDS.len(), nonzero(), small());
    (
        prop::collection::vec(if_node.clone(), 0..4),
        prop::collection::vec(prop::collection::vec(if_node, 0..4), 0..4),
        small(),
    )
        .prop_map(|(top, loops, ret)| Script { top, loops, ret })
}

fn value_strategy() -> impl Strategy<Value = V> {
    prop_oneof![
        prop::sample::select(VARS).prop_map(V::Var),
        small().prop_map(V::Const),
        // integers, to meet the loop index `k`
        (0i32..4).prop_map(|k| V::Const(k.into())),
    ]
}

fn node_comparison() -> impl Strategy<Value = NodeComparison> {
    prop::sample::select(vec![
        NodeComparison::Lt,
        NodeComparison::Le,
        NodeComparison::Gt,
        NodeComparison::Ge,
        NodeComparison::Eq,
        NodeComparison::Ne,
    ])
}

fn filter_strategy() -> impl Strategy<Value = F> {
    let leaf = prop_oneof![
        Just(F::True),
        Just(F::Even),
        prop::sample::select(IDS).prop_map(F::Id),
        prop::sample::select(vec![NodeKind::If, NodeKind::ForIterStart, NodeKind::Return])
            .prop_map(F::Kind),
        prop::sample::select(VARS).prop_map(F::Has),
        (node_comparison(), value_strategy(), value_strategy())
            .prop_map(|(op, a, b)| F::Cmp(op, a, b)),
    ];
    leaf.prop_recursive(3, 12, 2, |inner| {
        prop_oneof![
            inner.clone().prop_map(|g| F::Not(Box::new(g))),
            (inner.clone(), inner.clone()).prop_map(|(g, h)| F::And(Box::new(g), Box::new(h))),
            (inner.clone(), inner).prop_map(|(g, h)| F::Or(Box::new(g), Box::new(h))),
        ]
    })
}

fn trace_strategy() -> impl Strategy<Value = T> {
    prop_oneof![
        1 => Just(T::Input),
        3 => filter_strategy().prop_map(|f| T::Filter(Box::new(T::Input), f)),
        1 => (filter_strategy(), filter_strategy())
            .prop_map(|(f, g)| T::Filter(Box::new(T::Filter(Box::new(T::Input), f)), g)),
    ]
}

fn real_strategy() -> impl Strategy<Value = R> {
    let leaf = prop_oneof![
        small().prop_map(R::Const),
        trace_strategy().prop_map(R::Count),
        (trace_strategy(), prop::sample::select(VARS)).prop_map(|(t, x)| R::First(t, x)),
        (trace_strategy(), prop::sample::select(VARS)).prop_map(|(t, x)| R::Last(t, x)),
        (trace_strategy(), prop::sample::select(VARS)).prop_map(|(t, x)| R::Min(t, x)),
        (trace_strategy(), prop::sample::select(VARS)).prop_map(|(t, x)| R::Max(t, x)),
    ];
    leaf.prop_recursive(2, 6, 2, |inner| {
        let op = prop::sample::select(vec![ArithOp::Add, ArithOp::Sub, ArithOp::Mul]);
        prop_oneof![
            inner.clone().prop_map(|a| R::Neg(Box::new(a))),
            (op, inner.clone(), inner).prop_map(|(op, a, b)| R::Arith(
                op,
                Box::new(a),
                Box::new(b)
            )),
        ]
    })
}

fn comparison() -> impl Strategy<Value = Comparison> {
    prop::sample::select(vec![
        Comparison::Lt,
        Comparison::Le,
        Comparison::Gt,
        Comparison::Ge,
    ])
}

fn pred_strategy() -> impl Strategy<Value = B> {
    let leaf = prop_oneof![
        trace_strategy().prop_map(B::IfOr),
        (comparison(), real_strategy(), real_strategy()).prop_map(|(op, x, y)| B::Cmp(op, x, y)),
    ];
    leaf.prop_recursive(3, 16, 2, |inner| {
        prop_oneof![
            inner.clone().prop_map(|a| B::Not(Box::new(a))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| B::And(Box::new(a), Box::new(b))),
            (inner.clone(), inner).prop_map(|(a, b)| B::Or(Box::new(a), Box::new(b))),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, max_global_rejects: 100_000, ..ProptestConfig::default() })]

    #[test]
    fn robustness_is_positive_exactly_when_the_boolean_semantics_hold(
        s in script_strategy(),
        b in pred_strategy(),
    ) {
        let model = s.model();
        let expected = holds(&b, &model);
        prop_assume!(expected.is_some(), "a tie or an undefined value");
        let expected = expected.unwrap();
        let tr = script(&s.events());
        prop_assert_eq!(tr.len(), model.len());
        let p = to_pred(&b);
        let e = p.evaluate(&tr);
        prop_assert!(!e.nan, "{}", p);
        prop_assert_eq!(e.robustness > 0.0, expected, "{} = {}", p, e.robustness);
        prop_assert_eq!(e.satisfied, expected);
        prop_assert_eq!(p.holds(&tr), expected);
    }

    #[test]
    fn filters_select_what_the_model_selects(s in script_strategy(), t in trace_strategy()) {
        let model = s.model();
        let tr = script(&s.events());
        let got: Vec<usize> = to_trace(&t).select(&tr).into_iter().map(|i| i as usize).collect();
        prop_assert_eq!(got, select(&t, &model));
    }
}

// ---------------------------------------------------------------------------------------------
// Round trip: a wider vocabulary than the semantic property (division, user functions, odd
// names and numbers)

fn registry() -> Functions<f64> {
    let mut fns = Functions::new();
    fns.real("mu", |t: TraceView<'_, f64>| t.len() as f64)
        .unwrap();
    fns.real("dist_to_goal", |_t: TraceView<'_, f64>| 1.0)
        .unwrap();
    fns.insert_filter(even()).unwrap();
    fns.filter("near", |_t: TraceView<'_, f64>, _i| true)
        .unwrap();
    fns
}

fn odd_number() -> impl Strategy<Value = f64> {
    prop_oneof![
        small(),
        any::<f64>().prop_filter("no NaN (NaN != NaN)", |x| !x.is_nan()),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(-0.0),
        Just(1e-300),
        Just(123456789012345680000.0),
    ]
}

fn odd_name() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "x",
            "t",
            "state.pos",
            "s.0",
            "v[i]",
            "id",
            "kind",
            "true",
            "inf",
            "my var",
            "é"
        ])
        .prop_map(str::to_owned),
        "[a-z_][a-z0-9_.]{0,6}",
        any::<String>(),
    ]
}

fn wide_value() -> impl Strategy<Value = NodeValue> {
    let leaf = prop_oneof![
        odd_name().prop_map(|x| var(&x)),
        odd_number().prop_map(NodeValue::Const),
    ];
    leaf.prop_recursive(2, 6, 2, |inner| {
        let op = prop::sample::select(vec![ArithOp::Add, ArithOp::Sub, ArithOp::Mul, ArithOp::Div]);
        prop_oneof![
            inner.clone().prop_map(|a| -a),
            (op, inner.clone(), inner).prop_map(|(op, a, b)| NodeValue::Arith(
                op,
                Box::new(a),
                Box::new(b)
            )),
        ]
    })
}

fn wide_filter() -> impl Strategy<Value = Filter<f64>> {
    let fns = registry();
    let users: Vec<UserFilter<f64>> = fns
        .filter_names()
        .map(|n| fns.get_filter(n).unwrap().clone())
        .collect();
    let leaf = prop_oneof![
        any::<bool>().prop_map(Filter::Const),
        any::<String>().prop_map(|s| id(&s)),
        prop::sample::select(vec![
            NodeKind::If,
            NodeKind::ForIterStart,
            NodeKind::ForIterEnd,
            NodeKind::Return
        ])
        .prop_map(kind),
        odd_name().prop_map(|x| has(&x)),
        (node_comparison(), wide_value(), wide_value())
            .prop_map(|(op, a, b)| Filter::Compare(op, a, b)),
        prop::sample::select(users).prop_map(Filter::User),
    ];
    leaf.prop_recursive(3, 12, 2, |inner| {
        prop_oneof![
            inner.clone().prop_map(|g| !g),
            (inner.clone(), inner.clone()).prop_map(|(g, h)| g & h),
            (inner.clone(), inner).prop_map(|(g, h)| g | h),
        ]
    })
}

fn wide_trace() -> impl Strategy<Value = TraceExpr<f64>> {
    prop::collection::vec(wide_filter(), 0..3).prop_map(|fs| fs.into_iter().fold(input(), filter))
}

fn wide_real() -> impl Strategy<Value = Real<f64>> {
    let fns = registry();
    let users: Vec<UserFn<f64>> = fns
        .real_names()
        .map(|n| fns.get_real(n).unwrap().clone())
        .collect();
    let leaf = prop_oneof![
        odd_number().prop_map(constant),
        wide_trace().prop_map(count),
        (wide_trace(), odd_name()).prop_map(|(t, x)| first(t, &x)),
        (wide_trace(), odd_name()).prop_map(|(t, x)| last(t, &x)),
        (wide_trace(), odd_name()).prop_map(|(t, x)| min_of(t, &x)),
        (wide_trace(), odd_name()).prop_map(|(t, x)| max_of(t, &x)),
        (prop::sample::select(users), wide_trace()).prop_map(|(u, t)| u.of(t)),
    ];
    leaf.prop_recursive(3, 8, 2, |inner| {
        let op = prop::sample::select(vec![ArithOp::Add, ArithOp::Sub, ArithOp::Mul, ArithOp::Div]);
        prop_oneof![
            inner.clone().prop_map(|a| -a),
            (op, inner.clone(), inner).prop_map(|(op, a, b)| Real::Arith(
                op,
                Box::new(a),
                Box::new(b)
            )),
        ]
    })
}

fn wide_pred() -> impl Strategy<Value = Predicate<f64>> {
    let leaf = prop_oneof![
        wide_trace().prop_map(if_or),
        (comparison(), wide_real(), wide_real())
            .prop_map(|(op, x, y)| Predicate::Compare(op, x, y)),
    ];
    leaf.prop_recursive(4, 16, 2, |inner| {
        prop_oneof![
            inner.clone().prop_map(|a| !a),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| a & b),
            (inner.clone(), inner).prop_map(|(a, b)| a | b),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 500, ..ProptestConfig::default() })]

    #[test]
    fn printing_then_parsing_gives_the_same_predicate(p in wide_pred()) {
        let text = p.to_string();
        let back = Predicate::parse(&text, &registry());
        prop_assert!(back.is_ok(), "{}\n{}", text, back.unwrap_err());
        prop_assert_eq!(back.unwrap(), p, "{}", text);
    }

    #[test]
    fn the_semantic_vocabulary_round_trips_too(b in pred_strategy()) {
        let p = to_pred(&b);
        let mut fns = Functions::new();
        fns.insert_filter(even()).unwrap();
        let text = p.to_string();
        prop_assert_eq!(Predicate::parse(&text, &fns).unwrap(), p, "{}", text);
    }

    #[test]
    fn parsing_arbitrary_text_never_panics(text in any::<String>()) {
        let _ = text.parse::<Predicate<f64>>();
    }

}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn parsing_mangled_predicates_never_panics(p in wide_pred(), cut in any::<prop::sample::Index>(), junk in "[()!&|<=>,\"a-z0-9 .-]{0,3}") {
        let text = p.to_string();
        let mut at = cut.index(text.len() + 1);
        while !text.is_char_boundary(at) {
            at -= 1;
        }
        let mangled = format!("{}{}{}", &text[..at], junk, &text[at..]);
        if let Err(e) = Predicate::parse(&mangled, &registry()) {
            prop_assert!(e.offset() <= mangled.len());
            prop_assert!(e.line() >= 1 && e.column() >= 1);
        }
    }
}
