//! The record filter loses nothing a predicate reads: for the events and goals of the case
//! studies and random thetas, the robustness on a filtered trace equals the robustness on the
//! whole trace, bit for bit, on `f64` and (for the differentiable marble maze) on the
//! reverse-mode scalar, gradients included; and it records far less.

use marble_maze_traced::{Maze, simulate};
use proptest::prelude::*;
use pylic::predicate::Predicate;
use pylic::reverse::{self, Rev};
use pylic::{RecordFilter, Scalar, Tracer, trace};
use pylic_cases::marble_maze::{Hit, MazeDomain, MazeEvent};
use pylic_cases::marble_run::{MarbleRun, RunEvent};
use pylic_cases::password_locomotion::{PasswordDomain, PasswordEvent};

/// Robustness of `p` on the whole trace and on the filtered one.
fn both<S: Scalar + Copy, R>(p: &Predicate<S>, run: impl Fn() -> R) -> (S, S, usize, usize) {
    let (_, whole) = trace::<S, _>(&run);
    let mut tracer = Tracer::<S>::new().with_filter(RecordFilter::of([p]).expect("no user fns"));
    tracer.run(&run);
    let filtered = tracer.trace();
    (
        p.robustness(&whole),
        p.robustness(filtered),
        whole.len(),
        filtered.len(),
    )
}

fn maze_event(obstacle: usize, from: usize, len: usize, keep: Option<(usize, usize)>) -> MazeEvent {
    let to = (from + len).min(199);
    let keep = keep.map(|(o, f)| Hit {
        obstacle: o,
        from: f,
        to: (f + 40).min(199),
    });
    if obstacle == usize::MAX {
        MazeEvent::Goal { keep }
    } else {
        MazeEvent::Hit {
            hit: Hit { obstacle, from, to },
            keep,
        }
    }
}

fn thrusts() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-1.0f64..1.0, 400)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn maze_events_are_bit_identical_on_f64(
        theta in thrusts(),
        obstacle in prop_oneof![0usize..28, Just(usize::MAX)],
        from in 0usize..190,
        len in 0usize..100,
        keep in prop::option::of((0usize..28, 0usize..150)),
    ) {
        let domain = MazeDomain::new(Maze::default_case());
        let event = maze_event(obstacle, from, len, keep);
        let p = event.predicate::<f64>(domain.goal_spec());
        let (whole, filtered, n_whole, n_filtered) = both(&p, || simulate(domain.maze(), &theta));
        prop_assert_eq!(whole.to_bits(), filtered.to_bits(), "{} vs {} for {}", whole, filtered, event);
        prop_assert!(n_filtered < n_whole);
        // and the domain's own (filtered) evaluation is the same number
        let own = pylic::plan::DifferentiableDomain::robustness_generic::<f64>(&domain, &event, &theta);
        prop_assert_eq!(own.to_bits(), whole.to_bits());
    }

    #[test]
    fn maze_events_are_bit_identical_on_the_reverse_scalar(
        theta in thrusts(),
        obstacle in prop_oneof![0usize..28, Just(usize::MAX)],
        from in 0usize..190,
        keep in prop::option::of((0usize..28, 0usize..150)),
        free_from in 0usize..300,
    ) {
        let domain = MazeDomain::new(Maze::default_case());
        let event = maze_event(obstacle, from, 60, keep);
        let free: Vec<usize> = (free_from..400).collect();
        let whole = reverse::gradient(&theta, &free, |x: &[Rev]| {
            let p = event.predicate::<Rev>(domain.goal_spec());
            p.robustness(&trace::<Rev, _>(|| simulate(domain.maze(), x)).1)
        });
        let filtered = reverse::gradient(&theta, &free, |x: &[Rev]| {
            pylic::plan::DifferentiableDomain::robustness_generic::<Rev>(&domain, &event, x)
        });
        prop_assert_eq!(whole.0.to_bits(), filtered.0.to_bits());
        let bits = |g: &[f64]| g.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        prop_assert_eq!(bits(&whole.1), bits(&filtered.1));
    }

    #[test]
    fn marble_run_events_are_bit_identical(
        task in 1usize..=7,
        jitter in prop::collection::vec(-0.3f64..0.3, 48),
        b in 0usize..4,
        by in prop::option::of(0usize..400),
        goal in any::<bool>(),
    ) {
        let domain = MarbleRun::new(task);
        let theta: Vec<f64> = domain.start().iter().zip(&jitter).map(|(s, d)| s + d).collect();
        let event = if goal {
            RunEvent::Goal
        } else {
            RunEvent::HitBox { b: b.min(domain.task().boxes.len() - 1), by }
        };
        let p = domain.predicate(&event).into_owned();
        let (whole, filtered, n_whole, n_filtered) =
            both(&p, || marble_run_traced::simulate(domain.task(), &theta));
        prop_assert_eq!(whole.to_bits(), filtered.to_bits(), "{} vs {}", whole, filtered);
        prop_assert!(n_filtered < n_whole);
    }
}

