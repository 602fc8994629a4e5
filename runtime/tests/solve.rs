//! SOLVE: gradients against finite differences, CMA-ES and gradient ascent on small problems,
//! bounds, free coordinates, budgets, determinism, and evaluations that panic or give NaN.

use nalgebra::RealField;
use pylic::solve::{
    Ad, AsObjective, Bounds, Budget, Cmaes, CmaesOptions, Criterion, Differentiable, Exhausted,
    FORWARD_MAX_FREE, Failure, Free, GradientAscent, GradientOptions, Restarts, SolveError,
    SolveReport, Step, StopReason, gradient, gradient_reverse,
};
use pylic::{Scalar, trace};
use std::sync::Once;

/// Panics of the synthetic simulators carry this message; the hook below keeps them quiet.
const SYNTHETIC: &str = "synthetic simulator failure";

fn quiet_synthetic_panics() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let msg = info
                .payload()
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| info.payload().downcast_ref::<String>().cloned())
                .unwrap_or_default();
            if !msg.contains(SYNTHETIC) {
                default(info);
            }
        }));
    });
}

fn c<S: Scalar>(x: f64) -> S {
    S::constant(x)
}

/// A smooth 2-D point mass with drag and a sinusoidal wind, hand-instrumented like the
/// transpiler's output: `theta` holds (ax, ay) per step. Returns the final position.
fn glide<S: RealField + Copy>(theta: &[S]) -> (S, S) {
    let (mut x, mut y, mut vx, mut vy) = (S::zero(), S::zero(), S::zero(), S::zero());
    let dt: S = nalgebra::convert(0.1);
    let drag: S = nalgebra::convert(0.3);
    for (t, a) in theta.chunks(2).enumerate() {
        let _it = ::pylic::instrument::Iteration::begin("step", ::pylic::site![t]);
        let wind = (y * nalgebra::convert::<f64, S>(0.7)).sin() * nalgebra::convert::<f64, S>(0.2);
        vx += (a[0] + wind - drag * vx) * dt;
        vy += (a.get(1).copied().unwrap_or(S::zero()) - drag * vy * vy.abs()) * dt;
        x += vx * dt;
        y += vy * dt;
        // ID: near_wall
        let near = if ::pylic::tracing() {
            ::pylic::site![x].record_if(
                "near_wall",
                ::pylic::gt!(x, nalgebra::convert::<f64, S>(0.5)),
            )
        } else {
            x > nalgebra::convert(0.5)
        };
        if near {
            vx *= nalgebra::convert::<f64, S>(0.99);
        }
    }
    // ID: reached
    let d2 = (x - nalgebra::convert(1.0)).powi(2) + (y - nalgebra::convert(0.5)).powi(2);
    let _ = if ::pylic::tracing() {
        ::pylic::site![d2].record_if(
            "reached",
            ::pylic::lt!(d2, nalgebra::convert::<f64, S>(0.01)),
        )
    } else {
        d2 < nalgebra::convert(0.01)
    };
    (x, y)
}

/// Robustness of "reached": the last IfNode of the trace with that id.
struct Reach;
impl Differentiable for Reach {
    fn eval<S: Scalar + Copy>(&self, theta: &[S]) -> S {
        let (_, tr) = trace::<S, _>(|| glide(theta));
        let near = tr
            .with_id("near_wall")
            .filter_map(|n| n.robustness().copied())
            .fold(
                c::<S>(-10.0),
                |a, b| if b.value() > a.value() { b } else { a },
            );
        let reached = tr
            .with_id("reached")
            .last()
            .and_then(|n| n.robustness().copied());
        reached.unwrap_or(c(f64::NAN)) + near * c(0.01)
    }
}

fn central_differences(f: &impl Differentiable, theta: &[f64], h: f64) -> Vec<f64> {
    (0..theta.len())
        .map(|i| {
            let mut p = theta.to_vec();
            let mut m = theta.to_vec();
            p[i] += h;
            m[i] -= h;
            (f.eval::<f64>(&p) - f.eval::<f64>(&m)) / (2.0 * h)
        })
        .collect()
}

fn wavy_theta(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| 0.3 * ((i as f64) * 0.77).sin() + 0.1)
        .collect()
}

