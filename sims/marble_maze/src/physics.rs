//! The marble's state and one step of its dynamics: free flight, wall distance and bounce.
//!
//! All functions are generic over the scalar `S` so that the same code runs on `f64` and on a
//! forward-mode dual number.

use nalgebra::{RealField, Vector2};

use crate::geometry::{Obstacle, disc_box_contact, disc_box_distance};
use crate::maze::Maze;

/// The marble's state: a disc with a position and a velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State<S> {
    /// Position of the marble's centre.
    pub pos: Vector2<S>,
    /// Velocity of the marble.
    pub vel: Vector2<S>,
    /// Radius of the marble (a constant, carried so that a wall distance needs only the state
    /// and the obstacle).
    pub radius: f64,
    /// Whether the marble has been within the goal radius at some step so far.
    pub reached: bool,
}

impl<S: RealField + Copy> State<S> {
    /// The marble at rest at the maze's start.
    pub fn initial(maze: &Maze) -> Self {
        Self {
            pos: Vector2::new(
                S::from_subset(&maze.start[0]),
                S::from_subset(&maze.start[1]),
            ),
            vel: Vector2::zeros(),
            radius: maze.radius,
            reached: false,
        }
    }

    /// The same state with every scalar reduced to its `f64` value (drops derivatives).
    pub fn to_f64(&self) -> State<f64> {
        State {
            pos: self.pos.map(|x| x.to_subset_unchecked()),
            vel: self.vel.map(|x| x.to_subset_unchecked()),
            radius: self.radius,
            reached: self.reached,
        }
    }
}

/// The action of one step: each thrust component clipped to `[-1, 1]`.
pub fn clip<S: RealField + Copy>(x: S, y: S) -> Vector2<S> {
    let one = S::one();
    Vector2::new(x.clamp(-one, one), y.clamp(-one, one))
}

/// One step ignoring walls (semi-implicit Euler):
/// `vel += (max_thrust * action - drag * vel) * dt`, then `pos += vel * dt`.
pub fn step_nocoll<S: RealField + Copy>(
    maze: &Maze,
    state: &State<S>,
    action: Vector2<S>,
) -> State<S> {
    let dt = S::from_subset(&maze.dt);
    let thrust = S::from_subset(&maze.max_thrust);
    let drag = S::from_subset(&maze.drag);
    let vel = state.vel + (action * thrust - state.vel * drag) * dt;
    State {
        pos: state.pos + vel * dt,
        vel,
        ..*state
    }
}

/// Signed distance from the marble's surface to an obstacle; negative when penetrating.
pub fn get_distance<S: RealField + Copy>(state: &State<S>, obs: &Obstacle) -> S {
    disc_box_distance(obs, &state.pos, state.radius)
}

/// Resolves a contact with obstacle `i`: pushes the marble out of the box along the contact
/// normal until it just touches, and, if it moves into the wall, reflects the normal component
/// of its velocity scaled by the restitution.
pub fn step_coll<S: RealField + Copy>(maze: &Maze, state: &State<S>, i: usize) -> State<S> {
    let (dist, normal) = disc_box_contact(&maze.obstacles[i], &state.pos, state.radius);
    let mut next = *state;
    if dist < S::zero() {
        next.pos -= normal * dist;
    }
    let vn = next.vel.dot(&normal);
    if vn < S::zero() {
        let bounce = S::one() + S::from_subset(&maze.restitution);
        next.vel -= normal * (vn * bounce);
    }
    next
}

/// Euclidean distance from the marble's centre to the goal point (zero, with zero derivative,
/// exactly at the goal, where the square root is not differentiable).
pub fn goal_distance<S: RealField + Copy>(maze: &Maze, state: &State<S>) -> S {
    let dx = state.pos.x - S::from_subset(&maze.goal[0]);
    let dy = state.pos.y - S::from_subset(&maze.goal[1]);
    let d2 = dx * dx + dy * dy;
    if d2 > S::zero() { d2.sqrt() } else { S::zero() }
}
