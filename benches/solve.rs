//! The cost of SOLVE's inner loops, as ratios measured in one run (a bench binary that prints
//! tables; rounds are interleaved and the median of each variant is reported, so machine noise
//! hits all variants alike):
//!
//! 1. **Gradient cost** (marble maze): one robustness gradient of a Listing 2 event with every
//!    thrust free (400 coordinates) by reverse mode (ours, and echidna's for the comparison that
//!    chose ours) and by chunked forward mode with the planner's former chunk size (on rayon
//!    pools of 1 and 2 threads), against one plain simulation and one traced `f64` robustness
//!    evaluation; then forward against reverse mode for a few free coordinates.
//! 2. **Parallel scaling** (marble run, CMA-ES): one population of candidates evaluated on pools
//!    of 1 and 2 threads, and a fixed number of whole CMA-ES generations (sampling and updates
//!    included).
//!
//! `cargo bench --bench solve` (add `-- --quick` for fewer repetitions, `-- gradient` or
//! `-- scaling` for one table).

use marble_maze_traced::Maze;
use pylic::plan::{Domain, EventObjective};
use pylic::solve::{
    Budget, Cmaes, CmaesOptions, Differentiable, FORWARD_MAX_FREE, Free, gradient, gradient_reverse,
};
use pylic_cases::marble_maze::solver::CHUNK;
use pylic_cases::marble_maze::{Hit, MazeDomain, MazeEvent};
use pylic_cases::marble_run::{MarbleRun, RunEvent};
use pylic_cases::timing::{compare, uniform_theta as theta};
use rayon::prelude::*;
use std::hint::black_box;
use std::time::Duration;

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a rayon pool")
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn gradient_table(quick: bool) {
    let plain_maze = marble_maze::Maze::default_case();
    let domain = MazeDomain::new(Maze::default_case());
    let event = MazeEvent::Hit {
        hit: Hit {
            obstacle: 4,
            from: 0,
            to: 99,
        },
        keep: None,
    };
    let objective = EventObjective {
        domain: &domain,
        event: &event,
    };
    // The same with every iteration traced: what the gradient cost before loops skipped the
    // iterations the record filter keeps nothing of.
    let every_domain = MazeDomain::new(Maze::default_case()).with_iteration_skipping(false);
    let every = EventObjective {
        domain: &every_domain,
        event: &event,
    };
    let th = theta(plain_maze.theta_len(), 3);
    let free: Vec<usize> = (0..th.len()).collect();
    let (one, two) = (pool(1), pool(2));
    let echidna_gradient = || {
        echidna::grad(
            |x: &[echidna::Reverse<f64>]| objective.eval::<echidna::Reverse<f64>>(x),
            &th,
        )
    };
    let rev = gradient_reverse(&objective, &th, &free).expect("reverse gradient");
    let rev_every = gradient_reverse(&every, &th, &free).expect("reverse gradient");
    assert_eq!(
        rev.grad, rev_every.grad,
        "skipping iterations changes no gradient"
    );
    let g1 = one.install(|| gradient::<CHUNK, _>(&objective, &th, &free).expect("gradient"));
    let g2 = two.install(|| gradient::<CHUNK, _>(&objective, &th, &free).expect("gradient"));
    assert_eq!(g1, g2, "the gradient does not depend on the thread count");
    let ech = echidna_gradient();
    let close = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1.0))
    };
    assert!(close(&rev.grad, &g1.grad), "reverse and forward mode agree");
    assert!(
        close(&rev.grad, &ech),
        "our reverse mode and echidna's agree"
    );
    let t = compare(
        if quick { 5 } else { 15 },
        1,
        &mut [
            &mut || {
                for _ in 0..100 {
                    black_box(marble_maze::simulate::<f64>(&plain_maze, black_box(&th)));
                }
            },
            &mut || {
                for _ in 0..10 {
                    black_box(domain.robustness(&event, black_box(&th)));
                }
            },
            &mut || {
                for _ in 0..10 {
                    one.install(|| black_box(gradient_reverse(&objective, black_box(&th), &free)))
                        .ok();
                }
            },
            &mut || {
                one.install(|| black_box(echidna_gradient()));
            },
            &mut || {
                one.install(|| black_box(gradient::<CHUNK, _>(&objective, black_box(&th), &free)))
                    .ok();
            },
            &mut || {
                two.install(|| black_box(gradient::<CHUNK, _>(&objective, black_box(&th), &free)))
                    .ok();
            },
            &mut || {
                for _ in 0..10 {
                    black_box(every_domain.robustness(&event, black_box(&th)));
                }
            },
            &mut || {
                for _ in 0..10 {
                    one.install(|| black_box(gradient_reverse(&every, black_box(&th), &free)))
                        .ok();
                }
            },
        ],
    );
    let plain = t[0] / 100;
    let traced = t[1] / 10;
    println!(
        "Gradient of `hit obstacle 4 in steps 0..=99` on the default maze, {} free thrusts \
         (reverse mode: one pass; forward mode: chunk {CHUNK}, {} passes):\n",
        free.len(),
        g1.calls
    );
    println!("| what | ms | × plain simulation |");
    println!("|---|---:|---:|");
    let row = |name: &str, d: Duration| {
        println!(
            "| {name} | {:.3} | {:.1} |",
            ms(d),
            d.as_secs_f64() / plain.as_secs_f64()
        );
    };
    row("plain simulation (f64)", plain);
    row("robustness: traced simulation + predicate (f64)", traced);
    row(
        "robustness, every iteration traced (`with_iteration_skipping(false)`)",
        t[6] / 10,
    );
    row(
        "gradient, reverse mode (`pylic::reverse::Rev`), 1 thread",
        t[2] / 10,
    );
    row(
        "gradient, reverse mode (echidna 0.15 `Reverse<f64>`), 1 thread",
        t[3],
    );
    row("gradient, forward mode (num-dual), 1 thread", t[4]);
    row("gradient, forward mode (num-dual), 2 threads", t[5]);
    row(
        "gradient, reverse mode, 1 thread, every iteration traced",
        t[7] / 10,
    );
    println!();
    small_free_table(quick, &objective, &th);
}