#[test]
fn gradient_matches_finite_differences() {
    let theta = wavy_theta(26);
    let all: Vec<usize> = (0..theta.len()).collect();
    let fd = central_differences(&Reach, &theta, 1e-6);
    let g8 = gradient::<8, _>(&Reach, &theta, &all).unwrap();
    assert_eq!(g8.calls, 4); // ceil(26 / 8)
    assert_eq!(g8.nonfinite, 0);
    assert!((g8.rho - Reach.eval::<f64>(&theta)).abs() < 1e-12);
    let scale = fd.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(scale > 1e-3, "the test function must depend on theta");
    for (i, (a, b)) in g8.grad.iter().zip(&fd).enumerate() {
        assert!(
            (a - b).abs() < 1e-6 * scale.max(1.0),
            "partial {i}: AD {a} vs FD {b}"
        );
    }
    // every chunk size computes the same gradient
    for g in [
        gradient::<1, _>(&Reach, &theta, &all).unwrap(),
        gradient::<3, _>(&Reach, &theta, &all).unwrap(),
        gradient::<32, _>(&Reach, &theta, &all).unwrap(),
    ] {
        for (a, b) in g.grad.iter().zip(&g8.grad) {
            assert!((a - b).abs() < 1e-12);
        }
    }
}

#[test]
fn gradient_over_free_coordinates_only() {
    let theta = wavy_theta(20);
    let all: Vec<usize> = (0..20).collect();
    let full = gradient::<4, _>(&Reach, &theta, &all).unwrap();
    let free = [3, 11, 12, 19];
    let part = gradient::<4, _>(&Reach, &theta, &free).unwrap();
    assert_eq!(part.calls, 1);
    for (k, &i) in free.iter().enumerate() {
        assert!((part.grad[k] - full.grad[i]).abs() < 1e-12);
    }
    let none = gradient::<4, _>(&Reach, &theta, &[]).unwrap();
    assert!(none.grad.is_empty());
    assert_eq!(none.calls, 1);
}

/// "sum of the actions exceeds a target", with a failure region: panics when `theta[0] > 0.9`,
/// NaN when `theta[1] < -0.5`.
struct Treacherous {
    target: f64,
}
impl Differentiable for Treacherous {
    fn eval<S: Scalar + Copy>(&self, theta: &[S]) -> S {
        if theta[0].value() > 0.9 {
            panic!("{SYNTHETIC}: theta[0] too large");
        }
        if theta[1].value() < -0.5 {
            return c(f64::NAN);
        }
        theta.iter().fold(S::zero(), |a, b| a + *b) - c(self.target)
    }
}

fn cmaes(seed: u64) -> Cmaes {
    Cmaes::new(CmaesOptions {
        seed,
        ..Default::default()
    })
    .with_bounds(Bounds::uniform(6, -1.0, 1.0).unwrap())
}