proptest! {
    // a legged-robot run is tens of milliseconds: few cases
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    #[test]
    fn password_events_are_bit_identical(
        task in 1usize..=15,
        strides in prop::collection::vec(-1.0f64..1.0, 48),
        button in 0usize..3,
        presses in 0usize..3,
        after in prop::option::of(0usize..600),
        goal in any::<bool>(),
    ) {
        let domain = PasswordDomain::new(task);
        let event = if goal {
            PasswordEvent::Goal { after, open: false }
        } else {
            PasswordEvent::Press { button, presses, after, by: after.unwrap_or(0) + 200 }
        };
        let p = event.predicate();
        let (whole, filtered, n_whole, n_filtered) =
            both(&p, || password_locomotion_traced::simulate(domain.task(), &strides));
        prop_assert_eq!(whole.to_bits(), filtered.to_bits(), "{} vs {}", whole, filtered);
        prop_assert!(n_filtered < n_whole);
    }
}

#[test]
fn user_functions_need_the_whole_trace() {
    let mut functions = pylic::predicate::Functions::new();
    let p: Predicate<f64> = pylic::predicate::parse("count(input) > 3", &functions).unwrap();
    assert!(
        RecordFilter::of([&p]).is_some(),
        "built-in aggregates are node-local"
    );
    functions
        .real("everything", |v: pylic::predicate::TraceView<'_, f64>| {
            v.len() as f64
        })
        .unwrap();
    let p: Predicate<f64> = pylic::predicate::parse("everything(input) > 3", &functions).unwrap();
    assert!(RecordFilter::of([&p]).is_none());
}

#[test]
fn filtered_maze_trace_is_small() {
    let domain = MazeDomain::new(Maze::default_case());
    let event = maze_event(4, 0, 99, None);
    let p = event.predicate::<f64>(domain.goal_spec());
    let theta = vec![0.3; 400];
    let (_, _, whole, filtered) = both(&p, || simulate(domain.maze(), &theta));
    // the obstacle loop's iterations with obstacle 4 in steps 0..=99, and their steps
    assert!(filtered <= 300, "{filtered} records kept");
    assert!(whole > 10_000, "{whole} records in the whole trace");
}

#[test]
fn maze_iterations_the_filter_keeps_nothing_of_are_skipped() {
    // The generated `simulate` skips the steps after the event's window and, inside it, the
    // obstacles other than the event's: the same records, the same robustness, and most
    // records never made.
    let domain = MazeDomain::new(Maze::default_case());
    let event = maze_event(4, 0, 99, None);
    let p = event.predicate::<f64>(domain.goal_spec());
    let filter = RecordFilter::of([&p]).expect("no user fns");
    let theta: Vec<f64> = (0..400)
        .map(|k| ((k * 37) % 19) as f64 / 9.0 - 1.0)
        .collect();
    let mut skipping = Tracer::<f64>::new().with_filter(filter.clone());
    let mut every = Tracer::<f64>::new()
        .with_filter(filter)
        .with_skipping(false);
    let a = skipping.run(|| simulate(domain.maze(), &theta));
    let b = every.run(|| simulate(domain.maze(), &theta));
    assert_eq!(a, b);
    let describe = |t: &pylic::Trace<f64>| {
        (0..t.len())
            .map(|k| {
                let n = t.node(k);
                let vars: Vec<String> = n.prog_state().map(|(x, v)| format!("{x}={v:?}")).collect();
                format!("{} {:?} {}", n.id(), n.kind(), vars.join(","))
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(describe(skipping.trace()), describe(every.trace()));
    assert_eq!(
        p.robustness(skipping.trace()).to_bits(),
        p.robustness(every.trace()).to_bits()
    );
    assert!(
        skipping.records() * 2 < every.records(),
        "{} records made with skipping, {} without",
        skipping.records(),
        every.records()
    );
}
