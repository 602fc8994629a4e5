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
//! The rows (task x planner seed x budget x method) run through the shared sweep harness
//! (`pylic_cases::sweep`: `--list`, `--shard K/N`, resuming, one file per shard, `--table`):
//! one JSON line per row as soon as it is done, with the final progress (correct password
//! prefix over `len + 1`, 1 at the target), the progress over time (`progress_series`,
//! `[[seconds, progress], ...]`), wall and CPU time, the load at the start and end of the row
//! and the host. Then a table (per row: solved, time to solve, simulator calls, nodes, the
//! presses of the result) and the harness's summary per method. A planner call is one
//! `simulate` run (a press event's run stops at the end of its window, so "runs' worth", the
//! physics steps over the 800 of an episode, is the figure that compares). Simulated steps (`sim_steps`) count every physics step any simulator ran for
//! the row: for the planner, every run the domain made (SOLVE, GROW, progress); for the
//! CEM-MPC, every re-simulated prefix and candidate.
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

use clap::Parser;
use pylic::plan::{Observer, Update};
use pylic_cases::cem_mpc::CemSettings;
use pylic_cases::password_locomotion::{
    ChooseSettings, GrowOptions, PasswordDomain, PasswordEvent, PlanSettings, SolveSettings, mpc,
    plan,
};
use pylic_cases::progress::PlanProgress;
use pylic_cases::sweep::{self, BenchLine, Found, Method, Outcome, Record, Row, Sweep, SweepArgs};
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::process::ExitCode;

/// Run the password-locomotion planner on the tasks and print a table.
#[derive(Parser, Debug)]
#[command(name = "password-locomotion-bench", version, about, long_about = None)]
struct Cli {
    /// Tasks to run (comma-separated, 1 to 15; default: all). Methods: `pylic` (the tree
    /// planner) and `cem` (the CEM-MPC baseline, given the password).
    #[arg(long, value_delimiter = ',')]
    tasks: Vec<usize>,
    /// Simulator calls one SOLVE call may spend (default: the planner's).
    #[arg(long)]
    solve_calls: Option<u64>,
    /// Override SOLVE's settings with a JSON object over its defaults, e.g.
    /// '{"stages": [], "patience": null}' (the SOLVE before stages and stagnation stops).
    #[arg(long)]
    solve_config: Option<String>,
    /// The named GROW variant goal-only-when-open: offer the goal only once the trace shows the
    /// walls open (the paper's GROW, the default, offers it after every press).
    #[arg(long)]
    goal_only_when_open: bool,
    /// Most SOLVE calls per node (1: the paper's depth-first CHOOSE, which never retries).
    #[arg(long, default_value_t = ChooseSettings::default().max_attempts)]
    max_attempts: usize,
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
    #[command(flatten)]
    sweep: SweepArgs,
}

/// The methods this binary knows.
const METHODS: [&str; 2] = ["pylic", "cem"];

/// One task's outcome for one method: the method's part of a results line.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Line {
    /// Task name.
    name: String,
    /// The password.
    password: Vec<usize>,
    /// Solved (the target reached within the budget), stop, time, calls (CEM-MPC: candidates
    /// evaluated and decisions executed, each a partial run from the start), progress (correct
    /// password prefix over `len + 1`, 1 at the target) and its series.
    #[serde(flatten)]
    found: Found,
    /// Whole simulator runs' worth of physics steps (CEM-MPC only: every re-simulated prefix
    /// included, over the 800 steps of a run).
    #[serde(default)]
    runs_worth: Option<f64>,
    /// The CEM-MPC's reward (`waypoints` or `dense`; CEM-MPC only).
    #[serde(default)]
    cem_reward: Option<String>,
    /// Search-tree nodes (CEM-MPC: episodes).
    nodes: usize,
    /// Failed SOLVE calls (CEM-MPC: candidates whose evaluation failed).
    failed: usize,
    /// Whether GROW offered the goal after every press (the paper's rule).
    #[serde(default)]
    goal_when_closed: bool,
    /// Buttons pressed under the result's theta, in order.
    presses: Vec<usize>,
}

impl BenchLine for Line {
    fn found(&self) -> &Found {
        &self.found
    }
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
    cem_settings(cli, 0)?;
    let reward = match cli.cem_reward.as_str() {
        "shaped" => mpc::PwReward::Shaped,
        "sparse" => mpc::PwReward::Sparse,
        other => {
            return Err(format!(
                "unknown --cem-reward {other:?}; rewards are shaped, sparse"
            ));
        }
    };
    let plan0 = plan_settings(cli, 0, pylic::solve::Budget::UNLIMITED)?;
    let methods = sweep::chosen_methods(&cli.sweep, &METHODS)?
        .into_iter()
        .map(|name| match name {
            "cem" => Method {
                name,
                settings: json!({"cem": cem_settings(cli, 0).ok(), "reward": cli.cem_reward}),
                run: Box::new(move |row: &Row, _| cem_line(cli, row, reward)),
            },
            _ => Method {
                name,
                settings: json!({"plan": plan0,
                                 "goal_when_closed": !cli.goal_only_when_open}),
                run: Box::new(move |row: &Row, quiet| planner_line(cli, row, quiet)),
            },
        })
        .collect();
    let sweep = Sweep {
        name: "password-locomotion-bench",
        default_out: "results/password_locomotion_bench.jsonl",
        tasks: tasks.iter().map(|&n| n as u64).collect(),
        methods,
    };
    sweep::run(&cli.sweep, sweep, &print_table)
}

