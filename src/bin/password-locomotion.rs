//! `password-locomotion`: the Pylic planner on password locomotion (Section 4.2 of the paper,
//! on a 3-D four-legged robot in rapier3d, driven by joint torques).
//!
//! ```text
//! cargo run --release --bin password-locomotion -- --task 8
//! cargo run --release --bin password-locomotion -- --password 2,0 --svg pw20.svg --json pw20.json
//! ```
//!
//! Exit status: 0 when the target was reached; 2 when the budget ran out first; 3 when the
//! search stopped otherwise without reaching it (or the `--theta` given does not reach it); 1
//! on errors (bad arguments, an unwritable output file).
//!
//! The run is reproducible: the same `--seed` and `--threads` give the same search as long as
//! the budget does not cut it short (a wall-time budget stops wherever the clock says;
//! `--max-calls` does not depend on the machine).

use clap::Parser;
use password_locomotion_traced::{TASK_COUNT, Task, all_passwords};
use pylic::plan::{Domain, PlanResult, PlanStop, Update};
use pylic::solve::Budget;
use pylic_cases::cli::{plan_summary, thread_pool};
use pylic_cases::output::{write_atomic, write_json};
use pylic_cases::password_locomotion::{
    ChooseSettings, GrowOptions, PasswordDomain, PasswordEvent, PlanSettings, SolveSettings,
    VariantArgs, plan, svg,
};
use pylic_cases::progress::PlanProgress;
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Solve a password-locomotion task with the Pylic tree planner: walk a four-legged robot over
/// the buttons in some order until the walls around the target open, then into the target. The planner is
/// not told the password; each event is found by CMA-ES through the instrumented simulator.
#[derive(Parser, Debug)]
#[command(
    name = "password-locomotion",
    version,
    about,
    long_about = None,
    after_help = "Tasks 1-3 are the passwords 0, 1, 2; tasks 4-9 the two-button ones 0-1, 0-2, 1-0, 1-2, 2-0, 2-1; tasks 10-15 the three-button ones 0-1-2 ... 2-1-0.\nExit status: 0 when the target was reached, 2 when the budget ran out first, 3 when the search stopped otherwise without reaching it (or --theta does not reach it), 1 on errors."
)]
struct Cli {
    /// Task number, 1 to 15 (every password of distinct buttons, shortest first).
    #[arg(long, conflicts_with = "password")]
    task: Option<usize>,
    /// The password instead of a task number: distinct buttons 0 to 2, comma-separated, e.g. 2,0.
    #[arg(long, value_delimiter = ',')]
    password: Option<Vec<usize>>,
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
    /// GROW's window: steps after the parent's press in which the next press must happen.
    #[arg(long, default_value_t = GrowOptions::default().window)]
    window: usize,
    /// Most SOLVE calls per node: once no node is unexplored, failed ones are tried again up to
    /// this many times in all (1: the paper's depth-first CHOOSE, which never retries).
    #[arg(long, default_value_t = ChooseSettings::default().max_attempts)]
    max_attempts: usize,
    #[command(flatten)]
    variants: VariantArgs,
    /// Override SOLVE's settings with a JSON object over its defaults, e.g.
    /// '{"stages": [], "patience": null}' (the SOLVE before stages and stagnation stops).
    #[arg(long)]
    solve_config: Option<String>,
    /// Write the planner result (tree, record D, progress over time, solution) as JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Draw the buttons (numbered), the walls, the target, the torso's path and the robot's
    /// poses, seen from above, as SVG here.
    #[arg(long)]
    svg: Option<PathBuf>,
    /// Do not plan: simulate these actions (comma-separated theta, a translation u, v in
    /// [-1, 1] per segment, 48 in all) and report and draw them.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    theta: Option<Vec<f64>>,
    /// No progress bar and no summary (errors are still printed).
    #[arg(long, short)]
    quiet: bool,
}

/// What `--json` writes: the run's inputs and the planner result.
#[derive(Serialize)]
struct Report<'a> {
    task: Option<usize>,
    name: &'a str,
    password: &'a [usize],
    settings: &'a PlanSettings,
    grow: &'a GrowOptions,
    result: &'a PlanResult<PasswordEvent>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("password-locomotion: {e}");
            ExitCode::from(1)
        }
    }
}

/// The task the command line names, and its number when it is a built-in one.
fn chosen_task(cli: &Cli) -> Result<(Option<usize>, Task), String> {
    if let Some(password) = &cli.password {
        let mut distinct = password.clone();
        distinct.sort_unstable();
        distinct.dedup();
        if distinct.len() != password.len() {
            return Err(format!(
                "--password: the buttons must be distinct, got {password:?}"
            ));
        }
        if password.len() > 3 {
            return Err(format!(
                "--password: at most 3 buttons, got {}",
                password.len()
            ));
        }
        let task = Task::with_password(password).map_err(|e| format!("--password: {e}"))?;
        let n = all_passwords()
            .iter()
            .position(|p| p == password)
            .map(|k| k + 1);
        return Ok((n, task));
    }
    let n = cli.task.unwrap_or(1);
    if !(1..=TASK_COUNT).contains(&n) {
        return Err(format!("--task must be 1 to {TASK_COUNT}, got {n}"));
    }
    Ok((Some(n), password_locomotion_traced::task(n)))
}

