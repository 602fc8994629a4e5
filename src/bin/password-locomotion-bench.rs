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
//! `simulate` run (a press event's run starts from a snapshot after the parent's press and stops
//! at the end of its window, so "runs' worth", the physics steps over the 1200 of an episode, is
//! the figure that compares). Simulated steps (`sim_steps`) count every physics step any simulator ran for
//! the row: for the planner, every run the domain made (SOLVE, GROW, progress); for the
//! CEM-MPC, every candidate and executed segment.
//!
//! The CEM-MPC (`pylic_cases::password_locomotion::mpc`) is given the password as waypoints
//! (its buttons in order, then the target); `--cem-reward shaped` (the default, the paper's:
//! rewarded as the robot moves towards and traverses the waypoints) rewards each waypoint
//! reached plus minus the distance still to go along the waypoints at every step,
//! `--cem-reward sparse` (a named variant) the waypoints alone. A CEM-MPC call is one
//! candidate evaluated: its
//! at most `H` segments simulated from a clone of the committed state, so it is a partial run; the table's "runs' worth" (physics
//! steps simulated over the 1200 of a run) is the figure that compares with the planner's calls.
//!
//! SAC (`--methods sac`, `pylic_cases::password_locomotion::sac`) trains **one policy for all
//! the sweep's tasks** (multitask, a random password per training episode, the paper's shaped
//! reward), so its rows share one training run per planner seed and budget: the run gets the
//! per-task budget times the number of tasks (`--budget 60` over 15 tasks: 900 s of training;
//! `--calls N`: N training segments per task), the deterministic policy is judged on every
//! task at the start and every 500 training segments, and each task's row reports that task:
//! solved when an evaluation reached its target, `elapsed_s` the training time of that first
//! evaluation (so it can exceed the per-task budget: it is time of the shared run), `calls`
//! the training segments (environment steps) made by then, its progress over training time,
//! its share of the run's physics steps (`sim_steps`: the run's over the number of tasks) and
//! the whole run's figures (`sac_run_*`: wall and CPU time, segments, updates, episodes,
//! physics steps). The harness's `wall_s` and `cpu_s` of the first SAC row hold the whole
//! training run and those of the others next to nothing; the shared run is made once per
//! process (a resumed or sharded sweep trains it again in each process, identical only when
//! it stops on `--calls`). SAC is sequential, as SB3's: its rows say `threads: 1`.

use clap::Parser;
use pylic::plan::{Observer, Update};
use pylic_cases::cem_mpc::CemSettings;
use pylic_cases::password_locomotion::{
    ChooseSettings, GrowOptions, PasswordDomain, PasswordEvent, PlanSettings, SolveSettings,
    VariantArgs, mpc, plan, sac,
};
use pylic_cases::progress::PlanProgress;
use pylic_cases::sac::SacSettings;
use pylic_cases::sweep::{
    self, BenchLine, Found, Method, Outcome, Record, Row, RowBudget, Sweep, SweepArgs,
};
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::collections::HashMap;
use std::process::ExitCode;
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// Run the password-locomotion planner on the tasks and print a table.
#[derive(Parser, Debug)]
#[command(name = "password-locomotion-bench", version, about, long_about = None)]
struct Cli {
    /// Tasks to run (comma-separated, 1 to 15; default: all). Methods: `pylic` (the tree
    /// planner), `cem` (the CEM-MPC baseline, given the password) and `sac` (one SAC policy
    /// trained across these tasks, given the password as waypoints to observe).
    #[arg(long, value_delimiter = ',')]
    tasks: Vec<usize>,
    /// Simulator calls one SOLVE call may spend (default: the planner's).
    #[arg(long)]
    solve_calls: Option<u64>,
    /// Override SOLVE's settings with a JSON object over its defaults, e.g.
    /// '{"stages": [], "patience": null}' (the SOLVE before stages and stagnation stops).
    #[arg(long)]
    solve_config: Option<String>,
    /// GROW's window: steps after the parent's press in which the next press must happen
    /// (default: GROW's own, as `password-locomotion --help` shows it; part of the config
    /// hash only when given).
    #[arg(long)]
    window: Option<usize>,
    /// Most SOLVE calls per node (1: the paper's depth-first CHOOSE, which never retries).
    #[arg(long, default_value_t = ChooseSettings::default().max_attempts)]
    max_attempts: usize,
    #[command(flatten)]
    variants: VariantArgs,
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
    /// Override SAC's settings (SB3's defaults, evaluation every 500 segments) with a JSON
    /// object, e.g. '{"eval_every": 1000}'.
    #[arg(long)]
    sac_config: Option<String>,
    #[command(flatten)]
    sweep: SweepArgs,
}

