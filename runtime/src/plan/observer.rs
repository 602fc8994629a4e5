//! Watching the planner while it runs (progress bars, logs, JSON lines).

use super::tree::{Node, Tree};
use crate::solve::Budget;
use std::time::Duration;

/// What just happened.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UpdateKind {
    /// SOLVE succeeded on the node; GROW added its children (the node's last attempt says which).
    Solved,
    /// SOLVE failed on the node.
    Failed,
    /// The node's theta satisfies the goal: the planner stops with this solution.
    Solution,
}

/// A snapshot handed to an [`Observer`] after every SOLVE.
#[derive(Debug)]
pub struct Update<'a, E> {
    /// What happened.
    pub kind: UpdateKind,
    /// The node that was solved (its last attempt is the one just made).
    pub node: &'a Node<E>,
    /// The whole tree so far.
    pub tree: &'a Tree<E>,
    /// Simulator calls spent so far.
    pub calls: u64,
    /// Wall time since the planner started.
    pub elapsed: Duration,
    /// Best progress so far, in `[0, 1]`.
    pub best_progress: f64,
    /// The planner's budget.
    pub budget: &'a Budget,
}

/// Called by the planner after every SOLVE. Closures `FnMut(&Update<E>)` are observers.
pub trait Observer<E> {
    /// Receives one update.
    fn observe(&mut self, update: &Update<'_, E>);
}

impl<E, F: FnMut(&Update<'_, E>)> Observer<E> for F {
    fn observe(&mut self, update: &Update<'_, E>) {
        self(update)
    }
}

/// An observer that ignores everything.
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;

impl<E> Observer<E> for Silent {
    fn observe(&mut self, _: &Update<'_, E>) {}
}
