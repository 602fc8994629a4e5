//! `marble-run-bench`: the planner on the seven marble-run tasks, and optionally its guided
//! variant (method `pylic-guided`: deadlines on GROW's events) and the paper's baselines with
//! the same budget, threads and seeds: plain CMA-ES on the whole theta, restarted until the
//! budget runs out (`--baseline`, method `cmaes`), and the CEM-MPC over the platform placements
//! (method `cem`).
//!
//! ```text
//! cargo run --release --bin marble-run-bench -- --budget 60 --seed 1 --baseline --out results/marble_run_bench.jsonl
//! cargo run --release --bin marble-run-bench -- --budget 60 --methods pylic,pylic-guided,cmaes,cem --out results/marble_run_cem.jsonl
//! ```
//!
//! The rows (task x planner seed x budget x method) run through the shared sweep harness
//! (`pylic_cases::sweep`: `--list`, `--shard K/N`, resuming, one file per shard, `--table`):
//! one JSON line per row as soon as it is done, with the final progress (boxes hit over boxes),
//! the progress over time (`progress_series`, `[[seconds, progress], ...]`), wall and CPU time,
//! the load at the start and end of the row and the host. Then a table: per row whether it was
//! solved, the time to solve, simulator calls and the boxes hit; and the harness's summary per
//! method. Every method's call is one `simulate` run. Simulated steps (`sim_steps`) count every
//! physics step any run made for the row (a run is at most the task's `max_steps`, fewer when
//! the marble leaves the board): the planner's traced runs (GROW, progress, SOLVE), plain
//! CMA-ES's objective runs and replays, the CEM-MPC's rollouts.

use clap::Parser;
use pylic::plan::{Observer, Update};
use pylic_cases::cem_mpc::CemSettings;
use pylic_cases::marble_run::baseline::{BaselineSettings, plain_cmaes};
use pylic_cases::marble_run::mpc;
use pylic_cases::marble_run::{
    GUIDED_SLACK, MarbleRun, PlanSettings, RunEvent, SolveSettings, plan,
};
use pylic_cases::progress::PlanProgress;
use pylic_cases::sweep::{self, BenchLine, Found, Method, Outcome, Record, Row, Sweep, SweepArgs};
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::process::ExitCode;

/// Run the marble-run planner (and optionally its baselines) on the tasks and print a table.
#[derive(Parser, Debug)]
#[command(name = "marble-run-bench", version, about, long_about = None)]
struct Cli {
    /// Tasks to run (comma-separated, 1 to 7; default: all).
    #[arg(long, value_delimiter = ',')]
    tasks: Vec<usize>,
    /// Also run the baseline: plain CMA-ES on the whole theta with random restarts (the same
    /// as adding `cmaes` to `--methods`). Methods: `pylic` (the paper's tree planner),
    /// `pylic-guided` (the planner with deadlines on GROW's events, see `--slack`), `cmaes`
    /// (plain CMA-ES on the whole theta, restarted from a new random theta whenever it
    /// converges without solving, as the paper's) and `cem` (the CEM-MPC baseline). All get the
    /// same budget, threads and seeds.
    #[arg(long)]
    baseline: bool,
    /// Override the CEM-MPC's settings with a JSON object merged into its defaults, e.g.
    /// '{"population": 128, "iterations": 8}'.
    #[arg(long)]
    cem_config: Option<String>,
    /// `pylic-guided`'s deadline slack: the next box must be hit within this many times its
    /// even share of the steps left (see `marble-run --help`).
    #[arg(long, default_value_t = GUIDED_SLACK)]
    slack: f64,
    /// The planners' hit stages: SOLVE first asks for the hit within these fractions of the
    /// steps left after the parent's last hit, then with no deadline (comma-separated, each in
    /// `(0, 1)`; `none`: the event alone). Default: the planner's (`SolveSettings::stages`).
    #[arg(long)]
    stages: Option<String>,
    #[command(flatten)]
    sweep: SweepArgs,
}

