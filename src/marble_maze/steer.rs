//! A route-following initial guess for new thrusts: steer the marble at the route a little
//! ahead of where it is, as a waypoint-chasing controller would, and record the thrusts.

use super::route::Route;
use marble_maze_traced::{Maze, State, clip, get_distance, step_coll, step_nocoll};
use serde::{Deserialize, Serialize};

/// Gains of the steering guess: thrust `kp * (aim - pos) - kd * vel`, clipped, where `aim` is
/// the centre of the route cell `look` cells ahead of the marble's.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Steer {
    /// Gain on the offset to the aim point.
    pub kp: f64,
    /// Gain on the velocity (damping).
    pub kd: f64,
    /// How many route cells ahead to aim.
    pub look: usize,
}

impl Default for Steer {
    fn default() -> Self {
        Steer {
            kp: 2.0,
            kd: 0.5,
            look: 1,
        }
    }
}

impl Steer {
    /// Overwrites the thrusts of steps `from..=to` of `theta` with the controller's, simulating
    /// the marble (walls included) from the state the earlier thrusts lead to.
    pub fn apply(&self, maze: &Maze, route: &Route, theta: &mut [f64], from: usize, to: usize) {
        let horizon = maze.horizon;
        let to = to.min(horizon - 1);
        let mut state = State::<f64>::initial(maze);
        let points = maze.waypoints();
        for t in 0..=to {
            if t >= from {
                let p = [state.pos.x, state.pos.y];
                let k = route.index_at(p);
                let aim = points[(k + self.look).min(points.len() - 1)];
                theta[2 * t] = (self.kp * (aim[0] - p[0]) - self.kd * state.vel.x).clamp(-1.0, 1.0);
                theta[2 * t + 1] =
                    (self.kp * (aim[1] - p[1]) - self.kd * state.vel.y).clamp(-1.0, 1.0);
            }
            let mut next = step_nocoll(maze, &state, clip(theta[2 * t], theta[2 * t + 1]));
            for i in 0..maze.obstacles.len() {
                if get_distance(&next, &maze.obstacles[i]) < 0.0 {
                    next = step_coll(maze, &next, i);
                }
            }
            state = next;
        }
    }
}
