//! Times one `simulate` call per task: median and maximum over random platforms (most send the
//! marble out of the scene early), and one full-length episode. Maxima on a busy machine are
//! mostly scheduling noise; `search_solutions` also times a call on each solution found.
//!
//! `cargo run -p marble-run --release --example timing`
#[allow(unused_extern_crates)]
extern crate marble_run_traced as marble_run; // added by pylic-transpiler: the copy's library is renamed

use std::time::Instant;

use marble_run::{TASK_COUNT, simulate, task};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const RUNS: usize = 200;

fn main() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    println!("task  name        steps(max)  median_ms  max_ms  mean_steps_run");
    for n in 1..=TASK_COUNT {
        let task = task(n);
        let mut times = Vec::with_capacity(RUNS);
        let mut steps = 0;
        for _ in 0..RUNS {
            let theta: Vec<f64> = (0..task.theta_len())
                .map(|i| {
                    if i % 2 == 0 {
                        rng.random_range(task.bounds.x_min..task.bounds.x_max)
                    } else {
                        rng.random_range(task.bounds.y_min..task.bounds.y_max)
                    }
                })
                .collect();
            let start = Instant::now();
            let outcome = simulate(&task, &theta);
            times.push(start.elapsed().as_secs_f64() * 1e3);
            steps += outcome.path.len();
        }
        // A full-length episode: a flat platform holds the marble (which then falls asleep).
        let mut hold = vec![0.0; task.theta_len()];
        hold[..4].copy_from_slice(&[0.0, 8.0, 3.0, 8.0]);
        let start = Instant::now();
        let full = simulate(&task, &hold);
        let full_ms = start.elapsed().as_secs_f64() * 1e3;
        times.sort_by(f64::total_cmp);
        println!(
            "{n:<5} {:<11} {:>4}({:>4})  {:>9.3}  {:>6.3}  {:>6.1}   full-length run {:.3} ms",
            task.name,
            full.path.len(),
            task.max_steps,
            times[RUNS / 2],
            times[RUNS - 1],
            steps as f64 / RUNS as f64,
            full_ms
        );
    }
}
