//! The marble-maze case study: the instrumented simulator against the plain one, the event
//! predicates against the recorded trajectory, the text goal, GROW and SOLVE's free thrusts,
//! the picture, the CLI's exit statuses, and the planner on a small maze.

use marble_maze::SplitMix64;
use marble_maze_traced as traced;
use pylic::plan::{Domain, EventObjective, NodeId, PlanStop, Silent, Tree};
use pylic::solve::{Bounds, Free, GradientAscent, GradientOptions};
use pylic_cases::marble_maze::{
    Goal, GrowOptions, Hit, MazeDomain, MazeEvent, PlanConfig, Route, Run, plan, start_theta, svg,
};
use std::process::Command;

/// Random thrusts in `[-amp, amp]` (beyond 1 they exercise the clipping).
fn random_theta(len: usize, seed: u64, amp: f64) -> Vec<f64> {
    let mut rng = SplitMix64::new(seed);
    (0..len).map(|_| rng.uniform(-amp, amp)).collect()
}

/// Smooth thrusts that sweep the marble into several walls.
fn wavy_theta(len: usize, phase: f64) -> Vec<f64> {
    (0..len / 2)
        .flat_map(|t| {
            let s = t as f64 * 0.05;
            [(1.3 * s + phase).cos(), (0.7 * s + 0.4 + phase).sin()]
        })
        .collect()
}

/// The small test maze: 3 x 2 cells, goal 4 moves away and not in sight, 80 steps.
const SMALL: (usize, usize, usize, usize, u64) = (3, 2, 80, 4, 2);

/// The small maze, instrumented.
fn small_maze() -> traced::Maze {
    let (cols, rows, horizon, goal_moves, seed) = SMALL;
    let config = traced::MazeConfig {
        cols,
        rows,
        horizon,
        goal_moves,
        ..traced::MazeConfig::default()
    };
    traced::Maze::generate_with(seed, &config)
}

/// The small maze, plain.
fn small_plain_maze() -> marble_maze::Maze {
    let (cols, rows, horizon, goal_moves, seed) = SMALL;
    let config = marble_maze::MazeConfig {
        cols,
        rows,
        horizon,
        goal_moves,
        ..marble_maze::MazeConfig::default()
    };
    marble_maze::Maze::generate_with(seed, &config)
}

#[test]
fn instrumented_simulator_returns_exactly_the_plain_state() {
    for seed in [1u64, 7, 19] {
        let plain = marble_maze::Maze::generate(seed);
        let inst = traced::Maze::generate(seed);
        for k in 0..6 {
            let theta = if k % 2 == 0 {
                random_theta(plain.theta_len(), seed * 100 + k, 1.5)
            } else {
                wavy_theta(plain.theta_len(), k as f64)
            };
            let a = marble_maze::simulate(&plain, &theta);
            let b = traced::simulate(&inst, &theta);
            let (c, tr) = pylic::trace::<f64, _>(|| traced::simulate(&inst, &theta));
            for s in [&b, &c] {
                assert_eq!(
                    a.pos.x.to_bits(),
                    s.pos.x.to_bits(),
                    "maze {seed}, theta {k}"
                );
                assert_eq!(
                    a.pos.y.to_bits(),
                    s.pos.y.to_bits(),
                    "maze {seed}, theta {k}"
                );
                assert_eq!(
                    a.vel.x.to_bits(),
                    s.vel.x.to_bits(),
                    "maze {seed}, theta {k}"
                );
                assert_eq!(
                    a.vel.y.to_bits(),
                    s.vel.y.to_bits(),
                    "maze {seed}, theta {k}"
                );
                assert_eq!(a.reached, s.reached, "maze {seed}, theta {k}");
            }
            assert!(tr.with_id("collision_check").count() > 0);
        }
    }
}

