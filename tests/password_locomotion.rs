//! The password-locomotion case study: the instrumented simulator against the plain one, the
//! `button_press` records on the trace, the events' predicates, GROW and progress, the
//! picture, and the planner on a one-button password.

use password_locomotion_traced as traced;
use proptest::prelude::*;
use pylic::plan::{Domain, NodeId, PlanStop, Silent, Tree};
use pylic::solve::{Budget, Free};
use pylic::trace;
use pylic_cases::password_locomotion::{
    BUTTON_PRESS, NEW_PRESS, PasswordDomain, PasswordEvent, PlanSettings, plan, press_predicate,
    svg,
};
use std::time::Duration;

/// A theta whose every segment pushes with `(ax, ay)`.
fn constant(segments: usize, ax: f64, ay: f64) -> Vec<f64> {
    [ax, ay].repeat(segments)
}

/// Open-loop actions that steer the rover over `waypoints` in turn: segment by segment, the
/// run so far is simulated and the next force points from the rover's velocity towards 2.5 m/s
/// in the direction of the current waypoint (the next one once the rover is within 0.2 m).
fn steer(task: &traced::Task, waypoints: &[[f64; 2]]) -> Vec<f64> {
    let mut theta = vec![0.0; task.theta_len()];
    let mut w = 0;
    for k in 0..task.segments() {
        let o = traced::simulate(task, &theta);
        let t = k * task.segment_steps;
        let (p, v) = if t < 2 {
            (task.start, [0.0, 0.0])
        } else {
            let (a, b) = (o.path[t - 2], o.path[t - 1]);
            (b, [(b[0] - a[0]) * 60.0, (b[1] - a[1]) * 60.0])
        };
        while w + 1 < waypoints.len()
            && o.path[..t.max(1)]
                .iter()
                .any(|q| (q[0] - waypoints[w][0]).hypot(q[1] - waypoints[w][1]) < 0.2)
        {
            w += 1;
        }
        let [gx, gy] = waypoints[w];
        let dist = (gx - p[0]).hypot(gy - p[1]).max(1e-9);
        let want = [2.5 * (gx - p[0]) / dist, 2.5 * (gy - p[1]) / dist];
        theta[2 * k] = (0.8 * (want[0] - v[0])).clamp(-1.0, 1.0);
        theta[2 * k + 1] = (0.8 * (want[1] - v[1])).clamp(-1.0, 1.0);
    }
    theta
}

/// Steers over button 0, then button 2: presses 0, then 2.
fn via_button_0(task: &traced::Task) -> Vec<f64> {
    steer(task, &[task.buttons[0], task.buttons[2]])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn instrumented_and_plain_simulators_agree(
        n in 1..=traced::TASK_COUNT,
        theta in proptest::collection::vec(-1.2f64..1.2, 48),
    ) {
        let plain_task = password_locomotion::task(n);
        let task = traced::task(n);
        prop_assert_eq!(theta.len(), task.theta_len());
        let plain = password_locomotion::simulate(&plain_task, &theta);
        let (outcome, tr) = trace::<f64, _>(|| traced::simulate(&task, &theta));
        let untraced = traced::simulate(&task, &theta);
        for o in [&outcome, &untraced] {
            prop_assert_eq!(&o.presses, &plain.presses);
            prop_assert_eq!(o.opened_at, plain.opened_at);
            prop_assert_eq!(o.reached_at, plain.reached_at);
            prop_assert_eq!(&o.path, &plain.path);
            prop_assert_eq!(&o.trailer_path, &plain.trailer_path);
            prop_assert_eq!(o.closest_to_target.to_bits(), plain.closest_to_target.to_bits());
        }
        // One button_press record per step and button, one goal check per step.
        prop_assert_eq!(tr.with_id(BUTTON_PRESS).count(), task.horizon * task.buttons.len());
        prop_assert_eq!(tr.with_id("goal_reached").count(), task.horizon);
    }
}