/// The methods this binary knows.
const METHODS: [&str; 3] = ["pylic", "cem", "sac"];

/// One task's outcome for one method: the method's part of a results line.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Line {
    /// Task name.
    name: String,
    /// The password.
    password: Vec<usize>,
    /// Solved (the target reached within the budget), stop, time, calls (CEM-MPC: candidates
    /// evaluated and decisions executed, each a partial run from the committed state), progress (correct
    /// password prefix over `len + 1`, 1 at the target) and its series.
    #[serde(flatten)]
    found: Found,
    /// Whole simulator runs' worth of physics steps (CEM-MPC only: every candidate and
    /// executed segment, over the 1200 steps of a run).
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
    /// What the result's theta does on the instrumented simulator.
    #[serde(flatten)]
    replay: Replay,
    /// SAC only: this task in the shared multitask training run, and the run's figures.
    #[serde(flatten, default)]
    sac: Option<SacRow>,
}

/// What a row's result does when replayed: its presses, the walls, the target.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Replay {
    /// Buttons pressed under the result's theta, in order.
    presses: Vec<usize>,
    /// The step at which the walls opened (`None`: never; rows written before 2026-12-17 do
    /// not record it).
    #[serde(default)]
    opened_at: Option<usize>,
    /// The first step on the target (`None`: never reached).
    #[serde(default)]
    reached_at: Option<usize>,
    /// The target reached with the walls closed
    /// ([`password_locomotion_traced::Outcome::reached_with_walls_closed`]): a simulator
    /// bug, not a solution; the result scripts do not count such a row (rows written before
    /// 2026-12-17 do not record it).
    #[serde(default)]
    walls_closed_at_goal: bool,
}

impl Replay {
    /// The replay of `outcome`, the result of `row`; warns when the target was reached with
    /// the walls closed.
    fn of(row: &Row, outcome: &password_locomotion_traced::Outcome) -> Replay {
        let walls_closed_at_goal = outcome.reached_with_walls_closed();
        if walls_closed_at_goal {
            eprintln!(
                "warning: task {}: the result reaches the target at step {:?} with the walls closed",
                row.task, outcome.reached_at
            );
        }
        Replay {
            presses: outcome.press_order(),
            opened_at: outcome.opened_at,
            reached_at: outcome.reached_at,
            walls_closed_at_goal,
        }
    }
}

/// A SAC row's own figures: the task's evaluations and the shared run's totals.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct SacRow {
    /// Tasks the run trained on (the sweep's tasks).
    sac_run_tasks: Vec<usize>,
    /// The run's wall-time budget: the per-task budget times the number of tasks, seconds.
    sac_run_budget_s: f64,
    /// Wall seconds the whole run took.
    sac_run_wall_s: f64,
    /// Process CPU seconds the whole run took.
    sac_run_cpu_s: f64,
    /// Training segments (environment steps) of the whole run.
    sac_run_env_steps: u64,
    /// Evaluation segments of the whole run (every task, every evaluation).
    sac_run_eval_steps: u64,
    /// Gradient updates of the whole run.
    sac_run_updates: u64,
    /// Training episodes of the whole run.
    sac_run_episodes: u64,
    /// Physics steps of the whole run, training and evaluation.
    sac_run_physics_steps: u64,
    /// Why the run stopped.
    sac_run_stop: String,
    /// This task's evaluations, `[seconds, training segments, updates, progress, success]`.
    sac_eval_series: Vec<(f64, u64, u64, f64, bool)>,
    /// When a training (exploring) episode first reached this task's target, `[seconds,
    /// training segments]` (not what `solved` judges: that is the deterministic policy's).
    sac_train_solved_at: Option<(f64, u64)>,
}

/// The shared SAC runs of this process, by planner seed and budget key.
type SacRuns = Mutex<HashMap<(u64, String), Arc<SharedRun>>>;

