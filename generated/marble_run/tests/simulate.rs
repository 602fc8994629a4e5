//! Behaviour of `simulate`: determinism, scripted hits, misses, robustness to any theta, and
//! scripted solutions of tasks 1-3.
#[allow(unused_extern_crates)]
extern crate marble_run_traced as marble_run; // added by pylic-transpiler: the copy's library is renamed

use marble_run::{
    CONTACT_TOLERANCE, Outcome, TASK_COUNT, Task, platform_from_theta, simulate, task,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Every number of an outcome as bits, so that equality means bit-identical.
fn bits(o: &Outcome) -> (Vec<bool>, Vec<(usize, usize)>, Vec<u64>) {
    let mut numbers = Vec::new();
    numbers.extend(o.path.iter().flatten().map(|v| v.to_bits()));
    numbers.extend(o.platforms.iter().flatten().map(|v| v.to_bits()));
    numbers.extend(o.closest.iter().map(|v| v.to_bits()));
    (o.hit.clone(), o.hit_order.clone(), numbers)
}

/// A theta whose platforms are drawn uniformly inside the scene bounds.
fn random_theta(task: &Task, rng: &mut ChaCha8Rng) -> Vec<f64> {
    (0..task.theta_len())
        .map(|i| {
            if i % 2 == 0 {
                rng.random_range(task.bounds.x_min..task.bounds.x_max)
            } else {
                rng.random_range(task.bounds.y_min..task.bounds.y_max)
            }
        })
        .collect()
}

/// Pads the scripted platforms with zeros up to the task's theta length.
fn padded(task: &Task, platforms: &[f64]) -> Vec<f64> {
    let mut theta = platforms.to_vec();
    theta.resize(task.theta_len(), 0.0);
    theta
}

#[test]
fn same_theta_gives_bit_identical_runs() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for n in 1..=TASK_COUNT {
        let task = task(n);
        for _ in 0..5 {
            let theta = random_theta(&task, &mut rng);
            assert_eq!(
                bits(&simulate(&task, &theta)),
                bits(&simulate(&task, &theta))
            );
        }
    }
}

#[test]
fn a_ramp_towards_the_box_hits_it() {
    let task = task(1);
    // A ramp under the drop point, sloping down to the right onto the box.
    let theta = padded(&task, &[0.0, 9.0, 2.0, 8.0]);
    let outcome = simulate(&task, &theta);
    assert_eq!(outcome.hit, vec![true]);
    assert_eq!(outcome.hit_order.len(), 1);
    let (step, b) = outcome.hit_order[0];
    assert_eq!(b, 0);
    assert!(outcome.closest[0] < CONTACT_TOLERANCE);
    // The marble takes about a second to roll down the ramp onto the box.
    assert!((30..120).contains(&step), "hit at step {step}");
    // Platform 1 is placed at the hit, as given (the zeros are clamped into the scene).
    assert_eq!(outcome.platforms.len(), 2);
    assert_eq!(outcome.platforms[0], [0.0, 9.0, 2.0, 8.0]);
}

#[test]
fn a_ramp_away_from_the_boxes_hits_nothing() {
    for n in 1..=TASK_COUNT {
        let task = task(n);
        // A ramp under the drop point, sloping down to the left out of the scene.
        let theta = padded(&task, &[0.0, 8.5, 1.5, 9.0]);
        let outcome = simulate(&task, &theta);
        assert!(
            outcome.hit_order.is_empty(),
            "task {n}: {:?}",
            outcome.hit_order
        );
        assert_eq!(outcome.platforms.len(), 1);
        let [x, _] = *outcome.path.last().unwrap();
        assert!(x < task.bounds.x_min, "task {n}: marble ended at x = {x}");
        assert!(
            outcome.path.len() < task.max_steps,
            "episode ends once out of bounds"
        );
    }
}

