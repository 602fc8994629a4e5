//! `password-locomotion-bench`: the planner on the fifteen password-locomotion tasks (every
//! password of distinct buttons, length 1 to 3), one fixed budget each, and optionally the
//! paper's CEM-MPC baseline (`--methods pylic,cem`) with the same budget and threads, on the
//! 3-D legged robot of `sims/password_locomotion`.
//!
//! ```text
//! cargo run --release --bin password-locomotion-bench -- --budget 60 --threads 2 --out results/password_locomotion_bench.jsonl
//! cargo run --release --bin password-locomotion-bench -- --methods cem --budget 30 --threads 2 --out results/password_locomotion_cem.jsonl
//! ```
//!
//! Writes one JSON line per task as soon as it is done (a killed run keeps what it finished;
//! `--resume` skips the tasks already in the file), with the final progress (correct password
//! prefix over `len + 1`, 1 at the target) and the progress over time (`progress_series`,
//! `[[seconds, progress], ...]`), then prints a table (per task: solved, time to solve,
//! simulator calls, wall time, process CPU time, physics steps simulated, nodes, the presses of
//! the result) and a summary line (solved count, median
//! and maximum time and calls to solve) per method. A planner call is one `simulate` run. The
//! machine's load average is recorded with every line: other work on the machine slows the runs
//! down.
//!
//! The CEM-MPC (`pylic_cases::password_locomotion::mpc`) is given the password as waypoints
//! (its buttons in order, then the target); `--cem-reward shaped` (the default, the paper's:
//! rewarded as the robot moves towards and traverses the waypoints) rewards each waypoint
//! reached plus minus the distance still to go along the waypoints at every step,
//! `--cem-reward sparse` (a named variant) the waypoints alone. A CEM-MPC call is one
//! candidate evaluated: a
//! simulator run from the start (the committed segments re-simulated) to the end of the
//! candidate's at most `H` segments, so it is a partial run; the table's "runs' worth" (physics
//! steps simulated over the 800 of a run) is the figure that compares with the planner's calls.
//! "Physics steps" counts every step any simulator ran for the row: for the planner, every
//! traced run (SOLVE, GROW, progress) times 800; for the CEM-MPC, every re-simulated prefix
//! and candidate. CPU time is the process's user and system time over the row (all threads),
//! from `/proc/self/stat`.

use clap::Parser;
use pylic::plan::{Observer, PlanStop, Update};
use pylic::solve::Budget;
use pylic_cases::cem_mpc::CemSettings;
use pylic_cases::cli::{load_average, median, methods, read_json_lines, thread_pool};
use pylic_cases::output::append_json_line;
use pylic_cases::password_locomotion::{
    ChooseSettings, GrowOptions, PasswordDomain, PasswordEvent, PlanSettings, SolveSettings, mpc,
    plan,
};
use pylic_cases::progress::PlanProgress;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Run the password-locomotion planner on the tasks and print a table.
#[derive(Parser, Debug)]
#[command(name = "password-locomotion-bench", version, about, long_about = None)]
struct Cli {
    /// Wall-time budget per task, in seconds.
    #[arg(long, default_value_t = 60.0)]
    budget: f64,
    /// Tasks to run (comma-separated, 1 to 15; default: all).
    #[arg(long, value_delimiter = ',')]
    tasks: Vec<usize>,
    /// Planner seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Worker threads (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
    /// Simulator calls one SOLVE call may spend (default: the planner's).
    #[arg(long)]
    solve_calls: Option<u64>,
    /// The named GROW variant goal-only-when-open: offer the goal only once the trace shows the
    /// walls open (the paper's GROW, the default, offers it after every press).
    #[arg(long)]
    goal_only_when_open: bool,
    /// Most SOLVE calls per node (1: the paper's depth-first CHOOSE, which never retries).
    #[arg(long, default_value_t = ChooseSettings::default().max_attempts)]
    max_attempts: usize,
    /// JSON lines file, one line per task.
    #[arg(long, default_value = "results/password_locomotion_bench.jsonl")]
    out: PathBuf,
    /// Skip the tasks already in `--out` (and put them in the table).
    #[arg(long)]
    resume: bool,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
    /// Methods to run, comma-separated: `pylic` (the tree planner) and `cem` (the CEM-MPC
    /// baseline, given the password).
    #[arg(long, value_delimiter = ',', default_value = "pylic")]
    methods: Vec<String>,
    /// Override the CEM-MPC's settings with a JSON object merged into its defaults, e.g.
    /// '{"horizon": 8, "population": 96}'.
    #[arg(long)]
    cem_config: Option<String>,
    /// The CEM-MPC's reward: `shaped` (the paper's, the default: a reward for each waypoint,
    /// the next password button and then the target, first reached, plus minus the distance
    /// still to go along the waypoints at every step) or `sparse` (the named variant with the
    /// waypoint rewards alone, after Sartoretti et al.).
    #[arg(long, default_value = "shaped")]
    cem_reward: String,
}

