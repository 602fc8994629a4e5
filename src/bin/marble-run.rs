//! `marble-run`: the Pylic planner on a marble run (Section 4.3 of the paper).
//!
//! ```text
//! cargo run --release --bin marble-run -- --task 5
//! cargo run --release --bin marble-run -- --task 7 --method pylic-guided --svg run7.svg
//! cargo run --release --bin marble-run -- --task 7 --budget 120 --svg run7.svg --json run7.json
//! cargo run --release --bin marble-run -- --task 4 --goal 'if_or(filter(input, id == "box_hit" && b == 2))'
//! ```
//!
//! Exit status: 0 when the goal was reached; 2 when the budget ran out first; 3 when the search
//! stopped otherwise without reaching the goal (or the `--theta` given does not reach it); 1 on
//! errors (bad arguments, an invalid goal predicate, an unwritable output file).
//!
//! The default method is the paper's Pylic (GROW's plain "hit box j" events); `pylic-guided`
//! gives each event a deadline (`--slack`).
//!
//! The run is reproducible: the same `--seed` gives the same search as long as the budget does
//! not cut it short (a wall-time budget stops wherever the clock says; `--max-calls` does not
//! depend on the machine).

use clap::Parser;
use pylic::plan::{Domain, PlanResult, PlanStop, Update};
use pylic::predicate::{Functions, Predicate};
use pylic::solve::Budget;
use pylic_cases::cli::{plan_summary, thread_pool};
use pylic_cases::marble_run::{MarbleRun, PlanSettings, RunEvent, plan, svg};
use pylic_cases::output_paths::{self, Output};
use pylic_cases::progress::PlanProgress;
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Solve a marble run with the Pylic tree planner: place platforms so that the marble hits
/// every box, one box at a time, row by row, each platform found by CMA-ES through the
/// instrumented simulator.
#[derive(Parser, Debug)]
#[command(
    name = "marble-run",
    version,
    about,
    long_about = None,
    after_help = "Exit status: 0 when the goal was reached, 2 when the budget ran out first, 3 when the search stopped otherwise without reaching the goal (or --theta does not reach it), 1 on errors."
)]
struct Cli {
    /// Task number, 1 to 7 (rising difficulty; see sims/marble_run/README.md).
    #[arg(long, default_value_t = 1)]
    task: usize,
    /// Planner seed (every SOLVE call gets a seed derived from it).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Wall-time budget in seconds.
    #[arg(long, default_value_t = 60.0)]
    budget: f64,
    /// Simulator-call budget (default: unlimited; the time budget still applies).
    #[arg(long)]
    max_calls: Option<u64>,
    /// Worker threads for CMA-ES's population (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
    /// Write the planner result (tree, record D, progress over time, solution) as JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Draw the boxes, the platforms and the marble's path of the result as SVG here.
    #[arg(long)]
    svg: Option<PathBuf>,
    /// Goal as a trace predicate in text form, instead of "every box hit", e.g.
    /// 'if_or(filter(input, id == "box_hit" && b == 2))'.
    #[arg(long)]
    goal: Option<String>,
    /// Do not plan: simulate these platforms (comma-separated theta, 4 numbers per platform,
    /// one platform per box plus one) and report and draw them.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    theta: Option<Vec<f64>>,
    /// Planner method: `pylic` (the paper's GROW: plain "hit box j" events) or `pylic-guided`
    /// (each event gets a deadline: the next box must be hit within `--slack` times its even
    /// share of the steps left).
    #[arg(long, default_value = "pylic")]
    method: String,
    /// `pylic-guided`'s deadline slack.
    #[arg(long, default_value_t = pylic_cases::marble_run::GUIDED_SLACK)]
    slack: f64,
    /// No progress bar and no summary (errors are still printed).
    #[arg(long, short)]
    quiet: bool,
}

/// What `--json` writes: the run's inputs and the planner result.
#[derive(Serialize)]
struct Report<'a> {
    task: usize,
    name: &'a str,
    method: &'a str,
    /// GROW's deadline slack (`None`: the paper's GROW).
    slack: Option<f64>,
    goal: String,
    settings: &'a PlanSettings,
    result: &'a PlanResult<RunEvent>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("marble-run: {e}");
            ExitCode::from(1)
        }
    }
}

