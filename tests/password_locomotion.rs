//! The password-locomotion case study: the instrumented simulator against the plain one, the
//! `button_press` records on the trace, the events' predicates, GROW and progress, the
//! picture, and the planner on a one-button password.

use password_locomotion_traced as traced;
use proptest::prelude::*;
use pylic::plan::{Domain, NodeId, PlanStop, Silent, Tree};
use pylic::solve::{Budget, Free};
use pylic::trace;
use pylic_cases::password_locomotion::{
    BUTTON_PRESS, GrowOptions, NEW_PRESS, PasswordDomain, PasswordEvent, PlanSettings, plan,
    press_predicate, probe_theta, svg,
};

/// The probe walk (over buttons 1, 2 and 0, in that order, then standing still).
fn probe(task: &traced::Task) -> Vec<f64> {
    probe_theta(task)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]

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
            prop_assert_eq!(&o.height, &plain.height);
            prop_assert_eq!(&o.poses, &plain.poses);
            prop_assert_eq!(o.closest_to_target.to_bits(), plain.closest_to_target.to_bits());
        }
        // One button_press record per step and button, one goal check per step.
        prop_assert_eq!(tr.with_id(BUTTON_PRESS).count(), task.horizon * task.buttons.len());
        prop_assert_eq!(tr.with_id("goal_reached").count(), task.horizon);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4))]

    /// SOLVE's robustness runs only the event's window, from a snapshot after the parent's
    /// press; it must be the whole episode's.
    #[test]
    fn a_run_of_the_window_gives_the_whole_episodes_robustness(
        theta in proptest::collection::vec(-1.0f64..1.0, 48),
        button in 0usize..3,
        after in proptest::option::of(0usize..400),
        window in 1usize..400,
    ) {
        let domain = PasswordDomain::new(13); // password [1, 2, 0]
        let from = after.map_or(0, |s| s + 1);
        let by = (from + window - 1).min(1199);
        let presses = usize::from(after.is_some());
        let events = [
            PasswordEvent::Press { button, presses, after, by },
            PasswordEvent::Goal { after, open: false },
        ];
        // The probe gait presses buttons, so records with n > 0 and positive values occur too.
        for theta in [theta, probe(domain.task())] {
            for (k, e) in events.iter().enumerate() {
                let end = domain.window_end(e) as u64 + 1;
                let window = end - from as u64;
                let (runs, steps) = (domain.runs(), domain.physics_steps());
                let window_rho = domain.robustness(e, &theta);
                prop_assert_eq!(domain.runs(), runs + 1);
                // The first run after this parent's press simulates the steps before it once
                // (the snapshot), every later one the window alone.
                let first = if k == 0 { end } else { window };
                prop_assert_eq!(domain.physics_steps(), steps + first);
                let steps = domain.physics_steps();
                let again = domain.robustness(e, &theta);
                prop_assert_eq!(domain.physics_steps(), steps + window);
                prop_assert_eq!(again.to_bits(), window_rho.to_bits());
                let full = domain.robustness_full(e, &theta);
                prop_assert_eq!(window_rho.to_bits(), full.to_bits(), "{} {}", e, full);
            }
        }
    }
}

/// The coordinates SOLVE frees: the window's segments, after the parent's press.
#[test]
fn solve_frees_the_segments_of_the_window_only() {
    let domain = PasswordDomain::new(1);
    let press = |after, by| PasswordEvent::Press {
        button: 0,
        presses: 0,
        after,
        by,
    };
    assert_eq!(domain.free_of(&press(None, 299)), Free::Range(0..12));
    assert_eq!(domain.free_of(&press(None, 300)), Free::Range(0..14));
    // A press at step 120 (segment 2): segments 3.. to the one holding step 420 (segment 8).
    assert_eq!(domain.free_of(&press(Some(120), 420)), Free::Range(6..18));
    assert_eq!(
        domain.free_of(&PasswordEvent::Goal {
            after: Some(120),
            open: false,
        }),
        Free::Range(6..48)
    );
}