#[test]
fn cmaes_solves_inside_the_bounds() {
    let calls_outside = std::sync::atomic::AtomicU64::new(0);
    let rho = |t: &[f64]| {
        if t.iter().any(|x| x.abs() > 1.0) {
            calls_outside.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
        // only reachable near the corner of the box
        t.iter().sum::<f64>() - 5.5
    };
    let r = cmaes(3).solve(&rho, &[0.0; 6]).unwrap();
    assert_eq!(r.stop, StopReason::Success, "{r:?}");
    assert!(r.solved() && r.best_rho.unwrap() > 0.0);
    assert!(r.best_theta.iter().all(|x| x.abs() <= 1.0));
    assert_eq!(calls_outside.into_inner(), 0);
    assert_eq!(r.calls, r.evaluations);
}

#[test]
fn a_start_that_already_satisfies_costs_one_call() {
    let rho = |t: &[f64]| t[0] + 1.0;
    let r = cmaes(0).solve(&rho, &[0.0; 6]).unwrap();
    assert_eq!((r.stop, r.calls, r.iterations), (StopReason::Success, 1, 0));
}

#[test]
fn cmaes_survives_panics_and_nan() {
    quiet_synthetic_panics();
    let f = Treacherous { target: 3.0 };
    let r = cmaes(11).solve(&AsObjective(&f), &[0.0; 6]).unwrap();
    assert!(r.solved(), "{r:?}");
    assert!(
        r.failures.panics > 0,
        "the search should have stepped into the panic region: {r:?}"
    );
    assert!(r.failures.nan > 0, "and into the NaN region: {r:?}");
    assert!(r.best_theta[0] <= 0.9 && r.best_theta[1] >= -0.5);
}

#[test]
fn cmaes_is_deterministic_across_thread_counts() {
    quiet_synthetic_panics();
    let f = Treacherous { target: 4.5 };
    let run = |threads: usize, seed: u64| -> SolveReport {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut r = pool.install(|| cmaes(seed).solve(&AsObjective(&f), &[0.0; 6]).unwrap());
        r.elapsed_s = 0.0;
        r
    };
    let a = run(2, 5);
    assert_eq!(a, run(2, 5));
    assert_eq!(a, run(1, 5));
    assert_ne!(a.best_theta, run(2, 6).best_theta);
}

#[test]
fn cmaes_respects_the_call_budget() {
    let hopeless = |t: &[f64]| -1.0 - t[0].abs();
    for max in [0, 1, 5, 37, 200] {
        let r = cmaes(1)
            .solve_in(&hopeless, &[0.0; 6], &Free::All, &Budget::calls(max))
            .unwrap();
        assert!(r.calls <= max, "{max}: {r:?}");
        assert_eq!(r.stop, StopReason::Budget(Exhausted::Calls));
    }
    // the solver's own budget and the caller's: the tighter one
    let own = Cmaes::new(CmaesOptions {
        budget: Budget::calls(30),
        ..Default::default()
    });
    let r = own
        .solve_in(&hopeless, &[0.0; 6], &Free::All, &Budget::calls(100))
        .unwrap();
    assert!(r.calls <= 30);
    let r = own
        .solve_in(
            &hopeless,
            &[0.0; 6],
            &Free::All,
            &Budget::time(std::time::Duration::ZERO),
        )
        .unwrap();
    assert_eq!((r.stop, r.calls), (StopReason::Budget(Exhausted::Time), 0));
}

#[test]
fn cmaes_converges_and_restarts() {
    // a plateau: nothing to climb, CMA-ES's flat-fitness criteria end each run
    let flat = |_: &[f64]| -1.0;
    let one = cmaes(2).solve(&flat, &[0.0; 6]).unwrap();
    assert!(matches!(one.stop, StopReason::Converged(_)), "{one:?}");
    assert_eq!(one.runs, 1);
    for restarts in [
        Restarts::Ipop {
            max_restarts: 2,
            increase: 2,
        },
        Restarts::Bipop { max_restarts: 3 },
    ] {
        let s = Cmaes::new(CmaesOptions {
            restarts: restarts.clone(),
            ..Default::default()
        });
        let r = s.solve(&flat, &[0.0; 6]).unwrap();
        assert!(matches!(r.stop, StopReason::Converged(_)), "{r:?}");
        let max = match restarts {
            Restarts::Ipop { max_restarts, .. } | Restarts::Bipop { max_restarts } => max_restarts,
            Restarts::None => 0,
        };
        assert_eq!(r.runs, max + 1, "{restarts:?}");
        assert!(r.calls > one.calls);
    }
    let limited = Cmaes::new(CmaesOptions {
        max_generations: Some(3),
        ..Default::default()
    });
    assert_eq!(
        limited.solve(&flat, &[0.0; 2]).unwrap().stop,
        StopReason::IterationLimit
    );
}

#[test]
fn only_free_coordinates_change() {
    let rho = |t: &[f64]| t[2] + t[3] - 1.9;
    let start = [0.25, -0.5, 0.0, 0.0, 0.75, 0.1];
    let r = cmaes(4)
        .solve_in(&rho, &start, &Free::Range(2..4), &Budget::UNLIMITED)
        .unwrap();
    assert!(r.solved());
    for i in [0, 1, 4, 5] {
        assert_eq!(r.best_theta[i], start[i]);
    }
    let g = GradientAscent::new(GradientOptions::default())
        .with_bounds(Bounds::uniform(6, -1.0, 1.0).unwrap());
    let f = Treacherous { target: 2.2 };
    let r = g
        .solve_in(&f, &start, &Free::Indices(vec![5, 2]), &Budget::UNLIMITED)
        .unwrap();
    assert!(r.solved(), "{r:?}");
    for i in [0, 1, 3, 4] {
        assert_eq!(r.best_theta[i], start[i]);
    }
    assert_eq!(r.calls, r.evaluations); // two free coordinates: one pass per gradient
    let none = cmaes(0)
        .solve_in(&rho, &start, &Free::Indices(vec![]), &Budget::UNLIMITED)
        .unwrap();
    assert_eq!(
        (none.stop, none.calls),
        (StopReason::Converged(Criterion::NothingFree), 1)
    );
}

#[test]
fn gradient_ascent_solves_with_adam_and_plain_steps() {
    let f = Treacherous { target: 1.5 };
    let bounds = Bounds::uniform(6, -1.0, 1.0).unwrap();
    for step in [Step::adam(0.05), Step::Plain { lr: 0.05 }] {
        let g = GradientAscent::new(GradientOptions {
            step,
            ..Default::default()
        })
        .with_bounds(bounds.clone());
        let r = g.solve(&f, &[0.0; 6]).unwrap();
        assert_eq!(r.stop, StopReason::Success, "{step:?}: {r:?}");
        assert!(bounds.contains(&r.best_theta));
        assert_eq!(r.calls, r.evaluations); // 6 free coordinates: one reverse-mode pass each
    }
    // forward mode forced, chunk 2: three passes per gradient, and the same path
    let auto = GradientAscent::new(GradientOptions::default()).with_bounds(bounds.clone());
    let g = GradientAscent::<2>::with_chunk(GradientOptions {
        ad: Ad::Forward,
        ..GradientOptions::default()
    })
    .with_bounds(bounds);
    let r = g.solve(&f, &[0.0; 6]).unwrap();
    assert!(r.solved());
    assert_eq!(r.calls, 3 * r.evaluations);
    let a = auto.solve(&f, &[0.0; 6]).unwrap();
    assert_eq!(a.evaluations, r.evaluations);
    for (x, y) in a.best_theta.iter().zip(&r.best_theta) {
        assert!((x - y).abs() < 1e-12, "{x} vs {y}");
    }
}

#[test]
fn the_solver_chooses_forward_mode_only_for_tiny_free_sets() {
    assert_eq!(Ad::Auto.choose(1), Ad::Forward);
    assert_eq!(Ad::Auto.choose(FORWARD_MAX_FREE), Ad::Forward);
    assert_eq!(Ad::Auto.choose(FORWARD_MAX_FREE + 1), Ad::Reverse);
    assert_eq!(Ad::Forward.choose(400), Ad::Forward);
    // both modes give the same gradient on every free set
    let f = Treacherous { target: 1.5 };
    let theta = [0.1, -0.2, 0.3, 0.05, -0.4, 0.25];
    for free in [vec![2], vec![0, 5], vec![1, 2, 3], (0..6).collect()] {
        let fwd = gradient::<8, _>(&f, &theta, &free).unwrap();
        let rev = gradient_reverse(&f, &theta, &free).unwrap();
        assert_eq!(fwd.rho, rev.rho);
        for (x, y) in fwd.grad.iter().zip(&rev.grad) {
            assert!(
                (x - y).abs() <= 1e-12 * x.abs().max(1.0),
                "{free:?}: {x} vs {y}"
            );
        }
        assert_eq!(rev.calls, 1);
        let auto = Ad::Auto.gradient::<8, _>(&f, &theta, &free).unwrap();
        assert_eq!(auto.grad.len(), free.len());
    }
}

/// Panics and non-finite values inside a reverse-mode recording are counted failures, and the
/// recording is closed afterwards.
#[test]
fn reverse_mode_failures_are_counted_and_close_the_recording() {
    struct Bad(u8);
    impl Differentiable for Bad {
        fn eval<S: Scalar + Copy>(&self, theta: &[S]) -> S {
            match self.0 {
                0 => panic!("simulator exploded"),
                1 => theta[0] / c(0.0) * c(0.0),
                _ => theta[0] / c(0.0),
            }
        }
    }
    let theta = [1.0, 2.0, 3.0];
    let all = [0, 1, 2];
    assert_eq!(gradient_reverse(&Bad(0), &theta, &all), Err(Failure::Panic));
    assert!(!pylic::reverse::recording());
    assert_eq!(gradient_reverse(&Bad(1), &theta, &all), Err(Failure::Nan));
    assert_eq!(
        gradient_reverse(&Bad(2), &theta, &all),
        Err(Failure::PosInf)
    );
    assert!(!pylic::reverse::recording());
    let g = GradientAscent::new(GradientOptions::default());
    let r = g.solve(&Bad(0), &theta).unwrap();
    assert_eq!(r.stop, StopReason::NoValidPoint);
    assert_eq!(r.failures.panics, 1);
}

/// Piecewise: a plateau (zero gradient) left of 0, a slope right of it.
struct Plateau;
impl Differentiable for Plateau {
    fn eval<S: Scalar + Copy>(&self, theta: &[S]) -> S {
        if theta[0].value() < 0.0 {
            c(-1.0)
        } else {
            theta[0] - c(1.0)
        }
    }
}

#[test]
fn gradient_ascent_stops_on_convergence_and_budget() {
    let g = GradientAscent::new(GradientOptions::default());
    let r = g.solve(&Plateau, &[-0.5, 0.0]).unwrap();
    assert_eq!(r.stop, StopReason::Converged(Criterion::SmallGradient));
    assert_eq!(r.best_rho, Some(-1.0));
    // the bounds stop the climb short of success: the projected step vanishes
    let boxed = GradientAscent::new(GradientOptions::default())
        .with_bounds(Bounds::uniform(2, -1.0, 0.5).unwrap());
    let r = boxed.solve(&Plateau, &[0.1, 0.0]).unwrap();
    assert_eq!(r.stop, StopReason::Converged(Criterion::SmallStep), "{r:?}");
    assert_eq!(r.best_theta[0], 0.5);
    let r = g
        .solve_in(&Plateau, &[0.1, 0.0], &Free::All, &Budget::calls(5))
        .unwrap();
    assert_eq!((r.stop, r.calls), (StopReason::Budget(Exhausted::Calls), 5));
    let short = GradientAscent::new(GradientOptions {
        max_steps: 3,
        ..Default::default()
    });
    assert_eq!(
        short.solve(&Plateau, &[0.1, 0.0]).unwrap().stop,
        StopReason::IterationLimit
    );
}

#[test]
fn gradient_ascent_steps_back_from_failures() {
    quiet_synthetic_panics();
    // climbing theta[0] runs into the panic region at 0.9 before the target is reached
    let f = Treacherous { target: 0.95 };
    let g = GradientAscent::new(GradientOptions {
        step: Step::Plain { lr: 0.3 },
        ..Default::default()
    });
    let r = g
        .solve_in(
            &f,
            &[0.0, 0.0],
            &Free::Indices(vec![0]),
            &Budget::calls(200),
        )
        .unwrap();
    assert!(r.failures.panics > 0, "{r:?}");
    assert!(r.best_theta[0] <= 0.9);
    assert!(r.best_rho.is_some());
    // a start that fails: nothing to climb from
    let r = g.solve(&f, &[0.0, -0.9]).unwrap();
    assert_eq!(r.stop, StopReason::NoValidPoint);
    assert_eq!(r.failures.nan, 1);
    assert_eq!(r.best_rho, None);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let rho = |t: &[f64]| t[0];
    let s = cmaes(0);
    assert!(matches!(s.solve(&rho, &[]), Err(SolveError::Start(_))));
    assert!(matches!(
        s.solve(&rho, &[f64::NAN; 6]),
        Err(SolveError::Start(_))
    ));
    assert!(matches!(
        s.solve(&rho, &[0.0; 3]),
        Err(SolveError::Bounds(_))
    ));
    assert!(matches!(
        s.solve_in(&rho, &[0.0; 6], &Free::Range(4..9), &Budget::UNLIMITED),
        Err(SolveError::Free(_))
    ));
    let bad = Cmaes::new(CmaesOptions {
        sigma0: 0.0,
        ..Default::default()
    });
    assert!(matches!(
        bad.solve(&rho, &[0.0]),
        Err(SolveError::Options(_))
    ));
    let bad = Cmaes::new(CmaesOptions {
        population: Some(1),
        ..Default::default()
    });
    assert!(matches!(
        bad.solve(&rho, &[0.0]),
        Err(SolveError::Options(_))
    ));
    let bad = GradientAscent::new(GradientOptions {
        step: Step::Plain { lr: -1.0 },
        ..Default::default()
    });
    assert!(matches!(
        bad.solve(&Plateau, &[0.0]),
        Err(SolveError::Options(_))
    ));
    assert!(Bounds::new(vec![1.0], vec![0.0]).is_err());
}

#[test]
fn reports_serialize() {
    let r = cmaes(9)
        .solve(&|t: &[f64]| t.iter().sum::<f64>() - 2.0, &[0.0; 6])
        .unwrap();
    let json = serde_json::to_string(&r).unwrap();
    let back: SolveReport = serde_json::from_str(&json).unwrap();
    assert_eq!(back, r);
}
