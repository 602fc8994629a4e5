//! Evidence that the benchmark mazes are under-actuated, and solvable by bouncing.
//!
//! For every benchmark maze, searches (see `support/route_search.rs`) for the fastest run to
//! the goal twice: once allowing wall contacts, once forbidding them. The contact-free search
//! gets twice the horizon so that its time can be measured even when it exceeds the real one.
//! Prints both times next to the time budget `T * dt`, and the highest speed seen against the
//! speed at which a step could jump through a wall.
//!
//! ```text
//! cargo run --release -p marble-maze --example under_actuation [iterations]
//! ```
#[allow(unused_extern_crates)]
extern crate marble_maze_traced as marble_maze; // added by pylic-transpiler: the copy's library is renamed

#[path = "support/route_search.rs"]
mod route_search;

use marble_maze::{BENCHMARK_SEEDS, Maze, MazeConfig, trajectory};
use route_search::search;

fn main() {
    let iterations: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("iterations must be a number"))
        .unwrap_or(4000);
    let config = MazeConfig::default();
    let budget = config.horizon as f64 * config.dt;
    let long = MazeConfig {
        horizon: 2 * config.horizon,
        ..config
    };
    println!(
        "time budget T * dt = {} * {} = {budget:.2} s; {iterations} local-search steps\n",
        config.horizon, config.dt
    );
    println!("| seed | with contacts (s) | contacts | contact-free (s) | solved within T |");
    println!("|-----:|------------------:|---------:|-----------------:|:---------------:|");
    let (mut solved, mut free_within, mut vmax) = (0, 0, 0.0_f64);
    for seed in BENCHMARK_SEEDS {
        let maze = Maze::generate_with(seed, &config);
        let bounce = search(&maze, false, iterations, seed);
        let free = search(&Maze::generate_with(seed, &long), true, iterations, seed);
        for s in &trajectory(&maze, &bounce.theta).states {
            vmax = vmax.max(s.vel.norm());
        }
        let secs = |t: Option<usize>| {
            t.map_or("-".to_string(), |t| {
                format!("{:.2}", (t + 1) as f64 * maze.dt)
            })
        };
        let free_t = free.reached_at.filter(|_| free.contacts == 0);
        solved += usize::from(bounce.reached_at.is_some());
        free_within += usize::from(free_t.is_some_and(|t| t < maze.horizon));
        println!(
            "| {seed:4} | {:>17} | {:8} | {:>16} | {:^15} |",
            secs(bounce.reached_at),
            bounce.contacts,
            secs(free_t),
            if bounce.reached_at.is_some() {
                "yes"
            } else {
                "no"
            }
        );
    }
    let n = BENCHMARK_SEEDS.len();
    println!(
        "\nsolved with contacts within T: {solved}/{n}; contact-free runs found within T: {free_within}/{n}"
    );
    let jump = config.radius + 0.5 * config.wall_thickness;
    println!(
        "highest speed in the solutions: {vmax:.2} (one step: {:.3}); a step would have to exceed {jump:.3} (speed {:.2}) to cross a wall's midline",
        vmax * config.dt,
        jump / config.dt
    );
}