/// One task's outcome for one method: the method's part of a results line.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Line {
    /// Task name.
    name: String,
    /// Boxes in the task.
    boxes: usize,
    /// Solved (every box hit within the budget), stop, time, calls, progress (boxes hit over
    /// boxes) and its series.
    #[serde(flatten)]
    found: Found,
    /// Boxes hit by the best theta found.
    best_hits: usize,
    /// Search-tree nodes (pylic), CMA-ES runs (cmaes) or episodes (cem).
    nodes: usize,
    /// GROW's deadline slack (pylic; `None`: no deadlines).
    slack: Option<f64>,
}

impl BenchLine for Line {
    fn found(&self) -> &Found {
        &self.found
    }
}

/// The methods this binary knows.
const METHODS: [&str; 4] = ["pylic", "pylic-guided", "cmaes", "cem"];

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("marble-run-bench: {e}");
            ExitCode::from(1)
        }
    }
}

fn run(cli: &Cli) -> Result<(), String> {
    if !(cli.slack.is_finite() && cli.slack > 0.0) {
        return Err(format!("--slack must be positive, got {}", cli.slack));
    }
    let count = marble_run::TASK_COUNT;
    let tasks: Vec<usize> = if cli.tasks.is_empty() {
        (1..=count).collect()
    } else {
        cli.tasks.clone()
    };
    if let Some(bad) = tasks.iter().find(|n| !(1..=count).contains(n)) {
        return Err(format!("no task {bad}; tasks are 1 to {count}"));
    }
    let mut names = sweep::chosen_methods(&cli.sweep, &METHODS)?;
    if cli.baseline && !names.contains(&"cmaes") {
        names.push("cmaes");
    }
    check_cem_config(cli)?;
    let methods = names
        .iter()
        .map(|&name| method(cli, name))
        .collect::<Result<Vec<_>, String>>()?;
    let sweep = Sweep {
        name: "marble-run-bench",
        default_out: "results/marble_run_bench.jsonl",
        tasks: tasks.iter().map(|&n| n as u64).collect(),
        methods,
    };
    sweep::run(&cli.sweep, sweep, &print_table)
}

/// The planners' SOLVE settings: the defaults with `--stages` applied.
fn solve_settings(cli: &Cli) -> Result<SolveSettings, String> {
    let mut settings = SolveSettings::default();
    if let Some(text) = &cli.stages {
        settings.stages = if text.trim() == "none" {
            Vec::new()
        } else {
            text.split(',')
                .map(|f| match f.trim().parse::<f64>() {
                    Ok(x) if x > 0.0 && x < 1.0 => Ok(x),
                    _ => Err(format!(
                        "--stages: {f:?} is not a fraction in (0, 1) (or give `none`)"
                    )),
                })
                .collect::<Result<_, _>>()?
        };
    }
    Ok(settings)
}

/// The plug-in of method `name`.
fn method<'a>(cli: &'a Cli, name: &'static str) -> Result<Method<'a, Line>, String> {
    Ok(match name {
        "pylic" | "pylic-guided" => {
            // the paper's GROW has no deadlines; the guided variant's events carry them
            let slack = (name == "pylic-guided").then_some(cli.slack);
            let plan = PlanSettings {
                solve: solve_settings(cli)?,
                ..PlanSettings::default()
            };
            Method {
                name,
                settings: json!({"plan": plan, "slack": slack}),
                run: Box::new(move |row: &Row, quiet| planner_line(row, slack, &plan, quiet)),
            }
        }
        "cem" => Method {
            name,
            settings: json!({"cem_config": cli.cem_config}),
            run: Box::new(move |row: &Row, _| cem_line(cli, row)),
        },
        _ => Method {
            name,
            settings: json!({"sigma0": BaselineSettings::default().sigma0}),
            run: Box::new(|row: &Row, _| Ok(baseline_line(row))),
        },
    })
}

/// The CEM-MPC settings for `task`: its defaults with the row's seed and `--cem-config`
/// applied.
fn cem_settings(cli: &Cli, task: &marble_run::Task, seed: u64) -> Result<CemSettings, String> {
    let settings = mpc::default_settings(task, seed);
    match &cli.cem_config {
        Some(text) => settings.patched(text),
        None => Ok(settings),
    }
}

/// Checks `--cem-config` before anything runs (on every task, whose horizons differ).
fn check_cem_config(cli: &Cli) -> Result<(), String> {
    for n in 1..=marble_run::TASK_COUNT {
        cem_settings(cli, &marble_run::task(n), 0)?;
    }
    Ok(())
}

