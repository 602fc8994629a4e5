//! Tables behind the choices documented in `pylic::solve`: the cost of a forward-mode gradient
//! per chunk size (`solve::autodiff`'s table) and CMA-ES wall time on 1 and 2 threads for a
//! synthetic traced simulator. A bench binary that prints tables, not timed assertions:
//!
//! ```sh
//! cargo bench -p pylic --bench solve_tables                 # both
//! cargo bench -p pylic --bench solve_tables -- gradient     # or cmaes
//! ```
//!
//! Each figure is the fastest of several runs (the machine is shared; noise only adds time).
//! The case studies' own SOLVE costs are in the workspace's `benches/solve.rs`.

use pylic::solve::{Bounds, Budget, Cmaes, CmaesOptions, Differentiable, Free, gradient};
use pylic::{Scalar, trace};

fn wavy_theta(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| 0.3 * ((i as f64) * 0.77).sin() + 0.1)
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let named = args.iter().any(|a| a == "gradient" || a == "cmaes");
    if !named || args.iter().any(|a| a == "gradient") {
        gradient_cost();
    }
    if !named || args.iter().any(|a| a == "cmaes") {
        cmaes_scaling();
    }
}

/// The cost of a forward-mode gradient of a 400-input function of about 30k operations, per
/// chunk size.
fn gradient_cost() {
    use std::time::Instant;
    const DIM: usize = 400;
    /// A 200-step 2-D glide, about 150 operations per step: 30k in all, taped.
    struct Long;
    impl Differentiable for Long {
        fn eval<S: Scalar + Copy>(&self, theta: &[S]) -> S {
            let (_, tr) = trace::<S, _>(|| {
                let (mut x, mut y, mut vx, mut vy) = (S::zero(), S::zero(), S::zero(), S::zero());
                let k: S = nalgebra::convert(0.1);
                for (t, a) in theta.chunks(2).enumerate() {
                    let _it = ::pylic::instrument::Iteration::begin("step", ::pylic::site![t]);
                    for _ in 0..5 {
                        let w = (y * k).sin() * k + (x * k).cos() * k;
                        vx += (a[0] + w - k * vx) * k;
                        vy += (a[1] - w - k * vy * vy.abs()) * k;
                        x += vx * k;
                        y += vy * k;
                    }
                    let _ = ::pylic::site![x]
                        .record_if("hit", ::pylic::gt!(x, nalgebra::convert::<f64, S>(3.0)));
                }
                x + y
            });
            tr.with_id("hit")
                .filter_map(|n| n.robustness().copied())
                .fold(S::zero(), |a, b| a + b)
        }
    }
    let theta = wavy_theta(DIM);
    let all: Vec<usize> = (0..DIM).collect();
    // the fastest of several runs: the machine is shared, and noise only ever adds time
    let time = |f: &dyn Fn()| {
        (0..7)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min)
    };
    let plain = time(&|| {
        std::hint::black_box(Long.eval::<f64>(&theta));
    });
    println!("dim {DIM}, one f64 evaluation: {:.3} ms", plain * 1e3);
    println!(
        "{:>6} {:>7} {:>12} {:>12} {:>14}",
        "chunk", "passes", "1 thread ms", "2 threads ms", "x f64 (1 thr)"
    );
    macro_rules! row {
        ($($n:literal),*) => {$(
            let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
            let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
            let t1 = one.install(|| time(&|| { std::hint::black_box(gradient::<$n, _>(&Long, &theta, &all).unwrap()); }));
            let t2 = two.install(|| time(&|| { std::hint::black_box(gradient::<$n, _>(&Long, &theta, &all).unwrap()); }));
            println!("{:>6} {:>7} {:>12.2} {:>12.2} {:>14.0}", $n, DIM.div_ceil($n), t1 * 1e3, t2 * 1e3, t1 / plain);
        )*};
    }
    row!(1, 2, 4, 8, 12, 16, 24, 32, 48, 64, 100, 128);

    // num-dual's dynamically sized dual vector (not `Copy`, so simulators bounded by
    // `RealField + Copy` cannot use it): one pass with all 400 directions.
    fn long_clone<S: Scalar>(theta: &[S]) -> S {
        let (_, tr) = trace::<S, _>(|| {
            let (mut x, mut y, mut vx, mut vy) = (S::zero(), S::zero(), S::zero(), S::zero());
            let k: S = S::constant(0.1);
            for (t, a) in theta.chunks(2).enumerate() {
                let _it = ::pylic::instrument::Iteration::begin("step", ::pylic::site![t]);
                for _ in 0..5 {
                    let w = (y.clone() * k.clone()).sin() * k.clone()
                        + (x.clone() * k.clone()).cos() * k.clone();
                    vx += (a[0].clone() + w.clone() - k.clone() * vx.clone()) * k.clone();
                    vy +=
                        (a[1].clone() - w - k.clone() * vy.clone() * vy.clone().abs()) * k.clone();
                    x += vx.clone() * k.clone();
                    y += vy.clone() * k.clone();
                }
                let _ =
                    ::pylic::site![x].record_if("hit", ::pylic::gt!(x.clone(), S::constant(3.0)));
            }
            x + y
        });
        tr.with_id("hit")
            .filter_map(|n| n.robustness().cloned())
            .fold(S::zero(), |a, b| a + b)
    }
    use num_dual::DualDVec64;
    let dvec = time(&|| {
        let x: Vec<DualDVec64> = theta
            .iter()
            .enumerate()
            .map(|(i, &v)| DualDVec64::from_re(v).derivative(DIM, i))
            .collect();
        std::hint::black_box(long_clone(&x));
    });
    println!(
        "{:>6} {:>7} {:>12.2} {:>12} {:>14.0}",
        "DVec",
        1,
        dvec * 1e3,
        "-",
        dvec / plain
    );
}

