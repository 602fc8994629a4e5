//! `marble-run-bench`: the planner on the seven marble-run tasks, one fixed budget each, and
//! optionally its guided variant (method `pylic-guided`: deadlines on GROW's events) and the
//! paper's baselines with the same budget, threads and seed: plain CMA-ES on the whole theta,
//! restarted until the budget runs out (`--baseline`, method `cmaes`), and the CEM-MPC over
//! the platform placements (method `cem`).
//!
//! ```text
//! cargo run --release --bin marble-run-bench -- --budget 60 --seed 1 --baseline --out results/marble_run_bench.jsonl
//! cargo run --release --bin marble-run-bench -- --budget 60 --methods pylic,pylic-guided,cmaes,cem --out results/marble_run_cem.jsonl
//! ```
//!
//! Writes one JSON line per task and method as soon as it is done (a killed run keeps what it
//! finished; `--resume` skips what is already in the file), with the final progress (boxes hit
//! over boxes) and the progress over time (`progress_series`, `[[seconds, progress], ...]`),
//! then prints a table: per task and method whether it was solved, the time to solve,
//! simulator calls and the boxes hit; then per method the solved count and the median and
//! maximum time and calls to solve. Every method's call is one `simulate` run. The machine's
//! load average is recorded with every line: other work on the machine slows the runs down.

use clap::Parser;
use pylic::plan::{Observer, PlanStop, Update};
use pylic::solve::Budget;
use pylic_cases::cem_mpc::CemSettings;
use pylic_cases::cli::{load_average, median, methods, read_json_lines, thread_pool};
use pylic_cases::marble_run::baseline::{BaselineSettings, plain_cmaes};
use pylic_cases::marble_run::mpc;
use pylic_cases::marble_run::{GUIDED_SLACK, MarbleRun, PlanSettings, RunEvent, plan};
use pylic_cases::output::append_json_line;
use pylic_cases::progress::PlanProgress;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Run the marble-run planner (and optionally plain CMA-ES) on the tasks and print a table.
#[derive(Parser, Debug)]
#[command(name = "marble-run-bench", version, about, long_about = None)]
struct Cli {
    /// Wall-time budget per task and method, in seconds.
    #[arg(long, default_value_t = 60.0)]
    budget: f64,
    /// Tasks to run (comma-separated, 1 to 7; default: all).
    #[arg(long, value_delimiter = ',')]
    tasks: Vec<usize>,
    /// Planner seed (and the baseline's).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Worker threads (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
    /// JSON lines file, one line per task and method.
    #[arg(long, default_value = "results/marble_run_bench.jsonl")]
    out: PathBuf,
    /// Skip the tasks and methods already in `--out` (and put them in the table).
    #[arg(long)]
    resume: bool,
    /// Also run the baseline: plain CMA-ES on the whole theta with random restarts (the same
    /// as adding `cmaes` to `--methods`).
    #[arg(long)]
    baseline: bool,
    /// Methods to run, comma-separated: `pylic` (the paper's tree planner), `pylic-guided` (the
    /// planner with deadlines on GROW's events, see `--slack`), `cmaes` (plain CMA-ES on the
    /// whole theta, restarted from a new random theta whenever it converges without solving,
    /// as the paper's) and `cem` (the CEM-MPC baseline). All get the same budget, threads and
    /// seed.
    #[arg(long, value_delimiter = ',', default_value = "pylic")]
    methods: Vec<String>,
    /// Override the CEM-MPC's settings with a JSON object merged into its defaults, e.g.
    /// '{"population": 128, "iterations": 8}'.
    #[arg(long)]
    cem_config: Option<String>,
    /// `pylic-guided`'s deadline slack: the next box must be hit within this many times its
    /// even share of the steps left (see `marble-run --help`).
    #[arg(long, default_value_t = GUIDED_SLACK)]
    slack: f64,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// One task's outcome for one method: a line of the JSON lines file.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Line {
    /// `pylic` (the tree planner), `pylic-guided` (with deadlines), `cmaes` (plain CMA-ES on
    /// the whole theta) or `cem` (the CEM-MPC).
    method: String,
    /// Task number.
    task: usize,
    /// Task name.
    name: String,
    /// Boxes in the task.
    boxes: usize,
    /// Whether every box was hit within the budget.
    solved: bool,
    /// Why the run stopped.
    stop: String,
    /// Seconds the run took (until solved, or the whole budget).
    elapsed_s: f64,
    /// Simulator calls (until solved, or in the whole run).
    calls: u64,
    /// Boxes hit by the best theta found.
    best_hits: usize,
    /// Best progress: boxes hit over boxes.
    #[serde(default)]
    progress: Option<f64>,
    /// Best progress over time, `[seconds, progress]` at the start and at every improvement.
    #[serde(default)]
    progress_series: Vec<(f64, f64)>,
    /// Search-tree nodes (pylic), CMA-ES runs (cmaes) or episodes (cem).
    nodes: usize,
    /// GROW's deadline slack (pylic; `None`: no deadlines).
    slack: Option<f64>,
    /// Per-task budget, seconds.
    budget_s: f64,
    /// Seed.
    seed: u64,
    /// Worker threads.
    threads: usize,
    /// The 1-minute load average when the run started.
    load: Option<f64>,
}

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
    if !(cli.budget.is_finite() && cli.budget > 0.0) {
        return Err(format!("--budget must be positive, got {}", cli.budget));
    }
    if !(cli.slack.is_finite() && cli.slack > 0.0) {
        return Err(format!("--slack must be positive, got {}", cli.slack));
    }
    let tasks: Vec<usize> = if cli.tasks.is_empty() {
        (1..=marble_run::TASK_COUNT).collect()
    } else {
        cli.tasks.clone()
    };
    if let Some(bad) = tasks
        .iter()
        .find(|n| !(1..=marble_run::TASK_COUNT).contains(n))
    {
        return Err(format!(
            "no task {bad}; tasks are 1 to {}",
            marble_run::TASK_COUNT
        ));
    }
    let mut methods = methods(&cli.methods, &METHODS)?;
    if cli.baseline && !methods.contains(&"cmaes") {
        methods.push("cmaes");
    }
    if methods.is_empty() {
        return Err("--methods names no method".into());
    }
    let methods = &methods[..];
    check_cem_config(cli)?;
    let mut lines = read_previous(cli, &tasks, methods)?;
    let pool = thread_pool(cli.threads)?;
    let budget = Budget::time(Duration::from_secs_f64(cli.budget));
    for &n in &tasks {
        for &method in methods {
            if lines.iter().any(|l| l.task == n && l.method == method) {
                continue;
            }
            let load = load_average();
            let line = match method {
                "pylic" => pool.install(|| planner_line(cli, n, method, None, budget, load))?,
                "pylic-guided" => {
                    pool.install(|| planner_line(cli, n, method, Some(cli.slack), budget, load))?
                }
                "cem" => pool.install(|| cem_line(cli, n, budget, load))?,
                _ => pool.install(|| baseline_line(cli, n, budget, load)),
            };
            append_json_line(&cli.out, &line)
                .map_err(|e| format!("writing {}: {e}", cli.out.display()))?;
            eprintln!(
                "task {n} {method}: {} in {:.2} s, {} calls, {}/{} boxes (load {:.1})",
                if line.solved { "solved" } else { "NOT solved" },
                line.elapsed_s,
                line.calls,
                line.best_hits,
                line.boxes,
                load.unwrap_or(f64::NAN)
            );
            lines.push(line);
        }
    }
    lines.sort_by_key(|l| l.task);
    print_table(&lines, methods, cli.budget);
    Ok(())
}