/// The CEM-MPC settings: the password-locomotion defaults with `seed` and `--cem-config`
/// applied.
fn cem_settings(cli: &Cli, seed: u64) -> Result<CemSettings, String> {
    let settings = mpc::default_settings(seed);
    match &cli.cem_config {
        Some(text) => settings.patched(text),
        None => Ok(settings),
    }
}

/// The CEM-MPC baseline on the row's task, on the plain simulator; its solution is checked by
/// replaying it on the instrumented one.
fn cem_line(cli: &Cli, row: &Row, reward: mpc::PwReward) -> Result<Outcome<Line>, String> {
    let n = row.task as usize;
    let settings = cem_settings(cli, row.seed)?;
    let plain = password_locomotion::task(n);
    let r =
        mpc::solve(&plain, reward, &settings, &row.budget.budget()).map_err(|e| e.to_string())?;
    let domain = PasswordDomain::new(n);
    let theta = mpc::theta(&plain, &r.mpc.actions);
    let outcome = domain.observe(&theta).outcome;
    if r.mpc.solved && !outcome.solved() {
        return Err(format!(
            "task {n}: the CEM-MPC's solution does not reach the target when replayed"
        ));
    }
    Ok(Outcome {
        line: Line {
            name: plain.name.clone(),
            password: plain.password.clone(),
            found: Found::of_mpc(&r.mpc),
            runs_worth: Some(r.physics_steps as f64 / plain.horizon as f64),
            cem_reward: Some(cli.cem_reward.clone()),
            nodes: r.mpc.episodes as usize,
            failed: r.mpc.failures as usize,
            goal_when_closed: false,
            presses: outcome.press_order(),
        },
        sim_steps: Some(r.physics_steps),
        threads: rayon::current_num_threads(),
    })
}

/// The planner's settings for `seed` and `budget`.
fn plan_settings(
    cli: &Cli,
    seed: u64,
    budget: pylic::solve::Budget,
) -> Result<PlanSettings, String> {
    let mut solve = match &cli.solve_config {
        Some(text) => SolveSettings::from_json(text).map_err(|e| format!("--solve-config: {e}"))?,
        None => SolveSettings::default(),
    };
    if let Some(c) = cli.solve_calls {
        solve.calls = c;
    }
    Ok(PlanSettings {
        seed,
        budget,
        solve,
        choose: ChooseSettings {
            max_attempts: cli.max_attempts,
        },
    })
}

/// The tree planner on the row's task.
fn planner_line(cli: &Cli, row: &Row, quiet: bool) -> Result<Outcome<Line>, String> {
    let domain = PasswordDomain::new(row.task as usize).with_options(GrowOptions {
        goal_when_closed: !cli.goal_only_when_open,
        ..GrowOptions::default()
    });
    let settings = plan_settings(cli, row.seed, row.budget.budget())?;
    let mut bar = PlanProgress::new(row.budget.seconds, quiet);
    let result = plan(&domain, &settings, |u: &Update<'_, PasswordEvent>| {
        bar.observe(u)
    })
    .map_err(|e| e.to_string())?;
    bar.finish();
    let (_, _, failed) = result.tree.census();
    // A press's robustness runs only to the end of its window, so a call is a partial run:
    // the runs' worth is the physics steps over the horizon, as for the CEM-MPC.
    let steps = domain.physics_steps();
    let runs_worth = steps as f64 / domain.task().horizon as f64;
    Ok(Outcome {
        line: Line {
            name: domain.task().name.clone(),
            password: domain.task().password.clone(),
            found: Found::of_plan(&result),
            runs_worth: Some(runs_worth),
            cem_reward: None,
            nodes: result.tree.len(),
            failed,
            goal_when_closed: !cli.goal_only_when_open,
            presses: domain.observe(result.theta()).outcome.press_order(),
        },
        sim_steps: Some(steps),
        threads: result.threads,
    })
}

/// Digits joined by dashes, e.g. `2-0`.
fn dashed(v: &[usize]) -> String {
    let s: Vec<String> = v.iter().map(usize::to_string).collect();
    s.join("-")
}

fn print_table(records: &[Record<Line>]) {
    sweep::summary::print_header(&[
        ("task", '>'),
        ("password", '<'),
        ("method", '<'),
        ("seed", '>'),
        ("solved", '^'),
        ("time to solve (s)", '>'),
        ("simulator calls", '>'),
        ("runs' worth", '>'),
        ("nodes", '>'),
        ("failed", '>'),
        ("presses", '<'),
        ("progress", '>'),
        ("wall (s)", '>'),
        ("cpu (s)", '>'),
    ]);
    for r in records {
        let l = &r.line;
        let (solved, time) = l.found.cells(r.budget_s, 2);
        println!(
            "| {} | {} | {} | {} | {solved} | {time} | {} | {} | {} | {} | {} | {:.2} | {:.2} | {:.2} |",
            r.task,
            dashed(&l.password),
            r.method,
            r.seed,
            l.found.calls,
            l.runs_worth
                .map_or(l.found.calls.to_string(), |w| format!("{w:.0}")),
            l.nodes,
            l.failed,
            dashed(&l.presses),
            l.found.progress,
            r.wall_s,
            r.cpu_s,
        );
    }
}