/// The methods this binary knows.
const METHODS: [&str; 2] = ["pylic", "cem"];

/// One task's outcome: a line of the JSON lines file.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Line {
    /// `pylic` (the tree planner) or `cem` (the CEM-MPC baseline).
    method: String,
    /// Task number.
    task: usize,
    /// Task name.
    name: String,
    /// The password.
    password: Vec<usize>,
    /// Whether the target was reached within the budget.
    solved: bool,
    /// Why the run stopped.
    stop: String,
    /// Seconds the run took (until solved, or the whole budget).
    elapsed_s: f64,
    /// Process CPU seconds (user and system, all threads) over the row.
    #[serde(default)]
    cpu_s: Option<f64>,
    /// Physics steps simulated for the row (every simulator run of the method).
    #[serde(default)]
    physics_steps: Option<u64>,
    /// Simulator calls (until solved, or in the whole run; CEM-MPC: candidates evaluated and
    /// decisions executed, each a partial run from the start).
    calls: u64,
    /// Whole simulator runs' worth of physics steps (CEM-MPC only: every re-simulated prefix
    /// included, over the 800 steps of a run).
    #[serde(default)]
    runs_worth: Option<f64>,
    /// The CEM-MPC's reward (`shaped` or `sparse`; CEM-MPC only).
    #[serde(default)]
    cem_reward: Option<String>,
    /// Best progress: correct password prefix over `len + 1`, 1 at the target.
    progress: f64,
    /// Best progress over time, `[seconds, progress]` at the start, at every improvement and
    /// at the end.
    progress_series: Vec<(f64, f64)>,
    /// Search-tree nodes (CEM-MPC: episodes).
    nodes: usize,
    /// Failed SOLVE calls (CEM-MPC: candidates whose evaluation failed).
    failed: usize,
    /// Whether GROW offered the goal after every press (the paper's rule).
    #[serde(default)]
    goal_when_closed: bool,
    /// Buttons pressed under the result's theta, in order.
    presses: Vec<usize>,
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
            eprintln!("password-locomotion-bench: {e}");
            ExitCode::from(1)
        }
    }
}

