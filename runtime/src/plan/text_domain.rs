//! A planning domain written as text: events and a goal given as trace predicates over a
//! labelled simulator, so that planning on one's own simulator needs no hand-written
//! [`Domain`].
//!
//! ```
//! use pylic::plan::{Planner, TextDomain};
//! use pylic::solve::{Bounds, Budget, Cmaes, CmaesOptions};
//! # use pylic::instrument::Iteration;
//! // What the transpiler makes of a simulator whose two switches are labelled `switch`:
//! // `for i in 0..2 { // ID: switch
//! //     if theta[i] > 0.5 { .. } }`
//! fn simulate(theta: &[f64]) {
//!     for i in 0..2usize {
//! #       let _it = Iteration::begin("loop", ::pylic::site![i]);
//!         let x = theta[i];
//! #       let _ =
//!         ::pylic::site![x].record_if("switch", ::pylic::gt!(x, 0.5));
//!     }
//! }
//!
//! let domain = TextDomain::new(simulate, &[0.0, 0.0])
//!     .event("first", r#"if_or(filter(input, id == "switch" && i == 0))"#).unwrap()
//!     .event("second", r#"if_or(filter(input, id == "switch" && i == 1))"#).unwrap()
//!     .goal(r#"if_or(filter(input, id == "switch" && i == 0)) && if_or(filter(input, id == "switch" && i == 1))"#).unwrap();
//! let solver = Cmaes::new(CmaesOptions::default()).with_bounds(Bounds::uniform(2, 0.0, 1.0).unwrap());
//! let result = Planner::new(&domain, &solver).budget(Budget::calls(20_000)).run(&[0.0, 0.0]).unwrap();
//! assert!(result.solved());
//! ```
//!
//! The events are given in one of two ways ([`Grow`]):
//! - [`Grow::Offer`] (the default): from every solved node, GROW runs the simulator once and
//!   offers each event not yet on the node's path that does not already happen there, in the
//!   order the events were given, then the goal;
//! - [`Grow::Sequence`] ([`TextDomain::in_order`]): the events are a plan skeleton, each node
//!   offers the next event of the list, and the last one the goal.
//!
//! A node asks for its event *and* every event on its path (the robustness is their minimum),
//! so what was achieved on the way is kept. Progress is the paper's: the fraction of the
//! user's events that happen at a theta, over their number plus one for the goal (1 once the
//! goal holds).

use super::domain::Domain;
use super::tree::{NodeId, Tree};
use crate::predicate::{Functions, Predicate, Schema};
use serde::{Deserialize, Serialize};
use std::fmt;

/// An event of a [`TextDomain`]: the user's event `name` (or [`GOAL`]), asked for together
/// with the events achieved before it on the path (`keep`).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct TextEvent {
    /// The event's name as given to [`TextDomain::event`], or [`GOAL`].
    pub name: String,
    /// The events of the path before this one, which must still happen.
    pub keep: Vec<String>,
}

/// The name of the goal event.
pub const GOAL: &str = "goal";

/// How a [`TextDomain`] grows the tree.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Grow {
    /// Offer every event not on the path and not yet happening, then the goal.
    #[default]
    Offer,
    /// Offer the next event of the list, then (after the last) the goal.
    Sequence,
}

/// A predicate of a [`TextDomain`] that cannot be used, with the event it belongs to.
#[derive(Debug)]
pub struct TextError {
    /// The event (or [`GOAL`]).
    pub event: String,
    /// What is wrong: a parse error with its position in the text, or an unknown ID or
    /// variable with what the probe traces have; `None` for a name that is taken.
    pub error: Option<crate::predicate::Error>,
}

impl fmt::Display for TextError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.error {
            Some(e) => write!(f, "event `{}`: {e}", self.event),
            None => write!(f, "event `{}`: the name is taken", self.event),
        }
    }
}

impl std::error::Error for TextError {}

/// A [`Domain`] made of a traced simulator and text predicates (see the module docs).
pub struct TextDomain<F> {
    simulate: F,
    schema: Schema,
    functions: Functions<f64>,
    events: Vec<(String, Predicate<f64>)>,
    goal: Option<Predicate<f64>>,
    grow: Grow,
}

impl<F: Fn(&[f64]) + Sync> TextDomain<F> {
    /// A domain over `simulate`, which runs the instrumented simulator on a theta. The
    /// simulator is run once on `probe` to learn its node IDs and variables, against which
    /// every predicate is checked (add more with [`TextDomain::probe`]).
    pub fn new(simulate: F, probe: &[f64]) -> Self {
        let (_, trace) = crate::trace::<f64, _>(|| simulate(probe));
        TextDomain {
            simulate,
            schema: Schema::from_trace(&trace),
            functions: Functions::new(),
            events: Vec::new(),
            goal: None,
            grow: Grow::Offer,
        }
    }