/// The named variant retry-with-parent: a retry of a node below a press asks for the parent's
/// event and the node's at once, with the parent's segments free too; a first attempt, a child
/// of the root and the default are as before.
#[test]
fn retry_with_parent_frees_the_parents_segments_and_keeps_its_press() {
    let with = PasswordDomain::new(13).with_options(GrowOptions {
        retry_with_parent: true,
        ..GrowOptions::default()
    }); // password [1, 2, 0]
    let without = PasswordDomain::new(13);
    let theta = probe(with.task()); // presses 1, 2, 0 at steps 151, 283, 415
    let first = PasswordEvent::Press {
        button: 1,
        presses: 0,
        after: None,
        by: 499,
    };
    let second = PasswordEvent::Press {
        button: 2,
        presses: 1,
        after: Some(151),
        by: 650,
    };
    let mut tree = Tree::new(with.start());
    let a = tree
        .add_child(NodeId::ROOT, first.clone(), with.start())
        .unwrap();
    let b = tree.add_child(a, second.clone(), theta.clone()).unwrap();
    // Both nodes tried once (failed), through the tree's JSON form.
    let mut value = serde_json::to_value(&tree).unwrap();
    let attempt = pylic::plan::Attempt::new(
        0,
        pylic::solve::SolveReport::one_call(
            pylic::solve::StopReason::IterationLimit,
            Some(-1.0),
            theta.clone(),
        ),
    );

    let untried = tree.clone();
    for id in [a, b] {
        value["nodes"][id.0]["attempts"] = serde_json::to_value([&attempt]).unwrap();
    }
    let tried: Tree<PasswordEvent> = serde_json::from_value(value).unwrap();
    let both = PasswordEvent::All(vec![first.clone(), second.clone()]);
    assert_eq!(with.solve_event(&tried, b), Some(both.clone()));
    // from segment 0 (the parent is the root's child) to the one holding step 650 (13)
    assert_eq!(with.free(&tried, b), Free::Range(0..28));
    assert_eq!(without.free(&tried, b), Free::Range(8..28));
    for (domain, tree, node) in [
        (&with, &untried, b),
        (&with, &tried, a),
        (&without, &tried, b),
    ] {
        assert_eq!(domain.solve_event(tree, node), None);
        let own = tree.get(node).unwrap().event.clone().unwrap();
        assert_eq!(domain.free(tree, node), domain.free_of(&own));
    }
    // The conjunction's robustness is the least of the two, from a run of its window alone.
    let (r1, r2) = (
        with.robustness(&first, &theta),
        with.robustness(&second, &theta),
    );
    assert!(r1 > 0.0 && r2 > 0.0, "{r1} {r2}");
    let r = with.robustness(&both, &theta);
    assert_eq!(r.to_bits(), r1.min(r2).to_bits());
    assert_eq!(r.to_bits(), with.robustness_full(&both, &theta).to_bits());
    // free-press-segment: every attempt (the first too) frees the segment of the parent's press
    // (step 151: segment 3) and asks for that press from the segment's start on.
    let segment = PasswordDomain::new(13).with_options(GrowOptions {
        free_press_segment: true,
        ..GrowOptions::default()
    });
    let again = PasswordEvent::Press {
        button: 1,
        presses: 0,
        after: Some(149),
        by: 499,
    };
    let from_segment = PasswordEvent::All(vec![again.clone(), second.clone()]);
    for tree in [&untried, &tried] {
        assert_eq!(segment.solve_event(tree, b), Some(from_segment.clone()));
        assert_eq!(segment.free(tree, b), Free::Range(6..28));
        assert_eq!(segment.solve_event(tree, a), None);
    }
    // Both variants: the first attempt is free-press-segment's, the retries retry-with-parent's.
    let combined = PasswordDomain::new(13).with_options(GrowOptions {
        free_press_segment: true,
        retry_with_parent: true,
        ..GrowOptions::default()
    });
    assert_eq!(
        combined.solve_event(&untried, b),
        Some(from_segment.clone())
    );
    assert_eq!(combined.solve_event(&tried, b), Some(both.clone()));
    assert_eq!(combined.free(&tried, b), Free::Range(0..28));
    assert_eq!(combined.solve_event(&tried, a), None);
    let r = segment.robustness(&from_segment, &theta);
    assert_eq!(r.to_bits(), r1.min(r2).to_bits());
    assert_eq!(
        r.to_bits(),
        segment.robustness_full(&from_segment, &theta).to_bits()
    );
    // Not when the grandparent's press is in the same segment: freeing it could undo that press.
    // (presses at steps 151 and 170, both in segment 3)
    let third = PasswordEvent::Press {
        button: 0,
        presses: 2,
        after: Some(170),
        by: 670,
    };
    let mut close = Tree::new(with.start());
    let a = close
        .add_child(NodeId::ROOT, first.clone(), with.start())
        .unwrap();
    let b = close.add_child(a, second.clone(), theta.clone()).unwrap();
    let c = close.add_child(b, third, theta.clone()).unwrap();
    assert_eq!(segment.solve_event(&close, c), None);
    assert!(segment.solve_event(&close, b).is_some());
    // Walking the probe's second leg from the start instead breaks the parent's press (of
    // button 1 first), and so the conjunction.
    let mut swapped = theta.clone();
    swapped[..6].copy_from_slice(&[-1.0, -0.05, -1.0, -0.05, -1.0, -0.05]);
    assert!(with.robustness(&both, &swapped) <= 0.0);
}

