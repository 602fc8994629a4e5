//! The search tree of Algorithm 1: nodes are (meaningful event, theta) problems, rooted at
//! `(⊤, θ0)`.

use crate::solve::SolveReport;
use serde::{Deserialize, Serialize};

/// A node's index in its [`Tree`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(transparent)]
pub struct NodeId(pub usize);

impl NodeId {
    /// The root, `(⊤, θ0)`.
    pub const ROOT: NodeId = NodeId(0);
}

/// What became of a node.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Status {
    /// Never handed to SOLVE.
    Unexplored,
    /// Some SOLVE attempt found a theta where the event happens (the root always is).
    Solved,
    /// Every SOLVE attempt so far failed.
    Failed,
}

/// One SOLVE call on a node.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Attempt {
    /// The seed the solver was given.
    pub seed: u64,
    /// The solver's report (stop reason, best robustness and theta, calls, time).
    pub report: SolveReport,
    /// Robustness of the goal at the solver's theta, when the attempt succeeded and the budget
    /// allowed the check (ISSOLUTION is `goal_rho > 0`).
    pub goal_rho: Option<f64>,
    /// The domain's progress at the solver's theta, when the attempt succeeded.
    pub progress: Option<f64>,
    /// Children GROW added from this attempt's theta.
    pub children: Vec<NodeId>,
}

impl Attempt {
    /// The attempt of `report`, made with `seed`, before ISSOLUTION, progress and GROW have
    /// filled in the rest (no goal robustness, no progress, no children yet).
    pub fn new(seed: u64, report: SolveReport) -> Attempt {
        Attempt {
            seed,
            report,
            goal_rho: None,
            progress: None,
            children: Vec::new(),
        }
    }

    /// True when the event happens at the attempt's theta.
    pub fn solved(&self) -> bool {
        self.report.solved()
    }
}

/// A node: the problem "make `event` happen, starting from `start`".
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Node<E> {
    /// This node's index.
    pub id: NodeId,
    /// The parent; `None` for the root.
    pub parent: Option<NodeId>,
    /// Children in the order GROW returned them (over all successful attempts).
    pub children: Vec<NodeId>,
    /// Events from the root to here (0 for the root).
    pub depth: usize,
    /// The meaningful event; `None` for the root (`⊤`).
    pub event: Option<E>,
    /// The theta SOLVE starts from: the parent's solution (θ0 for the root).
    pub start: Vec<f64>,
    /// SOLVE calls on this node, in order.
    pub attempts: Vec<Attempt>,
    /// How often CHOOSE selected this node.
    pub selected: u32,
}

impl<E> Node<E> {
    /// True for the root.
    pub fn is_root(&self) -> bool {
        self.parent.is_none()
    }

    /// Solved, failed or unexplored.
    pub fn status(&self) -> Status {
        if self.is_root() || self.attempts.iter().any(Attempt::solved) {
            Status::Solved
        } else if self.attempts.is_empty() {
            Status::Unexplored
        } else {
            Status::Failed
        }
    }

    /// The theta of the first successful attempt (the start for the root).
    pub fn solution(&self) -> Option<&[f64]> {
        if self.is_root() {
            return Some(&self.start);
        }
        self.attempts
            .iter()
            .find(|a| a.solved())
            .map(|a| a.report.best_theta.as_slice())
    }

    /// The best robustness over all attempts.
    pub fn best_rho(&self) -> Option<f64> {
        self.attempts
            .iter()
            .filter_map(|a| a.report.best_rho)
            .fold(None, |b, r| Some(b.map_or(r, |b: f64| b.max(r))))
    }

    /// The best progress over the successful attempts.
    pub fn progress(&self) -> Option<f64> {
        self.attempts
            .iter()
            .filter_map(|a| a.progress)
            .fold(None, |b, p| Some(b.map_or(p, |b: f64| b.max(p))))
    }

    /// Simulator calls spent on this node.
    pub fn calls(&self) -> u64 {
        self.attempts.iter().map(|a| a.report.calls).sum()
    }

    /// Wall time spent solving this node, in seconds.
    pub fn elapsed_s(&self) -> f64 {
        self.attempts.iter().map(|a| a.report.elapsed_s).sum()
    }
}

/// The search tree.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tree<E> {
    nodes: Vec<Node<E>>,
}

impl<E: Clone> Tree<E> {
    /// A tree holding only the root `(⊤, theta0)`.
    pub fn new(theta0: Vec<f64>) -> Tree<E> {
        Tree {
            nodes: vec![Node {
                id: NodeId::ROOT,
                parent: None,
                children: Vec::new(),
                depth: 0,
                event: None,
                start: theta0,
                attempts: Vec::new(),
                selected: 0,
            }],
        }
    }

    /// Adds a child of `parent` for `event`, starting from `start`. `None` when `parent` is not
    /// in the tree.
    pub fn add_child(&mut self, parent: NodeId, event: E, start: Vec<f64>) -> Option<NodeId> {
        let depth = self.get(parent)?.depth + 1;
        let id = NodeId(self.nodes.len());
        self.nodes.push(Node {
            id,
            parent: Some(parent),
            children: Vec::new(),
            depth,
            event: Some(event),
            start,
            attempts: Vec::new(),
            selected: 0,
        });
        self.nodes[parent.0].children.push(id);
        Some(id)
    }

    /// The sequence of events from the root to `id` (the root's `⊤` left out).
    pub fn events(&self, id: NodeId) -> Vec<E> {
        self.path(id)
            .into_iter()
            .filter_map(|n| self.get(n).and_then(|n| n.event.clone()))
            .collect()
    }
}

impl<E> Tree<E> {
    /// The root.
    pub fn root(&self) -> &Node<E> {
        &self.nodes[0]
    }

    /// A node, if `id` is in the tree.
    pub fn get(&self, id: NodeId) -> Option<&Node<E>> {
        self.nodes.get(id.0)
    }

    pub(crate) fn get_mut(&mut self, id: NodeId) -> Option<&mut Node<E>> {
        self.nodes.get_mut(id.0)
    }

    /// All nodes, by id (creation order).
    pub fn nodes(&self) -> &[Node<E>] {
        &self.nodes
    }

    /// Number of nodes, the root included.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Never true: a tree has its root.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Node ids from the root to `id`, both included (empty when `id` is not in the tree).
    pub fn path(&self, id: NodeId) -> Vec<NodeId> {
        let mut path = Vec::new();
        let mut cur = self.get(id).map(|n| n.id);
        while let Some(c) = cur {
            if path.len() > self.nodes.len() {
                break; // a cycle (only possible in a hand-edited tree)
            }
            path.push(c);
            cur = self.get(c).and_then(|n| n.parent);
        }
        path.reverse();
        path
    }

    /// Node ids in depth-first pre-order (children in the order GROW returned them).
    pub fn depth_first(&self) -> Vec<NodeId> {
        let mut out = Vec::with_capacity(self.nodes.len());
        let mut stack = vec![NodeId::ROOT];
        while let Some(id) = stack.pop() {
            let Some(node) = self.get(id) else { continue };
            if out.len() > self.nodes.len() {
                break; // a cycle (only possible in a hand-edited tree)
            }
            out.push(id);
            stack.extend(node.children.iter().rev());
        }
        out
    }

    /// How many nodes have each status: `(unexplored, solved, failed)`.
    pub fn census(&self) -> (usize, usize, usize) {
        self.nodes
            .iter()
            .fold((0, 0, 0), |(u, s, f), n| match n.status() {
                Status::Unexplored => (u + 1, s, f),
                Status::Solved => (u, s + 1, f),
                Status::Failed => (u, s, f + 1),
            })
    }
}
