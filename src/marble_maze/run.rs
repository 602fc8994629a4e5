//! What one run of the simulator does under a theta, read off its trace: the obstacles hit in
//! order, the marble's path, and when the goal was reached.

use super::event::{COLLISION_CHECK, GOAL_REACHED};
use marble_maze_traced::{Maze, simulate, trajectory};
use pylic::trace;

/// One run of the marble under some theta.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// Contacts `(t, i)`: the `collision_check` IfNodes with positive robustness (the branch
    /// was taken: obstacle `i` penetrated at step `t`), in trace order.
    pub hits: Vec<(usize, usize)>,
    /// The marble's centre before the first step and after every step (`horizon + 1` points).
    pub positions: Vec<[f64; 2]>,
    /// The first step whose `goal_reached` IfNode has positive robustness, if any.
    pub goal_at: Option<usize>,
}

impl Run {
    /// Traces the instrumented `simulate` on `theta` (f64) and reads the hits and the goal off
    /// the trace; the positions come from `trajectory` (the same dynamics, recorded).
    pub fn of(maze: &Maze, theta: &[f64]) -> Run {
        let (_, tr) = trace::<f64, _>(|| simulate(maze, theta));
        let int = |n: &pylic::NodeRef<'_, f64>, x: &str| {
            n.var(x)
                .and_then(|v| v.as_int())
                .and_then(|v| usize::try_from(v).ok())
        };
        let mut hits = Vec::new();
        let mut goal_at = None;
        for n in tr.if_nodes() {
            let taken = n.robustness().is_some_and(|r| *r > 0.0);
            if !taken {
                continue;
            }
            if n.id() == COLLISION_CHECK {
                if let (Some(t), Some(i)) = (int(&n, "t"), int(&n, "i")) {
                    hits.push((t, i));
                }
            } else if n.id() == GOAL_REACHED && goal_at.is_none() {
                goal_at = int(&n, "t");
            }
        }
        Run {
            hits,
            positions: trajectory(maze, theta).positions(),
            goal_at,
        }
    }

    /// The first step in `from..=to` at which obstacle `obstacle` was hit.
    pub fn first_hit(&self, obstacle: usize, from: usize, to: usize) -> Option<usize> {
        self.hits
            .iter()
            .find(|&&(t, i)| i == obstacle && (from..=to).contains(&t))
            .map(|&(t, _)| t)
    }

    /// The position after step `t` (`t = None`: the start).
    pub fn position_after(&self, t: Option<usize>) -> [f64; 2] {
        let k = t.map_or(0, |t| t + 1).min(self.positions.len() - 1);
        self.positions[k]
    }
}
