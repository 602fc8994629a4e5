//! Looks for a solution (platforms that make the marble hit every box) of each task, two ways:
//!
//! * **random search** over the whole `theta` at once: every platform drawn at random, with a
//!   budget of simulator calls; this is the "plain search on the global problem" baseline;
//! * **incremental random search**: platform `k` is drawn at random with platforms `0..k`
//!   fixed to a prefix that already hits `k` boxes (drawn near where the marble is when the
//!   platform appears), keeping a candidate when it hits one more box, depth first with
//!   backtracking and restarts. It only shows that every task is solvable; it is a
//!   crude version of what the tree planner does.
//!
//! `cargo run -p marble-run --release --example search_solutions -- [budget] [seed]`
//! (budget: simulator calls per task and method, default 200000; seed default 1).
//! Prints one line per task and method, and the solution's theta when one is found.

use std::time::{Duration, Instant};

use marble_run::{Outcome, TASK_COUNT, Task, simulate, task};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Candidates kept per level of the incremental search before it backtracks.
const CHILDREN: usize = 3;
/// Draws per node of the incremental search before giving up on it.
const DRAWS_PER_NODE: usize = 2000;
/// How far from the marble the incremental search draws a platform's first endpoint.
const NEAR: f64 = 3.0;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let budget: usize = args.first().map_or(200_000, |a| a.parse().expect("budget"));
    let seed: u64 = args.get(1).map_or(1, |a| a.parse().expect("seed"));
    println!("budget {budget} simulator calls per task and method, seed {seed}");
    println!("task  name        dims  method       found  calls     time_s  best_hits");
    for n in 1..=TASK_COUNT {
        let task = task(n);
        let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_add(n as u64));
        let plain = random_search(&task, budget, &mut rng);
        report(n, &task, "random", &plain);
        let incremental = incremental_search(&task, budget, &mut rng);
        report(n, &task, "incremental", &incremental);
    }
}

/// The result of one search.
struct Search {
    calls: usize,
    elapsed: Duration,
    best_hits: usize,
    solution: Option<Vec<f64>>,
}

fn report(n: usize, task: &Task, method: &str, s: &Search) {
    println!(
        "{n:<5} {:<11} {:>4}  {method:<11}  {:<5}  {:>8}  {:>7.2}  {}/{}",
        task.name,
        task.theta_len(),
        if s.solution.is_some() { "yes" } else { "no" },
        s.calls,
        s.elapsed.as_secs_f64(),
        s.best_hits,
        task.boxes.len()
    );
    if let Some(theta) = &s.solution {
        let exact: Vec<String> = theta.iter().map(|v| format!("{v:?}")).collect();
        println!("      theta [{}]", exact.join(", "));
    }
}

/// A random platform: first endpoint uniform in the scene, any direction, length in
/// `[0.5, max]`.
fn random_platform(task: &Task, rng: &mut ChaCha8Rng) -> [f64; 4] {
    let b = task.bounds;
    let x = rng.random_range(b.x_min..b.x_max);
    let y = rng.random_range(b.y_min..b.y_max);
    let angle = rng.random_range(0.0..std::f64::consts::PI);
    let length = rng.random_range(0.5..task.max_platform_length);
    [x, y, x + length * angle.cos(), y + length * angle.sin()]
}

/// A random platform whose first endpoint is within [`NEAR`] metres of `at` (the marble's
/// position when the platform is placed), mostly below it.
fn platform_near(task: &Task, at: [f64; 2], rng: &mut ChaCha8Rng) -> [f64; 4] {
    let x = at[0] + rng.random_range(-NEAR..NEAR);
    let y = at[1] + rng.random_range(-NEAR..0.5 * NEAR);
    let angle = rng.random_range(0.0..std::f64::consts::PI);
    let length = rng.random_range(0.5..task.max_platform_length);
    [x, y, x + length * angle.cos(), y + length * angle.sin()]
}

fn random_search(task: &Task, budget: usize, rng: &mut ChaCha8Rng) -> Search {
    let start = Instant::now();
    let mut best_hits = 0;
    let mut theta = vec![0.0; task.theta_len()];
    for call in 1..=budget {
        for k in 0..=task.boxes.len() {
            theta[4 * k..4 * k + 4].copy_from_slice(&random_platform(task, rng));
        }
        let outcome = simulate(task, &theta);
        best_hits = best_hits.max(outcome.hits());
        if outcome.solved() {
            return Search {
                calls: call,
                elapsed: start.elapsed(),
                best_hits,
                solution: Some(theta),
            };
        }
    }
    Search {
        calls: budget,
        elapsed: start.elapsed(),
        best_hits,
        solution: None,
    }
}

fn incremental_search(task: &Task, budget: usize, rng: &mut ChaCha8Rng) -> Search {
    let start = Instant::now();
    let mut search = Incremental {
        task,
        budget,
        calls: 0,
        best_hits: 0,
    };
    let mut theta = vec![0.0; task.theta_len()];
    let mut solution = None;
    while solution.is_none() && search.calls < search.budget {
        solution = search.extend(&mut theta, 0, task.marble_start, rng);
    }
    Search {
        calls: search.calls,
        elapsed: start.elapsed(),
        best_hits: search.best_hits,
        solution,
    }
}

struct Incremental<'a> {
    task: &'a Task,
    budget: usize,
    calls: usize,
    best_hits: usize,
}

impl Incremental<'_> {
    /// Depth-first: `theta[..4k]` hits `k` boxes, the `k`-th hit with the marble at `at`;
    /// draw platform `k` near `at` until it hits `k + 1` boxes.
    fn extend(
        &mut self,
        theta: &mut [f64],
        k: usize,
        at: [f64; 2],
        rng: &mut ChaCha8Rng,
    ) -> Option<Vec<f64>> {
        let mut children = 0;
        for _ in 0..DRAWS_PER_NODE {
            if self.calls >= self.budget || children >= CHILDREN {
                return None;
            }
            let platform = platform_near(self.task, at, rng);
            theta[4 * k..4 * k + 4].copy_from_slice(&platform);
            self.calls += 1;
            let outcome: Outcome = simulate(self.task, theta);
            self.best_hits = self.best_hits.max(outcome.hits());
            if outcome.solved() {
                return Some(theta.to_vec());
            }
            if outcome.hits() > k {
                children += 1;
                let (step, _) = outcome.hit_order[k];
                let next_at = outcome.path[step];
                if let Some(solution) = self.extend(theta, k + 1, next_at, rng) {
                    return Some(solution);
                }
                theta[4 * k..4 * k + 4].copy_from_slice(&platform);
            }
        }
        None
    }
}
