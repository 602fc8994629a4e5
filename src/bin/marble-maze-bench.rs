//! `marble-maze-bench`: the planner on the 25 benchmark mazes, one fixed budget each.
//!
//! ```text
//! cargo run --release --bin marble-maze-bench -- --budget 60 --out results/marble_maze_bench.jsonl
//! ```
//!
//! Writes one JSON line per maze as soon as it is done (a killed run keeps what it finished;
//! `--resume` skips the mazes already in the file), then prints a table: per maze whether it
//! was solved, the time to solve, simulator calls, nodes, contacts and the step the goal was
//! reached at; then the solved count and the median and maximum time to solve. The machine's
//! load average is recorded with every maze: other work on the machine slows the planner down.

use clap::Parser;
use marble_maze_traced::{BENCHMARK_SEEDS, Maze};
use pylic::plan::PlanStop;
use pylic_cases::cli::{load_average, read_json_lines, thread_pool};
use pylic_cases::marble_maze::{Goal, PlanConfig, Run, plan, svg};
use pylic_cases::output::append_json_line;
use pylic_cases::progress::PlanProgress;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::process::ExitCode;

/// Run the marble-maze planner on the benchmark mazes and print a table.
#[derive(Parser, Debug)]
#[command(name = "marble-maze-bench", version)]
struct Cli {
    /// Wall-time budget per maze, in seconds.
    #[arg(long, default_value_t = 60.0)]
    budget: f64,
    /// Mazes to run (comma-separated seeds; default: the 25 benchmark seeds).
    #[arg(long, value_delimiter = ',')]
    seeds: Vec<u64>,
    /// Planner seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Worker threads (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
    /// JSON lines file, one line per maze.
    #[arg(long, default_value = "results/marble_maze_bench.jsonl")]
    out: PathBuf,
    /// Skip the mazes already in `--out` (and put them in the table).
    #[arg(long)]
    resume: bool,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
    /// Override GROW/SOLVE settings with a JSON object merged into the default `PlanConfig`
    /// (for tuning), e.g. '{"grow": {"pace": 2.2}}'.
    #[arg(long)]
    config: Option<String>,
}

/// One maze's outcome: a line of the JSON lines file.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Line {
    /// Maze seed.
    maze: u64,
    /// Whether the goal was reached within the budget.
    solved: bool,
    /// Why the planner stopped.
    stop: String,
    /// Seconds the planner ran.
    elapsed_s: f64,
    /// Simulator calls (a gradient over `d` free thrusts costs `ceil(d / 50)`).
    calls: u64,
    /// Nodes in the search tree.
    nodes: usize,
    /// SOLVE calls (successes and failures).
    solves: usize,
    /// Events on the path to the solution (or to the best node).
    events: usize,
    /// Wall contacts up to the goal in the solution.
    contacts: usize,
    /// Step at which the goal is reached, in the solution.
    goal_step: Option<usize>,
    /// Best progress (fraction of the route).
    progress: f64,
    /// Per-maze budget, seconds.
    budget_s: f64,
    /// Worker threads.
    threads: usize,
    /// The 1-minute load average when the maze started.
    load: Option<f64>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("marble-maze-bench: {e}");
            ExitCode::from(1)
        }
    }
}