/// The methods this binary knows.
const METHODS: [&str; 4] = ["pylic", "pylic-guided", "cmaes", "cem"];

/// The CEM-MPC settings for `task`: its defaults with `--seed` and `--cem-config` applied.
fn cem_settings(cli: &Cli, task: &marble_run::Task) -> Result<CemSettings, String> {
    let settings = mpc::default_settings(task, cli.seed);
    match &cli.cem_config {
        Some(text) => settings.patched(text),
        None => Ok(settings),
    }
}

/// Checks `--cem-config` before anything runs (on every task, whose horizons differ).
fn check_cem_config(cli: &Cli) -> Result<(), String> {
    for n in 1..=marble_run::TASK_COUNT {
        cem_settings(cli, &marble_run::task(n))?;
    }
    Ok(())
}

/// The CEM-MPC over the platform placements of task `n`.
fn cem_line(cli: &Cli, n: usize, budget: Budget, load: Option<f64>) -> Result<Line, String> {
    let task = marble_run::task(n);
    let settings = cem_settings(cli, &task)?;
    let r = mpc::solve(&task, &settings, &budget).map_err(|e| e.to_string())?;
    let boxes = task.boxes.len();
    let env = mpc::RunEnv::new(task.clone()).map_err(|e| e.to_string())?;
    if r.solved && !marble_run::simulate(&task, &env.theta(&r.actions, &[])).solved() {
        return Err(format!(
            "task {n}: the CEM-MPC's platforms do not hit every box when replayed"
        ));
    }
    Ok(Line {
        method: "cem".into(),
        task: n,
        name: task.name.clone(),
        boxes,
        solved: r.solved,
        stop: format!("{:?}", r.stop),
        elapsed_s: r.elapsed_s,
        calls: r.calls,
        best_hits: (r.progress * boxes as f64).round() as usize,
        progress: Some(r.progress),
        progress_series: r
            .progress_series
            .iter()
            .map(|s| (s.elapsed_s, s.progress))
            .collect(),
        nodes: r.episodes as usize,
        slack: None,
        budget_s: cli.budget,
        seed: cli.seed,
        threads: rayon::current_num_threads(),
        load,
    })
}