    /// Also learns the IDs and variables of a run on `theta` (for labels that run only there).
    pub fn probe(mut self, theta: &[f64]) -> Self {
        let (_, trace) = crate::trace::<f64, _>(|| (self.simulate)(theta));
        self.schema.add_trace(&trace);
        self
    }

    /// Makes the user functions of `functions` callable from the predicates that follow.
    pub fn functions(mut self, functions: Functions<f64>) -> Self {
        self.functions = functions;
        self
    }

    /// Adds the event `name`, the trace predicate `text` (its text form, as
    /// [`Predicate::parse`] reads it). An error names the event and the position in `text`, or
    /// the unknown ID or variable; a name used twice, or [`GOAL`], is an error.
    pub fn event(mut self, name: &str, text: &str) -> Result<Self, TextError> {
        let p = self.parse(name, text)?;
        if name == GOAL || self.events.iter().any(|(n, _)| n == name) {
            return Err(TextError {
                event: name.to_string(),
                error: None,
            });
        }
        self.events.push((name.to_string(), p));
        Ok(self)
    }

    /// Sets the goal, the trace predicate `text`.
    pub fn goal(mut self, text: &str) -> Result<Self, TextError> {
        self.goal = Some(self.parse(GOAL, text)?);
        Ok(self)
    }

    /// GROW offers the events in the order given, one after the other ([`Grow::Sequence`]).
    pub fn in_order(mut self) -> Self {
        self.grow = Grow::Sequence;
        self
    }

    /// Sets how GROW offers events.
    pub fn grow_by(mut self, grow: Grow) -> Self {
        self.grow = grow;
        self
    }

    /// The names of the events, in the order given.
    pub fn event_names(&self) -> impl Iterator<Item = &str> {
        self.events.iter().map(|(n, _)| n.as_str())
    }

    /// The names of the user's events that happen when the simulator runs on `theta`.
    pub fn happening(&self, theta: &[f64]) -> Vec<String> {
        let trace = self.run(theta);
        self.events
            .iter()
            .filter(|(_, p)| p.robustness(&trace) > 0.0)
            .map(|(n, _)| n.clone())
            .collect()
    }

    fn parse(&self, name: &str, text: &str) -> Result<Predicate<f64>, TextError> {
        Predicate::parse_bound(text, &self.functions, &self.schema).map_err(|error| TextError {
            event: name.to_string(),
            error: Some(error),
        })
    }

    fn run(&self, theta: &[f64]) -> crate::Trace<f64> {
        crate::trace::<f64, _>(|| (self.simulate)(theta)).1
    }

    fn predicate(&self, name: &str) -> &Predicate<f64> {
        if name == GOAL {
            return self.goal_predicate();
        }
        self.events
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, p)| p)
            .unwrap_or_else(|| panic!("no event `{name}` in this TextDomain"))
    }

    fn goal_predicate(&self) -> &Predicate<f64> {
        self.goal
            .as_ref()
            .expect("TextDomain::goal must be set before planning")
    }
}

impl<F: Fn(&[f64]) + Sync> Domain for TextDomain<F> {
    type Event = TextEvent;

    fn robustness(&self, event: &TextEvent, theta: &[f64]) -> f64 {
        let trace = self.run(theta);
        let mut rho = self.predicate(&event.name).robustness(&trace);
        for k in &event.keep {
            rho = rho.min(self.predicate(k).robustness(&trace));
        }
        rho
    }

    fn goal(&self) -> TextEvent {
        // Checked here so that a missing goal fails before the search starts.
        let _ = self.goal_predicate();
        TextEvent {
            name: GOAL.to_string(),
            keep: Vec::new(),
        }
    }

    fn grow(&self, tree: &Tree<TextEvent>, node: NodeId, theta: &[f64]) -> Vec<TextEvent> {
        let mut done: Vec<String> = match tree.events(node).pop() {
            Some(last) => {
                let mut d = last.keep;
                d.push(last.name);
                d
            }
            None => Vec::new(),
        };
        if done.iter().any(|d| d == GOAL) {
            return Vec::new();
        }
        let child = |name: &str, keep: &[String]| TextEvent {
            name: name.to_string(),
            keep: keep.to_vec(),
        };
        let mut out = Vec::new();
        match self.grow {
            Grow::Sequence => match self.events.iter().find(|(n, _)| !done.contains(n)) {
                Some((n, _)) => out.push(child(n, &done)),
                None => out.push(child(GOAL, &done)),
            },
            Grow::Offer => {
                let happening = self.happening(theta);
                for (n, _) in &self.events {
                    if !done.contains(n) && !happening.contains(n) {
                        out.push(child(n, &done));
                    }
                }
                done.retain(|d| d != GOAL);
                out.push(child(GOAL, &done));
            }
        }
        out
    }