fn run(cli: &Cli) -> Result<(), String> {
    if !(cli.budget.is_finite() && cli.budget > 0.0) {
        return Err(format!("--budget must be positive, got {}", cli.budget));
    }
    let seeds: Vec<u64> = if cli.seeds.is_empty() {
        BENCHMARK_SEEDS.to_vec()
    } else {
        cli.seeds.clone()
    };
    let mut lines: Vec<Line> = Vec::new();
    if cli.resume && cli.out.exists() {
        for line in read_json_lines::<Line>(&cli.out)? {
            if seeds.contains(&line.maze) && !lines.iter().any(|x| x.maze == line.maze) {
                lines.push(line);
            }
        }
    }
    let pool = thread_pool(cli.threads)?;
    let mut config = PlanConfig {
        budget_s: cli.budget,
        seed: cli.seed,
        ..PlanConfig::default()
    };
    if let Some(text) = &cli.config {
        config = config.patched(text)?;
    }
    for &seed in &seeds {
        if lines.iter().any(|l| l.maze == seed) {
            continue;
        }
        let maze = Maze::generate(seed);
        let load = load_average();
        let mut bar = PlanProgress::new(cli.budget, cli.quiet);
        let result = pool
            .install(|| {
                plan(
                    &maze,
                    Goal::Reached,
                    &config,
                    |u: &pylic::plan::Update<'_, _>| pylic::plan::Observer::observe(&mut bar, u),
                )
            })
            .map_err(|e| e.to_string())?;
        bar.finish();
        let sim = Run::of(&maze, result.theta());
        let events = match &result.solution {
            Some(s) => s.events.len(),
            None => result.best.events.len(),
        };
        let line = Line {
            maze: seed,
            solved: result.solved(),
            stop: match &result.stop {
                PlanStop::Budget(e) => format!("budget ({e:?})"),
                other => format!("{other:?}"),
            },
            elapsed_s: result.elapsed_s,
            calls: result.calls,
            nodes: result.tree.len(),
            solves: result.dataset.len(),
            events,
            contacts: svg::contacts(&sim).len(),
            goal_step: if result.solved() { sim.goal_at } else { None },
            progress: result.best_progress(),
            budget_s: cli.budget,
            threads: result.threads,
            load,
        };
        append_json_line(&cli.out, &line)
            .map_err(|e| format!("writing {}: {e}", cli.out.display()))?;
        eprintln!(
            "maze {seed:2}: {} in {:.1} s, {} calls, progress {:.0}% (load {:.1})",
            if line.solved { "solved" } else { "NOT solved" },
            line.elapsed_s,
            line.calls,
            100.0 * line.progress,
            load.unwrap_or(f64::NAN)
        );
        lines.push(line);
    }
    lines.sort_by_key(|l| l.maze);
    print_table(&lines, cli.budget);
    Ok(())
}

fn print_table(lines: &[Line], budget: f64) {
    println!(
        "| maze | solved | time to solve (s) | simulator calls | nodes | contacts | goal at step | load |"
    );
    println!(
        "|-----:|:------:|------------------:|----------------:|------:|---------:|-------------:|-----:|"
    );
    for l in lines {
        println!(
            "| {:4} | {:^6} | {:>17} | {:15} | {:5} | {:8} | {:>12} | {:4.1} |",
            l.maze,
            if l.solved { "yes" } else { "no" },
            if l.solved {
                format!("{:.1}", l.elapsed_s)
            } else {
                format!("> {budget:.0}")
            },
            l.calls,
            l.nodes,
            l.contacts,
            l.goal_step.map_or("-".into(), |t| t.to_string()),
            l.load.unwrap_or(f64::NAN)
        );
    }
    let mut times: Vec<f64> = lines
        .iter()
        .filter(|l| l.solved)
        .map(|l| l.elapsed_s)
        .collect();
    times.sort_by(f64::total_cmp);
    let median = match times.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => times[n / 2],
        n => 0.5 * (times[n / 2 - 1] + times[n / 2]),
    };
    let max = times.last().copied().unwrap_or(f64::NAN);
    let calls: Vec<u64> = lines.iter().filter(|l| l.solved).map(|l| l.calls).collect();
    let median_calls = {
        let mut c = calls.clone();
        c.sort_unstable();
        c.get(c.len() / 2).copied().unwrap_or(0)
    };
    println!(
        "\nsolved {}/{} within {budget:.0} s each; time to solve: median {median:.1} s, max {max:.1} s; simulator calls to solve: median {median_calls}",
        times.len(),
        lines.len()
    );
}
