//! `marble-maze-bench`: the planner on the 25 benchmark mazes (or the 25 held-out ones,
//! `--set heldout`), one fixed budget each, and optionally the guided planner and the paper's
//! baselines, the CEM-MPC and Soft Actor-Critic
//! (`--methods pylic,pylic-guided,cem,cem-dense,sac,sac-dense`), with the same budget, threads
//! and seeds.
//!
//! ```text
//! cargo run --release --bin marble-maze-bench -- --budget 60 --out results/marble_maze_bench.jsonl
//! cargo run --release --bin marble-maze-bench -- --set heldout --methods pylic,pylic-guided,cem --out results/marble_maze_heldout.jsonl
//! cargo run --release --bin marble-maze-bench -- --methods sac --seeds 1,2,3 --budget 60 --threads 2 --out results/marble_maze_sac.jsonl
//! ```
//!
//! Methods: `pylic` is the paper's Pylic (no route knowledge); `pylic-guided` knows the
//! corridor route (see `PlanConfig::guided`); `cem` is the CEM-MPC with the paper's sparse
//! waypoint reward, `cem-dense` with a dense route reward (both are given the route's
//! waypoints, as the paper's baselines are); `sac` is SAC trained from scratch per maze with
//! the paper's sparse waypoint reward, `sac-dense` with the dense one (both observe the next
//! waypoint; see `pylic_cases::marble_maze::sac`). SAC is sequential, as SB3's: one
//! environment, one gradient step per environment step, its network math on one thread of
//! its own, so its rows say `threads: 1` whatever `--threads` is. A SAC call is one
//! environment step (one simulator step), training or evaluation.
//!
//! The rows (maze x planner seed x budget x method) run through the shared sweep harness
//! (`pylic_cases::sweep`: `--list`, `--shard K/N`, resuming, one file per shard, `--table`):
//! one JSON line per row as soon as it is done (the maze seed is its `task`), with the best
//! progress over time (`progress_series`, `[[seconds, progress], ...]`), wall and CPU time, the
//! load at the start and end of the row and the host. Then a table: per row whether it was
//! solved, the time to solve, simulator calls, nodes, contacts and the step the goal was
//! reached at (and, for the CEM-MPC, whole runs' worth of simulated steps); and the harness's
//! summary per method.
//!
//! A CEM-MPC call is one candidate's segment of at most `H = 40` steps, not a whole run of 200
//! steps; `sim_steps / 200` (the table's "runs' worth") is the figure that compares with the
//! planner's calls. Every method counts its simulated steps (`sim_steps`): the planner's
//! include GROW's and progress's runs, SOLVE's robustness runs and gradient passes (each pass
//! counted once; `ad_steps` and `lane_steps` say how many were on AD numbers and with how many
//! derivative lanes) and the guided planner's steering guesses.

use clap::Parser;
use marble_maze_traced::{BENCHMARK_SEEDS, HELDOUT_SEEDS, Maze};
use pylic_cases::cem_mpc::CemSettings;
use pylic_cases::marble_maze::{Goal, PlanConfig, Run, mpc, plan_counting, sac, svg};
use pylic_cases::progress::PlanProgress;
use pylic_cases::sac::SacSettings;
use pylic_cases::sim_steps::SimSteps;
use pylic_cases::sweep::{self, BenchLine, Found, Method, Outcome, Record, Row, Sweep, SweepArgs};
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::process::ExitCode;

