//! The meaningful events of password locomotion and their trace predicates (Listing 2 style).
//!
//! "Press button `j` next, after the current events" is the paper's Listing 2 with the
//! simulator's `button_press` check: `if_or(filter(input, id == "button_press" && i == j &&
//! t > s && t <= e && n == m))`, where `s` is the step of the parent's press, `e` closes a
//! window of [`GrowOptions::window`](super::GrowOptions) steps after it, and `m` is the number
//! of presses up to `s` (`n`, captured by the check, counts the presses before it): the
//! records of steps after `s` before any other button is pressed. Its robustness is the largest
//! `r - d` over them: positive when the torso's centre gets inside button `j`'s disc before it
//! enters another one, otherwise minus the closest approach to it (beyond the radius). So a
//! stray press on the way (which would change the keypad's sequence) does not count as
//! success. "Reach the target" is the `goal_reached` check after the parent's press.

use pylic::predicate::{Predicate, filter, id, if_or, input, var};
use serde::{Deserialize, Serialize};
use std::fmt;

/// ID of the labelled `if` that tests whether the torso's centre is within a button's disc
/// (`if d < r { // ID: button_press`); its prog_state holds `d` and `r`, and through the loop
/// scopes the step `t` and the button `i`.
pub const BUTTON_PRESS: &str = "button_press";

/// ID of the labelled `if` taken when the robot's torso enters a button's disc it was not in at the
/// step before (the edge of a press); through the loop scopes it sees `t` and `i`.
pub const NEW_PRESS: &str = "new_press";

/// ID of the labelled `if` taken at the press that completes the password (the walls open).
pub const PASSWORD_ENTERED: &str = "password_entered";

/// ID of the goal check (`if g < target_radius { // ID: goal_reached`); its prog_state holds
/// `g` and the step `t`.
pub const GOAL_REACHED: &str = "goal_reached";

/// A meaningful event of password locomotion, as a node of the planner's tree asks SOLVE for
/// it.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum PasswordEvent {
    /// The torso's centre gets inside button `button`'s disc at a step `t` with
    /// `after < t <= by` (`after`: the parent's press; `None` for children of the root,
    /// meaning from step 0), before any other press: as press number `presses + 1`.
    Press {
        /// The button, as in `Task::buttons`.
        button: usize,
        /// The presses before this one (the parent's and its ancestors').
        presses: usize,
        /// The step of the parent's press (`None`: the start).
        after: Option<usize>,
        /// The last step of the window (inclusive).
        by: usize,
    },
    /// The torso's centre gets inside the target's disc after step `after` (`None`: at any
    /// step; the task's goal).
    Goal {
        /// The step of the parent's press (`None`: the start).
        after: Option<usize>,
        /// Whether GROW read the walls open by the parent's press off the parent's trace (the
        /// `password_entered` branch taken). The predicate does not read it; GROW orders the
        /// children by it and SOLVE may give such a goal its own call cap
        /// ([`SolveSettings::open_goal_calls`](super::SolveSettings::open_goal_calls)).
        /// Absent in JSON written before it: false.
        #[serde(default)]
        open: bool,
    },
    /// Every one of these events at once, the conjunction of their predicates (robustness:
    /// the least of theirs). Never a node's own event: it is what SOLVE is asked for when a
    /// retry frees the parent's segments too (the named variant retry-with-parent,
    /// [`PasswordDomain::solve_event`](pylic::plan::Domain::solve_event)): the parent's event and
    /// the node's, so that the parent's press still happens, in its window, as the same press
    /// number.
    All(Vec<PasswordEvent>),
}

impl PasswordEvent {
    /// The task's goal, ISSOLUTION's predicate: the target reached at any step.
    pub const GOAL: PasswordEvent = PasswordEvent::Goal {
        after: None,
        open: false,
    };

    /// The step of the parent's press that this event comes after (`None`: the start).
    /// For [`PasswordEvent::All`], the earliest of its events' (`None` when any is from the
    /// start).
    pub fn after(&self) -> Option<usize> {
        match self {
            PasswordEvent::Press { after, .. } | PasswordEvent::Goal { after, .. } => *after,
            PasswordEvent::All(events) => events.iter().map(PasswordEvent::after).min().flatten(),
        }
    }

    /// The button to press, for a press event (for [`PasswordEvent::All`], its last event's).
    pub fn button(&self) -> Option<usize> {
        match self {
            PasswordEvent::Press { button, .. } => Some(*button),
            PasswordEvent::Goal { .. } => None,
            PasswordEvent::All(events) => events.last().and_then(PasswordEvent::button),
        }
    }