#[test]
fn scripted_presses_appear_on_the_trace_with_their_button() {
    let task = traced::task(12); // password [1, 0, 2]
    let theta = probe(&task);
    let (outcome, tr) = trace::<f64, _>(|| traced::simulate(&task, &theta));
    assert_eq!(outcome.press_order(), [1, 2, 0], "{:?}", outcome.presses);
    assert_eq!(outcome.opened_at, None, "1-2-0 is not 1-0-2");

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

    // The event predicates agree: 1 is the first press, 2 the second, and 2 is not first.
    let (t0, _) = outcome.presses[0];
    let horizon = task.horizon - 1;
    assert!(press_predicate(1, 0, None, horizon).evaluate(&tr).satisfied);
    assert!(!press_predicate(2, 0, None, horizon).evaluate(&tr).satisfied);
    assert!(
        press_predicate(2, 1, Some(t0), horizon)
            .evaluate(&tr)
            .satisfied
    );
    assert!(
        !press_predicate(0, 1, Some(t0), horizon)
            .evaluate(&tr)
            .satisfied
    );
}

#[test]
fn the_walls_open_only_for_the_password() {
    // The probe walks over 1, 2, 0: the walls open at the press that completes the password.
    for (n, opens_at_press) in [
        (2, Some(0)),  // 1
        (3, Some(1)),  // 2
        (1, Some(2)),  // 0
        (8, Some(2)),  // 2-0
        (13, Some(2)), // 1-2-0
        (4, None),     // 0-1
        (12, None),    // 1-0-2
    ] {
        let task = traced::task(n);
        let o = traced::simulate(&task, &probe(&task));
        assert_eq!(o.press_order(), vec![1, 2, 0], "task {n}");
        assert_eq!(
            o.opened_at,
            opens_at_press.map(|k: usize| o.presses[k].0),
            "task {n}"
        );
        assert!(!o.solved(), "task {n}: the probe stops on button 0");
    }
}

#[test]
fn grow_offers_unpressed_buttons_and_the_goal_first_once_open() {
    let domain = PasswordDomain::new(2); // password [1]
    let start = domain.start();
    let tree: Tree<PasswordEvent> = Tree::new(start.clone());
    let children = domain.grow(&tree, NodeId::ROOT, &start);
    let by = domain.options().window - 1;
    let mut expected: Vec<PasswordEvent> = (0..3)
        .map(|button| PasswordEvent::Press {
            button,
            presses: 0,
            after: None,
            by,
        })
        .collect();
    expected.push(PasswordEvent::GOAL);
    assert_eq!(
        children, expected,
        "the paper's GROW: the goal last while closed"
    );

    // The probe presses 1 first, which opens the walls: its node offers the goal first.
    let mut tree = tree;
    let walk = probe(domain.task());
    let press1 = tree
        .add_child(NodeId::ROOT, expected[1].clone(), start.clone())
        .unwrap();
    // Only the segments acting in the window (steps 0 to window - 1) are free.
    let window = domain.options().window;
    let segments = domain.task().segment_of(window - 1) + 1;
    assert!(segments < domain.task().theta_len() / 2);
    assert_eq!(domain.free(&tree, press1), Free::Range(0..2 * segments));
    let o = domain.observe(&walk);
    let s = o.presses[0].0;
    let children = domain.grow(&tree, press1, &walk);
    // The walls opened at the node's press: GROW offers the goal first and says so.
    assert_eq!(
        children[0],
        PasswordEvent::Goal {
            after: Some(s),
            open: true
        }
    );
    assert_eq!(children.len(), 3);
    assert!(children[1..].iter().all(|e| e.button() != Some(1)));
    assert_eq!(domain.progress(&tree, press1, &walk), 0.5);
    let goal = tree
        .add_child(press1, children[0].clone(), walk.clone())
        .unwrap();
    let k = domain.task().segment_of(s) + 1;
    assert_eq!(
        domain.free(&tree, goal),
        Free::Range(2 * k..domain.task().theta_len())
    );
    assert!(domain.robustness(&children[0], &walk) < 0.0, "stops short");
    assert!(domain.runs() > 0);
    assert!(domain.physics_steps() <= domain.runs() * 1200);
    // A press's robustness simulates its window, not the episode.
    let (runs, steps) = (domain.runs(), domain.physics_steps());
    domain.robustness(&expected[1], &walk);
    assert_eq!(domain.runs(), runs + 1);
    assert_eq!(domain.physics_steps(), steps + window as u64);
    assert!(window < domain.task().horizon);
}