    fn progress(&self, _tree: &Tree<TextEvent>, _node: NodeId, theta: &[f64]) -> f64 {
        self.happening(theta).len() as f64 / (self.events.len() + 1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::instrument::Iteration;
    use crate::plan::Planner;
    use crate::solve::{Bounds, Budget, Cmaes, CmaesOptions};

    /// Two switches at `theta[i] > 0.5`; the goal `done` needs both.
    // `i` is the loop variable the events' predicates read (`i == 0`), so it stays a range loop.
    #[allow(clippy::needless_range_loop)]
    fn simulate(theta: &[f64]) {
        let mut on = 0;
        for i in 0..2usize {
            let _it = Iteration::begin("loop", crate::site![i]);
            let x = theta[i];
            if crate::site![x].record_if("switch", crate::gt!(x, 0.5)) {
                on += 1;
            }
        }
        let _ = crate::site![on].record_if("done", crate::ge!(on, 2));
    }

    fn domain() -> TextDomain<fn(&[f64])> {
        TextDomain::new(simulate as fn(&[f64]), &[0.0, 0.0])
            .event("a", r#"if_or(filter(input, id == "switch" && i == 0))"#)
            .unwrap()
            .event("b", r#"if_or(filter(input, id == "switch" && i == 1))"#)
            .unwrap()
            .goal(r#"if_or(filter(input, id == "done"))"#)
            .unwrap()
    }

    fn solver() -> Cmaes {
        Cmaes::new(CmaesOptions::default()).with_bounds(Bounds::uniform(2, 0.0, 1.0).unwrap())
    }

    #[test]
    fn offer_grows_the_events_not_happening_then_the_goal() {
        let d = domain();
        let tree = Tree::new(vec![0.0, 0.0]);
        let names = |v: Vec<TextEvent>| v.into_iter().map(|e| e.name).collect::<Vec<_>>();
        assert_eq!(
            names(d.grow(&tree, NodeId::ROOT, &[0.0, 0.0])),
            ["a", "b", "goal"]
        );
        assert_eq!(
            names(d.grow(&tree, NodeId::ROOT, &[0.9, 0.0])),
            ["b", "goal"]
        );
        assert_eq!(d.progress(&tree, NodeId::ROOT, &[0.9, 0.0]), 1.0 / 3.0);
    }

    #[test]
    fn a_node_keeps_the_events_of_its_path() {
        let d = domain();
        let ev = TextEvent {
            name: "b".into(),
            keep: vec!["a".into()],
        };
        assert!(d.robustness(&ev, &[0.9, 0.9]) > 0.0);
        assert!(d.robustness(&ev, &[0.1, 0.9]) < 0.0);
    }

    #[test]
    fn plans_with_both_grows() {
        for d in [domain(), domain().in_order()] {
            let r = Planner::new(&d, &solver())
                .budget(Budget::calls(20_000))
                .run(&[0.0, 0.0])
                .unwrap();
            assert!(r.solved(), "{:?}", r.stop);
            let s = r.solution.as_ref().unwrap();
            // The goal may hold at the node of the last switch already (ISSOLUTION is checked
            // after every success), so the path ends with the goal or with a switch.
            assert!(!s.events.is_empty());
            assert_eq!(d.happening(&s.theta), ["a", "b"]);
        }
        let seq = domain().in_order();
        let tree = Tree::new(vec![0.0, 0.0]);
        let first = seq.grow(&tree, NodeId::ROOT, &[0.0, 0.0]);
        assert_eq!(first.len(), 1);
        assert_eq!(first[0].name, "a");
    }

    #[test]
    fn unknown_ids_and_bad_text_are_errors_naming_the_event() {
        let d = TextDomain::new(simulate as fn(&[f64]), &[0.0, 0.0]);
        let e = d
            .event("x", r#"if_or(filter(input, id == "swtich"))"#)
            .err()
            .unwrap();
        let msg = e.to_string();
        assert!(
            msg.starts_with("event `x`:") && msg.contains("swtich"),
            "{msg}"
        );
        let d = TextDomain::new(simulate as fn(&[f64]), &[0.0, 0.0]);
        let e = d.goal("if_or(filter(input, ").err().unwrap();
        assert!(e.to_string().starts_with("event `goal`:"), "{e}");
        let d = TextDomain::new(simulate as fn(&[f64]), &[0.0, 0.0]);
        assert!(
            d.event(GOAL, r#"if_or(filter(input, id == "done"))"#)
                .is_err()
        );
    }
}