#[test]
fn hit_predicates_agree_in_sign_with_the_trajectory() {
    let maze = traced::Maze::generate(3);
    let plain = marble_maze::Maze::generate(3);
    let domain = MazeDomain::new(maze.clone());
    let windows = [(0, 199), (0, 49), (50, 120), (121, 199), (77, 77)];
    let mut positives = 0;
    for k in 0..3u64 {
        let theta = if k == 0 {
            wavy_theta(maze.theta_len(), 0.0)
        } else {
            random_theta(maze.theta_len(), k, 1.0)
        };
        let run = marble_maze::trajectory(&plain, &theta);
        for obstacle in 0..maze.obstacles.len() {
            for &(from, to) in &windows {
                let event = MazeEvent::Hit {
                    hit: Hit { obstacle, from, to },
                    keep: None,
                };
                let rho = domain.robustness(&event, &theta);
                let hit = run
                    .collisions
                    .iter()
                    .any(|&(t, i)| i == obstacle && (from..=to).contains(&t));
                assert_eq!(
                    rho > 0.0,
                    hit,
                    "theta {k}, obstacle {obstacle}, window {from}..={to}: rho {rho}"
                );
                positives += usize::from(hit);
            }
        }
        // The goal, and a conjunction with a kept hit.
        let goal = domain.robustness(&MazeEvent::GOAL, &theta);
        assert_eq!(goal > 0.0, run.goal_reached_at.is_some());
        if let Some(&(t, i)) = run.collisions.first() {
            let keep = Hit {
                obstacle: i,
                from: 0,
                to: t,
            };
            let both = domain.robustness(&MazeEvent::Goal { keep: Some(keep) }, &theta);
            assert_eq!(both, goal.min(domain.robustness(&hit_event(keep), &theta)));
        }
    }
    assert!(positives > 5, "the thetas should hit some walls");
}

fn hit_event(hit: Hit) -> MazeEvent {
    MazeEvent::Hit { hit, keep: None }
}

#[test]
fn run_reads_the_hits_off_the_trace() {
    let maze = traced::Maze::generate(1);
    let plain = marble_maze::Maze::generate(1);
    let theta = wavy_theta(maze.theta_len(), 0.3);
    let run = Run::of(&maze, &theta);
    let reference = marble_maze::trajectory(&plain, &theta);
    assert_eq!(run.hits, reference.collisions);
    assert_eq!(run.goal_at, reference.goal_reached_at);
    assert_eq!(run.positions, reference.positions());
}

