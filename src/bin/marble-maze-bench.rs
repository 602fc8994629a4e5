//! `marble-maze-bench`: the planner on the 25 benchmark mazes, one fixed budget each, and
//! optionally the paper's baselines, the CEM-MPC and SAC (`--methods pylic,cem,sac`), with the
//! same budget and seeds (SAC's network math runs on one thread, see `pylic_cases::sac`).
//!
//! ```text
//! cargo run --release --bin marble-maze-bench -- --budget 60 --out results/marble_maze_bench.jsonl
//! cargo run --release --bin marble-maze-bench -- --budget 30 --methods pylic,cem --out results/marble_maze_cem.jsonl
//! cargo run --release --bin marble-maze-bench -- --budget 60 --methods sac --out results/marble_maze_sac.jsonl
//! ```
//!
//! Writes one JSON line per maze and method as soon as it is done (a killed run keeps what it
//! finished; `--resume` skips the mazes and methods already in the file), with the best
//! progress over time (`progress_series`, `[[seconds, progress], ...]`), then prints a table:
//! per maze whether it was solved, the time to solve, simulator calls, nodes, contacts and the
//! step the goal was reached at (and, for the CEM-MPC, whether it solved, its time, calls and
//! whole runs' worth of simulated steps); then per method the solved count and the median and
//! maximum time to solve. The machine's load average is recorded with every line: other work
//! on the machine slows the planner down.
//!
//! A CEM-MPC call is one candidate's segment of at most `H = 40` steps, not a whole run of 200
//! steps; `sim_steps / 200` (the table's "runs' worth") is the figure that compares with the
//! planner's calls.

use clap::Parser;
use marble_maze_traced::{BENCHMARK_SEEDS, Maze};
use pylic::plan::PlanStop;
use pylic::solve::Budget;
use pylic_cases::cem_mpc::CemSettings;
use pylic_cases::cli::{load_average, median, methods, read_json_lines, thread_pool};
use pylic_cases::marble_maze::{Goal, PlanConfig, Run, mpc, plan, sac, svg};
use pylic_cases::output::append_json_line;
use pylic_cases::progress::PlanProgress;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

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
    /// Methods to run, comma-separated: `pylic` (the tree planner), `cem` (the CEM-MPC
    /// baseline) and `sac` (Soft Actor-Critic, trained from scratch per maze).
    #[arg(long, value_delimiter = ',', default_value = "pylic")]
    methods: Vec<String>,
    /// Override the CEM-MPC's settings with a JSON object merged into its defaults, e.g.
    /// '{"horizon": 60, "population": 128}'.
    #[arg(long)]
    cem_config: Option<String>,
    /// The CEM-MPC's reward: `waypoints` (the paper's, after Sartoretti et al.: a reward for
    /// each route cell first reached, and the goal bonus; the default) or `route` (dense
    /// progress along the route at every step, a stronger baseline than the paper's).
    #[arg(long, default_value = "waypoints")]
    cem_reward: String,
    /// SAC's reward: `waypoints` (the paper's sparse reward; the default) or `route` (dense).
    #[arg(long, default_value = "waypoints")]
    sac_reward: String,
    /// Override SAC's settings (SB3's defaults) with a JSON object, e.g. '{"batch_size": 64}'.
    #[arg(long)]
    sac_config: Option<String>,
    /// Override GROW/SOLVE settings with a JSON object merged into the default `PlanConfig`
    /// (for tuning), e.g. '{"grow": {"pace": 2.2}}'.
    #[arg(long)]
    config: Option<String>,
}

/// One maze's outcome: a line of the JSON lines file.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Line {
    /// `pylic` (the tree planner), `cem` (the CEM-MPC baseline) or `sac`; lines written before there
    /// were methods are the planner's.
    #[serde(default = "planner")]
    method: String,
    /// Maze seed.
    maze: u64,
    /// Whether the goal was reached within the budget.
    solved: bool,
    /// Why the planner stopped.
    stop: String,
    /// Seconds the planner ran.
    elapsed_s: f64,
    /// Simulator calls (planner: whole runs, a gradient over `d` free thrusts costs
    /// `ceil(d / 50)`; CEM-MPC: candidate segments of at most `H` steps plus executed
    /// decisions; SAC: environment steps, training and evaluation).
    calls: u64,
    /// Simulated steps (CEM-MPC and SAC; divided by the horizon, whole runs' worth).
    #[serde(default)]
    sim_steps: Option<u64>,
    /// Nodes in the search tree (CEM-MPC, SAC: episodes).
    nodes: usize,
    /// SOLVE calls, successes and failures (CEM-MPC: decisions executed; SAC: updates).
    solves: usize,
    /// Events on the path to the solution or to the best node (CEM-MPC: 0).
    events: usize,
    /// Wall contacts up to the goal in the solution.
    contacts: usize,
    /// Step at which the goal is reached, in the solution.
    goal_step: Option<usize>,
    /// Best progress (fraction of the route).
    progress: f64,
    /// Best progress over time, `[seconds, progress]` at the start and at every improvement.
    #[serde(default)]
    progress_series: Vec<(f64, f64)>,
    /// Per-maze budget, seconds.
    budget_s: f64,
    /// Worker threads.
    threads: usize,
    /// The 1-minute load average when the maze started.
    load: Option<f64>,
    /// SAC only: CPU time, environment steps, updates, evaluation episodes.
    #[serde(flatten, default)]
    sac: Option<sac::SacRow>,
}