fn run(cli: &Cli) -> Result<ExitCode, String> {
    if !(1..=marble_run::TASK_COUNT).contains(&cli.task) {
        return Err(format!(
            "--task must be 1 to {}, got {}",
            marble_run::TASK_COUNT,
            cli.task
        ));
    }
    if !(cli.budget.is_finite() && cli.budget >= 0.0) {
        return Err(format!(
            "--budget must be a finite, non-negative number of seconds, got {}",
            cli.budget
        ));
    }
    if !(cli.slack.is_finite() && cli.slack > 0.0) {
        return Err(format!("--slack must be positive, got {}", cli.slack));
    }
    let slack = match cli.method.as_str() {
        "pylic" => None,
        "pylic-guided" => Some(cli.slack),
        other => {
            return Err(format!(
                "unknown --method {other:?}; methods are pylic, pylic-guided"
            ));
        }
    };
    let mut domain = MarbleRun::new(cli.task).with_slack(slack);
    if let Some(text) = &cli.goal {
        let goal = Predicate::parse(text, &Functions::new()).map_err(|e| format!("--goal: {e}"))?;
        domain = domain.with_goal(goal).map_err(|e| format!("--goal: {e}"))?;
    }
    domain.validate().map_err(|e| e.to_string())?;
    if let Some(theta) = &cli.theta {
        if cli.json.is_some() {
            return Err(
                "--json is written by a planner run; with --theta (a replay) only --svg is \
                        drawn: drop one of them"
                    .into(),
            );
        }
        check_theta(cli.task, &domain, theta)?;
        output_paths::prepare_all(&[("--svg", cli.svg.as_deref())])?;
        return replay(cli, &domain, theta);
    }
    let mut budget = Budget::time(Duration::from_secs_f64(cli.budget));
    if let Some(n) = cli.max_calls {
        budget = budget.with_calls(n);
    }
    let settings = PlanSettings {
        seed: cli.seed,
        budget,
        ..PlanSettings::default()
    };
    let pool = thread_pool(cli.threads)?;
    // Before planning: an unwritable output must not cost the whole budget.
    output_paths::prepare_all(&[
        ("--json", cli.json.as_deref()),
        ("--svg", cli.svg.as_deref()),
    ])?;

    let mut bar = PlanProgress::new(cli.budget, cli.quiet);
    let result = pool
        .install(|| {
            plan(&domain, &settings, |u: &Update<'_, RunEvent>| {
                pylic::plan::Observer::observe(&mut bar, u)
            })
        })
        .map_err(|e| e.to_string())?;
    bar.finish();

    let name = domain.task().name.clone();
    let mut outputs = Vec::new();
    if let Some(path) = &cli.json {
        let report = Report {
            task: cli.task,
            name: &name,
            method: &cli.method,
            slack: domain.slack(),
            goal: domain.goal_predicate().to_string(),
            settings: &settings,
            result: &result,
        };
        let content = serde_json::to_vec_pretty(&report).map_err(|e| e.to_string());
        outputs.push(Output {
            flag: "--json",
            path,
            content,
        });
    }
    if let Some(path) = &cli.svg {
        let title = format!("task {} ({name})", cli.task);
        let content = svg::render(&domain, result.theta(), &title).map(String::into_bytes);
        outputs.push(Output {
            flag: "--svg",
            path,
            content,
        });
    }
    let written = output_paths::write_all(outputs);
    if !cli.quiet {
        summary(cli, &domain, &result);
    }
    written?;
    Ok(match result.stop {
        PlanStop::Solved => ExitCode::SUCCESS,
        PlanStop::Budget(_) => ExitCode::from(2),
        _ => ExitCode::from(3),
    })
}

/// `--theta`: the task's length, finite numbers, inside the task's bounds (nothing is clamped
/// or replaced).
fn check_theta(task: usize, domain: &MarbleRun, theta: &[f64]) -> Result<(), String> {
    let len = domain.task().theta_len();
    if theta.len() != len {
        return Err(format!(
            "--theta: task {task} needs {len} numbers (4 per platform), got {}",
            theta.len()
        ));
    }
    let bounds = domain.bounds();
    for (i, &v) in theta.iter().enumerate() {
        let (lo, hi) = (bounds.lower()[i], bounds.upper()[i]);
        if !v.is_finite() {
            return Err(format!(
                "--theta: number {} is {v}, not a finite number",
                i + 1
            ));
        }
        if !(lo..=hi).contains(&v) {
            return Err(format!(
                "--theta: number {} (platform {}, coordinate {}) is {v}, outside task {task}'s \
                 bounds [{lo}, {hi}]",
                i + 1,
                i / 4 + 1,
                i % 4 + 1
            ));
        }
    }
    Ok(())
}

/// `--theta`: simulates the given platforms, prints what happened and draws it.
fn replay(cli: &Cli, domain: &MarbleRun, theta: &[f64]) -> Result<ExitCode, String> {
    let mut written = Ok(());
    if let Some(path) = &cli.svg {
        let title = format!("task {} ({})", cli.task, domain.task().name);
        written = output_paths::write_all(vec![Output {
            flag: "--svg",
            path,
            content: svg::render(domain, theta, &title).map(String::into_bytes),
        }]);
    }
    let goal = domain.robustness(&RunEvent::Goal, theta);
    if !cli.quiet {
        println!("goal robustness {goal:.4}");
        hits_and_platforms(domain, theta);
    }
    written?;
    Ok(if goal > 0.0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    })
}

fn summary(cli: &Cli, domain: &MarbleRun, result: &PlanResult<RunEvent>) {
    println!(
        "{}",
        plan_summary(
            &format!("task {} ({})", cli.task, domain.task().name),
            result
        )
    );
    let events = match &result.solution {
        Some(s) => &s.events,
        None => &result.best.events,
    };
    for (k, e) in events.iter().enumerate() {
        println!("  {}. {e}", k + 1);
    }
    hits_and_platforms(domain, result.theta());
}

/// Prints the boxes hit under `theta` and its platforms.
fn hits_and_platforms(domain: &MarbleRun, theta: &[f64]) {
    let boxes = domain.task().boxes.len();
    let o = domain.observe(theta);
    let order: Vec<String> = o.hits.iter().map(|(s, b)| format!("{b}@{s}")).collect();
    println!(
        "boxes hit (box@step): {} ({} of {boxes})",
        order.join(" > "),
        o.hit_count()
    );
    for (k, p) in o.outcome.platforms.iter().enumerate() {
        println!(
            "  platform {k}: ({:.3}, {:.3}) - ({:.3}, {:.3})",
            p[0], p[1], p[2], p[3]
        );
    }
}
