//! CHOOSE: which node the planner solves next. The two strategies of the paper's case studies,
//! and closures.

use super::dataset::Dataset;
use super::tree::{Node, NodeId, Status, Tree};

/// The CHOOSE routine of Algorithm 1: the next node to solve, or `None` to stop (nothing left).
///
/// Closures `FnMut(&Tree<E>, &Dataset) -> Option<NodeId>` are strategies. Returning the root or
/// an id not in the tree stops the planner with
/// [`PlanStop::InvalidChoice`](super::PlanStop::InvalidChoice).
pub trait Choose<E> {
    /// The next node to hand to SOLVE.
    fn choose(&mut self, tree: &Tree<E>, dataset: &Dataset) -> Option<NodeId>;
}

impl<E, F: FnMut(&Tree<E>, &Dataset) -> Option<NodeId>> Choose<E> for F {
    fn choose(&mut self, tree: &Tree<E>, dataset: &Dataset) -> Option<NodeId> {
        self(tree, dataset)
    }
}

/// The first unexplored node in depth-first order (children in GROW's order): the marble maze
/// and password case studies. Failed nodes are not retried; the planner stops when no node is
/// unexplored.
#[derive(Clone, Copy, Debug, Default)]
pub struct DepthFirst;

impl<E> Choose<E> for DepthFirst {
    fn choose(&mut self, tree: &Tree<E>, _: &Dataset) -> Option<NodeId> {
        tree.depth_first().into_iter().find(|&id| {
            tree.get(id)
                .is_some_and(|n| n.status() == Status::Unexplored)
        })
    }
}

/// The number of meaningful events a node stands for, as [`Score`] counts them by default: the
/// events on its path already achieved (the parent's depth), plus its own once it is solved.
pub fn events_on_path<E>(_: &Tree<E>, node: &Node<E>) -> f64 {
    let own = usize::from(node.status() == Status::Solved);
    (node.depth.saturating_sub(1) + own) as f64
}

/// Every non-root node scores `events(node) / times selected` and the highest is chosen: the
/// marble run's CHOOSE ("the number of collisions in that node so far divided by the number of
/// times that the node has been selected before"). A node never selected scores `+inf`; ties go
/// to more events, then to the older node. Solved nodes are selected again (SOLVE with a new seed
/// may find another solution, and GROW then adds children from it), and so are failed ones.
///
/// `events` defaults to [`events_on_path`]; a domain can count its own (the marble run counts
/// the boxes the marble hits under the node's theta).
#[derive(Clone, Debug)]
pub struct Score<F> {
    events: F,
    max_selections: Option<u32>,
}

impl<E> Score<fn(&Tree<E>, &Node<E>) -> f64> {
    /// Score by [`events_on_path`].
    pub fn by_path() -> Self {
        Score {
            events: events_on_path::<E>,
            max_selections: None,
        }
    }
}

impl<F> Score<F> {
    /// Score with a domain's own count of events of a node.
    pub fn new(events: F) -> Score<F> {
        Score {
            events,
            max_selections: None,
        }
    }

    /// Never select a node more than `n` times (the planner stops when every node has been).
    pub fn max_selections(mut self, n: u32) -> Score<F> {
        self.max_selections = Some(n);
        self
    }
}

impl<E, F: Fn(&Tree<E>, &Node<E>) -> f64> Choose<E> for Score<F> {
    fn choose(&mut self, tree: &Tree<E>, _: &Dataset) -> Option<NodeId> {
        let mut best: Option<(f64, f64, NodeId)> = None;
        for node in tree.nodes().iter().filter(|n| !n.is_root()) {
            if self.max_selections.is_some_and(|m| node.selected >= m) {
                continue;
            }
            let events = (self.events)(tree, node);
            let events = if events.is_nan() { 0.0 } else { events };
            let score = if node.selected == 0 {
                f64::INFINITY
            } else {
                events / f64::from(node.selected)
            };
            let better = match best {
                None => true,
                Some((s, e, _)) => score > s || (score == s && events > e),
            };
            if better {
                best = Some((score, events, node.id));
            }
        }
        best.map(|(_, _, id)| id)
    }
}