/// CMA-ES wall time on 1 and 2 threads for a simulator of about 0.4 ms per call (fastest of 3
/// runs).
fn cmaes_scaling() {
    use std::collections::BTreeSet;
    use std::sync::Mutex;
    use std::time::Instant;
    let threads_seen = Mutex::new(BTreeSet::new());
    let sim = |t: &[f64]| -> f64 {
        if let Ok(mut s) = threads_seen.lock() {
            s.insert(format!("{:?}", std::thread::current().id()));
        }
        let (_, tr) = trace::<f64, _>(|| {
            let mut x = 0.0f64;
            for (i, a) in t.iter().cycle().take(4_000).enumerate() {
                x = (x + 0.01 * a).sin() * 0.999 + 1e-3 * (i as f64).cos();
                let _ = ::pylic::site![x].record_if("hit", ::pylic::gt!(x, 10.0));
            }
            x
        });
        tr.with_id("hit")
            .filter_map(|n| n.robustness().copied())
            .fold(f64::MIN, f64::max)
    };
    let t = Instant::now();
    sim(&[0.1; 40]);
    println!("one call: {:.3} ms", t.elapsed().as_secs_f64() * 1e3);
    for population in [16, 64] {
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let solver = Cmaes::new(CmaesOptions {
                population: Some(population),
                ..Default::default()
            })
            .with_bounds(Bounds::uniform(40, -1.0, 1.0).unwrap());
            let mut best = f64::INFINITY;
            let mut calls = 0;
            threads_seen.lock().unwrap().clear();
            for _ in 0..3 {
                let t = Instant::now();
                let r = pool.install(|| {
                    solver
                        .solve_in(&sim, &[0.0; 40], &Free::All, &Budget::calls(2_000))
                        .unwrap()
                });
                best = best.min(t.elapsed().as_secs_f64());
                calls = r.calls;
            }
            let seen = threads_seen.lock().unwrap().len();
            println!(
                "population {population:>3}, {threads} thread(s): {:>7.1} ms for {calls} calls \
                 (evaluated on {seen} threads)",
                best * 1e3
            );
        }
    }
}