fn planner() -> String {
    "pylic".into()
}

/// The methods this binary knows.
const METHODS: [&str; 3] = ["pylic", "cem", "sac"];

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
    let methods = methods(&cli.methods, &METHODS)?;
    if methods.is_empty() {
        return Err("--methods names no method".into());
    }
    let cem = cem_settings(cli)?;
    let reward = match cli.cem_reward.as_str() {
        "route" => mpc::MazeReward::Route,
        "waypoints" => mpc::MazeReward::Waypoints,
        other => {
            return Err(format!(
                "unknown --cem-reward {other:?}; rewards are route, waypoints"
            ));
        }
    };
    let mut lines: Vec<Line> = Vec::new();
    if cli.resume && cli.out.exists() {
        for line in read_json_lines::<Line>(&cli.out)? {
            let wanted = seeds.contains(&line.maze) && methods.contains(&line.method.as_str());
            let seen = lines
                .iter()
                .any(|x| x.maze == line.maze && x.method == line.method);
            if wanted && !seen {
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
        for &method in &methods {
            if lines.iter().any(|l| l.maze == seed && l.method == method) {
                continue;
            }
            let load = load_average();
            let line = match method {
                "cem" => pool.install(|| cem_line(cli, seed, reward, &cem, load))?,
                "sac" => sac_line(cli, seed, load)?,
                _ => planner_line(cli, &pool, &config, seed, load)?,
            };
            append_json_line(&cli.out, &line)
                .map_err(|e| format!("writing {}: {e}", cli.out.display()))?;
            eprintln!(
                "maze {seed:2} {method}: {} in {:.1} s, {} calls, progress {:.0}% (load {:.1})",
                if line.solved { "solved" } else { "NOT solved" },
                line.elapsed_s,
                line.calls,
                100.0 * line.progress,
                load.unwrap_or(f64::NAN)
            );
            lines.push(line);
        }
    }
    lines.sort_by_key(|l| l.maze);
    print_table(&lines, &methods, cli.budget);
    Ok(())
}

/// The CEM-MPC settings: the maze defaults with `--seed` and `--cem-config` applied.
fn cem_settings(cli: &Cli) -> Result<CemSettings, String> {
    let settings = mpc::default_settings(cli.seed);
    match &cli.cem_config {
        Some(text) => settings.patched(text),
        None => Ok(settings),
    }
}

/// The CEM-MPC baseline on maze `seed`, on the plain simulator.
fn cem_line(
    cli: &Cli,
    seed: u64,
    reward: mpc::MazeReward,
    settings: &CemSettings,
    load: Option<f64>,
) -> Result<Line, String> {
    let plain = marble_maze::Maze::generate(seed);
    let budget = Budget::time(Duration::from_secs_f64(cli.budget));
    let r = mpc::solve_with(&plain, reward, settings, &budget).map_err(|e| e.to_string())?;
    let maze = Maze::generate(seed);
    let mut theta = r.actions.clone();
    theta.resize(maze.theta_len(), 0.0);
    let sim = Run::of(&maze, &theta);
    if r.solved && sim.goal_at.is_none() {
        return Err(format!(
            "maze {seed}: the CEM-MPC's solution does not reach the goal when replayed"
        ));
    }
    Ok(Line {
        method: "cem".into(),
        maze: seed,
        solved: r.solved,
        stop: format!("{:?}", r.stop),
        elapsed_s: r.elapsed_s,
        calls: r.calls,
        sim_steps: Some(r.steps),
        nodes: r.episodes as usize,
        solves: r.decisions as usize,
        events: 0,
        contacts: svg::contacts(&sim).len(),
        goal_step: if r.solved { sim.goal_at } else { None },
        progress: r.progress,
        progress_series: r
            .progress_series
            .iter()
            .map(|s| (s.elapsed_s, s.progress))
            .collect(),
        budget_s: cli.budget,
        threads: rayon::current_num_threads(),
        load,
        sac: None,
    })
}

/// SAC trained from scratch on maze `seed`, on the plain simulator (one thread).
fn sac_line(cli: &Cli, seed: u64, load: Option<f64>) -> Result<Line, String> {
    let reward = match cli.sac_reward.as_str() {
        "route" => mpc::MazeReward::Route,
        "waypoints" => mpc::MazeReward::Waypoints,
        other => {
            return Err(format!(
                "unknown --sac-reward {other:?}; rewards are route, waypoints"
            ));
        }
    };
    let mut settings = pylic_cases::sac::SacSettings {
        seed: cli.seed,
        ..Default::default()
    };
    if let Some(text) = &cli.sac_config {
        settings = settings.patched(text)?;
    }
    let plain = marble_maze::Maze::generate(seed);
    let budget = Budget::time(Duration::from_secs_f64(cli.budget));
    let r = sac::solve(&plain, reward, &settings, &budget).map_err(|e| e.to_string())?;
    let maze = Maze::generate(seed);
    let mut theta = r.actions.clone();
    theta.resize(maze.theta_len(), 0.0);
    let sim = Run::of(&maze, &theta);
    if r.solved && sim.goal_at.is_none() {
        return Err(format!(
            "maze {seed}: SAC's solution does not reach the goal when replayed"
        ));
    }
    Ok(Line {
        method: "sac".into(),
        maze: seed,
        solved: r.solved,
        stop: format!("{:?}", r.stop),
        elapsed_s: r.elapsed_s,
        calls: r.env_steps + r.eval_steps,
        sim_steps: Some(r.env_steps + r.eval_steps),
        nodes: r.episodes as usize,
        solves: r.updates as usize,
        events: 0,
        contacts: svg::contacts(&sim).len(),
        goal_step: if r.solved { sim.goal_at } else { None },
        progress: r.progress,
        progress_series: r
            .progress_series
            .iter()
            .map(|s| (s.elapsed_s, s.progress))
            .collect(),
        budget_s: cli.budget,
        threads: 1,
        load,
        sac: Some(sac::SacRow::of(&r, reward)),
    })
}

/// The tree planner on maze `seed`.
fn planner_line(
    cli: &Cli,
    pool: &rayon::ThreadPool,
    config: &PlanConfig,
    seed: u64,
    load: Option<f64>,
) -> Result<Line, String> {
    let maze = Maze::generate(seed);
    let mut bar = PlanProgress::new(cli.budget, cli.quiet);
    let result = pool
        .install(|| {
            plan(
                &maze,
                Goal::Reached,
                config,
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
    Ok(Line {
        method: "pylic".into(),
        maze: seed,
        solved: result.solved(),
        stop: match &result.stop {
            PlanStop::Budget(e) => format!("budget ({e:?})"),
            other => format!("{other:?}"),
        },
        elapsed_s: result.elapsed_s,
        calls: result.calls,
        sim_steps: None,
        nodes: result.tree.len(),
        solves: result.dataset.len(),
        events,
        contacts: svg::contacts(&sim).len(),
        goal_step: if result.solved() { sim.goal_at } else { None },
        progress: result.best_progress(),
        progress_series: result
            .progress
            .iter()
            .map(|s| (s.elapsed_s, s.progress))
            .collect(),
        budget_s: cli.budget,
        threads: result.threads,
        load,
        sac: None,
    })
}

fn print_table(lines: &[Line], methods: &[&str], budget: f64) {
    println!(
        "| maze | method | solved | time to solve (s) | simulator calls | runs' worth | nodes | contacts | goal at step | progress | load |"
    );
    println!(
        "|-----:|:-------|:------:|------------------:|----------------:|------------:|------:|---------:|-------------:|---------:|-----:|"
    );
    let horizon = Maze::generate(1).horizon as f64;
    for l in lines {
        println!(
            "| {:4} | {:6} | {:^6} | {:>17} | {:15} | {:>11} | {:5} | {:8} | {:>12} | {:7.0}% | {:4.1} |",
            l.maze,
            l.method,
            if l.solved { "yes" } else { "no" },
            if l.solved {
                format!("{:.1}", l.elapsed_s)
            } else {
                format!("> {budget:.0}")
            },
            l.calls,
            l.sim_steps.map_or(l.calls.to_string(), |s| format!(
                "{:.0}",
                s as f64 / horizon
            )),
            l.nodes,
            l.contacts,
            l.goal_step.map_or("-".into(), |t| t.to_string()),
            100.0 * l.progress,
            l.load.unwrap_or(f64::NAN)
        );
    }
    println!();
    for m in methods {
        let of: Vec<&Line> = lines.iter().filter(|l| l.method == *m).collect();
        let solved: Vec<&&Line> = of.iter().filter(|l| l.solved).collect();
        let sorted = |f: &dyn Fn(&Line) -> f64| {
            let mut v: Vec<f64> = solved.iter().map(|l| f(l)).collect();
            v.sort_by(f64::total_cmp);
            v
        };
        let times = sorted(&|l| l.elapsed_s);
        let calls = sorted(&|l| l.calls as f64);
        let worth = sorted(&|l| l.sim_steps.map_or(l.calls as f64, |s| s as f64 / horizon));
        let mut progress: Vec<f64> = of.iter().map(|l| l.progress).collect();
        progress.sort_by(f64::total_cmp);
        println!(
            "{m}: solved {}/{} within {budget:.0} s each; to solve: time median {:.1} s, max {:.1} s; simulator calls median {:.0}, max {:.0}; runs' worth median {:.0}; final progress median {:.0}%",
            times.len(),
            of.len(),
            median(&times),
            times.last().copied().unwrap_or(f64::NAN),
            median(&calls),
            calls.last().copied().unwrap_or(f64::NAN),
            median(&worth),
            100.0 * median(&progress),
        );
    }
}
