//! The marble-run case study: the `box_hit` records on the trace, the instrumented simulator
//! against the plain one, the domain's GROW and free platform, goals from text, the baseline's
//! objective, the picture, and the planner on the two easiest tasks.

use marble_run_traced as traced;
use proptest::prelude::*;
use pylic::plan::{Domain, NodeId, PlanStop, Silent, Tree};
use pylic::predicate::{Functions, Predicate};
use pylic::solve::{Budget, Free};
use pylic::trace;
use pylic_cases::marble_run::baseline::surrogate;
use pylic_cases::marble_run::{
    BOX_HIT_ID, GUIDED_SLACK, MarbleRun, PlanSettings, RunEvent, hit_predicate, hits_in_trace,
    plan, svg,
};
use std::time::Duration;

/// Hand-made platforms that solve tasks 1 to 3 (from `sims/marble_run/tests/simulate.rs`),
/// hitting the boxes row by row, left to right.
const SCRIPTED: [(usize, &[f64]); 3] = [
    (1, &[0.0, 9.0, 2.0, 8.0]),
    (2, &[0.0, 9.0, 2.0, 8.0, 2.5, 7.2, 4.8, 7.8]),
    (3, &[0.0, 9.0, 2.0, 8.0, 3.5, 6.3, 6.0, 5.3]),
];

/// `platforms` followed by parked platforms, as long as task `n`'s theta.
fn padded(n: usize, platforms: &[f64]) -> Vec<f64> {
    let mut theta = MarbleRun::new(n).start();
    theta[..platforms.len()].copy_from_slice(platforms);
    theta
}

#[test]
fn scripted_platforms_hit_their_boxes_and_the_trace_records_it() {
    for (n, platforms) in SCRIPTED {
        let task = traced::task(n);
        let theta = padded(n, platforms);
        let (outcome, tr) = trace::<f64, _>(|| traced::simulate(&task, &theta));
        assert!(outcome.solved(), "task {n}: {:?}", outcome.hit_order);
        let expected = outcome.hit_order.clone();
        assert_eq!(expected.len(), task.boxes.len());
        assert_eq!(hits_in_trace(&tr), expected, "task {n}");

        // Every box_hit record: robustness CONTACT_TOLERANCE - d, positive exactly at a hit.
        let mut records = 0;
        for node in tr.with_id(BOX_HIT_ID) {
            records += 1;
            let rho = *node.robustness().expect("box_hit is an if");
            let d = node.var("d").and_then(|v| v.as_f64()).expect("d captured");
            let b = node.var("b").and_then(|v| v.as_int()).expect("b captured") as usize;
            let step = node
                .var("step")
                .and_then(|v| v.as_int())
                .expect("step captured") as usize;
            assert_eq!(rho, traced::CONTACT_TOLERANCE - d);
            assert_eq!(
                rho > 0.0,
                expected.contains(&(step, b)),
                "task {n} b {b} step {step}"
            );
        }
        assert!(records > expected.len());

        // The event predicates agree with the simulator's own report.
        let domain = MarbleRun::new(n);
        for b in 0..task.boxes.len() {
            let p = hit_predicate(b, None);
            assert!(p.evaluate(&tr).satisfied, "task {n} box {b}");
            assert!(domain.robustness(&RunEvent::HitBox { b, by: None }, &theta) > 0.0);
        }
        assert!(domain.robustness(&RunEvent::Goal, &theta) > 0.0);
    }
}

#[test]
fn a_miss_has_the_closest_approach_as_negative_robustness() {
    let n = 1;
    let task = traced::task(n);
    let theta = padded(n, &[0.0, 8.5, 1.5, 9.0]); // a ramp away from the box
    let (outcome, tr) = trace::<f64, _>(|| traced::simulate(&task, &theta));
    assert_eq!(outcome.hits(), 0);
    assert!(hits_in_trace(&tr).is_empty());
    let rho = hit_predicate(0, None).robustness(&tr);
    assert_eq!(rho, traced::CONTACT_TOLERANCE - outcome.closest[0]);
    assert!(rho < 0.0);
}

/// The plain and the instrumented outcome, field by field (they are different types).
fn same_outcome(plain: &marble_run::Outcome, traced: &traced::Outcome) -> bool {
    plain.hit == traced.hit
        && plain.hit_order == traced.hit_order
        && plain.path == traced.path
        && plain.platforms == traced.platforms
        && plain.closest == traced.closest
}

/// A theta of task `n` with every coordinate drawn from a little beyond the scene (so that the
/// clamping is exercised too).
fn any_theta(n: usize) -> impl Strategy<Value = Vec<f64>> {
    let len = marble_run::task(n).theta_len();
    proptest::collection::vec(-1.0f64..13.0, len)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn instrumented_and_plain_simulators_agree(
        (n, theta) in (1usize..=marble_run::TASK_COUNT).prop_flat_map(|n| (Just(n), any_theta(n)))
    ) {
        let plain = marble_run::simulate(&marble_run::task(n), &theta);
        let task = traced::task(n);
        let untraced = traced::simulate(&task, &theta);
        let (on_tape, tr) = trace::<f64, _>(|| traced::simulate(&task, &theta));
        prop_assert!(same_outcome(&plain, &untraced));
        prop_assert!(same_outcome(&plain, &on_tape));
        prop_assert_eq!(hits_in_trace(&tr), plain.hit_order);
    }
}

