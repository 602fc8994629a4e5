//! `marble-maze`: the Pylic planner on a marble maze (Section 4.1 of the paper).
//!
//! ```text
//! cargo run --release --bin marble-maze                       # the default maze
//! cargo run --release --bin marble-maze -- --maze 7 --svg maze7.svg --json maze7.json
//! cargo run --release --bin marble-maze -- --goal 'if_or(filter(input, id == "goal_reached" && t <= 150))'
//! cargo run --release --bin marble-maze -- --method pylic-guided --maze 7
//! ```
//!
//! The default method is the paper's Pylic (no route knowledge); `pylic-guided` knows the
//! corridor route (see `PlanConfig::guided`).
//!
//! Exit status: 0 when the goal was reached; 2 when the time budget ran out first; 3 when the
//! search tree was exhausted without reaching the goal; 1 on errors (bad arguments, an invalid
//! goal predicate, an unwritable output file).

use clap::Parser;
use marble_maze_traced::{DEFAULT_SEED, Maze};
use pylic::plan::{PlanResult, PlanStop, Update};
use pylic_cases::cli::{plan_summary, thread_pool};
use pylic_cases::marble_maze::{Goal, MazeEvent, PlanConfig, Run, plan, svg};
use pylic_cases::output_paths::{self, Output};
use pylic_cases::progress::PlanProgress;
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;

/// Solve a marble maze with the Pylic tree planner: bounce off a sequence of walls, found by
/// gradient ascent through the instrumented simulator, then reach the goal.
#[derive(Parser, Debug)]
#[command(
    name = "marble-maze",
    version,
    after_help = "Exit status: 0 goal reached; 2 time budget ran out first; 3 search tree exhausted \
                  without reaching the goal; 1 error (bad arguments, invalid goal predicate, \
                  unwritable output)."
)]
struct Cli {
    /// Maze seed (the benchmark mazes are seeds 1 to 25; seed 1 is the default maze).
    #[arg(long, default_value_t = DEFAULT_SEED)]
    maze: u64,
    /// Planner method: `pylic` (the paper's Pylic: GROW offers a hit for every obstacle not hit
    /// yet, in index order, after the goal; depth-first CHOOSE; gradient SOLVE from the
    /// parent's theta; no route knowledge) or `pylic-guided` (knows the corridor route, the
    /// baselines' waypoints: children ranked along it and cut to 4, the goal first only near
    /// the route's end, nodes behind a pace or sent back pruned, new thrusts started from a
    /// route-steering controller, walls offered again after another one).
    #[arg(long, default_value = "pylic")]
    method: String,
    /// Planner seed: the start theta's small random thrusts.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Wall-time budget in seconds.
    #[arg(long, default_value_t = 60.0)]
    budget: f64,
    /// Worker threads for the gradient passes (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
    /// Write the planner result (tree, record D, progress over time, solution) as JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Draw the maze, the found trajectory, the walls hit in order, and the goal as SVG here.
    #[arg(long)]
    svg: Option<PathBuf>,
    /// Goal as a trace predicate in text form, instead of the `goal_reached` check, e.g.
    /// 'if_or(filter(input, id == "goal_reached" && t <= 150))'.
    #[arg(long)]
    goal: Option<String>,
    /// Length in steps of the window after the last event in which the next wall must be hit.
    #[arg(long)]
    window: Option<usize>,
    /// Override planner settings with a JSON object merged into the method's (see `PlanConfig`
    /// in the docs), e.g. '{"grow": {"revisit": true}, "solve": {"tail": "Zero"}}'.
    #[arg(long)]
    config: Option<String>,
    /// No progress bar and no summary (errors are still printed).
    #[arg(long, short)]
    quiet: bool,
}

/// What `--json` writes: the run's inputs and the planner result.
#[derive(Serialize)]
struct Report<'a> {
    maze: u64,
    method: &'a str,
    goal: String,
    config: &'a PlanConfig,
    result: &'a PlanResult<MazeEvent>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("marble-maze: {e}");
            ExitCode::from(1)
        }
    }
}

