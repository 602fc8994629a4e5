//! Looks for a solution (platforms that make the marble hit every box) of each task, two ways:
//!
//! * **random search** over the whole `theta` at once: every platform drawn at random, with a
//!   budget of simulator calls; this is the "plain search on the global problem" baseline;
//! * **staged search**: platform `k` is searched with platforms `0..k` fixed to a prefix that
//!   already hits `k` boxes, by a (1+1) evolution strategy that starts from random platforms
//!   near where the marble is when platform `k` appears and minimises the distance between
//!   the marble and the nearest box not hit yet in the first row not complete, until one more
//!   box is hit with the rows hit in order, top first; depth first with backtracking and
//!   restarts. It shows that every task is solvable; it is a crude,
//!   hand-written cousin of the tree planner (which uses the `box_hit` records and CMA-ES).
//!
//! `cargo run -p marble-run --release --example search_solutions -- [budget] [seed] [methods]`
//! (budget: simulator calls per task and method, default 200000; seed default 1; methods
//! `random`, `staged` or both, default `random,staged`).
//! Prints one line per task and method, and the solution's theta when one is found.
#[allow(unused_extern_crates)]
extern crate marble_run_traced as marble_run; // added by pylic-transpiler: the copy's library is renamed

use std::time::{Duration, Instant};

use marble_run::{Outcome, TASK_COUNT, Task, simulate, task};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Platforms tried per stage of the staged search before it backtracks.
const CHILDREN: usize = 3;
/// Restarts of the evolution strategy per stage.
const ES_RESTARTS: usize = 4;
/// Evaluations per restart, the first `ES_SEEDS` of them random draws.
const ES_ITERATIONS: usize = 400;
const ES_SEEDS: usize = 40;
/// Initial and smallest step size of the evolution strategy, in metres.
const ES_SIGMA: f64 = 0.3;
const ES_SIGMA_MIN: f64 = 0.01;
/// How far from the marble the staged search draws a platform's first endpoint.
const NEAR: f64 = 3.0;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let budget: usize = args.first().map_or(200_000, |a| a.parse().expect("budget"));
    let seed: u64 = args.get(1).map_or(1, |a| a.parse().expect("seed"));
    let methods = args.get(2).map_or("random,staged", String::as_str);
    println!("budget {budget} simulator calls per task and method, seed {seed}");
    println!("task  name        dims  method       found  calls     time_s  best_hits");
    for n in 1..=TASK_COUNT {
        let task = task(n);
        let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_add(n as u64));
        if methods.contains("random") {
            let plain = random_search(&task, budget, &mut rng);
            report(n, &task, "random", &plain);
        }
        if methods.contains("staged") {
            let staged = staged_search(&task, budget, &mut rng);
            report(n, &task, "staged", &staged);
        }
    }
}

/// The result of one search.
struct Search {
    calls: usize,
    elapsed: Duration,
    best_hits: usize,
    /// A theta with `best_hits` hits.
    best: Vec<f64>,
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
    let exact: Vec<String> = s.best.iter().map(|v| format!("{v:?}")).collect();
    let what = if s.solution.is_some() {
        "solution"
    } else {
        "best"
    };
    println!(
        "      {what} theta [{}]\n      one simulate call on it: {:.3} ms",
        exact.join(", "),
        time_one_call(task, &s.best)
    );
}