#[test]
fn progress_counts_the_password_prefix() {
    let domain = PasswordDomain::new(13); // password [1, 2, 0]
    let o = domain.observe(&probe(domain.task())); // presses 1, 2, 0
    let (t0, t1, t2) = (o.presses[0].0, o.presses[1].0, o.presses[2].0);
    assert_eq!(domain.prefix_progress(&o, None), 0.0);
    assert_eq!(domain.prefix_progress(&o, Some(t0)), 0.25);
    assert_eq!(domain.prefix_progress(&o, Some(t1)), 0.5);
    assert_eq!(domain.prefix_progress(&o, Some(t2)), 0.75);
    let domain = PasswordDomain::new(12); // password [1, 0, 2]
    assert_eq!(domain.prefix_progress(&o, Some(t0)), 0.25);
    assert_eq!(domain.prefix_progress(&o, Some(t1)), 0.0); // "1-2" is no prefix of 1-0-2
}

/// A small layout for the planner's test, so that a run is cheap: button 0 (the first press
/// child in depth-first order) at 1.2 m straight ahead, the walled target at 3 m, 8 s episodes
/// of 8 segments (16 numbers).
fn small_task(password: &[usize]) -> traced::Task {
    let mut task = traced::Task::with_password(password).unwrap();
    task.buttons[0] = [0.0, 1.2];
    task.target = [0.0, 3.0];
    task.enclosure_half = 0.7;
    task.horizon = 400;
    task
}

#[test]
fn the_planner_solves_a_one_button_password_on_a_call_budget() {
    // A window of 4 s for the press leaves the goal 4 s.
    let domain = PasswordDomain::for_task(small_task(&[0])).with_options(GrowOptions {
        window: 200,
        ..GrowOptions::default()
    });
    domain.validate().unwrap();
    let settings = PlanSettings {
        seed: 1,
        budget: Budget::calls(1_000),
        ..PlanSettings::default()
    };
    let result = plan(&domain, &settings, Silent).unwrap();
    assert_eq!(result.stop, PlanStop::Solved, "{:?}", result.best);
    assert!(result.calls <= 1_000);
    let o = domain.observe(result.theta());
    assert!(o.outcome.solved());
    assert_eq!(
        o.opened_at
            .map(|t| o.presses.iter().any(|p| p.0 == t && p.1 == 0)),
        Some(true)
    );
    assert_eq!(result.best_progress(), 1.0);
    let events = &result.solution.as_ref().unwrap().events;
    assert!(matches!(events.last(), Some(PasswordEvent::Goal { .. })));
    let doc = svg::render(&domain, result.theta(), "small task, password 0").unwrap();
    assert!(
        doc.starts_with("<svg") && doc.contains("target reached"),
        "{}",
        &doc[..200.min(doc.len())]
    );
}

