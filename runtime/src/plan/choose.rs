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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::tree::Attempt;
    use crate::solve::{SolveReport, StopReason};

    fn attempt(solved: bool) -> Attempt {
        let rho = if solved { 1.0 } else { -1.0 };
        Attempt::new(
            0,
            SolveReport::one_call(StopReason::Success, Some(rho), vec![0.0]),
        )
    }

    /// root -> a -> (a1, a2), root -> b
    fn tree() -> Tree<&'static str> {
        let mut t = Tree::new(vec![0.0]);
        let a = t.add_child(NodeId::ROOT, "a", vec![0.0]).unwrap();
        t.add_child(NodeId::ROOT, "b", vec![0.0]).unwrap();
        t.add_child(a, "a1", vec![0.0]).unwrap();
        t.add_child(a, "a2", vec![0.0]).unwrap();
        t
    }

    fn mark(t: &mut Tree<&'static str>, id: usize, solved: bool, selected: u32) {
        let n = t.get_mut(NodeId(id)).unwrap();
        n.attempts.push(attempt(solved));
        n.selected = selected;
    }

    #[test]
    fn depth_first_takes_the_first_unexplored_node_in_pre_order() {
        let mut t = tree();
        let d = Dataset::default();
        assert_eq!(
            t.depth_first(),
            vec![NodeId(0), NodeId(1), NodeId(3), NodeId(4), NodeId(2)]
        );
        assert_eq!(DepthFirst.choose(&t, &d), Some(NodeId(1)));
        mark(&mut t, 1, true, 1);
        assert_eq!(DepthFirst.choose(&t, &d), Some(NodeId(3)));
        mark(&mut t, 3, false, 1);
        assert_eq!(DepthFirst.choose(&t, &d), Some(NodeId(4)));
        mark(&mut t, 4, false, 1);
        assert_eq!(DepthFirst.choose(&t, &d), Some(NodeId(2)));
        mark(&mut t, 2, false, 1);
        assert_eq!(DepthFirst.choose(&t, &d), None);
    }

    #[test]
    fn score_is_events_over_selections_with_unselected_first() {
        let mut t = tree();
        let d = Dataset::default();
        let mut s = Score::by_path();
        // all unselected: +inf; ties go to more events (a1, a2 have one event behind them)
        assert_eq!(s.choose(&t, &d), Some(NodeId(3)));
        mark(&mut t, 1, true, 1); // a: 1 event / 1
        mark(&mut t, 2, false, 1); // b: 0 / 1
        mark(&mut t, 3, false, 1); // a1: 1 / 1
        mark(&mut t, 4, true, 3); // a2: 2 / 3
        // a and a1 tie at 1 with one event each: the older one
        assert_eq!(s.choose(&t, &d), Some(NodeId(1)));
        t.get_mut(NodeId(1)).unwrap().selected = 4; // a: 1/4
        assert_eq!(s.choose(&t, &d), Some(NodeId(3)));
        t.get_mut(NodeId(3)).unwrap().selected = 2; // a1: 1/2
        assert_eq!(s.choose(&t, &d), Some(NodeId(4))); // a2: 2/3
        let mut capped = Score::by_path().max_selections(2);
        // a (4), a2 (3) and a1 (2) are at the cap; b (1) is left
        assert_eq!(capped.choose(&t, &d), Some(NodeId(2)));
        t.get_mut(NodeId(2)).unwrap().selected = 2;
        assert_eq!(capped.choose(&t, &d), None);
        // a domain's own count of events
        let mut by_name = Score::new(
            |_: &Tree<&'static str>, n: &Node<&'static str>| {
                if n.event == Some("b") { 100.0 } else { 0.0 }
            },
        );
        assert_eq!(by_name.choose(&t, &d), Some(NodeId(2)));
    }
}