/// Forward against reverse mode when few coordinates are free (the window of one thrust pair
/// and a few more): where `Ad::Auto` switches ([`FORWARD_MAX_FREE`]).
fn small_free_table(quick: bool, objective: &EventObjective<'_, MazeDomain>, th: &[f64]) {
    println!("Few free coordinates (the last thrusts of the window), 1 thread:\n");
    println!(
        "| free | forward, one pass of DualSVec64<free> (µs) | reverse (µs) | forward / reverse |"
    );
    println!("|---:|---:|---:|---:|");
    let sizes: [usize; 4] = [1, 2, 4, 8];
    for d in sizes {
        let free: Vec<usize> = (190 - d..190).collect();
        let forward = |free: &[usize]| match d {
            1 => gradient::<1, _>(objective, th, free),
            2 => gradient::<2, _>(objective, th, free),
            4 => gradient::<4, _>(objective, th, free),
            _ => gradient::<8, _>(objective, th, free),
        };
        let t = compare(
            if quick { 5 } else { 15 },
            5,
            &mut [
                &mut || {
                    black_box(forward(&free)).ok();
                },
                &mut || {
                    black_box(gradient_reverse(objective, th, &free)).ok();
                },
            ],
        );
        println!(
            "| {d} | {:.0} | {:.0} | {:.2} |",
            t[0].as_secs_f64() * 1e6,
            t[1].as_secs_f64() * 1e6,
            t[0].as_secs_f64() / t[1].as_secs_f64()
        );
    }
    println!("\n`Ad::Auto` uses forward mode for at most {FORWARD_MAX_FREE} free coordinates.\n");
}

fn scaling_table(quick: bool) {
    let domain = MarbleRun::new(4);
    let goal = RunEvent::Goal;
    let start = domain.start();
    let population: Vec<Vec<f64>> = (0..16)
        .map(|k| {
            start
                .iter()
                .zip(theta(start.len(), 100 + k))
                .map(|(s, d)| s + 0.05 * d)
                .collect()
        })
        .collect();
    let generations = 3;
    let cmaes = Cmaes::new(CmaesOptions {
        population: Some(16),
        max_generations: Some(generations),
        margin: f64::MAX,
        seed: 5,
        ..CmaesOptions::default()
    })
    .with_bounds(domain.bounds());
    let objective = EventObjective {
        domain: &domain,
        event: &goal,
    };
    let (one, two) = (pool(1), pool(2));
    let evaluate = |p: &rayon::ThreadPool| {
        p.install(|| {
            population
                .par_iter()
                .map(|th| domain.robustness(&goal, th))
                .collect::<Vec<f64>>()
        })
    };
    assert_eq!(
        evaluate(&one),
        evaluate(&two),
        "results do not depend on the thread count"
    );
    let solve = |p: &rayon::ThreadPool| {
        p.install(|| {
            cmaes
                .solve_in(&objective, &start, &Free::All, &Budget::UNLIMITED)
                .expect("cmaes")
        })
    };
    let (r1, r2) = (solve(&one), solve(&two));
    assert_eq!(
        (r1.best_theta.clone(), r1.calls),
        (r2.best_theta, r2.calls),
        "a CMA-ES run does not depend on the thread count"
    );
    let t = compare(
        if quick { 3 } else { 9 },
        // Several runs back to back per sample, as SOLVE runs generations: a pool whose workers
        // have gone to sleep (as they do while the other variants run) takes milliseconds on
        // this virtual machine to get both of them working again, which would dominate a
        // single 2 ms population.
        5,
        &mut [
            &mut || {
                black_box(evaluate(&one));
            },
            &mut || {
                black_box(evaluate(&two));
            },
            &mut || {
                black_box(solve(&one));
            },
            &mut || {
                black_box(solve(&two));
            },
        ],
    );
    println!(
        "CMA-ES on marble-run task 4 ({} parameters), population 16:\n",
        start.len()
    );
    println!("| what | 1 thread (ms) | 2 threads (ms) | speed-up |");
    println!("|---|---:|---:|---:|");
    println!(
        "| one population (16 traced simulations + predicate) | {:.1} | {:.1} | {:.2}x |",
        ms(t[0]),
        ms(t[1]),
        t[0].as_secs_f64() / t[1].as_secs_f64()
    );
    println!(
        "| {generations} CMA-ES generations ({} calls) | {:.1} | {:.1} | {:.2}x |",
        r1.calls,
        ms(t[2]),
        ms(t[3]),
        t[2].as_secs_f64() / t[3].as_secs_f64()
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let quick = args.iter().any(|a| a == "--quick");
    // `gradient` or `scaling` picks one table; neither (or `--bench`, which cargo adds) runs both.
    let only = |name: &str| {
        let named = args.iter().any(|a| a == "gradient" || a == "scaling");
        !named || args.iter().any(|a| a == name)
    };
    if only("gradient") {
        gradient_table(quick);
    }
    if only("scaling") {
        scaling_table(quick);
    }
}