#[test]
fn grow_offers_the_first_row_with_a_box_not_hit() {
    // Task 5 rows: [0, 1], [2, 3]. From the start nothing is hit: the first row, by step
    // 1.5 * 480 / 4 = 180 with the guided variant's deadlines, or any step (the paper's GROW,
    // the default).
    let domain = MarbleRun::new(5).with_slack(Some(GUIDED_SLACK));
    let tree = Tree::new(domain.start());
    let start = domain.start();
    let by = Some(180);
    assert_eq!(
        domain.grow(&tree, NodeId::ROOT, &start),
        vec![RunEvent::HitBox { b: 0, by }, RunEvent::HitBox { b: 1, by }]
    );
    let plain = MarbleRun::new(5);
    assert_eq!(plain.slack(), None);
    assert_eq!(
        plain.grow(&tree, NodeId::ROOT, &start),
        vec![
            RunEvent::HitBox { b: 0, by: None },
            RunEvent::HitBox { b: 1, by: None }
        ]
    );
    assert_eq!(domain.progress(&tree, NodeId::ROOT, &start), 0.0);
    assert_eq!(domain.free_platform(&start), 0);

    // Task 3 rows: [0], [1]. With the ramp onto box 0 only, GROW offers box 1 (the last box:
    // no deadline but the episode's end) and frees platform 1.
    let domain = MarbleRun::new(3);
    let theta = padded(3, &[0.0, 9.0, 2.0, 8.0]);
    assert_eq!(domain.observe(&theta).hits.len(), 1);
    let event = RunEvent::HitBox { b: 1, by: None };
    assert_eq!(
        domain.grow(&tree, NodeId::ROOT, &theta),
        vec![event.clone()]
    );
    assert_eq!(domain.progress(&tree, NodeId::ROOT, &theta), 0.5);
    let mut tree = Tree::new(domain.start());
    let child = tree.add_child(NodeId::ROOT, event, theta.clone()).unwrap();
    assert_eq!(domain.free(&tree, child), Free::Range(4..8));
    // Where platform 1 appears: where the marble touched box 0.
    let at = domain.placement(&theta, 1).unwrap();
    let b0 = domain.task().boxes[0];
    assert!((at[0] - b0.center[0]).abs() < b0.half_extents[0] + 0.2);
    assert!((at[1] - b0.center[1]).abs() < b0.half_extents[1] + 0.2);
}