/// Run the marble-maze planner on the benchmark mazes and print a table.
#[derive(Parser, Debug)]
#[command(name = "marble-maze-bench", version)]
struct Cli {
    /// Maze set: `benchmark` (seeds 1 to 25; settings may be tuned on 1 to 8 only) or
    /// `heldout` (seeds 101 to 125, never tuned on).
    #[arg(long, default_value = "benchmark")]
    set: String,
    /// Mazes to run (comma-separated maze seeds; default: the whole `--set`). Methods
    /// (`--methods`): `pylic` (the paper's tree planner, no route knowledge), `pylic-guided`
    /// (the planner with the corridor route: children ranked along it and cut to 4, the goal
    /// first only near the route's end, pace and backtrack pruning, new thrusts from a
    /// route-steering controller, walls offered again), `cem` (the CEM-MPC with the paper's
    /// sparse waypoint reward, after Sartoretti et al.) and `cem-dense` (the CEM-MPC with dense
    /// progress along the route at every step, a stronger baseline than the paper's), `sac`
    /// and `sac-dense` (Soft Actor-Critic with those two rewards).
    #[arg(long, value_delimiter = ',')]
    seeds: Vec<u64>,
    /// Override the CEM-MPC's settings with a JSON object merged into its defaults, e.g.
    /// '{"horizon": 60, "population": 128}'.
    #[arg(long)]
    cem_config: Option<String>,
    /// Override GROW/SOLVE settings with a JSON object merged into each planner method's
    /// `PlanConfig` (for tuning, on mazes 1 to 8 only), e.g. '{"grow": {"revisit": true}}'.
    #[arg(long)]
    config: Option<String>,
    /// Override SAC's settings (SB3's defaults) with a JSON object, e.g. '{"batch_size": 64}'.
    #[arg(long)]
    sac_config: Option<String>,
    #[command(flatten)]
    sweep: SweepArgs,
}

/// One maze's outcome for one method: the method's part of a results line.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Line {
    /// Solved (the goal reached within the budget), stop, time, calls (planner: whole runs; a
    /// reverse-mode gradient is one call, a forward-mode one `ceil(d / N)` passes over `d` free
    /// thrusts; CEM-MPC: candidate segments of at most `H` steps plus executed decisions),
    /// progress (fraction of the route) and its series.
    #[serde(flatten)]
    found: Found,
    /// The maze set, `benchmark` or `heldout` (`None` for `--seeds` outside both).
    #[serde(default)]
    set: Option<String>,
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
    /// Of the row's simulated steps, those run on AD numbers (gradient passes; each counted
    /// once in `sim_steps`); `None` in rows written before steps were counted.
    #[serde(default)]
    ad_steps: Option<u64>,
    /// `ad_steps` weighted by each pass's derivative lanes (1 in reverse mode, `N` for a
    /// forward chunk of `N`).
    #[serde(default)]
    lane_steps: Option<u64>,
    /// SAC only: environment steps, updates, episodes, evaluation episodes over training time.
    #[serde(flatten, default)]
    sac: Option<sac::SacRow>,
}

impl BenchLine for Line {
    fn found(&self) -> &Found {
        &self.found
    }
}

/// The methods this binary knows.
const METHODS: [&str; 6] = [
    "pylic",
    "pylic-guided",
    "cem",
    "cem-dense",
    "sac",
    "sac-dense",
];

/// The reward of SAC method `name`, if it is one: `sac` the paper's sparse waypoint reward,
/// `sac-dense` the dense route progress.
fn sac_reward(name: &str) -> Option<mpc::MazeReward> {
    match name {
        "sac" => Some(mpc::MazeReward::Waypoints),
        "sac-dense" => Some(mpc::MazeReward::Route),
        _ => None,
    }
}

/// The seeds of maze set `name`.
fn maze_set(name: &str) -> Result<&'static [u64], String> {
    match name {
        "benchmark" => Ok(&BENCHMARK_SEEDS),
        "heldout" => Ok(&HELDOUT_SEEDS),
        other => Err(format!(
            "unknown --set {other:?}; sets are benchmark, heldout"
        )),
    }
}