/// The CEM-MPC over the platform placements of the row's task.
fn cem_line(cli: &Cli, row: &Row) -> Result<Outcome<Line>, String> {
    let n = row.task as usize;
    let task = marble_run::task(n);
    let settings = cem_settings(cli, &task, row.seed)?;
    let r = mpc::solve(&task, &settings, &row.budget.budget()).map_err(|e| e.to_string())?;
    let boxes = task.boxes.len();
    let env = mpc::RunEnv::new(task.clone()).map_err(|e| e.to_string())?;
    if r.solved && !marble_run::simulate(&task, &env.theta(&r.actions, &[])).solved() {
        return Err(format!(
            "task {n}: the CEM-MPC's platforms do not hit every box when replayed"
        ));
    }
    Ok(Outcome {
        line: Line {
            name: task.name.clone(),
            boxes,
            found: Found::of_mpc(&r),
            best_hits: (r.progress * boxes as f64).round() as usize,
            nodes: r.episodes as usize,
            slack: None,
        },
        sim_steps: Some(r.steps),
        threads: rayon::current_num_threads(),
    })
}

/// The tree planner on the row's task.
fn planner_line(
    row: &Row,
    slack: Option<f64>,
    plan_settings: &PlanSettings,
    quiet: bool,
) -> Result<Outcome<Line>, String> {
    let domain = MarbleRun::new(row.task as usize).with_slack(slack);
    let settings = PlanSettings {
        seed: row.seed,
        budget: row.budget.budget(),
        ..plan_settings.clone()
    };
    let mut bar = PlanProgress::new(row.budget.seconds, quiet);
    let result = plan(&domain, &settings, |u: &Update<'_, RunEvent>| {
        bar.observe(u)
    })
    .map_err(|e| e.to_string())?;
    bar.finish();
    let boxes = domain.task().boxes.len();
    Ok(Outcome {
        line: Line {
            name: domain.task().name.clone(),
            boxes,
            found: Found::of_plan(&result),
            best_hits: domain.hit_count(result.theta()),
            nodes: result.nodes(),
            slack,
        },
        sim_steps: Some(domain.sim_steps().totals().steps),
        threads: result.threads,
    })
}

/// Plain CMA-ES on the whole theta of the row's task.
fn baseline_line(row: &Row) -> Outcome<Line> {
    let task = marble_run::task(row.task as usize);
    let settings = BaselineSettings {
        seed: row.seed,
        ..BaselineSettings::default()
    };
    let r = plain_cmaes(&task, row.budget.budget(), &settings);
    Outcome {
        line: Line {
            name: task.name.clone(),
            boxes: task.boxes.len(),
            found: Found {
                solved: r.solved,
                stop: if r.solved { "Solved" } else { "budget" }.into(),
                elapsed_s: r.elapsed_s,
                calls: r.calls,
                progress: r.best_hits as f64 / task.boxes.len().max(1) as f64,
                progress_series: r.progress_series.clone(),
                restarts: 0,
            },
            best_hits: r.best_hits,
            nodes: r.runs as usize,
            slack: None,
        },
        sim_steps: Some(r.steps),
        threads: rayon::current_num_threads(),
    }
}

fn print_table(records: &[Record<Line>]) {
    sweep::summary::print_header(&[
        ("task", '>'),
        ("name", '<'),
        ("boxes", '>'),
        ("method", '<'),
        ("seed", '>'),
        ("solved", '^'),
        ("time to solve (s)", '>'),
        ("simulator calls", '>'),
        ("boxes hit", '>'),
        ("wall (s)", '>'),
        ("cpu (s)", '>'),
        ("simulated steps", '>'),
    ]);
    for r in records {
        let l = &r.line;
        let (solved, time) = l.found.cells(r.budget_s, 2);
        println!(
            "| {} | {} | {} | {} | {} | {solved} | {time} | {} | {}/{} | {:.2} | {:.2} | {} |",
            r.task,
            l.name,
            l.boxes,
            r.method,
            r.seed,
            l.found.calls,
            l.best_hits,
            l.boxes,
            r.wall_s,
            r.cpu_s,
            r.sim_steps.map_or("-".into(), |s| s.to_string()),
        );
    }
}
