//! Every bench row's simulated steps: what the maze planner and the marble run's methods count.

use marble_maze_traced::Maze;
use pylic::solve::Budget;
use pylic_cases::marble_maze::{Goal, PlanConfig, plan_counting};
use pylic_cases::marble_run::MarbleRun;
use pylic_cases::marble_run::baseline::{BaselineSettings, plain_cmaes};
use pylic_cases::sim_steps::SimSteps;
use std::time::Duration;

#[test]
fn the_maze_planner_counts_every_run_and_its_gradient_passes() {
    let maze = Maze::default_case();
    let config = PlanConfig {
        budget_s: 600.0,
        max_calls: Some(120),
        ..PlanConfig::default()
    };
    let counter = SimSteps::new();
    let result =
        plan_counting(&maze, Goal::Reached, &config, pylic::plan::Silent, &counter).unwrap();
    let t = counter.totals();
    let horizon = maze.horizon as u64;
    // The paper's planner has no steering guess: every run is a whole episode.
    assert_eq!(t.steps % horizon, 0, "{t:?}");
    // Every simulator call is a run; GROW and progress run the simulator beyond the calls.
    assert!(
        t.steps / horizon > result.calls,
        "{t:?} for {} calls",
        result.calls
    );
    // Gradient SOLVE: reverse-mode passes (one lane) and forward passes of a few lanes.
    assert!(t.ad_steps > 0 && t.ad_steps < t.steps, "{t:?}");
    let lanes = t
        .lane_steps
        .expect("the solvers' scalar types have known lanes");
    assert!(lanes >= t.ad_steps && lanes <= 4 * t.ad_steps, "{t:?}");
}

#[test]
fn a_marble_run_robustness_counts_the_steps_its_run_simulated() {
    let domain = MarbleRun::new(2);
    let theta = domain.start();
    let before = domain.sim_steps().totals().steps;
    let event = pylic_cases::marble_run::RunEvent::HitBox { b: 0, by: None };
    pylic::plan::Domain::robustness(&domain, &event, &theta);
    let ran = marble_run_traced::simulate(domain.task(), &theta)
        .path
        .len() as u64;
    assert!(ran > 0);
    assert_eq!(domain.sim_steps().totals().steps - before, ran);
    assert_eq!(domain.sim_steps().clone().totals().ad_steps, 0);
}

#[test]
fn plain_cmaes_counts_its_physics_steps() {
    let task = marble_run::task(2);
    let max_steps = task.max_steps as u64;
    let r = plain_cmaes(
        &task,
        Budget::calls(40).with_time(Duration::from_secs(600)),
        &BaselineSettings::default(),
    );
    // Every objective run, plus one replay per improvement; each at most `max_steps`.
    assert!(r.steps >= r.calls, "{} steps, {} calls", r.steps, r.calls);
    assert!(r.steps <= (r.calls + u64::from(r.runs)) * max_steps);
}
