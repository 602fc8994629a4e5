//! Tracing overhead per case study, measured as ratios in one run: the plain simulator, the
//! instrumented simulator with no tape active, and with a tape active, on the same theta.
//! Runs are interleaved (plain, untraced, traced, plain, ...) and the median of each is
//! reported, so machine noise hits all three alike. Also prints tape records and bytes per
//! simulated step, for `f64` traces and for the dual-number traces of gradient SOLVE.
//!
//! `cargo bench --bench overhead` (add `-- --quick` for fewer repetitions).

use pylic_cases::timing::{compare, uniform_theta as theta};
use std::hint::black_box;
use std::time::Duration;

fn row(name: &str, t: &[Duration], steps: usize, records: usize, bytes: usize) {
    let ns = |d: Duration| d.as_secs_f64() * 1e9;
    println!(
        "| {name} | {:.1} | {:.1} ({:.3}x) | {:.1} ({:.3}x) | {:.1} | {:.0} |",
        ns(t[0]) / 1e3,
        ns(t[1]) / 1e3,
        ns(t[1]) / ns(t[0]),
        ns(t[2]) / 1e3,
        ns(t[2]) / ns(t[0]),
        records as f64 / steps as f64,
        bytes as f64 / steps as f64,
    );
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let reps = if quick { 5 } else { 31 };
    println!(
        "| case | plain (µs) | instrumented, no tape (µs, ratio) | instrumented, tape (µs, ratio) | records/step | tape bytes/step |"
    );
    println!("|---|---|---|---|---|---|");

    // the instrumented crate has its own copies of the types
    let maze = marble_maze::Maze::default_case();
    let traced_maze = marble_maze_traced::Maze::default_case();
    let th = theta(maze.theta_len(), 7);
    let mut tracer = pylic::Tracer::<f64>::new();
    tracer.run(|| marble_maze_traced::simulate::<f64>(&traced_maze, &th));
    let records = tracer.trace().len();
    let bytes = tracer.trace().memory_bytes();
    // The record filter of the gradient bench's event (Listing 2, `hit obstacle 4 in steps
    // 0..=99`), as the maze's SOLVE traces: only what that predicate can read.
    let event = pylic_cases::marble_maze::MazeEvent::Hit {
        hit: pylic_cases::marble_maze::Hit {
            obstacle: 4,
            from: 0,
            to: 99,
        },
        keep: None,
    };
    let goal = pylic_cases::marble_maze::Goal::Reached;
    let predicate = event.predicate::<f64>(&goal);
    let mut filtered = pylic::Tracer::<f64>::new()
        .with_filter(pylic::RecordFilter::of([&predicate]).expect("no user functions"));
    filtered.run(|| marble_maze_traced::simulate::<f64>(&traced_maze, &th));
    let (f_records, f_bytes) = (filtered.trace().len(), filtered.trace().memory_bytes());
    // The same filter with every iteration traced (no iteration skipped): the same records.
    let mut every = pylic::Tracer::<f64>::new()
        .with_filter(pylic::RecordFilter::of([&predicate]).expect("no user functions"))
        .with_skipping(false);
    every.run(|| marble_maze_traced::simulate::<f64>(&traced_maze, &th));
    assert_eq!(
        every.trace().len(),
        f_records,
        "skipping keeps the same records"
    );
    let t = compare(
        reps,
        if quick { 20 } else { 200 },
        &mut [
            &mut || {
                black_box(marble_maze::simulate::<f64>(
                    black_box(&maze),
                    black_box(&th),
                ));
            },
            &mut || {
                black_box(marble_maze_traced::simulate::<f64>(
                    black_box(&traced_maze),
                    black_box(&th),
                ));
            },
            &mut || {
                black_box(tracer.run(|| {
                    marble_maze_traced::simulate::<f64>(black_box(&traced_maze), black_box(&th))
                }));
            },
            &mut || {
                black_box(filtered.run(|| {
                    marble_maze_traced::simulate::<f64>(black_box(&traced_maze), black_box(&th))
                }));
            },
            &mut || {
                black_box(every.run(|| {
                    marble_maze_traced::simulate::<f64>(black_box(&traced_maze), black_box(&th))
                }));
            },
        ],
    );
    row(
        "marble maze (default maze, 200 steps)",
        &t,
        maze.horizon,
        records,
        bytes,
    );
    row(
        "marble maze, tape with the record filter of `hit obstacle 4 in steps 0..=99`",
        &[t[0], t[1], t[3]],
        maze.horizon,
        f_records,
        f_bytes,
    );
    row(
        "marble maze, the same filter, every iteration traced (`with_skipping(false)`)",
        &[t[0], t[1], t[4]],
        maze.horizon,
        f_records,
        f_bytes,
    );

    let task = marble_run::task(4);
    let traced_task = marble_run_traced::task(4);
    let th = theta(task.theta_len(), 11);
    let mut tracer = pylic::Tracer::<f64>::new();
    tracer.run(|| marble_run_traced::simulate(&traced_task, &th));
    let records = tracer.trace().len();
    let bytes = tracer.trace().memory_bytes();
    let t =
        compare(
            if quick { 3 } else { 11 },
            if quick { 2 } else { 5 },
            &mut [
                &mut || {
                    black_box(marble_run::simulate(black_box(&task), black_box(&th)));
                },
                &mut || {
                    black_box(marble_run_traced::simulate(
                        black_box(&traced_task),
                        black_box(&th),
                    ));
                },
                &mut || {
                    black_box(tracer.run(|| {
                        marble_run_traced::simulate(black_box(&traced_task), black_box(&th))
                    }));
                },
            ],
        );
    row("marble run (task 4)", &t, task.max_steps, records, bytes);

    // The tape of gradient SOLVE: the same maze run on the planner's dual numbers.
    type Dual = num_dual::DualSVec64<{ pylic_cases::marble_maze::solver::CHUNK }>;
    let th = theta(maze.theta_len(), 7);
    // Seeded as gradient SOLVE seeds a chunk: the first CHUNK thrusts carry unit derivatives
    // (an unseeded dual number has no derivative part and costs next to an f64).
    let dual: Vec<Dual> = th
        .iter()
        .enumerate()
        .map(|(k, &x)| {
            let d = Dual::from_re(x);
            if k < pylic_cases::marble_maze::solver::CHUNK {
                d.derivative(k)
            } else {
                d
            }
        })
        .collect();
    let mut tracer = pylic::Tracer::<Dual>::new();
    tracer.run(|| marble_maze_traced::simulate::<Dual>(&traced_maze, &dual));
    let (records, bytes) = (tracer.trace().len(), tracer.trace().memory_bytes());
    let t = compare(
        reps,
        if quick { 2 } else { 20 },
        &mut [
            &mut || {
                black_box(marble_maze::simulate::<Dual>(
                    black_box(&maze),
                    black_box(&dual),
                ));
            },
            &mut || {
                black_box(marble_maze_traced::simulate::<Dual>(
                    black_box(&traced_maze),
                    black_box(&dual),
                ));
            },
            &mut || {
                black_box(tracer.run(|| {
                    marble_maze_traced::simulate::<Dual>(black_box(&traced_maze), black_box(&dual))
                }));
            },
        ],
    );
    row(
        "marble maze on dual numbers (gradient SOLVE's scalar)",
        &t,
        maze.horizon,
        records,
        bytes,
    );
    println!(
        "\nMarble maze on `DualSVec64<{}>` (gradient SOLVE's scalar, {} bytes): {:.1} records/step, {:.0} tape bytes/step, {:.2} MB per trace",
        pylic_cases::marble_maze::solver::CHUNK,
        std::mem::size_of::<Dual>(),
        tracer.trace().len() as f64 / maze.horizon as f64,
        tracer.trace().memory_bytes() as f64 / maze.horizon as f64,
        tracer.trace().memory_bytes() as f64 / 1e6,
    );

    // The tape of gradient SOLVE now: reverse mode, every run inside a recording with all 400
    // thrusts free (what one gradient's forward run costs), with the record filter.
    use pylic::reverse::{self, Rev};
    let all: Vec<usize> = (0..th.len()).collect();
    let p_rev = event.predicate::<Rev>(&goal);
    let mut rev_tracer = pylic::Tracer::<Rev>::new()
        .with_filter(pylic::RecordFilter::of([&p_rev]).expect("no user functions"));
    let (mut rev_records, mut rev_bytes) = (0, 0);
    reverse::gradient(&th, &all, |x| {
        let s = rev_tracer.run(|| marble_maze_traced::simulate::<Rev>(&traced_maze, x));
        rev_records = rev_tracer.trace().len();
        rev_bytes = rev_tracer.trace().memory_bytes();
        s.pos.x
    });
    let t = compare(
        reps,
        if quick { 2 } else { 20 },
        &mut [
            &mut || {
                black_box(reverse::gradient(black_box(&th), &all, |x| {
                    marble_maze::simulate::<Rev>(black_box(&maze), x).pos.x
                }));
            },
            &mut || {
                black_box(reverse::gradient(black_box(&th), &all, |x| {
                    marble_maze_traced::simulate::<Rev>(black_box(&traced_maze), x)
                        .pos
                        .x
                }));
            },
            &mut || {
                black_box(reverse::gradient(black_box(&th), &all, |x| {
                    rev_tracer
                        .run(|| marble_maze_traced::simulate::<Rev>(black_box(&traced_maze), x))
                        .pos
                        .x
                }));
            },
        ],
    );
    row(
        "marble maze on `Rev` (reverse mode, run + backward sweep, 400 free), filtered tape",
        &t,
        maze.horizon,
        rev_records,
        rev_bytes,
    );

    // Password locomotion on the legged robot: the probe walk of task 13 (three presses).
    let task = password_locomotion::task(13);
    let traced_task = password_locomotion_traced::task(13);
    let th = pylic_cases::password_locomotion::probe_theta(&traced_task);
    let mut tracer = pylic::Tracer::<f64>::new();
    tracer.run(|| password_locomotion_traced::simulate(&traced_task, &th));
    let (records, bytes) = (tracer.trace().len(), tracer.trace().memory_bytes());
    let (reps_pw, inner_pw) = if quick { (3, 1) } else { (11, 3) };
    let t = compare(
        reps_pw,
        inner_pw,
        &mut [
            &mut || {
                black_box(password_locomotion::simulate(
                    black_box(&task),
                    black_box(&th),
                ));
            },
            &mut || {
                black_box(password_locomotion_traced::simulate(
                    black_box(&traced_task),
                    black_box(&th),
                ));
            },
            &mut || {
                black_box(tracer.run(|| {
                    password_locomotion_traced::simulate(black_box(&traced_task), black_box(&th))
                }));
            },
        ],
    );
    row(
        &format!(
            "password locomotion (task 13, probe walk, {} steps)",
            task.horizon
        ),
        &t,
        task.horizon,
        records,
        bytes,
    );

    // SOLVE's runs of a later event start from a snapshot of the episode after the parent's
    // press: a clone and the window's steps, instead of every step from the start.
    use password_locomotion_traced::{Episode, advance};
    let half = traced_task.horizon / 2;
    let saved = advance(&traced_task, &th, Episode::new(&traced_task), half);
    let mut resumed = pylic::Tracer::<f64>::new();
    let t = compare(
        reps_pw,
        inner_pw,
        &mut [
            &mut || {
                black_box(tracer.run(|| {
                    password_locomotion_traced::simulate(black_box(&traced_task), black_box(&th))
                }));
            },
            &mut || {
                let e = black_box(&saved).clone();
                black_box(
                    resumed.run(|| advance(&traced_task, black_box(&th), e, traced_task.horizon)),
                );
            },
            &mut || {
                black_box(black_box(&saved).clone());
            },
        ],
    );
    let us = |d: Duration| d.as_secs_f64() * 1e6;
    println!(
        "\nPassword locomotion, traced: the whole episode {:.0} µs; from a snapshot after step {half} (clone + {} steps) {:.0} µs ({:.3}x); the clone alone {:.1} µs ({:.2} steps' worth)",
        us(t[0]),
        traced_task.horizon - half,
        us(t[1]),
        us(t[1]) / us(t[0]),
        us(t[2]),
        us(t[2]) / (us(t[0]) / traced_task.horizon as f64),
    );
}
