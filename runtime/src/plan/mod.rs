//! The tree planner of Algorithm 1: a search over sequences of meaningful events.
//!
//! A case study supplies a [`Domain`] (its events, their robustness, the goal, GROW and the
//! progress of a node), a SOLVE routine ([`NodeSolver`]: [`Cmaes`](crate::solve::Cmaes) or
//! [`GradientAscent`](crate::solve::GradientAscent)) and a CHOOSE strategy ([`Choose`]:
//! [`DepthFirst`] or [`Score`], or a closure); the [`Planner`] owns the budget and the loop and
//! returns a [`PlanResult`] holding the solution, the tree, the record `D`, and the progress
//! metric over time. An [`Observer`] sees every SOLVE outcome while it runs.
//!
//! For the simple case, [`TextDomain`] is a whole domain made of a traced simulator and events
//! and a goal written as text predicates, with a GROW that offers the user's events in turn.
//!
//! ```
//! use pylic::plan::{Domain, NodeId, Planner, Tree};
//! use pylic::solve::{Bounds, Budget, Cmaes, CmaesOptions};
//!
//! /// Two "switches" at theta[0] > 0.5 and theta[1] > 0.5; the goal needs both.
//! struct Switches;
//! #[derive(Clone, Debug, PartialEq)]
//! enum Ev { Switch(usize), Both }
//! impl Domain for Switches {
//!     type Event = Ev;
//!     fn robustness(&self, e: &Ev, t: &[f64]) -> f64 {
//!         match e {
//!             Ev::Switch(i) => t[*i] - 0.5,
//!             Ev::Both => (t[0] - 0.5).min(t[1] - 0.5),
//!         }
//!     }
//!     fn goal(&self) -> Ev { Ev::Both }
//!     fn grow(&self, _: &Tree<Ev>, _: NodeId, t: &[f64]) -> Vec<Ev> {
//!         let mut next: Vec<Ev> = (0..2).filter(|&i| t[i] <= 0.5).map(Ev::Switch).collect();
//!         next.push(Ev::Both);
//!         next
//!     }
//!     fn progress(&self, _: &Tree<Ev>, _: NodeId, t: &[f64]) -> f64 {
//!         (0..2).filter(|&i| t[i] > 0.5).count() as f64 / 2.0
//!     }
//! }
//!
//! let solver = Cmaes::new(CmaesOptions::default()).with_bounds(Bounds::uniform(2, 0.0, 1.0).unwrap());
//! let result = Planner::new(&Switches, &solver).budget(Budget::calls(10_000)).run(&[0.0, 0.0]).unwrap();
//! assert!(result.solved());
//! assert_eq!(result.best_progress(), 1.0);
//! ```

mod choose;
mod dataset;
mod domain;
mod observer;
mod planner;
mod result;
mod solver;
mod text_domain;
mod tree;

pub use choose::{Choose, DepthFirst, Score, events_on_path};
pub use dataset::{Dataset, Entry};
pub use domain::{DifferentiableDomain, Domain, EventObjective};
pub use observer::{Observer, Silent, Update, UpdateKind};
pub use planner::{PlanError, PlanOptions, Planner};
pub use result::{Best, PlanResult, PlanStop, ProgressSample, Round, Solution};
pub use solver::NodeSolver;
pub use text_domain::{GOAL, Grow, TextDomain, TextError, TextEvent};
pub use tree::{Attempt, Node, NodeId, Status, Tree};
