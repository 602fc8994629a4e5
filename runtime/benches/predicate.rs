//! Cost of evaluating trace predicates, per trace node, on a trace shaped like the marble maze's:
//! 200 steps x 10 obstacles, one `collision_check` IfNode per obstacle and step with `v`, inside
//! the loops over `t` and `i` (6,401 nodes, 2,000 of them IfNodes).
//!
//! Run with `cargo bench -p pylic --bench predicate`; criterion reports the time per node as
//! the time per "element".

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use num_dual::Dual64;
use pylic::instrument::Iteration;
use pylic::predicate::*;
use pylic::{Scalar, Trace, trace, tracing};
use std::hint::black_box;

/// Listing 1's loop structure with a distance per obstacle and step.
fn maze<S: Scalar + Copy>(steps: i64, obstacles: i64) -> Trace<S> {
    trace::<S, _>(|| {
        let mut x = S::constant(0.0);
        for t in 0..steps {
            let _step = Iteration::begin("step", ::pylic::site![t]);
            x += S::constant(0.5);
            for i in 0..obstacles {
                let _obstacle = Iteration::begin("obstacle", ::pylic::site![i]);
                let v = x - S::constant(10.0 * i as f64 + 3.0);
                let v = v * v - S::constant(1.0);
                let c = if tracing() {
                    ::pylic::site![v]
                        .record_if("collision_check", ::pylic::lt!(v, S::constant(0.0)))
                } else {
                    v < S::constant(0.0)
                };
                if c {
                    x -= S::constant(0.25);
                }
            }
        }
        ::pylic::ret!("maze_ret", x, ::pylic::site![x])
    })
    .1
}

const LISTING_2: &str =
    r#"if_or(filter(input, id == "collision_check" && t >= 0 && t <= 60 && i == 3))"#;

fn bench(c: &mut Criterion) {
    let tr = maze::<f64>(200, 10);
    let nodes = tr.len() as u64;
    let schema = Schema::from_trace(&tr);
    let mut fns = Functions::<f64>::new();
    fns.real("n", |t: TraceView<'_, f64>| t.len() as f64)
        .unwrap();

    let mut group = c.benchmark_group("predicate per node");
    group.throughput(Throughput::Elements(nodes));
    let cases: Vec<(&str, &str)> = vec![
        ("listing 2", LISTING_2),
        (
            "listing 2, chained",
            r#"if_or(filter(input, id == "collision_check" && 0 <= t <= 60 && i == 3))"#,
        ),
        ("if_or(input)", "if_or(input)"),
        ("last x", r#"last(input, x) > 90"#),
        (
            "nested filters",
            r#"if_or(filter(filter(input, id == "collision_check"), t <= 60 && i == 3))"#,
        ),
        (
            "user fn of a filter",
            r#"n(filter(input, id == "collision_check" && i == 3)) > 10"#,
        ),
    ];
    for (name, text) in cases {
        let p = Predicate::parse(text, &fns).unwrap();
        let bound = p.clone().bind(&schema).unwrap();
        let mut ev = Evaluator::new();
        group.bench_function(format!("{name} (text-built)"), |b| {
            b.iter(|| ev.robustness(black_box(&p), black_box(&tr)))
        });
        group.bench_function(format!("{name} (bound)"), |b| {
            b.iter(|| ev.robustness(black_box(&bound), black_box(&tr)))
        });
    }

    // Listing 2 in Rust, with a fresh evaluator per call (what `Predicate::robustness` does)
    let p: Predicate<f64> = if_or(filter(
        input(),
        id("collision_check") & var("t").ge(0) & var("t").le(60) & var("i").eq(3),
    ));
    group.bench_function("listing 2 (Rust-built, Predicate::robustness)", |b| {
        b.iter(|| black_box(&p).robustness(black_box(&tr)))
    });

    // on a dual-number trace: the same pass, plus the derivative of the winner
    let dual = maze::<Dual64>(200, 10);
    let pd: Predicate<Dual64> = LISTING_2.parse().unwrap();
    let pd = pd.bind(&Schema::from_trace(&dual)).unwrap();
    group.bench_function("listing 2 (bound, Dual64 trace)", |b| {
        b.iter(|| black_box(&pd).robustness(black_box(&dual)))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