/// One multitask SAC run and what it cost.
struct SharedRun {
    result: sac::PwSacResult,
    tasks: Vec<usize>,
    budget_s: f64,
    wall_s: f64,
    cpu_s: f64,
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
    grow_options(cli)?;
    sac_settings(cli, 0)?;
    let runs: SacRuns = Mutex::new(HashMap::new());
    let (runs, tasks_ref) = (&runs, &tasks);
    let methods = sweep::chosen_methods(&cli.sweep, &METHODS)?
        .into_iter()
        .map(|name| match name {
            "sac" => Method {
                name,
                settings: json!({"sac": sac_settings(cli, 0).ok(), "reward": "shaped",
                                 "tasks": tasks_ref}),
                run: Box::new(move |row: &Row, _| sac_line(cli, row, tasks_ref, runs)),
            },
            "cem" => Method {
                name,
                settings: json!({"cem": cem_settings(cli, 0).ok(), "reward": cli.cem_reward}),
                run: Box::new(move |row: &Row, _| cem_line(cli, row, reward)),
            },
            _ => Method {
                name,
                settings: planner_settings_key(cli, &plan0),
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

/// The planner's part of a row's config hash: its settings and GROW's options (the window
/// only when `--window` is given, so that rows written before it existed keep their keys).
fn planner_settings_key(cli: &Cli, plan: &PlanSettings) -> serde_json::Value {
    let mut key = json!({"plan": plan, "goal_when_closed": !cli.variants.goal_only_when_open});
    if let Some(w) = cli.window {
        key["window"] = json!(w);
    }
    if cli.variants.retry_with_parent {
        key["retry_with_parent"] = json!(true);
    }
    if cli.variants.free_press_segment {
        key["free_press_segment"] = json!(true);
    }
    key
}

/// GROW's options of the planner rows (a window of 0 steps is an error).
fn grow_options(cli: &Cli) -> Result<GrowOptions, String> {
    if cli.window == Some(0) {
        return Err("--window must be at least 1 step".into());
    }
    Ok(cli
        .variants
        .grow_options(cli.window.unwrap_or(GrowOptions::default().window)))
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

/// SAC's settings: the password-locomotion defaults with `seed` and `--sac-config` applied.
fn sac_settings(cli: &Cli, seed: u64) -> Result<SacSettings, String> {
    let settings = sac::default_settings(seed);
    match &cli.sac_config {
        Some(text) => settings.patched(text),
        None => Ok(settings),
    }
}

/// The shared multitask run of the row's seed and budget, trained on first use.
fn shared_run(
    cli: &Cli,
    row: &Row,
    tasks: &[usize],
    runs: &SacRuns,
) -> Result<Arc<SharedRun>, String> {
    let key = (row.seed, row.budget.key());
    let mut runs = runs.lock().map_err(|_| "a SAC run panicked".to_string())?;
    if let Some(r) = runs.get(&key) {
        return Ok(r.clone());
    }
    let n = tasks.len() as f64;
    let budget = RowBudget {
        seconds: row.budget.seconds * n,
        calls: row.budget.calls.map(|c| c * tasks.len() as u64),
    };
    let plain: Vec<_> = tasks
        .iter()
        .map(|&k| password_locomotion::task(k))
        .collect();
    let settings = sac_settings(cli, row.seed)?;
    eprintln!(
        "sac: one multitask run for {} tasks, seed {}, budget {} (the per-task budget {} times {})",
        tasks.len(),
        row.seed,
        budget.key(),
        row.budget.key(),
        tasks.len()
    );
    let (cpu, clock) = (sweep::usage::cpu_seconds(), Instant::now());
    let result = sac::train(&plain, mpc::PwReward::Shaped, &settings, &budget.budget())
        .map_err(|e| e.to_string())?;
    let run = Arc::new(SharedRun {
        result,
        tasks: tasks.to_vec(),
        budget_s: budget.seconds,
        wall_s: clock.elapsed().as_secs_f64(),
        cpu_s: sweep::usage::cpu_seconds() - cpu,
    });
    runs.insert(key, run.clone());
    Ok(run)
}

/// The row's task in the shared multitask SAC run; its best evaluation is checked by
/// replaying it on the instrumented simulator.
fn sac_line(
    cli: &Cli,
    row: &Row,
    tasks: &[usize],
    runs: &SacRuns,
) -> Result<Outcome<Line>, String> {
    let n = row.task as usize;
    let run = shared_run(cli, row, tasks, runs)?;
    let k = run
        .tasks
        .iter()
        .position(|&t| t == n)
        .ok_or_else(|| format!("task {n} is not among the SAC run's tasks"))?;
    let r = &run.result.sac;
    let mine = &r.tasks[k];
    let plain = password_locomotion::task(n);
    let theta = mpc::theta(&plain, &mine.actions);
    let outcome = PasswordDomain::new(n).observe(&theta).outcome;
    if mine.solved_at.is_some() && !outcome.solved() {
        return Err(format!(
            "task {n}: SAC's solving evaluation does not reach the target when replayed"
        ));
    }
    let steps = run.result.physics_steps / run.tasks.len() as u64;
    let found = Found {
        solved: mine.solved_at.is_some(),
        stop: match mine.solved_at {
            Some(_) => "Solved".into(),
            None => format!("{:?}", r.stop),
        },
        elapsed_s: mine.solved_at.map_or(r.elapsed_s, |s| s.elapsed_s),
        calls: mine.solved_at.map_or(r.env_steps, |s| s.env_steps),
        progress: mine.progress,
        progress_series: mine
            .progress_series
            .iter()
            .map(|s| (s.elapsed_s, s.progress))
            .collect(),
        restarts: 0,
    };
    let series = r
        .eval_series
        .iter()
        .filter(|s| s.task == k)
        .map(|s| (s.elapsed_s, s.env_steps, s.updates, s.progress, s.success))
        .collect();
    Ok(Outcome {
        line: Line {
            name: plain.name.clone(),
            password: plain.password.clone(),
            found,
            runs_worth: Some(steps as f64 / plain.horizon as f64),
            cem_reward: None,
            nodes: r.episodes as usize,
            failed: 0,
            goal_when_closed: false,
            replay: Replay::of(row, &outcome),
            sac: Some(SacRow {
                sac_run_tasks: run.tasks.clone(),
                sac_run_budget_s: run.budget_s,
                sac_run_wall_s: run.wall_s,
                sac_run_cpu_s: run.cpu_s,
                sac_run_env_steps: r.env_steps,
                sac_run_eval_steps: r.eval_steps,
                sac_run_updates: r.updates,
                sac_run_episodes: r.episodes,
                sac_run_physics_steps: run.result.physics_steps,
                sac_run_stop: format!("{:?}", r.stop),
                sac_eval_series: series,
                sac_train_solved_at: mine.train_solved_at.map(|s| (s.elapsed_s, s.env_steps)),
            }),
        },
        sim_steps: Some(steps),
        threads: 1,
    })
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
            replay: Replay::of(row, &outcome),
            sac: None,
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
        choose: cli.variants.choose(cli.max_attempts),
    })
}

/// The tree planner on the row's task.
fn planner_line(cli: &Cli, row: &Row, quiet: bool) -> Result<Outcome<Line>, String> {
    let domain = PasswordDomain::new(row.task as usize).with_options(grow_options(cli)?);
    let settings = plan_settings(cli, row.seed, row.budget.budget())?;
    let mut bar = PlanProgress::new(row.budget.seconds, quiet);
    let result = plan(&domain, &settings, |u: &Update<'_, PasswordEvent>| {
        bar.observe(u)
    })
    .map_err(|e| e.to_string())?;
    bar.finish();
    // A press's robustness runs only to the end of its window, so a call is a partial run:
    // the runs' worth is the physics steps over the horizon, as for the CEM-MPC.
    let steps = domain.physics_steps();
    let runs_worth = steps as f64 / domain.task().horizon as f64;
    let outcome = domain.observe(result.theta()).outcome;
    Ok(Outcome {
        line: Line {
            name: domain.task().name.clone(),
            password: domain.task().password.clone(),
            found: Found::of_plan(&result),
            runs_worth: Some(runs_worth),
            cem_reward: None,
            nodes: result.nodes(),
            failed: result.census().2,
            goal_when_closed: !cli.variants.goal_only_when_open,
            replay: Replay::of(row, &outcome),
            sac: None,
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
            dashed(&l.replay.presses),
            l.found.progress,
            r.wall_s,
            r.cpu_s,
        );
    }
}
