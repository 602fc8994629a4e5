//! Runs the marble maze many times, plain or instrumented, on `f64` or on the dual numbers of
//! gradient SOLVE (for profilers and quick timings):
//! `cargo run --release --example profile_maze -- [plain|untraced|traced|filtered|dual-plain|dual-traced|rev-plain|rev-gradient] [runs]`
//! (`filtered`: traced with the record filter of the bench event `hit obstacle 4 in steps
//! 0..=99`; `rev-plain`: the plain simulator's gradient by reverse mode; `rev-gradient`: that
//! event's robustness gradient, 400 thrusts free, as gradient SOLVE computes it).

use num_dual::DualSVec64;
use std::time::Instant;

/// The dual number the marble-maze planner differentiates with.
type Dual = DualSVec64<{ pylic_cases::marble_maze::solver::CHUNK }>;

fn main() {
    let mut args = std::env::args().skip(1);
    let mode = args.next().unwrap_or_else(|| "untraced".to_string());
    let runs: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(20_000);
    let maze = marble_maze::Maze::default_case();
    let traced = marble_maze_traced::Maze::default_case();
    let theta: Vec<f64> = (0..maze.theta_len())
        .map(|k| ((k * 7919) % 200) as f64 / 100.0 - 1.0)
        .collect();
    let dual: Vec<Dual> = theta
        .iter()
        .enumerate()
        .map(|(k, &x)| {
            let d = Dual::from_re(x);
            if k < 50 { d.derivative(k) } else { d }
        })
        .collect();
    let domain = pylic_cases::marble_maze::MazeDomain::new(traced.clone());
    let event = pylic_cases::marble_maze::MazeEvent::Hit {
        hit: pylic_cases::marble_maze::Hit {
            obstacle: 4,
            from: 0,
            to: 99,
        },
        keep: None,
    };
    let objective = pylic::plan::EventObjective {
        domain: &domain,
        event: &event,
    };
    let all: Vec<usize> = (0..theta.len()).collect();
    let predicate = event.predicate::<f64>(domain.goal_spec());
    let mut filtered = pylic::Tracer::<f64>::new()
        .with_filter(pylic::RecordFilter::of([&predicate]).expect("no user functions"));
    let mut tracer = pylic::Tracer::<f64>::new();
    let mut dual_tracer = pylic::Tracer::<Dual>::new();
    let mut acc = 0.0;
    let start = Instant::now();
    for _ in 0..runs {
        acc += match mode.as_str() {
            "plain" => marble_maze::simulate::<f64>(&maze, &theta).pos.x,
            "traced" => {
                tracer
                    .run(|| marble_maze_traced::simulate::<f64>(&traced, &theta))
                    .pos
                    .x
            }
            "filtered" => {
                filtered
                    .run(|| marble_maze_traced::simulate::<f64>(&traced, &theta))
                    .pos
                    .x
            }
            "rev-plain" => {
                pylic::reverse::gradient(&theta, &all, |x| marble_maze::simulate(&maze, x).pos.x).0
            }
            "rev-gradient" => {
                pylic::solve::gradient_reverse(&objective, &theta, &all)
                    .expect("gradient")
                    .rho
            }
            "dual-plain" => marble_maze::simulate::<Dual>(&maze, &dual).pos.x.re,
            "dual-traced" => {
                dual_tracer
                    .run(|| marble_maze_traced::simulate::<Dual>(&traced, &dual))
                    .pos
                    .x
                    .re
            }
            _ => marble_maze_traced::simulate::<f64>(&traced, &theta).pos.x,
        };
    }
    let per_run = start.elapsed().as_secs_f64() / runs as f64;
    let bytes = match mode.as_str() {
        "traced" => tracer.trace().memory_bytes(),
        "filtered" => filtered.trace().memory_bytes(),
        "dual-traced" => dual_tracer.trace().memory_bytes(),
        _ => 0,
    };
    println!(
        "{mode}: {:.1} µs per run, {bytes} tape bytes ({acc})",
        per_run * 1e6
    );
}
