//! The meaningful events of the marble maze and their trace predicates (Listing 2 style).

use super::goal::Goal;
use pylic::Scalar;
use pylic::predicate::{Predicate, filter, id, if_or, input, var};
use serde::{Deserialize, Serialize};
use std::fmt;

/// ID of the collision check in `simulate` (`if v < 0 { // ID: collision_check`); its
/// prog_state holds the signed distance `v`, and through the loop scopes the step `t` and the
/// obstacle index `i`.
pub const COLLISION_CHECK: &str = "collision_check";

/// ID of the goal check in `simulate` (`if g < goal_radius { // ID: goal_reached`); its
/// prog_state holds the goal distance `g` and the step `t`.
pub const GOAL_REACHED: &str = "goal_reached";

/// "The marble hits obstacle `obstacle` at some step `t` with `from <= t <= to`".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Hit {
    /// Index into `maze.obstacles`.
    pub obstacle: usize,
    /// First step of the window.
    pub from: usize,
    /// Last step of the window (inclusive).
    pub to: usize,
}

impl Hit {
    /// Listing 2 with this hit's obstacle and window:
    /// `if_or(filter(input, id == "collision_check" && t >= from && t <= to && i == obstacle))`.
    /// Its robustness is the largest penetration `-v` of the obstacle over the window (when
    /// negative: minus the closest approach).
    pub fn predicate<S>(&self) -> Predicate<S> {
        if_or(filter(
            input(),
            id(COLLISION_CHECK)
                & var("t").ge(self.from as i64)
                & var("t").le(self.to as i64)
                & var("i").eq(self.obstacle as i64),
        ))
    }

    /// The same hit with its window ending at `to` (or earlier).
    pub fn until(self, to: usize) -> Hit {
        Hit {
            to: self.to.min(to),
            ..self
        }
    }
}

/// A meaningful event of the marble maze, as a node of the planner's tree asks SOLVE for it.
///
/// Besides its own event a node *keeps* its parent's hit: SOLVE may change the thrusts from
/// the start of the parent's window on (so that, for instance, the approach to the last wall
/// can be bent to set up the next bounce), and its predicate is the conjunction of both, so
/// that every event on the path from the root still happens at the solution.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum MazeEvent {
    /// Hit an obstacle in the window that follows the parent's event (and keep the parent's
    /// hit).
    Hit {
        /// The new hit.
        hit: Hit,
        /// The parent's hit, which must still happen (none for children of the root).
        keep: Option<Hit>,
    },
    /// Reach the goal: the domain's goal predicate (by default the `goal_reached` check at any
    /// step), and keep the parent's hit.
    Goal {
        /// The parent's hit, which must still happen (none for the task's goal itself and for
        /// children of the root).
        keep: Option<Hit>,
    },
}

impl MazeEvent {
    /// The task's goal, ISSOLUTION's predicate.
    pub const GOAL: MazeEvent = MazeEvent::Goal { keep: None };

    /// The new hit, for a hit event.
    pub fn hit(&self) -> Option<&Hit> {
        match self {
            MazeEvent::Hit { hit, .. } => Some(hit),
            MazeEvent::Goal { .. } => None,
        }
    }

    /// The parent's hit that the event keeps.
    pub fn keep(&self) -> Option<&Hit> {
        match self {
            MazeEvent::Hit { keep, .. } | MazeEvent::Goal { keep } => keep.as_ref(),
        }
    }

    /// The event's trace predicate: its own (a [`Hit::predicate`] or `goal`'s) and, when it
    /// keeps the parent's hit, `&&` that hit's.
    pub fn predicate<S: Scalar>(&self, goal: &Goal) -> Predicate<S> {
        let own = match self {
            MazeEvent::Hit { hit, .. } => hit.predicate(),
            MazeEvent::Goal { .. } => goal.predicate(),
        };
        match self.keep() {
            Some(k) => own & k.predicate(),
            None => own,
        }
    }
}

/// The default goal: the `goal_reached` check held at some step,
/// `if_or(filter(input, id == "goal_reached"))`; its robustness is the largest
/// `goal_radius - g` of the run.
pub fn goal_reached<S>() -> Predicate<S> {
    if_or(filter(input(), id(GOAL_REACHED)))
}

impl fmt::Display for Hit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "hit obstacle {} in steps {}..={}",
            self.obstacle, self.from, self.to
        )
    }
}

impl fmt::Display for MazeEvent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MazeEvent::Hit { hit, .. } => write!(f, "{hit}")?,
            MazeEvent::Goal { .. } => f.write_str("reach the goal")?,
        }
        if let Some(k) = self.keep() {
            write!(
                f,
                " (keeping obstacle {} in {}..={})",
                k.obstacle, k.from, k.to
            )?;
        }
        Ok(())
    }
}
