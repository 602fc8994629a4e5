//! Reverse-mode gradients through the instrumented marble maze (the case study whose simulator
//! is differentiable; the marble run and password locomotion step rapier, a black box for
//! CMA-ES, and have no differentiable path) against forward mode and central finite
//! differences, on windows where only some thrusts are free; and planner results that do not
//! depend on the thread count.

use marble_maze_traced::Maze;
use pylic::plan::EventObjective;
use pylic::solve::{Differentiable, gradient, gradient_reverse};
use pylic_cases::marble_maze::{Goal, Hit, MazeDomain, MazeEvent, PlanConfig, plan};

fn wavy(len: usize, phase: f64) -> Vec<f64> {
    (0..len)
        .map(|k| (0.9 * ((k as f64) * 0.37 + phase).sin()).clamp(-0.95, 0.95))
        .collect()
}

#[test]
fn reverse_mode_matches_forward_mode_and_finite_differences_on_windows() {
    let domain = MazeDomain::new(Maze::default_case());
    let events = [
        MazeEvent::Hit {
            hit: Hit {
                obstacle: 4,
                from: 0,
                to: 99,
            },
            keep: None,
        },
        MazeEvent::Hit {
            hit: Hit {
                obstacle: 7,
                from: 40,
                to: 140,
            },
            keep: Some(Hit {
                obstacle: 4,
                from: 0,
                to: 60,
            }),
        },
        MazeEvent::Goal { keep: None },
    ];
    let windows: [std::ops::Range<usize>; 3] = [0..400, 80..200, 390..400];
    let mut agree_fd = 0usize;
    let mut total = 0usize;
    for (k, event) in events.iter().enumerate() {
        let objective = EventObjective {
            domain: &domain,
            event,
        };
        let theta = wavy(400, k as f64);
        for w in &windows {
            let free: Vec<usize> = w.clone().collect();
            let rev = gradient_reverse(&objective, &theta, &free).unwrap();
            let fwd = gradient::<8, _>(&objective, &theta, &free).unwrap();
            assert_eq!(rev.rho, fwd.rho);
            assert_eq!(rev.grad.len(), free.len());
            for (a, b) in rev.grad.iter().zip(&fwd.grad) {
                assert!(
                    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0),
                    "{a} vs {b}"
                );
            }
            // Central differences, on a few coordinates of the window (the simulator is only
            // piecewise smooth: a contact that switches inside the stencil breaks the
            // difference, not the derivative).
            for (j, &i) in free.iter().enumerate().step_by(7) {
                let h = 1e-6;
                let (mut up, mut down) = (theta.clone(), theta.clone());
                up[i] += h;
                down[i] -= h;
                let fd = (objective.eval::<f64>(&up) - objective.eval::<f64>(&down)) / (2.0 * h);
                total += 1;
                if (fd - rev.grad[j]).abs() <= 1e-4 * fd.abs().max(1.0) {
                    agree_fd += 1;
                }
            }
        }
    }
    assert!(
        agree_fd * 10 >= total * 9,
        "reverse mode agrees with central differences on {agree_fd} of {total} coordinates"
    );
}

#[test]
fn the_planner_gives_the_same_result_on_one_and_two_threads() {
    let maze = Maze::default_case();
    let config = PlanConfig {
        budget_s: 600.0,
        max_calls: Some(150),
        ..PlanConfig::default()
    };
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| plan(&maze, Goal::Reached, &config, pylic::plan::Silent).unwrap())
    };
    let (one, mut two) = (run(1), run(2));
    assert!(one.tree.len() > 1);
    assert_eq!((one.threads, two.threads), (1, 2));
    two.threads = one.threads;
    // (compared without printing both: a maze result holds thousands of numbers)
    assert!(
        one.without_timings() == two.without_timings(),
        "the planner's result depends on the thread count"
    );
}