#[test]
fn scripted_presses_appear_on_the_trace_with_their_button() {
    let task = traced::task(2); // password [1]
    let theta = via_button_0(&task);
    let (outcome, tr) = trace::<f64, _>(|| traced::simulate(&task, &theta));
    assert_eq!(outcome.press_order()[..2], [0, 2], "{:?}", outcome.presses);
    assert_eq!(outcome.opened_at, None, "button 1 was never pressed");

    // Every button_press record: robustness r - d, positive exactly when inside the disc.
    let mut inside = Vec::new();
    for node in tr.with_id(BUTTON_PRESS) {
        let rho = *node.robustness().expect("button_press is an if");
        let d = node.var("d").and_then(|v| v.as_f64()).expect("d captured");
        let r = node.var("r").and_then(|v| v.as_f64()).expect("r captured");
        let i = node.var("i").and_then(|v| v.as_int()).expect("i captured") as usize;
        let t = node.var("t").and_then(|v| v.as_int()).expect("t captured") as usize;
        let n = node.var("n").and_then(|v| v.as_int()).expect("n captured") as usize;
        assert_eq!(rho, r - d);
        assert_eq!(rho > 0.0, d < task.button_radius);
        let before = outcome
            .presses
            .iter()
            .filter(|p| p.0 < t || (p.0 == t && p.1 < i))
            .count();
        assert_eq!(n, before, "presses before button {i}'s check at step {t}");
        if rho > 0.0 {
            inside.push((t, i));
        }
    }
    // The first step inside each disc is a press, with the right `i`.
    for &(t, i) in &outcome.presses {
        assert!(inside.contains(&(t, i)), "press {i} at {t}");
        assert!(!inside.contains(&(t.wrapping_sub(1), i)));
    }
    let edges: Vec<(usize, usize)> = tr
        .with_id(NEW_PRESS)
        .filter(|n| n.robustness().is_some_and(|r| *r > 0.0))
        .map(|n| {
            (
                n.var("t").and_then(|v| v.as_int()).unwrap() as usize,
                n.var("i").and_then(|v| v.as_int()).unwrap() as usize,
            )
        })
        .collect();
    assert_eq!(edges, outcome.presses);

    // The event predicates agree: 0 is the first press, 2 the second, and 2 is not first.
    let (t0, _) = outcome.presses[0];
    let horizon = task.horizon - 1;
    assert!(press_predicate(0, 0, None, horizon).evaluate(&tr).satisfied);
    assert!(!press_predicate(2, 0, None, horizon).evaluate(&tr).satisfied);
    assert!(
        press_predicate(2, 1, Some(t0), horizon)
            .evaluate(&tr)
            .satisfied
    );
    assert!(
        !press_predicate(1, 1, Some(t0), horizon)
            .evaluate(&tr)
            .satisfied
    );
}

#[test]
fn the_walls_open_only_for_the_password() {
    let up = constant(24, 0.0, 0.6);
    for (n, opens) in [(3, true), (1, false), (2, false), (8, false)] {
        let task = traced::task(n);
        let o = traced::simulate(&task, &up);
        assert_eq!(o.press_order(), vec![2], "task {n}");
        assert_eq!(o.opened_at.is_some(), opens, "task {n}");
        assert_eq!(o.solved(), opens, "task {n}");
    }
}

#[test]
fn grow_offers_unpressed_buttons_and_the_goal_once_open() {
    let domain = PasswordDomain::new(3); // password [2]
    let start = domain.start();
    let tree: Tree<PasswordEvent> = Tree::new(start.clone());
    let children = domain.grow(&tree, NodeId::ROOT, &start);
    let by = domain.options().window - 1;
    let expected: Vec<PasswordEvent> = (0..3)
        .map(|button| PasswordEvent::Press {
            button,
            presses: 0,
            after: None,
            by,
        })
        .collect();
    assert_eq!(children, expected, "no goal while the walls are closed");

    // Driving straight up presses 2 and opens the walls: its node offers the goal first.
    let mut tree = tree;
    let up = constant(24, 0.0, 0.6);
    let press2 = tree
        .add_child(NodeId::ROOT, expected[2].clone(), start.clone())
        .unwrap();
    assert_eq!(domain.free(&tree, press2), Free::Range(0..48));
    let o = domain.observe(&up);
    let s = o.presses[0].0;
    let children = domain.grow(&tree, press2, &up);
    assert_eq!(children[0], PasswordEvent::Goal { after: Some(s) });
    assert_eq!(children.len(), 3);
    assert!(children[1..].iter().all(|e| e.button() != Some(2)));
    assert_eq!(domain.progress(&tree, press2, &up), 0.5);
    let goal = tree
        .add_child(press2, children[0].clone(), up.clone())
        .unwrap();
    let k = domain.task().segment_of(s) + 1;
    assert_eq!(
        domain.free(&tree, goal),
        Free::Range(2 * k..domain.task().theta_len())
    );
    assert!(domain.robustness(&children[0], &up) > 0.0);
    assert!(domain.robustness(&PasswordEvent::GOAL, &up) > 0.0);
}