/// Median wall time of one `simulate(task, theta)` call, in milliseconds.
fn time_one_call(task: &Task, theta: &[f64]) -> f64 {
    let mut times: Vec<f64> = (0..21)
        .map(|_| {
            let start = Instant::now();
            std::hint::black_box(simulate(task, std::hint::black_box(theta)));
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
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
    let mut best = Vec::new();
    let mut theta = vec![0.0; task.theta_len()];
    for call in 1..=budget {
        for k in 0..=task.boxes.len() {
            theta[4 * k..4 * k + 4].copy_from_slice(&random_platform(task, rng));
        }
        let outcome = simulate(task, &theta);
        if outcome.hits() > best_hits || best.is_empty() {
            best_hits = outcome.hits();
            best = theta.clone();
        }
        if outcome.solved() {
            return Search {
                calls: call,
                elapsed: start.elapsed(),
                best_hits,
                best,
                solution: Some(theta),
            };
        }
    }
    Search {
        calls: budget,
        elapsed: start.elapsed(),
        best_hits,
        best,
        solution: None,
    }
}

fn staged_search(task: &Task, budget: usize, rng: &mut ChaCha8Rng) -> Search {
    let start = Instant::now();
    let mut search = Staged {
        task,
        budget,
        calls: 0,
        best_hits: 0,
        best: Vec::new(),
    };
    let mut theta = vec![0.0; task.theta_len()];
    let mut solution = None;
    while solution.is_none() && search.calls < search.budget {
        solution = search.extend(&mut theta, 0, 0, task.marble_start, rng);
    }
    Search {
        calls: search.calls,
        elapsed: start.elapsed(),
        best_hits: search.best_hits,
        best: search.best,
        solution,
    }
}

/// Depth-first search over platforms, one stage per platform, with a (1+1) evolution
/// strategy in each stage.
struct Staged<'a> {
    task: &'a Task,
    budget: usize,
    calls: usize,
    best_hits: usize,
    best: Vec<f64>,
}

/// What one evaluation of a stage's candidate platform gave.
enum Eval {
    /// The candidate hits one more box; the hit happened at `step` with the marble at `at`.
    Hit { step: usize, at: [f64; 2] },
    /// No new hit; the closest the marble came to a box that is not hit yet.
    Miss(f64),
    /// The whole task is solved.
    Solved,
}

impl Staged<'_> {
    /// `theta[..4k]` hits `k` boxes, the `k`-th hit at `from_step` with the marble at `at`;
    /// searches platform `k` until it hits `k + 1` boxes, then recurses.
    fn extend(
        &mut self,
        theta: &mut [f64],
        k: usize,
        from_step: usize,
        at: [f64; 2],
        rng: &mut ChaCha8Rng,
    ) -> Option<Vec<f64>> {
        for _ in 0..CHILDREN {
            let (platform, step, next_at) = self.stage(theta, k, from_step, at, rng)?;
            theta[4 * k..4 * k + 4].copy_from_slice(&platform);
            if step == usize::MAX {
                return Some(theta.to_vec());
            }
            if let Some(solution) = self.extend(theta, k + 1, step, next_at, rng) {
                return Some(solution);
            }
        }
        None
    }

    /// One stage: a few restarts of a (1+1)-ES on platform `k`, minimising the distance to
    /// the nearest box not hit yet. Returns the platform and its hit (`usize::MAX` as the step
    /// when it solves the task), or `None` when the stage or the budget runs out.
    fn stage(
        &mut self,
        theta: &mut [f64],
        k: usize,
        from_step: usize,
        at: [f64; 2],
        rng: &mut ChaCha8Rng,
    ) -> Option<([f64; 4], usize, [f64; 2])> {
        for _ in 0..ES_RESTARTS {
            let mut best = platform_near(self.task, at, rng);
            let mut best_cost = f64::INFINITY;
            let mut sigma = ES_SIGMA;
            for i in 0..ES_ITERATIONS {
                if self.calls >= self.budget {
                    return None;
                }
                let candidate = if i < ES_SEEDS {
                    platform_near(self.task, at, rng)
                } else {
                    std::array::from_fn(|j| best[j] + sigma * gaussian(rng))
                };
                match self.eval(theta, k, from_step, &candidate) {
                    Eval::Solved => return Some((candidate, usize::MAX, at)),
                    Eval::Hit { step, at } => return Some((candidate, step, at)),
                    Eval::Miss(cost) if cost < best_cost => {
                        best = candidate;
                        best_cost = cost;
                        sigma *= 1.5;
                    }
                    Eval::Miss(_) => sigma = (sigma * 0.9).max(ES_SIGMA_MIN),
                }
            }
        }
        None
    }

    fn eval(&mut self, theta: &mut [f64], k: usize, from_step: usize, platform: &[f64; 4]) -> Eval {
        theta[4 * k..4 * k + 4].copy_from_slice(platform);
        self.calls += 1;
        let outcome: Outcome = simulate(self.task, theta);
        if outcome.hits() > self.best_hits || self.best.is_empty() {
            self.best_hits = outcome.hits();
            self.best = theta.to_vec();
        }
        if outcome.solved() {
            return Eval::Solved;
        }
        if outcome.hits() > k && in_row_order(self.task, &outcome) {
            let (step, _) = outcome.hit_order[k];
            return Eval::Hit {
                step,
                at: outcome.path[step],
            };
        }
        // Like the planner's GROW: aim at the boxes not hit yet in the first such row.
        let row = self
            .task
            .rows
            .iter()
            .find(|row| row.iter().any(|&b| !outcome.hit[b]))
            .expect("an unsolved task has a box not hit");
        let mut closest = f64::INFINITY;
        for p in outcome.path.iter().skip(from_step) {
            for &b in row.iter().filter(|&&b| !outcome.hit[b]) {
                let spec = &self.task.boxes[b];
                let dx = ((p[0] - spec.center[0]).abs() - spec.half_extents[0]).max(0.0);
                let dy = ((p[1] - spec.center[1]).abs() - spec.half_extents[1]).max(0.0);
                closest = closest.min(dx.hypot(dy));
            }
        }
        Eval::Miss(closest)
    }
}

/// Whether every box hit so far was hit after all boxes of the rows above it.
fn in_row_order(task: &Task, outcome: &Outcome) -> bool {
    let row_of = |b: usize| task.rows.iter().position(|row| row.contains(&b));
    outcome
        .hit_order
        .windows(2)
        .all(|w| row_of(w[0].1) <= row_of(w[1].1))
        && task.rows.iter().enumerate().all(|(r, row)| {
            // A box of a lower row is hit only once this row is complete.
            row.iter().all(|&b| outcome.hit[b])
                || outcome.hit_order.iter().all(|&(_, b)| row_of(b) <= Some(r))
        })
}

/// A standard normal sample (Box-Muller).
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = rng.random_range(f64::EPSILON..1.0);
    let v: f64 = rng.random_range(0.0..1.0);
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}