/// With `--resume`, the lines of `--out` for these tasks and methods.
fn read_previous(cli: &Cli, tasks: &[usize], methods: &[&str]) -> Result<Vec<Line>, String> {
    let mut lines: Vec<Line> = Vec::new();
    if !(cli.resume && cli.out.exists()) {
        return Ok(lines);
    }
    for line in read_json_lines::<Line>(&cli.out)? {
        let wanted = tasks.contains(&line.task) && methods.contains(&line.method.as_str());
        let seen = lines
            .iter()
            .any(|x| x.task == line.task && x.method == line.method);
        if wanted && !seen {
            lines.push(line);
        }
    }
    Ok(lines)
}

/// The tree planner (`method`, with GROW's deadline `slack`) on task `n`.
fn planner_line(
    cli: &Cli,
    n: usize,
    method: &str,
    slack: Option<f64>,
    budget: Budget,
    load: Option<f64>,
) -> Result<Line, String> {
    let domain = MarbleRun::new(n).with_slack(slack);
    let settings = PlanSettings {
        seed: cli.seed,
        budget,
        ..PlanSettings::default()
    };
    let mut bar = PlanProgress::new(cli.budget, cli.quiet);
    let result = plan(&domain, &settings, |u: &Update<'_, RunEvent>| {
        bar.observe(u)
    })
    .map_err(|e| e.to_string())?;
    bar.finish();
    let boxes = domain.task().boxes.len();
    Ok(Line {
        method: method.into(),
        task: n,
        name: domain.task().name.clone(),
        boxes,
        solved: result.solved(),
        stop: match &result.stop {
            PlanStop::Budget(e) => format!("budget ({e:?})"),
            other => format!("{other:?}"),
        },
        elapsed_s: result.elapsed_s,
        calls: result.calls,
        best_hits: domain.hit_count(result.theta()),
        progress: Some(result.best_progress()),
        progress_series: result
            .progress
            .iter()
            .map(|s| (s.elapsed_s, s.progress))
            .collect(),
        nodes: result.tree.len(),
        slack,
        budget_s: cli.budget,
        seed: cli.seed,
        threads: result.threads,
        load,
    })
}

/// Plain CMA-ES on the whole theta of task `n`.
fn baseline_line(cli: &Cli, n: usize, budget: Budget, load: Option<f64>) -> Line {
    let task = marble_run::task(n);
    let settings = BaselineSettings {
        seed: cli.seed,
        ..BaselineSettings::default()
    };
    let r = plain_cmaes(&task, budget, &settings);
    Line {
        method: "cmaes".into(),
        task: n,
        name: task.name.clone(),
        boxes: task.boxes.len(),
        solved: r.solved,
        stop: if r.solved { "Solved" } else { "budget" }.into(),
        elapsed_s: r.elapsed_s,
        calls: r.calls,
        best_hits: r.best_hits,
        progress: Some(r.best_hits as f64 / task.boxes.len().max(1) as f64),
        progress_series: r.progress_series.clone(),
        nodes: r.runs as usize,
        slack: None,
        budget_s: cli.budget,
        seed: cli.seed,
        threads: rayon::current_num_threads(),
        load,
    }
}

fn print_table(lines: &[Line], methods: &[&str], budget: f64) {
    let mut header = String::from("| task | name | boxes |");
    let mut rule = String::from("|-----:|:-----|------:|");
    for m in methods {
        header.push_str(&format!(
            " {m}: solved | time to solve (s) | simulator calls | boxes hit |"
        ));
        rule.push_str(":------:|------------------:|----------------:|----------:|");
    }
    println!("{header}\n{rule}");
    let mut tasks: Vec<usize> = lines.iter().map(|l| l.task).collect();
    tasks.dedup();
    for n in tasks {
        let Some(first) = lines.iter().find(|l| l.task == n) else {
            continue;
        };
        let mut row = format!("| {n} | {} | {} |", first.name, first.boxes);
        for m in methods {
            match lines.iter().find(|l| l.task == n && l.method == *m) {
                Some(l) => row.push_str(&format!(
                    " {} | {} | {} | {}/{} |",
                    if l.solved { "yes" } else { "no" },
                    if l.solved {
                        format!("{:.2}", l.elapsed_s)
                    } else {
                        format!("> {budget:.0}")
                    },
                    l.calls,
                    l.best_hits,
                    l.boxes
                )),
                None => row.push_str(" - | - | - | - |"),
            }
        }
        println!("{row}");
    }
    println!();
    for m in methods {
        let of: Vec<&Line> = lines.iter().filter(|l| l.method == *m).collect();
        let mut times: Vec<f64> = of
            .iter()
            .filter(|l| l.solved)
            .map(|l| l.elapsed_s)
            .collect();
        times.sort_by(f64::total_cmp);
        let mut calls: Vec<f64> = of
            .iter()
            .filter(|l| l.solved)
            .map(|l| l.calls as f64)
            .collect();
        calls.sort_by(f64::total_cmp);
        println!(
            "{m}: solved {}/{} within {budget:.0} s each; to solve: time median {:.2} s, max {:.2} s; simulator calls median {:.0}, max {:.0}",
            times.len(),
            of.len(),
            median(&times),
            times.last().copied().unwrap_or(f64::NAN),
            median(&calls),
            calls.last().copied().unwrap_or(f64::NAN),
        );
    }
}