/// The set `seed` belongs to, if any.
fn set_of(seed: u64) -> Option<String> {
    ["benchmark", "heldout"]
        .into_iter()
        .find(|s| maze_set(s).is_ok_and(|v| v.contains(&seed)))
        .map(String::from)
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
    let set = maze_set(&cli.set)?;
    let mazes: Vec<u64> = if cli.seeds.is_empty() {
        set.to_vec()
    } else {
        cli.seeds.clone()
    };
    cem_settings(cli, 0)?;
    sac_settings(cli, 0)?;
    let mut methods = Vec::new();
    for name in sweep::chosen_methods(&cli.sweep, &METHODS)? {
        if let Some(reward) = sac_reward(name) {
            methods.push(Method {
                name,
                settings: json!({"sac": sac_settings(cli, 0).ok(), "reward": sac::reward_name(reward)}),
                run: Box::new(move |row: &Row, _| sac_line(cli, row, reward)),
            });
            continue;
        }
        methods.push(match mpc::MazeReward::of_method(name) {
            Some(reward) => Method {
                name,
                settings: json!({"cem": cem_settings(cli, 0).ok(), "reward": reward.method()}),
                run: Box::new(move |row: &Row, _| cem_line(cli, row, reward)),
            },
            None => {
                let mut config = PlanConfig::method(name)?;
                if let Some(text) = &cli.config {
                    config = config.patched(text)?;
                }
                Method {
                    name,
                    settings: json!({"plan": config}),
                    run: Box::new(move |row: &Row, quiet| planner_line(&config, row, quiet)),
                }
            }
        });
    }
    let sweep = Sweep {
        name: "marble-maze-bench",
        default_out: "results/marble_maze_bench.jsonl",
        tasks: mazes,
        methods,
    };
    sweep::run(&cli.sweep, sweep, &print_table)
}

/// The CEM-MPC settings: the maze defaults with `seed` and `--cem-config` applied.
fn cem_settings(cli: &Cli, seed: u64) -> Result<CemSettings, String> {
    let settings = mpc::default_settings(seed);
    match &cli.cem_config {
        Some(text) => settings.patched(text),
        None => Ok(settings),
    }
}

/// SAC's settings: SB3's defaults with `seed` and `--sac-config` applied.
fn sac_settings(cli: &Cli, seed: u64) -> Result<SacSettings, String> {
    let settings = SacSettings {
        seed,
        ..SacSettings::default()
    };
    match &cli.sac_config {
        Some(text) => settings.patched(text),
        None => Ok(settings),
    }
}

/// A baseline's actions replayed through the instrumented simulator of maze `seed` (padded
/// with zero thrust); an error when `solved` is claimed and the goal is not reached.
fn replay(seed: u64, actions: &[f64], solved: bool, who: &str) -> Result<Run, String> {
    let maze = Maze::generate(seed);
    let mut theta = actions.to_vec();
    theta.resize(maze.theta_len(), 0.0);
    let sim = Run::of(&maze, &theta);
    if solved && sim.goal_at.is_none() {
        return Err(format!(
            "maze {seed}: {who} solution does not reach the goal when replayed"
        ));
    }
    Ok(sim)
}

/// SAC trained from scratch on the row's maze, on the plain simulator.
fn sac_line(cli: &Cli, row: &Row, reward: mpc::MazeReward) -> Result<Outcome<Line>, String> {
    let seed = row.task;
    let settings = sac_settings(cli, row.seed)?;
    let plain = marble_maze::Maze::generate(seed);
    let r =
        sac::solve(&plain, reward, &settings, &row.budget.budget()).map_err(|e| e.to_string())?;
    let sim = replay(seed, &r.actions, r.solved, "SAC's")?;
    Ok(Outcome {
        line: Line {
            found: Found::of_sac(&r),
            set: set_of(seed),
            nodes: r.episodes as usize,
            solves: r.updates as usize,
            events: 0,
            contacts: svg::contacts(&sim).len(),
            goal_step: if r.solved { sim.goal_at } else { None },
            ad_steps: Some(0),
            lane_steps: Some(0),
            sac: Some(sac::SacRow::of(&r, reward)),
        },
        sim_steps: Some(r.env_steps + r.eval_steps),
        threads: 1,
    })
}