#[test]
fn goals_from_text_are_checked_against_the_trace() {
    let goal = |text: &str| Predicate::parse(text, &Functions::new()).unwrap();
    let ok =
        MarbleRun::new(4).with_goal(goal(r#"if_or(filter(input, id == "box_hit" && b == 2))"#));
    let domain = ok.expect("a valid goal");
    domain.validate().unwrap();
    let bad_id = MarbleRun::new(4).with_goal(goal(r#"if_or(filter(input, id == "box_hits"))"#));
    let message = bad_id.err().expect("unknown ID").to_string();
    assert!(message.contains("box_hit"), "{message}");
    let bad_var =
        MarbleRun::new(4).with_goal(goal(r#"if_or(filter(input, id == "box_hit" && i == 2))"#));
    assert!(bad_var.is_err());
}

#[test]
fn the_baseline_objective_is_positive_exactly_on_solutions() {
    for (n, platforms) in SCRIPTED {
        let task = marble_run::task(n);
        let mut theta = platforms.to_vec();
        theta.resize(task.theta_len(), 0.0);
        assert!(surrogate(&task, &theta) > 0.0, "task {n}");
        // Without its last platform the last box is missed.
        let len = platforms.len();
        theta[len - 4..len].copy_from_slice(&[0.0, 0.0, 0.3, 0.0]);
        let r = surrogate(&task, &theta);
        assert!(r < 0.0 && r > -1.0, "task {n}: {r}");
    }
}

#[test]
fn the_picture_shows_the_scene() {
    let domain = MarbleRun::new(3);
    let doc = svg::render(&domain, &padded(3, SCRIPTED[2].1), "task 3").unwrap();
    assert!(doc.starts_with("<svg"));
    assert!(doc.contains("2 of 2 boxes hit"));
    assert!(doc.contains("<polyline") || doc.contains("<path"));
}

#[test]
fn the_planner_solves_tasks_1_to_3() {
    for n in [1, 2, 3] {
        let domain = MarbleRun::new(n);
        let settings = PlanSettings {
            seed: 1,
            budget: Budget::calls(20_000).with_time(Duration::from_secs(60)),
            ..PlanSettings::default()
        };
        let result = plan(&domain, &settings, Silent).unwrap();
        assert_eq!(result.stop, PlanStop::Solved, "task {n}");
        let solution = result.solution.as_ref().unwrap();
        let o = domain.observe(&solution.theta);
        assert!(o.outcome.solved());
        // The events on the path are hits of boxes, and each was hit.
        assert!(!solution.events.is_empty());
        for e in &solution.events {
            let RunEvent::HitBox { b, .. } = e else {
                panic!("unexpected event {e:?}")
            };
            assert!(o.is_hit(*b));
        }
        assert_eq!(result.best_progress(), 1.0);
    }
}

#[test]
fn planner_runs_repeat_for_a_seed() {
    let domain = MarbleRun::new(3);
    let settings = PlanSettings {
        seed: 7,
        budget: Budget::calls(5_000),
        ..PlanSettings::default()
    };
    let once = plan(&domain, &settings, Silent).unwrap().without_timings();
    let again = plan(&domain, &settings, Silent).unwrap().without_timings();
    assert_eq!(once, again);
}

/// Runs the `marble-run` binary with `args`.
fn marble_run_cli(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_marble-run"))
        .args(args)
        .output()
        .expect("marble-run runs")
}

#[test]
fn the_cli_solves_task_1_and_writes_its_outputs() {
    let dir = std::env::temp_dir().join(format!("marble-run-cli-{}", std::process::id()));
    let json = dir.join("run.json");
    let picture = dir.join("run.svg");
    let out = marble_run_cli(&[
        "--task",
        "1",
        "--seed",
        "1",
        "--budget",
        "60",
        "--quiet",
        "--json",
        json.to_str().unwrap(),
        "--svg",
        picture.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(report["task"], 1);
    assert_eq!(report["result"]["stop"], "Solved");
    assert!(
        std::fs::read_to_string(&picture)
            .unwrap()
            .contains("1 of 1 boxes hit")
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_cli_rejects_bad_input_with_status_1() {
    let bad_goal = marble_run_cli(&[
        "--task",
        "2",
        "--goal",
        r#"if_or(filter(input, id == "nope"))"#,
    ]);
    assert_eq!(bad_goal.status.code(), Some(1));
    let message = String::from_utf8_lossy(&bad_goal.stderr);
    assert!(message.contains("unknown node ID"), "{message}");
    let bad_task = marble_run_cli(&["--task", "8"]);
    assert_eq!(bad_task.status.code(), Some(1));
    let bad_method = marble_run_cli(&["--task", "1", "--method", "guided"]);
    assert_eq!(bad_method.status.code(), Some(1));
    let message = String::from_utf8_lossy(&bad_method.stderr);
    assert!(message.contains("pylic, pylic-guided"), "{message}");
    let short_theta = marble_run_cli(&["--task", "1", "--theta", "1,2,3"]);
    assert_eq!(short_theta.status.code(), Some(1));
    // A scripted solution replays with status 0; a miss with 3.
    let hit = marble_run_cli(&["--task", "1", "--quiet", "--theta", "0,9,2,8,0,0,0.3,0"]);
    assert_eq!(hit.status.code(), Some(0));
    let miss = marble_run_cli(&["--task", "1", "--quiet", "--theta", "0,8.5,1.5,9,0,0,0.3,0"]);
    assert_eq!(miss.status.code(), Some(3));
}

#[test]
fn the_cli_checks_theta_and_output_paths_before_running() {
    let len = pylic_cases::marble_run::MarbleRun::new(1)
        .task()
        .theta_len();
    let theta = |v: &str| vec![v; len].join(",");
    let nan = marble_run_cli(&["--task", "1", "--theta", &theta("nan")]);
    assert_eq!(nan.status.code(), Some(1), "{nan:?}");
    let err = String::from_utf8_lossy(&nan.stderr);
    assert!(
        err.contains("--theta: number 1 is NaN, not a finite number"),
        "{err}"
    );
    let far = marble_run_cli(&["--task", "1", "--theta", &theta("1e9")]);
    assert_eq!(far.status.code(), Some(1), "{far:?}");
    let err = String::from_utf8_lossy(&far.stderr);
    assert!(err.contains("outside task 1's bounds"), "{err}");
    let inf = marble_run_cli(&["--task", "1", "--budget", "inf"]);
    let err = String::from_utf8_lossy(&inf.stderr);
    assert!(err.contains("finite, non-negative"), "{err}");

    // A path under a file is refused before planning (a budget of an hour would otherwise be
    // spent first), naming the file.
    let dir = std::env::temp_dir().join(format!("marble-run-paths-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("file");
    std::fs::write(&file, "x").unwrap();
    let bad = file.join("run.json");
    let out = marble_run_cli(&[
        "--task",
        "1",
        "--budget",
        "3600",
        "--quiet",
        "--json",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!("{} is a file, not a folder", file.display())),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