    /// The event's trace predicate: [`press_predicate`] or [`goal_predicate`].
    pub fn predicate(&self) -> Predicate<f64> {
        match self {
            PasswordEvent::Press {
                button,
                presses,
                after,
                by,
            } => press_predicate(*button, *presses, *after, *by),
            PasswordEvent::Goal { after, .. } => goal_predicate(*after),
            PasswordEvent::All(events) => all_predicate(events),
        }
    }
}

/// The conjunction of the events' predicates, in their order (`p1 && p2 && ...`).
///
/// # Panics
///
/// If `events` is empty (there is no predicate that is always true in Table 1).
pub fn all_predicate(events: &[PasswordEvent]) -> Predicate<f64> {
    events
        .iter()
        .map(PasswordEvent::predicate)
        .reduce(|p, q| p & q)
        .expect("PasswordEvent::All holds at least one event")
}

/// `if_or(filter(input, id == "button_press" && i == j && t > s && t <= by && n == m))`:
/// button `j` pressed after step `s` (the clause is left out for `None`) and by step `by`, as
/// the next press after the first `m`.
pub fn press_predicate(j: usize, m: usize, after: Option<usize>, by: usize) -> Predicate<f64> {
    let f = id(BUTTON_PRESS) & var("i").eq(j as i64);
    let f = match after {
        Some(s) => f & var("t").gt(s as i64),
        None => f,
    };
    if_or(filter(
        input(),
        f & var("t").le(by as i64) & var("n").eq(m as i64),
    ))
}

/// `if_or(filter(input, id == "goal_reached" && t > s))` (without the clause for `None`):
/// the target reached after step `s`. Its robustness is the largest `target_radius - g`.
pub fn goal_predicate(after: Option<usize>) -> Predicate<f64> {
    match after {
        Some(s) => if_or(filter(input(), id(GOAL_REACHED) & var("t").gt(s as i64))),
        None => if_or(filter(input(), id(GOAL_REACHED))),
    }
}

impl fmt::Display for PasswordEvent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PasswordEvent::Press {
                button,
                presses,
                after: Some(s),
                by,
            } => write!(
                f,
                "press button {button} next (press {}) in steps {}..={by}",
                presses + 1,
                s + 1
            ),
            PasswordEvent::Press {
                button,
                presses,
                after: None,
                by,
            } => write!(
                f,
                "press button {button} next (press {}) by step {by}",
                presses + 1
            ),
            PasswordEvent::Goal {
                after: Some(s),
                open,
            } => {
                write!(f, "reach the target after step {s}")?;
                if *open {
                    f.write_str(" (the walls open)")?;
                }
                Ok(())
            }
            PasswordEvent::Goal { after: None, .. } => f.write_str("reach the target"),
            PasswordEvent::All(events) => {
                for (k, e) in events.iter().enumerate() {
                    if k > 0 {
                        f.write_str(", then ")?;
                    }
                    write!(f, "{e}")?;
                }
                Ok(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_forms_round_trip() {
        let p = press_predicate(2, 1, Some(40), 190);
        let text = r#"if_or(filter(input, id == "button_press" && i == 2 && t > 40 && t <= 190 && n == 1))"#;
        assert_eq!(p.to_string(), text);
        assert_eq!(text.parse::<Predicate<f64>>().unwrap(), p);
        assert_eq!(
            goal_predicate(None).to_string(),
            r#"if_or(filter(input, id == "goal_reached"))"#
        );
        let both = PasswordEvent::All(vec![
            PasswordEvent::Press {
                button: 1,
                presses: 0,
                after: None,
                by: 499,
            },
            PasswordEvent::Press {
                button: 2,
                presses: 1,
                after: Some(40),
                by: 540,
            },
        ]);
        let text = r#"if_or(filter(input, id == "button_press" && i == 1 && t <= 499 && n == 0)) && if_or(filter(input, id == "button_press" && i == 2 && t > 40 && t <= 540 && n == 1))"#;
        assert_eq!(both.predicate().to_string(), text);
        assert_eq!(text.parse::<Predicate<f64>>().unwrap(), both.predicate());
        assert_eq!((both.after(), both.button()), (None, Some(2)));
        assert_eq!(
            both.to_string(),
            "press button 1 next (press 1) by step 499, then press button 2 next (press 2) in steps 41..=540"
        );
    }
}
