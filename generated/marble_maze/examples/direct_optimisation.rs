//! The naive baseline of Section 2: optimise the final distance to the goal directly.
//!
//! For every benchmark maze, runs projected Adam on `goal_distance(simulate(theta))` from three
//! starting points (no thrust, thrust straight at the goal, seeded random thrust), with exact
//! gradients from forward-mode dual numbers (num-dual, in chunks of `CHUNK` inputs), and prints
//! the best final distance and whether the marble reached the goal.
//!
//! ```text
//! cargo run --release -p marble-maze --example direct_optimisation [iterations]
//! ```
#[allow(unused_extern_crates)]
extern crate marble_maze_traced as marble_maze; // added by pylic-transpiler: the copy's library is renamed

use std::time::Instant;

use marble_maze::{BENCHMARK_SEEDS, Maze, SplitMix64, goal_distance, simulate};
use nalgebra::{Const, U1};
use num_dual::DualSVec64;

/// Number of inputs differentiated per forward pass.
const CHUNK: usize = 40;

/// Final distance to the goal and its gradient with respect to every entry of `theta`.
fn value_and_gradient(maze: &Maze, theta: &[f64]) -> (f64, Vec<f64>) {
    let mut grad = vec![0.0; theta.len()];
    let mut value = f64::NAN;
    for first in (0..theta.len()).step_by(CHUNK) {
        let dual: Vec<DualSVec64<CHUNK>> = theta
            .iter()
            .enumerate()
            .map(|(j, &x)| {
                let d = DualSVec64::<CHUNK>::from_re(x);
                if (first..first + CHUNK).contains(&j) {
                    d.derivative(j - first)
                } else {
                    d
                }
            })
            .collect();
        let g = goal_distance(maze, &simulate(maze, &dual));
        value = g.re;
        let eps = g.eps.unwrap_generic(Const::<CHUNK>, U1);
        for (j, slot) in grad.iter_mut().enumerate().skip(first).take(CHUNK) {
            *slot = eps[j - first];
        }
    }
    (value, grad)
}

/// Outcome of one optimisation run.
struct Outcome {
    distance: f64,
    reached: bool,
}

/// Projected Adam on the final goal distance, keeping the best iterate.
fn adam(maze: &Maze, mut theta: Vec<f64>, iterations: usize) -> Outcome {
    let (lr, b1, b2, eps) = (0.05_f64, 0.9_f64, 0.999_f64, 1e-8);
    let mut m = vec![0.0; theta.len()];
    let mut v = vec![0.0; theta.len()];
    let mut best = Outcome {
        distance: f64::INFINITY,
        reached: false,
    };
    for k in 1..=iterations {
        let (value, grad) = value_and_gradient(maze, &theta);
        let reached = simulate(maze, &theta).reached;
        if value < best.distance {
            best.distance = value;
        }
        best.reached |= reached;
        if reached {
            break;
        }
        let (c1, c2) = (1.0 - b1.powi(k as i32), 1.0 - b2.powi(k as i32));
        for j in 0..theta.len() {
            m[j] = b1 * m[j] + (1.0 - b1) * grad[j];
            v[j] = b2 * v[j] + (1.0 - b2) * grad[j] * grad[j];
            theta[j] = (theta[j] - lr * (m[j] / c1) / ((v[j] / c2).sqrt() + eps)).clamp(-1.0, 1.0);
        }
    }
    best
}

/// The three starting points: no thrust, thrust straight at the goal, seeded random thrust.
fn starts(maze: &Maze) -> Vec<(&'static str, Vec<f64>)> {
    let d = [maze.goal[0] - maze.start[0], maze.goal[1] - maze.start[1]];
    let n = d[0].hypot(d[1]);
    let mut rng = SplitMix64::new(maze.seed);
    vec![
        ("zero", vec![0.0; maze.theta_len()]),
        (
            "straight",
            (0..maze.theta_len()).map(|k| d[k % 2] / n).collect(),
        ),
        (
            "random",
            (0..maze.theta_len())
                .map(|_| rng.uniform(-1.0, 1.0))
                .collect(),
        ),
    ]
}

fn main() {
    let iterations: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("iterations must be a number"))
        .unwrap_or(100);
    println!("direct optimisation of the final goal distance: projected Adam, lr 0.05,");
    println!("{iterations} iterations from each of 3 starts (zero, straight, random)\n");
    println!(
        "| seed | start dist | best final dist | goal radius | reached | best start | time (s) |"
    );
    println!(
        "|-----:|-----------:|----------------:|------------:|:-------:|:-----------|---------:|"
    );
    let mut solved = 0;
    let total = Instant::now();
    for seed in BENCHMARK_SEEDS {
        let maze = Maze::generate(seed);
        let clock = Instant::now();
        let start_dist = goal_distance(&maze, &marble_maze::State::<f64>::initial(&maze));
        let mut best: Option<(&str, Outcome)> = None;
        for (name, theta) in starts(&maze) {
            let out = adam(&maze, theta, iterations);
            let better = best.as_ref().is_none_or(|(_, b)| {
                (out.reached && !b.reached)
                    || (out.reached == b.reached && out.distance < b.distance)
            });
            if better {
                best = Some((name, out));
            }
        }
        let (name, out) = best.expect("three starts");
        solved += usize::from(out.reached);
        println!(
            "| {seed:4} | {start_dist:10.3} | {:15.3} | {:11.3} | {:^7} | {name:10} | {:8.2} |",
            out.distance,
            maze.goal_radius,
            if out.reached { "yes" } else { "no" },
            clock.elapsed().as_secs_f64()
        );
    }
    println!(
        "\nreached the goal in {solved} of {} mazes ({:.1} s in total)",
        BENCHMARK_SEEDS.len(),
        total.elapsed().as_secs_f64()
    );
}