fn run(cli: &Cli) -> Result<ExitCode, String> {
    let (number, task) = chosen_task(cli)?;
    if !(cli.budget.is_finite() && cli.budget >= 0.0) {
        return Err(format!(
            "--budget must be a non-negative number of seconds, got {}",
            cli.budget
        ));
    }
    if cli.max_attempts == 0 {
        return Err("--max-attempts must be at least 1".into());
    }
    if cli.window == 0 {
        return Err("--window must be at least 1 step".into());
    }
    let domain = PasswordDomain::for_task(task).with_options(cli.variants.grow_options(cli.window));
    domain.validate().map_err(|e| e.to_string())?;
    let title = match number {
        Some(n) => format!("task {n} ({})", domain.task().name),
        None => domain.task().name.clone(),
    };
    if let Some(theta) = &cli.theta {
        return replay(cli, &domain, theta, &title);
    }
    let mut budget = Budget::time(Duration::from_secs_f64(cli.budget));
    if let Some(n) = cli.max_calls {
        budget = budget.with_calls(n);
    }
    let settings = PlanSettings {
        seed: cli.seed,
        budget,
        solve: match &cli.solve_config {
            Some(text) => {
                SolveSettings::from_json(text).map_err(|e| format!("--solve-config: {e}"))?
            }
            None => SolveSettings::default(),
        },
        choose: cli.variants.choose(cli.max_attempts),
    };
    let pool = thread_pool(cli.threads)?;

    let mut bar = PlanProgress::new(cli.budget, cli.quiet);
    let result = pool
        .install(|| {
            plan(&domain, &settings, |u: &Update<'_, PasswordEvent>| {
                pylic::plan::Observer::observe(&mut bar, u)
            })
        })
        .map_err(|e| e.to_string())?;
    bar.finish();

    if let Some(path) = &cli.json {
        let report = Report {
            task: number,
            name: &domain.task().name,
            password: &domain.task().password,
            settings: &settings,
            grow: domain.options(),
            result: &result,
        };
        write_json(path, &report).map_err(|e| format!("writing {}: {e}", path.display()))?;
    }
    if let Some(path) = &cli.svg {
        let doc = svg::render(&domain, result.theta(), &title)?;
        write_atomic(path, doc.as_bytes())
            .map_err(|e| format!("writing {}: {e}", path.display()))?;
    }
    if !cli.quiet {
        summary(&title, &domain, &result);
    }
    Ok(match result.stop {
        PlanStop::Solved => ExitCode::SUCCESS,
        PlanStop::Budget(_) => ExitCode::from(2),
        _ => ExitCode::from(3),
    })
}

/// `--theta`: simulates the given actions, prints what happened and draws it.
fn replay(
    cli: &Cli,
    domain: &PasswordDomain,
    theta: &[f64],
    title: &str,
) -> Result<ExitCode, String> {
    let len = domain.task().theta_len();
    check_theta(theta, len)?;
    if let Some(path) = &cli.svg {
        let doc = svg::render(domain, theta, title)?;
        write_atomic(path, doc.as_bytes())
            .map_err(|e| format!("writing {}: {e}", path.display()))?;
    }
    let goal = domain.robustness(&PasswordEvent::GOAL, theta);
    if !cli.quiet {
        println!("goal robustness {goal:.4}");
        presses(domain, theta);
    }
    Ok(if goal > 0.0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    })
}

/// Checks a `--theta`: `len` numbers, every one finite and in `[-1, 1]`.
fn check_theta(theta: &[f64], len: usize) -> Result<(), String> {
    if theta.len() != len {
        return Err(format!(
            "--theta: needs {len} numbers (a translation u, v per segment), got {}",
            theta.len()
        ));
    }
    if let Some((k, x)) = theta
        .iter()
        .enumerate()
        .find(|(_, x)| !(x.is_finite() && (-1.0..=1.0).contains(*x)))
    {
        return Err(format!(
            "--theta: number {} (segment {}, leg {}) is {x}; every stride is a finite number in [-1, 1]",
            k + 1,
            k / 4,
            k % 4
        ));
    }
    Ok(())
}

fn summary(title: &str, domain: &PasswordDomain, result: &PlanResult<PasswordEvent>) {
    println!("{}", plan_summary(title, result));
    let events = match &result.solution {
        Some(s) => &s.events,
        None => &result.best.events,
    };
    for (k, e) in events.iter().enumerate() {
        println!("  {}. {e}", k + 1);
    }
    presses(domain, result.theta());
}

/// Prints the presses, the opening of the walls and the arrival under `theta`.
fn presses(domain: &PasswordDomain, theta: &[f64]) {
    let o = domain.observe(theta);
    let order: Vec<String> = o.presses.iter().map(|(s, b)| format!("{b}@{s}")).collect();
    println!(
        "presses (button@step): {}",
        if order.is_empty() {
            "none".to_string()
        } else {
            order.join(" > ")
        }
    );
    match o.opened_at {
        Some(t) => println!("walls opened at step {t}"),
        None => println!("walls stayed closed"),
    }
    match o.outcome.reached_at {
        Some(t) => println!("target reached at step {t}"),
        None => println!(
            "target not reached (closest {:.3} m from its centre)",
            o.outcome.closest_to_target
        ),
    }
}