/// The CEM-MPC baseline on the row's maze, on the plain simulator.
fn cem_line(cli: &Cli, row: &Row, reward: mpc::MazeReward) -> Result<Outcome<Line>, String> {
    let seed = row.task;
    let settings = cem_settings(cli, row.seed)?;
    let plain = marble_maze::Maze::generate(seed);
    let r = mpc::solve_with(&plain, reward, &settings, &row.budget.budget())
        .map_err(|e| e.to_string())?;
    let sim = replay(seed, &r.actions, r.solved, "the CEM-MPC's")?;
    Ok(Outcome {
        line: Line {
            found: Found::of_mpc(&r),
            set: set_of(seed),
            nodes: r.episodes as usize,
            solves: r.decisions as usize,
            events: 0,
            contacts: svg::contacts(&sim).len(),
            goal_step: if r.solved { sim.goal_at } else { None },
            ad_steps: Some(0),
            lane_steps: Some(0),
            sac: None,
        },
        sim_steps: Some(r.steps),
        threads: rayon::current_num_threads(),
    })
}

/// The tree planner on the row's maze.
fn planner_line(config: &PlanConfig, row: &Row, quiet: bool) -> Result<Outcome<Line>, String> {
    let maze = Maze::generate(row.task);
    let config = PlanConfig {
        budget_s: row.budget.seconds,
        max_calls: row.budget.calls.or(config.max_calls),
        seed: row.seed,
        ..config.clone()
    };
    let mut bar = PlanProgress::new(row.budget.seconds, quiet);
    let counter = SimSteps::new();
    let result = plan_counting(
        &maze,
        Goal::Reached,
        &config,
        |u: &pylic::plan::Update<'_, _>| pylic::plan::Observer::observe(&mut bar, u),
        &counter,
    )
    .map_err(|e| e.to_string())?;
    let steps = counter.totals();
    bar.finish();
    let sim = Run::of(&maze, result.theta());
    let events = match &result.solution {
        Some(s) => s.events.len(),
        None => result.best.events.len(),
    };
    Ok(Outcome {
        line: Line {
            found: Found::of_plan(&result),
            set: set_of(row.task),
            nodes: result.nodes(),
            solves: result.dataset.len(),
            events,
            contacts: svg::contacts(&sim).len(),
            goal_step: if result.solved() { sim.goal_at } else { None },
            ad_steps: Some(steps.ad_steps),
            lane_steps: steps.lane_steps,
            sac: None,
        },
        sim_steps: Some(steps.steps),
        threads: result.threads,
    })
}

fn print_table(records: &[Record<Line>]) {
    sweep::summary::print_header(&[
        ("maze", '>'),
        ("method", '<'),
        ("seed", '>'),
        ("solved", '^'),
        ("time to solve (s)", '>'),
        ("simulator calls", '>'),
        ("runs' worth", '>'),
        ("nodes", '>'),
        ("contacts", '>'),
        ("goal at step", '>'),
        ("progress", '>'),
        ("wall (s)", '>'),
        ("cpu (s)", '>'),
        ("load", '>'),
    ]);
    let horizon = Maze::generate(1).horizon as f64;
    for r in records {
        let l = &r.line;
        let (solved, time) = l.found.cells(r.budget_s, 1);
        println!(
            "| {:4} | {:12} | {} | {solved:^6} | {time:>17} | {:15} | {:>11} | {:5} | {:8} | {:>12} | {:7.0}% | {:.1} | {:.1} | {:4.1} |",
            r.task,
            r.method,
            r.seed,
            l.found.calls,
            r.sim_steps.map_or(l.found.calls.to_string(), |s| format!(
                "{:.0}",
                s as f64 / horizon
            )),
            l.nodes,
            l.contacts,
            l.goal_step.map_or("-".into(), |t| t.to_string()),
            100.0 * l.found.progress,
            r.wall_s,
            r.cpu_s,
            r.load_start.unwrap_or(f64::NAN)
        );
    }
}