#[test]
fn any_theta_is_valid() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let specials = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e300,
        -1e300,
        f64::MIN_POSITIVE,
        0.0,
        -0.0,
    ];
    for n in 1..=TASK_COUNT {
        let task = task(n);
        for round in 0..40 {
            let theta: Vec<f64> = (0..task.theta_len())
                .map(|_| match round % 3 {
                    0 => rng.random_range(-50.0..50.0),
                    1 => specials[rng.random_range(0..specials.len())],
                    _ => rng.random_range(-1.0..1.0) * 10f64.powi(rng.random_range(-5..40)),
                })
                .collect();
            let outcome = simulate(&task, &theta);
            assert_eq!(outcome.hit.len(), task.boxes.len());
            assert!(outcome.path.iter().flatten().all(|v| v.is_finite()));
            let b = task.bounds;
            for p in &outcome.platforms {
                assert!(p[0] >= b.x_min && p[0] <= b.x_max && p[2] >= b.x_min && p[2] <= b.x_max);
                assert!(p[1] >= b.y_min && p[1] <= b.y_max && p[3] >= b.y_min && p[3] <= b.y_max);
                assert!((p[2] - p[0]).hypot(p[3] - p[1]) <= task.max_platform_length + 1e-9);
            }
        }
    }
}

#[test]
fn platforms_are_placed_at_first_hits() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for n in 1..=TASK_COUNT {
        let task = task(n);
        for _ in 0..20 {
            let theta = random_theta(&task, &mut rng);
            let outcome = simulate(&task, &theta);
            assert_eq!(outcome.platforms.len(), outcome.hits() + 1);
            for (k, platform) in outcome.platforms.iter().enumerate() {
                assert_eq!(
                    *platform,
                    platform_from_theta(&task, &theta[4 * k..4 * k + 4])
                );
            }
            let mut seen = vec![false; task.boxes.len()];
            for window in outcome.hit_order.windows(2) {
                assert!(window[0].0 <= window[1].0, "hit order is by step");
            }
            for &(_, b) in &outcome.hit_order {
                assert!(!seen[b], "a box is hit at most once");
                seen[b] = true;
            }
            assert_eq!(seen, outcome.hit);
        }
    }
}

/// Hand-made solutions of tasks 1-3 (the platforms that matter; the rest is padding): a ramp
/// from under the drop point onto box 0, then a platform that carries the marble to box 1.
const SOLUTIONS: [(usize, &[f64]); 3] = [
    (1, &[0.0, 9.0, 2.0, 8.0]),
    (2, &[0.0, 9.0, 2.0, 8.0, 2.5, 7.2, 4.8, 7.8]),
    (3, &[0.0, 9.0, 2.0, 8.0, 3.5, 6.3, 6.0, 5.3]),
];

#[test]
fn scripted_solutions_solve_tasks_1_to_3() {
    for (n, platforms) in SOLUTIONS {
        let task = task(n);
        let outcome = simulate(&task, &padded(&task, platforms));
        assert!(
            outcome.solved(),
            "task {n}: hit order {:?}",
            outcome.hit_order
        );
        let order: Vec<usize> = outcome.hit_order.iter().map(|&(_, b)| b).collect();
        let in_rows: Vec<usize> = task.rows.concat();
        assert_eq!(
            order, in_rows,
            "task {n}: boxes are hit row by row, left to right"
        );
    }
}

#[test]
fn scripted_solutions_are_not_knife_edge() {
    for (n, platforms) in SOLUTIONS {
        let task = task(n);
        for i in 0..platforms.len() {
            for delta in [-0.03, 0.03] {
                let mut theta = padded(&task, platforms);
                theta[i] += delta;
                assert!(
                    simulate(&task, &theta).solved(),
                    "task {n}: theta[{i}] += {delta}"
                );
            }
        }
    }
}

#[test]
fn random_search_solves_task_1() {
    let task = task(1);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let found = (0..2000).any(|_| simulate(&task, &random_theta(&task, &mut rng)).solved());
    assert!(found);
}

/// In this crate the label comment is on its `if` line; in an instrumented copy of it (which
/// runs these same tests, and has no comments left) the label is the ID of one recorded `if`.
#[test]
fn the_only_label_is_box_hit_on_its_if_line() {
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut labels = Vec::new();
    let mut recorded = Vec::new();
    for entry in std::fs::read_dir(src).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        if text.starts_with("// @generated") {
            recorded.extend(text.matches("\"box_hit\", [").map(str::to_string));
            continue;
        }
        for line in text.lines().filter(|l| l.contains("// ID:")) {
            labels.push(line.trim().to_string());
        }
    }
    if recorded.is_empty() {
        assert_eq!(labels, ["if d < CONTACT_TOLERANCE { // ID: box_hit"]);
    } else {
        assert!(labels.is_empty(), "{labels:?}");
        assert_eq!(recorded.len(), 1);
    }
}
