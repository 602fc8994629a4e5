//! The simulation loop of Listing 1 of the paper, and a recording variant for plotting.

use nalgebra::RealField;

use crate::maze::Maze;
use crate::physics::{State, clip, get_distance, goal_distance, step_coll, step_nocoll};

/// Simulates the marble for `maze.horizon` steps under the thrusts `theta` and returns the final
/// state (Listing 1).
///
/// `theta` is flat, `[x0, y0, x1, y1, ...]`; entries are clipped to `[-1, 1]`, so any finite
/// value is valid. The collision check is labelled `collision_check` and the goal check
/// `goal_reached` for the tracing transpiler.
///
/// # Panics
/// If `theta.len() != maze.theta_len()`.
// rustfmt would move each node label comment onto the line after its `if`; the transpiler reads
// a label from the line of the node it names, so this function is formatted by hand.
#[rustfmt::skip]
pub fn simulate<S: RealField + Copy>(maze: &Maze, theta: &[S]) -> State<S> {
    check_theta_len(maze, theta.len());
    let mut state = State::initial(maze);
    for t in 0..maze.horizon {
        let action = clip(theta[2 * t], theta[2 * t + 1]);
        let mut new_state = step_nocoll(maze, &state, action);
        for i in 0..maze.obstacles.len() {
            let v = get_distance(&new_state, &maze.obstacles[i]);
            if v < S::zero() { // ID: collision_check
                new_state = step_coll(maze, &new_state, i);
            }
        }
        let g = goal_distance(maze, &new_state);
        if g < S::from_subset(&maze.goal_radius) { // ID: goal_reached
            new_state.reached = true;
        }
        state = new_state;
    }
    state
}

/// Everything a plot of one run needs: the state at every step and the contacts in order.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory<S> {
    /// `horizon + 1` states: the initial state, then the state after each step.
    pub states: Vec<State<S>>,
    /// Contacts as `(t, i)`: at step `t` the marble penetrated obstacle `i` and was bounced;
    /// in the order they were resolved.
    pub collisions: Vec<(usize, usize)>,
    /// First step whose resulting state lies within the goal radius, if any.
    pub goal_reached_at: Option<usize>,
}

impl<S: RealField + Copy> Trajectory<S> {
    /// The final state (equal to what [`simulate`] returns).
    pub fn final_state(&self) -> &State<S> {
        self.states
            .last()
            .expect("a trajectory holds the initial state")
    }

    /// Marble centre positions as `f64` pairs, one per state.
    pub fn positions(&self) -> Vec<[f64; 2]> {
        self.states
            .iter()
            .map(|s| {
                let p = s.to_f64().pos;
                [p.x, p.y]
            })
            .collect()
    }
}

/// Runs the same dynamics as [`simulate`] and records every state and contact.
///
/// # Panics
/// If `theta.len() != maze.theta_len()`.
pub fn trajectory<S: RealField + Copy>(maze: &Maze, theta: &[S]) -> Trajectory<S> {
    check_theta_len(maze, theta.len());
    let mut state = State::initial(maze);
    let mut out = Trajectory {
        states: Vec::with_capacity(maze.horizon + 1),
        collisions: Vec::new(),
        goal_reached_at: None,
    };
    out.states.push(state);
    for t in 0..maze.horizon {
        let action = clip(theta[2 * t], theta[2 * t + 1]);
        let mut new_state = step_nocoll(maze, &state, action);
        for i in 0..maze.obstacles.len() {
            if get_distance(&new_state, &maze.obstacles[i]) < S::zero() {
                new_state = step_coll(maze, &new_state, i);
                out.collisions.push((t, i));
            }
        }
        if goal_distance(maze, &new_state) < S::from_subset(&maze.goal_radius) {
            new_state.reached = true;
            out.goal_reached_at.get_or_insert(t);
        }
        state = new_state;
        out.states.push(state);
    }
    out
}

/// Panics with a clear message when `theta` has the wrong length.
fn check_theta_len(maze: &Maze, len: usize) {
    assert_eq!(
        len,
        maze.theta_len(),
        "theta must hold 2 * horizon = {} thrust components, got {len}",
        maze.theta_len()
    );
}