fn run(cli: &Cli) -> Result<ExitCode, String> {
    if !(cli.budget.is_finite() && cli.budget >= 0.0) {
        return Err(format!(
            "--budget must be a finite, non-negative number of seconds, got {}",
            cli.budget
        ));
    }
    let maze = Maze::generate(cli.maze);
    let goal = match &cli.goal {
        Some(text) => Goal::parse(text, &maze).map_err(|e| e.to_string())?,
        None => Goal::Reached,
    };
    let mut config = PlanConfig {
        budget_s: cli.budget,
        seed: cli.seed,
        ..PlanConfig::method(&cli.method)?
    };
    if let Some(patch) = &cli.config {
        config = config.patched(patch)?;
    }
    if let Some(w) = cli.window {
        if w == 0 {
            return Err("--window must be at least 1".into());
        }
        config.grow.window = w;
    }
    let pool = thread_pool(cli.threads)?;
    // Before planning: an unwritable output must not cost the whole budget.
    output_paths::prepare_all(&[
        ("--json", cli.json.as_deref()),
        ("--svg", cli.svg.as_deref()),
    ])?;

    let mut bar = PlanProgress::new(cli.budget, cli.quiet);
    let result = pool
        .install(|| {
            plan(&maze, goal.clone(), &config, |u: &Update<'_, MazeEvent>| {
                pylic::plan::Observer::observe(&mut bar, u)
            })
        })
        .map_err(|e| e.to_string())?;
    bar.finish();

    let theta = result.theta();
    let sim = Run::of(&maze, theta);
    let mut outputs = Vec::new();
    if let Some(path) = &cli.json {
        let report = Report {
            maze: cli.maze,
            method: &cli.method,
            goal: goal.text(),
            config: &config,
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
        let caption = caption(cli.maze, &result, &sim, maze.dt);
        let content = svg::render(&maze, &sim, &caption).map(String::into_bytes);
        outputs.push(Output {
            flag: "--svg",
            path,
            content,
        });
    }
    let written = output_paths::write_all(outputs);
    if !cli.quiet {
        summary(cli, &result, &sim, &maze);
    }
    written?;
    Ok(match result.stop {
        PlanStop::Solved => ExitCode::SUCCESS,
        PlanStop::Budget(_) => ExitCode::from(2),
        _ => ExitCode::from(3),
    })
}

/// One line for the picture.
fn caption(seed: u64, result: &PlanResult<MazeEvent>, sim: &Run, dt: f64) -> String {
    let contacts = svg::contacts(sim).len();
    match sim.goal_at {
        Some(t) if result.solved() => format!(
            "maze {seed}: goal at {:.2} s after {contacts} wall contacts (numbered); {} events planned, {} nodes searched",
            (t + 1) as f64 * dt,
            result.solution.as_ref().map_or(0, |s| s.events.len()),
            result.tree.len()
        ),
        _ => format!(
            "maze {seed}: not solved; best progress {:.0}% of the route, {contacts} wall contacts",
            100.0 * result.best_progress()
        ),
    }
}

fn summary(cli: &Cli, result: &PlanResult<MazeEvent>, sim: &Run, maze: &Maze) {
    println!("{}", plan_summary(&format!("maze {}", cli.maze), result));
    let events = match &result.solution {
        Some(s) => &s.events,
        None => &result.best.events,
    };
    for (k, e) in events.iter().enumerate() {
        let at = match e {
            MazeEvent::Hit { hit, .. } => sim.first_hit(hit.obstacle, hit.from, hit.to),
            MazeEvent::Goal { .. } => sim.goal_at,
        };
        let at = at.map_or(String::new(), |t| format!(": at step {t}"));
        println!("  {}. {e}{at}", k + 1);
    }
    if let Some(t) = sim.goal_at {
        println!(
            "goal reached at step {t} ({:.2} s of {:.2} s)",
            (t + 1) as f64 * maze.dt,
            maze.horizon as f64 * maze.dt
        );
    }
}
