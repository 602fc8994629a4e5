//! A simple search for thrust sequences that drive the marble along the maze's corridor route,
//! shared by the `under_actuation` example and the `solvable` test.
//!
//! Step 1 tries a family of waypoint-chasing feedback controllers (thrust towards a cell centre
//! a few cells ahead on the route, with velocity damping) and records each one's open-loop
//! thrusts. Step 2 refines the best of them by a seeded random local search on the thrusts.
//! With `contact_free` set, only runs that touch no wall before reaching the goal count.

#![allow(dead_code)]

use marble_maze::{
    Maze, SplitMix64, State, clip, get_distance, goal_distance, step_coll, step_nocoll, trajectory,
};

/// A thrust sequence found by [`search`].
pub struct Found {
    /// Thrusts, `maze.theta_len()` entries, all in `[-1, 1]`.
    pub theta: Vec<f64>,
    /// First step within the goal radius, if any.
    pub reached_at: Option<usize>,
    /// Number of wall contacts before the goal was reached (or in the whole run).
    pub contacts: usize,
}

/// Open-loop thrusts of a waypoint-chasing controller (gain `kp`, damping `kd`, aiming `look`
/// cells ahead of the furthest route cell visited so far); zero thrust once the goal is reached.
pub fn controller_theta(maze: &Maze, kp: f64, kd: f64, look: usize) -> Vec<f64> {
    let route = maze.cell_path();
    let points = maze.waypoints();
    let mut theta = vec![0.0; maze.theta_len()];
    let mut state = State::<f64>::initial(maze);
    let mut k = 0;
    for t in 0..maze.horizon {
        if state.reached {
            break;
        }
        if let Some(cell) = maze.cell_of([state.pos.x, state.pos.y])
            && let Some(j) = route.iter().position(|&c| c == cell)
        {
            k = k.max(j);
        }
        let aim = points[(k + look).min(points.len() - 1)];
        let ax = (kp * (aim[0] - state.pos.x) - kd * state.vel.x).clamp(-1.0, 1.0);
        let ay = (kp * (aim[1] - state.pos.y) - kd * state.vel.y).clamp(-1.0, 1.0);
        theta[2 * t] = ax;
        theta[2 * t + 1] = ay;
        let mut next = step_nocoll(maze, &state, clip(ax, ay));
        for i in 0..maze.obstacles.len() {
            if get_distance(&next, &maze.obstacles[i]) < 0.0 {
                next = step_coll(maze, &next, i);
            }
        }
        next.reached |= goal_distance(maze, &next) < maze.goal_radius;
        state = next;
    }
    theta
}

/// Evaluates a thrust sequence: `(score, reached_at, contacts)`, where the score is the step
/// at which the goal is reached; when it is not reached, the horizon plus how far the marble
/// still is from the goal along the corridors (cells to go, then the straight distance); and
/// infinity when `contact_free` is set and the marble touched a wall before the goal.
pub fn evaluate(maze: &Maze, theta: &[f64], contact_free: bool) -> (f64, Option<usize>, usize) {
    let run = trajectory(maze, theta);
    let end = run.goal_reached_at.unwrap_or(usize::MAX);
    let contacts = run.collisions.iter().filter(|c| c.0 <= end).count();
    let score = match run.goal_reached_at {
        _ if contact_free && contacts > 0 => f64::INFINITY,
        Some(t) => t as f64,
        None => {
            let last = run.final_state();
            let to_go = maze
                .cell_of([last.pos.x, last.pos.y])
                .and_then(|c| maze.grid.distances(maze.goal_cell)[maze.grid.index(c)])
                .unwrap_or(maze.grid.len());
            maze.horizon as f64 + to_go as f64 * maze.cell_size + goal_distance(maze, last)
        }
    };
    (score, run.goal_reached_at, contacts)
}

/// Best controller of the family, then `iterations` steps of random local search from it.
pub fn search(maze: &Maze, contact_free: bool, iterations: usize, seed: u64) -> Found {
    let mut best_theta = vec![0.0; maze.theta_len()];
    let mut best = evaluate(maze, &best_theta, contact_free).0;
    for kp in [0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 20.0, 100.0] {
        for kd in [
            0.0, 0.1, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 16.0,
        ] {
            for look in 1..=3 {
                let theta = controller_theta(maze, kp, kd, look);
                let score = evaluate(maze, &theta, contact_free).0;
                if score < best {
                    best = score;
                    best_theta = theta;
                }
            }
        }
    }
    let mut rng = SplitMix64::new(seed);
    for _ in 0..iterations {
        let mut cand = best_theta.clone();
        let len = 1 + rng.below(20);
        let from = rng.below(maze.horizon);
        let (dx, dy) = (rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5));
        for t in from..(from + len).min(maze.horizon) {
            cand[2 * t] = (cand[2 * t] + dx).clamp(-1.0, 1.0);
            cand[2 * t + 1] = (cand[2 * t + 1] + dy).clamp(-1.0, 1.0);
        }
        let score = evaluate(maze, &cand, contact_free).0;
        if score <= best {
            best = score;
            best_theta = cand;
        }
    }
    let (_, reached_at, contacts) = evaluate(maze, &best_theta, contact_free);
    Found {
        theta: best_theta,
        reached_at,
        contacts,
    }
}