fn run(cli: &Cli) -> Result<(), String> {
    let count = password_locomotion_traced::TASK_COUNT;
    if !(cli.budget.is_finite() && cli.budget > 0.0) {
        return Err(format!("--budget must be positive, got {}", cli.budget));
    }
    if cli.max_attempts == 0 {
        return Err("--max-attempts must be at least 1".into());
    }
    if cli.solve_calls == Some(0) {
        return Err("--solve-calls must be at least 1".into());
    }
    let tasks: Vec<usize> = if cli.tasks.is_empty() {
        (1..=count).collect()
    } else {
        cli.tasks.clone()
    };
    if let Some(bad) = tasks.iter().find(|n| !(1..=count).contains(n)) {
        return Err(format!("no task {bad}; tasks are 1 to {count}"));
    }
    let methods = methods(&cli.methods, &METHODS)?;
    if methods.is_empty() {
        return Err("--methods names no method".into());
    }
    let cem = cem_settings(cli)?;
    let reward = match cli.cem_reward.as_str() {
        "shaped" => mpc::PwReward::Shaped,
        "sparse" => mpc::PwReward::Sparse,
        other => {
            return Err(format!(
                "unknown --cem-reward {other:?}; rewards are shaped, sparse"
            ));
        }
    };
    let mut lines = read_previous(cli, &tasks, &methods)?;
    let pool = thread_pool(cli.threads)?;
    let budget = Budget::time(Duration::from_secs_f64(cli.budget));
    for &n in &tasks {
        for &method in &methods {
            if lines.iter().any(|l| l.task == n && l.method == method) {
                continue;
            }
            let load = load_average();
            let cpu = process_cpu_s();
            let mut line = match method {
                "cem" => pool.install(|| cem_line(cli, n, reward, &cem, budget, load))?,
                _ => pool.install(|| planner_line(cli, n, budget, load))?,
            };
            line.cpu_s = cpu.zip(process_cpu_s()).map(|(a, b)| b - a);
            append_json_line(&cli.out, &line)
                .map_err(|e| format!("writing {}: {e}", cli.out.display()))?;
            eprintln!(
                "task {n} ({}) {method}: {} in {:.2} s (CPU {:.2} s), {} calls, {} physics steps, progress {:.2} (load {:.1})",
                line.name,
                if line.solved { "solved" } else { "NOT solved" },
                line.elapsed_s,
                line.cpu_s.unwrap_or(f64::NAN),
                line.calls,
                line.physics_steps.unwrap_or(0),
                line.progress,
                load.unwrap_or(f64::NAN)
            );
            lines.push(line);
        }
    }
    lines.sort_by_key(|l| l.task);
    print_table(&lines, &methods, cli.budget);
    Ok(())
}

/// The CEM-MPC settings: the password-locomotion defaults with `--seed` and `--cem-config`
/// applied.
fn cem_settings(cli: &Cli) -> Result<CemSettings, String> {
    let settings = mpc::default_settings(cli.seed);
    match &cli.cem_config {
        Some(text) => settings.patched(text),
        None => Ok(settings),
    }
}

/// The CEM-MPC baseline on task `n`, on the plain simulator; its solution is checked by
/// replaying it on the instrumented one.
fn cem_line(
    cli: &Cli,
    n: usize,
    reward: mpc::PwReward,
    settings: &CemSettings,
    budget: Budget,
    load: Option<f64>,
) -> Result<Line, String> {
    let plain = password_locomotion::task(n);
    let r = mpc::solve(&plain, reward, settings, &budget).map_err(|e| e.to_string())?;
    let domain = PasswordDomain::new(n);
    let theta = mpc::theta(&plain, &r.mpc.actions);
    let outcome = domain.observe(&theta).outcome;
    if r.mpc.solved && !outcome.solved() {
        return Err(format!(
            "task {n}: the CEM-MPC's solution does not reach the target when replayed"
        ));
    }
    Ok(Line {
        method: "cem".into(),
        task: n,
        name: plain.name.clone(),
        password: plain.password.clone(),
        solved: r.mpc.solved,
        stop: format!("{:?}", r.mpc.stop),
        elapsed_s: r.mpc.elapsed_s,
        cpu_s: None,
        physics_steps: Some(r.physics_steps),
        calls: r.mpc.calls,
        runs_worth: Some(r.physics_steps as f64 / plain.horizon as f64),
        cem_reward: Some(cli.cem_reward.clone()),
        progress: r.mpc.progress,
        progress_series: r
            .mpc
            .progress_series
            .iter()
            .map(|s| (s.elapsed_s, s.progress))
            .collect(),
        nodes: r.mpc.episodes as usize,
        failed: r.mpc.failures as usize,
        goal_when_closed: false,
        presses: outcome.press_order(),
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
        let wanted = methods.contains(&line.method.as_str()) && tasks.contains(&line.task);
        let seen = lines
            .iter()
            .any(|x| x.task == line.task && x.method == line.method);
        if wanted && !seen {
            lines.push(line);
        }
    }
    Ok(lines)
}

/// The tree planner on task `n`.
fn planner_line(cli: &Cli, n: usize, budget: Budget, load: Option<f64>) -> Result<Line, String> {
    let domain = PasswordDomain::new(n).with_options(GrowOptions {
        goal_when_closed: !cli.goal_only_when_open,
        ..GrowOptions::default()
    });
    let mut solve = SolveSettings::default();
    if let Some(c) = cli.solve_calls {
        solve.calls = c;
    }
    let settings = PlanSettings {
        seed: cli.seed,
        budget,
        solve,
        choose: ChooseSettings {
            max_attempts: cli.max_attempts,
        },
    };
    let mut bar = PlanProgress::new(cli.budget, cli.quiet);
    let result = plan(&domain, &settings, |u: &Update<'_, PasswordEvent>| {
        bar.observe(u)
    })
    .map_err(|e| e.to_string())?;
    bar.finish();
    let (_, _, failed) = result.tree.census();
    Ok(Line {
        method: "pylic".into(),
        task: n,
        name: domain.task().name.clone(),
        password: domain.task().password.clone(),
        solved: result.solved(),
        stop: match &result.stop {
            PlanStop::Budget(e) => format!("budget ({e:?})"),
            other => format!("{other:?}"),
        },
        elapsed_s: result.elapsed_s,
        cpu_s: None,
        physics_steps: Some(domain.physics_steps()),
        calls: result.calls,
        runs_worth: None,
        cem_reward: None,
        progress: result.best_progress(),
        progress_series: result
            .progress
            .iter()
            .map(|s| (s.elapsed_s, s.progress))
            .collect(),
        nodes: result.tree.len(),
        failed,
        goal_when_closed: !cli.goal_only_when_open,
        presses: domain.observe(result.theta()).outcome.press_order(),
        budget_s: cli.budget,
        seed: cli.seed,
        threads: result.threads,
        load,
    })
}