#[test]
fn a_goal_solve_spends_at_most_its_own_cap() {
    use pylic::plan::NodeSolver;
    use pylic_cases::password_locomotion::{SolveSettings, solver};
    // From the start the walls are closed: the goal cannot succeed and runs to a cap.
    let domain = PasswordDomain::for_task(small_task(&[0]));
    let closed = PasswordEvent::Goal {
        after: None,
        open: false,
    };
    let free = domain.free_of(&closed);
    let solve = |goal: &PasswordEvent, goal_calls, open_goal_calls| {
        let settings = SolveSettings {
            goal_calls,
            open_goal_calls,
            patience: None,
            tol_fun: 0.0,
            ..SolveSettings::default()
        };
        solver(&domain, &settings)
            .solve_node(
                &domain,
                goal,
                &domain.start(),
                &free,
                &Budget::calls(100),
                7,
            )
            .unwrap()
    };
    let capped = solve(&closed, Some(30), Some(60));
    assert!(!capped.solved());
    assert!(capped.calls <= 30, "{} calls", capped.calls);
    // Without its own cap the goal spends what the planner gives it (here 100 calls).
    let uncapped = solve(&closed, None, None);
    assert!(uncapped.calls > 30, "{} calls", uncapped.calls);
    assert!(uncapped.calls <= 100, "{} calls", uncapped.calls);
    // A goal GROW offered with the walls open has the open-wall cap, or the goal cap without
    // one. The flag changes only the cap: the same seed's first 30 calls are the capped
    // run's, which did not succeed, so it spends more than 30 (and here, pressing button 0,
    // the password, on its way, it may succeed within the 60).
    let open = PasswordEvent::Goal {
        after: None,
        open: true,
    };
    let open_capped = solve(&open, Some(30), Some(60));
    assert!(
        open_capped.calls > 30 && open_capped.calls <= 60,
        "{} calls",
        open_capped.calls
    );
    assert!(solve(&open, Some(30), None).calls <= 30);
}

#[test]
fn same_seed_same_search_on_one_and_two_threads() {
    let domain = PasswordDomain::for_task(small_task(&[1]));
    let settings = PlanSettings {
        seed: 3,
        budget: Budget::calls(300),
        ..PlanSettings::default()
    };
    let go = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| plan(&domain, &settings, Silent).unwrap())
    };
    let (a, b) = (go(1), go(2));
    assert_eq!(a.theta(), b.theta());
    assert_eq!(a.calls, b.calls);
    assert_eq!(a.tree.len(), b.tree.len());
    assert_eq!(a.best_progress(), b.best_progress());
}

#[test]
fn the_cem_mpc_baseline_replays_on_the_traced_sim_and_stops_on_its_budget() {
    use pylic_cases::cem_mpc::CemSettings;
    use pylic_cases::password_locomotion::mpc;
    let plain = password_locomotion::task(2); // password [1]
    let settings = CemSettings {
        horizon: 2,
        population: 8,
        elites: 2,
        iterations: 1,
        ..mpc::default_settings(0)
    };
    let r = mpc::solve(&plain, mpc::PwReward::Shaped, &settings, &Budget::calls(40)).unwrap();
    // The candidates stop at the budget; an executed decision may add one call past it.
    assert!((40..=41).contains(&r.mpc.calls), "{}", r.mpc.calls);
    assert!(!r.mpc.progress_series.is_empty());
    assert!(r.physics_steps > 0);
    // Its committed segments mean the same on the instrumented simulator.
    let theta = mpc::theta(&plain, &r.mpc.actions);
    let o = PasswordDomain::new(2).observe(&theta).outcome;
    assert_eq!(
        o,
        password_locomotion_traced::simulate(&traced::task(2), &theta)
    );
}

#[test]
fn the_default_planner_starts_again_on_an_exhausted_tree_and_the_variant_stops() {
    use pylic_cases::password_locomotion::{ChooseSettings, SolveSettings};
    // One attempt per node and SOLVE calls too short to press a button: the tree of password
    // 1 is exhausted within a few dozen calls.
    let domain = PasswordDomain::for_task(small_task(&[1]));
    let settings = |restart: bool| PlanSettings {
        seed: 5,
        budget: Budget::calls(160),
        solve: SolveSettings {
            calls: 8,
            goal_calls: Some(8),
            open_goal_calls: Some(8),
            restarts: 0,
            stages: Vec::new(),
            ..SolveSettings::default()
        },
        choose: ChooseSettings {
            max_attempts: 1,
            restart_when_exhausted: restart,
            ..ChooseSettings::default()
        },
    };
    assert!(ChooseSettings::default().restart_when_exhausted);
    let stops = plan(&domain, &settings(false), Silent).unwrap();
    assert_eq!(
        stops.stop,
        PlanStop::TreeExhausted,
        "{:?}",
        stops.tree.census()
    );
    let goes_on = plan(&domain, &settings(true), Silent).unwrap();
    assert!(!goes_on.restarts.is_empty());
    assert!(
        goes_on.solved() || matches!(goes_on.stop, PlanStop::Budget(_)),
        "{:?}",
        goes_on.stop
    );
    assert!(goes_on.calls > stops.calls && goes_on.calls <= 161);
    assert_eq!(goes_on.restarts[0].tree.len(), stops.tree.len());
    assert_eq!(goes_on.restarts[0].calls, stops.calls);
}
