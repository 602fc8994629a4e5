//! The generic simulator on forward-mode dual numbers: same values as on `f64`, derivatives that
//! match central finite differences.
#[allow(unused_extern_crates)]
extern crate marble_maze_traced as marble_maze; // added by pylic-transpiler: the copy's library is renamed

use marble_maze::{Maze, SplitMix64, goal_distance, simulate, trajectory};
use nalgebra::{Const, U1};
use num_dual::{Dual64, DualSVec64};

/// A smooth thrust schedule that drives the marble into several walls.
fn wavy_theta(maze: &Maze) -> Vec<f64> {
    (0..maze.horizon)
        .flat_map(|t| {
            let s = t as f64 * 0.05;
            [0.9 * (1.3 * s).cos(), 0.9 * (0.7 * s + 0.4).sin()]
        })
        .collect()
}

#[test]
fn dual_run_has_the_f64_value_and_the_finite_difference_derivative() {
    let maze = Maze::default_case();
    let theta = wavy_theta(&maze);
    let plain = trajectory(&maze, &theta);
    assert!(
        plain.collisions.len() >= 3,
        "the run should bounce: {:?}",
        plain.collisions
    );
    for k in [0, 1, 37, 120, 251] {
        let dual: Vec<Dual64> = theta
            .iter()
            .enumerate()
            .map(|(j, &x)| {
                let d = Dual64::from_re(x);
                if j == k { d.derivative() } else { d }
            })
            .collect();
        let end = simulate(&maze, &dual);
        let end_f = plain.final_state();
        assert_eq!(end.pos.x.re, end_f.pos.x);
        assert_eq!(end.pos.y.re, end_f.pos.y);
        assert_eq!(end.reached, end_f.reached);

        let h = 1e-6;
        let mut up = theta.clone();
        let mut down = theta.clone();
        up[k] += h;
        down[k] -= h;
        let (pu, pd) = (simulate(&maze, &up).pos, simulate(&maze, &down).pos);
        let fd = (pu - pd) / (2.0 * h);
        let ad = [end.pos.x.eps, end.pos.y.eps];
        for axis in 0..2 {
            let tol = 1e-5 * (1.0 + fd[axis].abs());
            assert!(
                (ad[axis] - fd[axis]).abs() < tol,
                "theta[{k}], axis {axis}: dual {} vs finite difference {}",
                ad[axis],
                fd[axis]
            );
        }
    }
}

#[test]
fn vector_dual_gradient_of_the_goal_distance() {
    const N: usize = 8;
    let maze = Maze::default_case();
    let mut rng = SplitMix64::new(11);
    let theta: Vec<f64> = (0..maze.theta_len())
        .map(|_| rng.uniform(-0.9, 0.9))
        .collect();
    let first = 40; // differentiate with respect to theta[first..first + N]
    let dual: Vec<DualSVec64<N>> = theta
        .iter()
        .enumerate()
        .map(|(j, &x)| {
            let d = DualSVec64::<N>::from_re(x);
            if (first..first + N).contains(&j) {
                d.derivative(j - first)
            } else {
                d
            }
        })
        .collect();
    let g = goal_distance(&maze, &simulate(&maze, &dual));
    assert_eq!(g.re, goal_distance(&maze, &simulate(&maze, &theta)));
    let grad = g.eps.unwrap_generic(Const::<N>, U1);
    for j in 0..N {
        let h = 1e-6;
        let mut up = theta.clone();
        let mut down = theta.clone();
        up[first + j] += h;
        down[first + j] -= h;
        let fd = (goal_distance(&maze, &simulate(&maze, &up))
            - goal_distance(&maze, &simulate(&maze, &down)))
            / (2.0 * h);
        assert!(
            (grad[j] - fd).abs() < 1e-5 * (1.0 + fd.abs()),
            "{j}: {} vs {fd}",
            grad[j]
        );
    }
    assert!(grad.iter().all(|x| x.is_finite()));
}