/// The process's CPU time so far (user and system, every thread), in seconds, from
/// `/proc/self/stat` (fields 14 and 15, in Linux's fixed USER_HZ of 100 ticks a second);
/// `None` where it cannot be read.
fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The command name (field 2) is in parentheses and may hold spaces: count after it.
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

/// Digits joined by dashes, e.g. `2-0`.
fn dashed(v: &[usize]) -> String {
    let s: Vec<String> = v.iter().map(usize::to_string).collect();
    s.join("-")
}

fn print_table(lines: &[Line], methods: &[&str], budget: f64) {
    println!(
        "| task | password | method | solved | time to solve (s) | wall (s) | CPU (s) | simulator calls | runs' worth | physics steps | nodes | failed | presses | progress |"
    );
    println!(
        "|-----:|:---------|:-------|:------:|------------------:|---------:|--------:|----------------:|------------:|--------------:|------:|-------:|:--------|---------:|"
    );
    for l in lines {
        println!(
            "| {} | {} | {} | {} | {} | {:.2} | {} | {} | {} | {} | {} | {} | {} | {:.2} |",
            l.task,
            dashed(&l.password),
            l.method,
            if l.solved { "yes" } else { "no" },
            if l.solved {
                format!("{:.2}", l.elapsed_s)
            } else {
                format!("> {budget:.0}")
            },
            l.elapsed_s,
            l.cpu_s.map_or("-".to_string(), |c| format!("{c:.2}")),
            l.calls,
            l.runs_worth
                .map_or(l.calls.to_string(), |w| format!("{w:.0}")),
            l.physics_steps.map_or("-".to_string(), |s| s.to_string()),
            l.nodes,
            l.failed,
            dashed(&l.presses),
            l.progress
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
        let worth = sorted(&|l| l.runs_worth.unwrap_or(l.calls as f64));
        let mut progress: Vec<f64> = of.iter().map(|l| l.progress).collect();
        progress.sort_by(f64::total_cmp);
        println!(
            "{m}: solved {}/{} within {budget:.0} s each; to solve: time median {:.2} s, max {:.2} s; simulator calls median {:.0}, max {:.0}; runs' worth median {:.0}; final progress median {:.2}",
            solved.len(),
            of.len(),
            median(&times),
            times.last().copied().unwrap_or(f64::NAN),
            median(&calls),
            calls.last().copied().unwrap_or(f64::NAN),
            median(&worth),
            median(&progress),
        );
    }
}