#[test]
fn a_text_goal_parses_and_a_bad_one_is_rejected_with_what_is_available() {
    let maze = traced::Maze::default_case();
    let text = r#"if_or(filter(input, id == "goal_reached" && t <= 150))"#;
    let goal = Goal::parse(text, &maze).expect("a valid goal");
    assert_eq!(goal.text(), text);
    assert_eq!(
        Goal::Reached.text(),
        r#"if_or(filter(input, id == "goal_reached"))"#
    );
    // A text goal's robustness follows the trajectory: on the small maze's solution, the goal
    // by its step, but not by the step before.
    let small = small_maze();
    let config = PlanConfig {
        max_calls: Some(3_000),
        ..PlanConfig::default()
    };
    let solution = plan(&small, Goal::Reached, &config, Silent)
        .unwrap()
        .solution
        .expect("the small maze is solved");
    let g = marble_maze::trajectory(&small_plain_maze(), &solution.theta)
        .goal_reached_at
        .unwrap();
    for (by, reached) in [(g, true), (g - 1, false)] {
        let text = format!(r#"if_or(filter(input, id == "goal_reached" && t <= {by}))"#);
        let goal = Goal::parse(&text, &small).unwrap();
        let domain = MazeDomain::with(small.clone(), goal, Default::default());
        let rho = domain.robustness(&MazeEvent::GOAL, &solution.theta);
        assert_eq!(rho > 0.0, reached, "{text}: {rho}");
    }

    let unknown_id = Goal::parse(r#"if_or(filter(input, id == "goal"))"#, &maze).unwrap_err();
    let message = unknown_id.to_string();
    assert!(message.contains("unknown node ID"), "{message}");
    assert!(message.contains("collision_check") && message.contains("goal_reached"));
    let unknown_var = Goal::parse(
        r#"if_or(filter(input, id == "goal_reached" && x < 1))"#,
        &maze,
    )
    .unwrap_err();
    assert!(
        unknown_var.message.contains("unknown variable `x`"),
        "{unknown_var}"
    );
    assert!(
        unknown_var
            .available
            .iter()
            .any(|l| l.contains("\"goal_reached\""))
    );
    let malformed = Goal::parse("if_or(filter(input,", &maze).unwrap_err();
    assert!(!malformed.message.is_empty());
}

#[test]
fn route_progress_runs_from_start_to_goal_along_the_waypoints() {
    let maze = traced::Maze::generate(1);
    let route = Route::new(&maze);
    let w = maze.waypoints();
    let c = maze.cell_size;
    assert_eq!(route.length(), maze.path_length());
    for (k, &p) in w.iter().enumerate() {
        assert!(
            (route.arc_length(p) - k as f64 * c).abs() < 1e-9,
            "waypoint {k}"
        );
        if k + 1 < w.len() {
            let mid = [0.5 * (p[0] + w[k + 1][0]), 0.5 * (p[1] + w[k + 1][1])];
            assert!((route.arc_length(mid) - (k as f64 + 0.5) * c).abs() < 1e-9);
        }
    }
    assert_eq!(route.fraction(maze.start), 0.0);
    assert_eq!(route.fraction(maze.goal), 1.0);
}

#[test]
fn the_default_grow_is_the_papers_every_obstacle_in_order_and_the_goal() {
    let maze = traced::Maze::generate(1);
    let domain = MazeDomain::new(maze.clone());
    assert_eq!(domain.options(), &GrowOptions::default());
    assert!(!PlanConfig::default().uses_route());
    let theta = start_theta(&maze, 0, 0.05);
    let tree: Tree<MazeEvent> = Tree::new(theta.clone());
    let children = domain.grow(&tree, NodeId::ROOT, &theta);
    // The goal first, then one hit per obstacle, in index order: nothing ranked, nothing cut.
    assert_eq!(children[0], MazeEvent::Goal { keep: None });
    let hits: Vec<usize> = children[1..]
        .iter()
        .map(|e| e.hit().expect("a hit").obstacle)
        .collect();
    assert_eq!(hits, (0..maze.obstacles.len()).collect::<Vec<_>>());

    // Without `revisit` (the paper's rule to the letter), a node whose theta hit some walls
    // before its event offers none of them again; with it, only the one just hit is left out.
    let wavy = wavy_theta(maze.theta_len(), 0.0);
    let run = Run::of(&maze, &wavy);
    let (t, last) = *run.hits.last().expect("the wavy thrusts hit walls");
    let event = MazeEvent::Hit {
        hit: Hit {
            obstacle: last,
            from: 0,
            to: t,
        },
        keep: None,
    };
    let mut tree: Tree<MazeEvent> = Tree::new(wavy.clone());
    let node = tree.add_child(NodeId::ROOT, event, wavy.clone()).unwrap();
    let offered = |revisit: bool| -> Vec<usize> {
        let options = GrowOptions {
            revisit,
            ..GrowOptions::default()
        };
        let d = MazeDomain::with(maze.clone(), Goal::Reached, options);
        d.grow(&tree, node, &wavy)
            .iter()
            .filter_map(|e| e.hit().map(|h| h.obstacle))
            .collect()
    };
    // The node's event happens at the first contact with `last` in its window.
    let step = run.first_hit(last, 0, t).unwrap();
    let hit_before: Vec<usize> = run
        .hits
        .iter()
        .filter(|h| h.0 <= step)
        .map(|h| h.1)
        .collect();
    let strict = offered(false);
    assert!(strict.iter().all(|j| !hit_before.contains(j)), "{strict:?}");
    assert_eq!(
        strict.len() + {
            let mut u = hit_before.clone();
            u.sort_unstable();
            u.dedup();
            u.len()
        },
        maze.obstacles.len()
    );
    let again = offered(true);
    assert!(!again.contains(&last));
    assert_eq!(again.len(), maze.obstacles.len() - 1);
}

#[test]
fn grow_offers_ranked_hits_and_the_goal_and_free_keeps_earlier_events() {
    let maze = traced::Maze::generate(1);
    let domain = MazeDomain::with(maze.clone(), Goal::Reached, GrowOptions::guided());
    assert!(PlanConfig::guided().uses_route());
    let theta = start_theta(&maze, 0, 0.05);
    let tree: Tree<MazeEvent> = Tree::new(theta.clone());
    let children = domain.grow(&tree, NodeId::ROOT, &theta);
    assert!(children.contains(&MazeEvent::Goal { keep: None }));
    let hits: Vec<Hit> = children.iter().filter_map(|e| e.hit().copied()).collect();
    assert_eq!(hits.len(), 4, "cut to the best 4");
    assert!(hits.iter().all(|h| h.from == 0 && h.to >= h.from));
    assert!(children.iter().all(|e| e.keep().is_none()));
    // Maze 1's route goes up three cells first: the wall at its top end (obstacle 4) is the
    // first wall to bounce off; the goal, far along the route, comes last.
    assert_eq!(hits[0].obstacle, 4);
    assert_eq!(children.last(), Some(&MazeEvent::Goal { keep: None }));

    // A child of a hit keeps it, and SOLVE may change the thrusts from the kept hit's window.
    let mut tree = tree;
    let first = tree
        .add_child(NodeId::ROOT, children[0].clone(), theta.clone())
        .unwrap();
    let keep = Hit {
        obstacle: 4,
        from: 0,
        to: 70,
    };
    let child = MazeEvent::Hit {
        hit: Hit {
            obstacle: 9,
            from: 61,
            to: 160,
        },
        keep: Some(keep),
    };
    let second = tree.add_child(first, child, theta).unwrap();
    assert_eq!(
        domain.free(&tree, first),
        Free::Range(0..2 * (hits[0].to + 1))
    );
    assert_eq!(domain.free(&tree, second), Free::Range(0..2 * 161));
}

#[test]
fn the_planner_solves_a_small_maze() {
    let maze = small_maze();
    assert!(
        maze.straight_line_blocked(),
        "the goal must not be in sight"
    );
    for method in ["pylic", "pylic-guided"] {
        let config = PlanConfig {
            budget_s: 120.0,
            max_calls: Some(3_000),
            ..PlanConfig::method(method).unwrap()
        };
        let result = plan(&maze, Goal::Reached, &config, Silent).unwrap();
        assert_eq!(
            result.stop,
            PlanStop::Solved,
            "{method}: {:?}",
            result.tree.census()
        );
        let solution = result.solution.as_ref().unwrap();
        // The solution reaches the goal in the plain simulator, and every hit on its path
        // happens.
        let plain = small_plain_maze();
        let run = marble_maze::trajectory(&plain, &solution.theta);
        assert!(run.goal_reached_at.is_some(), "{method}");
        assert!(solution.theta.iter().all(|x| x.abs() <= 1.0));
        for e in &solution.events {
            if let Some(h) = e.hit() {
                assert!(
                    run.collisions
                        .iter()
                        .any(|&(t, i)| i == h.obstacle && (h.from..=h.to).contains(&t)),
                    "{method}: {e} does not happen in the solution"
                );
            }
        }
        assert_eq!(result.best_progress(), 1.0);
        // The same run again gives the same result (the call budget involves no clock).
        let again = plan(&maze, Goal::Reached, &config, Silent).unwrap();
        assert_eq!(again.without_timings(), result.clone().without_timings());
    }
}

#[test]
fn planner_methods_are_named_and_an_unknown_one_is_an_error() {
    assert_eq!(PlanConfig::method("pylic").unwrap(), PlanConfig::default());
    assert_eq!(
        PlanConfig::method("pylic-guided").unwrap(),
        PlanConfig::guided()
    );
    assert_ne!(PlanConfig::default(), PlanConfig::guided());
    // A patch sets what it names and rejects what the configuration does not have.
    let patched = PlanConfig::default()
        .patched(r#"{"grow": {"revisit": true}, "solve": {"lr": 0.1}}"#)
        .unwrap();
    assert!(patched.grow.revisit && patched.solve.lr == 0.1);
    assert_eq!(patched.grow.window, PlanConfig::default().grow.window);
    let e = PlanConfig::default()
        .patched(r#"{"grow": {"goal_near": 3}}"#)
        .unwrap_err();
    assert!(e.contains("goal_near"), "{e}");
    let e = PlanConfig::method("guided").unwrap_err();
    assert!(
        e.contains("\"guided\"") && e.contains("pylic, pylic-guided"),
        "{e}"
    );
}

#[test]
fn plain_gradient_ascent_on_the_goal_alone_does_not_solve_the_small_maze() {
    // Section 2's naive approach: gradient ascent on the goal's robustness from the planner's
    // start, over all thrusts, with the same budget of steps the planner's goal SOLVE has twice.
    let maze = small_maze();
    let domain = MazeDomain::new(maze.clone());
    let gradient = GradientAscent::<40>::with_chunk(GradientOptions {
        max_steps: 300,
        ..Default::default()
    })
    .with_bounds(Bounds::uniform(maze.theta_len(), -1.0, 1.0).unwrap());
    let objective = EventObjective {
        domain: &domain,
        event: &MazeEvent::GOAL,
    };
    let report = gradient
        .solve(&objective, &start_theta(&maze, 0, 0.05))
        .unwrap();
    assert!(!report.solved(), "{report:?}");
}

#[test]
fn the_picture_shows_walls_path_contacts_and_goal() {
    let maze = traced::Maze::generate(1);
    let theta = wavy_theta(maze.theta_len(), 0.0);
    let run = Run::of(&maze, &theta);
    let doc = svg::render(&maze, &run, "test").unwrap();
    assert!(doc.starts_with("<svg") || doc.contains("<svg"));
    let contacts = svg::contacts(&run);
    assert!(!contacts.is_empty());
    // A label for every obstacle (its index) and every contact (its number), and the caption.
    let texts = doc.matches("</text>").count();
    assert_eq!(texts, 1 + maze.obstacles.len() + contacts.len());
    assert_eq!(doc.matches("<rect").count(), 1 + maze.obstacles.len());
    assert!(doc.contains("test"));
}

#[test]
fn the_cli_reports_bad_goals_and_a_spent_budget_by_exit_status() {
    let exe = env!("CARGO_BIN_EXE_marble-maze");
    let bad = Command::new(exe)
        .args(["--quiet", "--goal", r#"if_or(filter(input, id == "nope"))"#])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(1));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("unknown node ID") && err.contains("collision_check"),
        "{err}"
    );
    let spent = Command::new(exe)
        .args(["--quiet", "--budget", "0"])
        .output()
        .unwrap();
    assert_eq!(spent.status.code(), Some(2), "{spent:?}");
}

#[test]
fn the_cli_checks_configs_and_output_paths_before_planning() {
    let exe = env!("CARGO_BIN_EXE_marble-maze");
    let typo = Command::new(exe)
        .args(["--quiet", "--config", r#"{"grow": {"max_childrn": 8}}"#])
        .output()
        .unwrap();
    assert_eq!(typo.status.code(), Some(1));
    let err = String::from_utf8_lossy(&typo.stderr);
    assert!(
        err.contains("unknown field `max_childrn`") && err.contains("`max_children`"),
        "{err}"
    );
    let inf = Command::new(exe)
        .args(["--quiet", "--budget", "inf"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&inf.stderr).contains("finite, non-negative"));

    let dir = std::env::temp_dir().join(format!("marble-maze-paths-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("file"), "x").unwrap();
    let bad = dir.join("file/maze.svg");
    let out = Command::new(exe)
        .args([
            "--quiet",
            "--budget",
            "3600",
            "--svg",
            bad.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(1),
        "refused before planning: {out:?}"
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("is a file, not a folder"));

    // Missing folders are created, and said.
    let svg = dir.join("new/folder/maze.svg");
    let json = dir.join("new/maze.json");
    let ok = Command::new(exe)
        .args(["--quiet", "--budget", "0"])
        .args([
            "--svg",
            svg.to_str().unwrap(),
            "--json",
            json.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(ok.status.code(), Some(2), "{ok:?}");
    assert!(String::from_utf8_lossy(&ok.stderr).contains("created the missing folder"));
    assert!(svg.is_file() && json.is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}