#[test]
fn progress_counts_the_password_prefix() {
    let domain = PasswordDomain::new(12); // password [1, 0, 2]
    let o = domain.observe(&via_button_0(domain.task())); // presses 0, then 2
    assert_eq!(o.outcome.press_order()[..2], [0, 2], "{:?}", o.presses);
    let (t0, t1) = (o.presses[0].0, o.presses[1].0);
    assert_eq!(domain.prefix_progress(&o, None), 0.0);
    assert_eq!(domain.prefix_progress(&o, Some(t0)), 0.0); // "0" is no prefix of 1-0-2
    assert_eq!(domain.prefix_progress(&o, Some(t1)), 0.0);
    let domain = PasswordDomain::new(5); // password [0, 2]
    assert_eq!(domain.prefix_progress(&o, Some(t0)), 1.0 / 3.0);
    assert_eq!(domain.prefix_progress(&o, Some(t1)), 2.0 / 3.0);
}

#[test]
fn the_planner_solves_a_one_button_password_quickly() {
    let domain = PasswordDomain::new(2); // password [1]
    domain.validate().unwrap();
    let settings = PlanSettings {
        seed: 1,
        budget: Budget::time(Duration::from_secs(30)).with_calls(20_000),
        ..PlanSettings::default()
    };
    let result = plan(&domain, &settings, Silent).unwrap();
    assert_eq!(result.stop, PlanStop::Solved);
    let o = domain.observe(result.theta());
    assert!(o.outcome.solved());
    assert_eq!(
        o.opened_at
            .map(|t| o.presses.iter().any(|p| p.0 == t && p.1 == 1)),
        Some(true)
    );
    assert_eq!(result.best_progress(), 1.0);
    let events = &result.solution.as_ref().unwrap().events;
    assert!(matches!(events.last(), Some(PasswordEvent::Goal { .. })));
    // Same seed, same calls budget: the same search.
    let again = plan(&domain, &settings, Silent).unwrap();
    assert_eq!(again.theta(), result.theta());
    let doc = svg::render(&domain, result.theta(), "task 2").unwrap();
    assert!(
        doc.starts_with("<svg") && doc.contains("target reached"),
        "{}",
        &doc[..200.min(doc.len())]
    );
}

#[test]
fn the_cem_mpc_baseline_solves_a_one_button_password_and_replays_on_the_traced_sim() {
    use pylic_cases::cem_mpc::CemSettings;
    use pylic_cases::password_locomotion::mpc;
    let plain = password_locomotion::task(1); // password [0]
    let settings = CemSettings {
        population: 24,
        elites: 4,
        iterations: 2,
        ..mpc::default_settings(0)
    };
    let r = mpc::solve(
        &plain,
        mpc::PwReward::Dense,
        &settings,
        &Budget::calls(8_000),
    )
    .unwrap();
    assert!(r.mpc.solved, "{:?}", r.mpc);
    assert!(r.mpc.calls <= 8_000);
    let theta = mpc::theta(&plain, &r.mpc.actions);
    let o = PasswordDomain::new(1).observe(&theta).outcome;
    assert!(o.solved());
    assert_eq!(o.press_order().first(), Some(&0));
    // Budget exhaustion with the sparse reward: a result, not a panic.
    let r = mpc::solve(
        &plain,
        mpc::PwReward::Waypoints,
        &settings,
        &Budget::calls(30),
    )
    .unwrap();
    // The candidates stop at the budget; an executed decision may add one call past it.
    assert!((30..=31).contains(&r.mpc.calls), "{}", r.mpc.calls);
    assert!(!r.mpc.solved && !r.mpc.progress_series.is_empty());
}
