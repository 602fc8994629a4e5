//! The marble run's meaningful events and their trace predicates.
//!
//! The only event the paper's marble-run planner uses is "the marble collides with box `j`":
//! the `if` labelled `box_hit` in `sims/marble_run/src/sim.rs` is taken while the loop variable
//! `b` is `j`. In Rust and as text:
//!
//! ```
//! use pylic_cases::marble_run::{RunEvent, hit_predicate};
//! let p = hit_predicate(3, None);
//! assert_eq!(p.to_string(), r#"if_or(filter(input, id == "box_hit" && b == 3))"#);
//! let by = hit_predicate(3, Some(200));
//! assert_eq!(by.to_string(), r#"if_or(filter(input, id == "box_hit" && b == 3 && step <= 200))"#);
//! assert_eq!(RunEvent::HitBox { b: 3, by: Some(200) }.to_string(), "hit box 3 by step 200");
//! ```
//!
//! Its robustness is the largest `CONTACT_TOLERANCE - d` over the steps at which box `j` was
//! tested, `d` being the signed distance between the marble and the box: positive exactly when
//! the marble touched it, and otherwise minus how close it came (less the tolerance), which is
//! what CMA-ES climbs. The optional deadline `step <= by` is the time window of the paper's
//! Listing 2 ("collide with obstacle 3 between timesteps 0 and 60"); GROW sets it so that the
//! boxes left can still be reached before the episode ends (see [`super::MarbleRun`]). The goal
//! is the conjunction over all boxes, without deadlines ([`all_boxes_predicate`]).

use pylic::predicate::{Predicate, filter, id, if_or, input, var};
use serde::{Deserialize, Serialize};
use std::fmt;

/// The ID of the labelled `if` that tests a collision between the marble and a box.
pub const BOX_HIT_ID: &str = "box_hit";

/// A meaningful event of the marble run.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum RunEvent {
    /// The marble collides with box `b` ([`hit_predicate`]), by step `by` when given.
    HitBox {
        /// The box index, as in `Task::boxes`.
        b: usize,
        /// The last step at which the hit counts (`None`: any step).
        by: Option<usize>,
    },
    /// The task's goal: by default every box hit ([`all_boxes_predicate`]), or the predicate
    /// given on the command line.
    Goal,
}

impl fmt::Display for RunEvent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunEvent::HitBox { b, by: None } => write!(f, "hit box {b}"),
            RunEvent::HitBox { b, by: Some(s) } => write!(f, "hit box {b} by step {s}"),
            RunEvent::Goal => write!(f, "goal"),
        }
    }
}

/// `if_or(filter(input, id == "box_hit" && b == j))`: the marble collides with box `j`; with
/// `by`, `&& step <= by` is added: it does so by step `by`.
pub fn hit_predicate(j: usize, by: Option<usize>) -> Predicate<f64> {
    let f = id(BOX_HIT_ID) & var("b").eq(j as f64);
    match by {
        Some(s) => if_or(filter(input(), f & var("step").le(s as f64))),
        None => if_or(filter(input(), f)),
    }
}

/// The conjunction of [`hit_predicate`] over boxes `0..boxes`: every box is hit (the marble
/// run's goal). Its robustness is the smallest of the boxes' robustness values.
///
/// # Panics
///
/// If `boxes` is 0.
pub fn all_boxes_predicate(boxes: usize) -> Predicate<f64> {
    assert!(boxes > 0, "a marble-run task has at least one box");
    (1..boxes).fold(hit_predicate(0, None), |p, j| p & hit_predicate(j, None))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_forms_round_trip() {
        let p = all_boxes_predicate(2);
        let text = r#"if_or(filter(input, id == "box_hit" && b == 0)) && if_or(filter(input, id == "box_hit" && b == 1))"#;
        assert_eq!(p.to_string(), text);
        assert_eq!(text.parse::<Predicate<f64>>().unwrap(), p);
    }
}
