//! What the planner returns: the solution (if any), the best partial result, the whole tree,
//! timings, calls, and the progress metric over time. Serialisable to JSON and back.

use super::dataset::Dataset;
use super::tree::{NodeId, Tree};
use crate::solve::{Exhausted, FailureCounts};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// Why the planner stopped.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PlanStop {
    /// A node's theta satisfies the goal.
    Solved,
    /// A limit of the planner's budget was reached.
    Budget(Exhausted),
    /// CHOOSE had nothing left to choose.
    TreeExhausted,
    /// The limit on SOLVE calls ([`PlanOptions::max_attempts`](super::PlanOptions)) was reached.
    AttemptLimit,
    /// CHOOSE returned the root or a node that is not in the tree.
    InvalidChoice(NodeId),
    /// SOLVE rejected its input for a node (for example the free coordinates the domain gave do
    /// not fit theta). The tree so far is kept.
    SolverError {
        /// The node.
        node: NodeId,
        /// The solver's message.
        message: String,
    },
}

/// The paper's "progress" at some point of the run: the best fraction of the task solved so far.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProgressSample {
    /// Seconds since the planner started.
    pub elapsed_s: f64,
    /// Simulator calls spent so far.
    pub calls: u64,
    /// Best progress so far, in `[0, 1]`.
    pub progress: f64,
}

/// The solution: a theta satisfying the goal, and the meaningful events that led to it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Solution<E> {
    /// The node whose theta satisfies the goal.
    pub node: NodeId,
    /// The theta.
    pub theta: Vec<f64>,
    /// The goal's robustness at `theta` (positive).
    pub goal_rho: f64,
    /// The events on the path from the root to `node`, in order.
    pub events: Vec<E>,
}

/// The best partial result: the solved node with the highest progress (the first one reached on
/// ties; the root when nothing was solved).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Best<E> {
    /// The node.
    pub node: NodeId,
    /// Its theta.
    pub theta: Vec<f64>,
    /// Its progress.
    pub progress: f64,
    /// The events on the path from the root to it.
    pub events: Vec<E>,
}

/// Everything a planner run produced.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanResult<E> {
    /// Why it stopped.
    pub stop: PlanStop,
    /// The solution, when the goal was reached.
    pub solution: Option<Solution<E>>,
    /// The best partial result (the solution's node when solved).
    pub best: Best<E>,
    /// The search tree with every node's attempts (outcome, robustness, stop reason, calls,
    /// time).
    pub tree: Tree<E>,
    /// The record `D` of successes and failures, in order.
    pub dataset: Dataset,
    /// Best progress over time: a sample at the start, at every improvement, and at the end.
    pub progress: Vec<ProgressSample>,
    /// Simulator calls spent: by SOLVE, and one per goal check.
    pub calls: u64,
    /// Wall time, in seconds.
    pub elapsed_s: f64,
    /// Failed evaluations in all SOLVE calls, by reason.
    pub failures: FailureCounts,
    /// Panics in the domain's GROW or progress (caught; GROW then adds no child, progress is 0).
    pub domain_panics: u64,
    /// The planner's seed.
    pub seed: u64,
    /// Threads of the rayon pool the planner ran on.
    pub threads: usize,
    /// The rounds before the last, oldest first, when the planner restarted on an exhausted
    /// tree ([`PlanOptions::restart_when_exhausted`](super::PlanOptions)); `tree` and `dataset`
    /// are the last round's.
    #[serde(default = "Vec::new", skip_serializing_if = "Vec::is_empty")]
    pub restarts: Vec<Round<E>>,
}

/// A round of a planner run that ended with its tree exhausted and was followed by a restart.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Round<E> {
    /// The seed its SOLVE calls were derived from.
    pub seed: u64,
    /// Its search tree.
    pub tree: Tree<E>,
    /// Its record `D`.
    pub dataset: Dataset,
    /// Its best partial result (node ids are of its tree).
    pub best: Best<E>,
    /// Simulator calls of the whole run when it ended.
    pub calls: u64,
    /// Seconds into the run when it ended.
    pub elapsed_s: f64,
}

impl<E> PlanResult<E> {
    /// True when the goal was reached.
    pub fn solved(&self) -> bool {
        self.solution.is_some()
    }

    /// The solution's theta, else the best partial one.
    pub fn theta(&self) -> &[f64] {
        match &self.solution {
            Some(s) => &s.theta,
            None => &self.best.theta,
        }
    }

    /// The best progress reached.
    pub fn best_progress(&self) -> f64 {
        self.best.progress
    }

    /// The trees of every round, oldest first (one unless the planner restarted).
    pub fn trees(&self) -> impl Iterator<Item = &Tree<E>> + '_ {
        self.restarts
            .iter()
            .map(|r| &r.tree)
            .chain(std::iter::once(&self.tree))
    }

    /// Nodes in every round's tree.
    pub fn nodes(&self) -> usize {
        self.trees().map(Tree::len).sum()
    }

    /// (unexplored, solved, failed) nodes over every round's tree ([`Tree::census`]).
    pub fn census(&self) -> (usize, usize, usize) {
        self.trees()
            .map(Tree::census)
            .fold((0, 0, 0), |a, c| (a.0 + c.0, a.1 + c.1, a.2 + c.2))
    }

    /// The result with every wall-clock field set to zero, for comparing runs (the rest is
    /// deterministic for a seed and a thread count).
    pub fn without_timings(mut self) -> Self {
        self.elapsed_s = 0.0;
        for s in &mut self.progress {
            s.elapsed_s = 0.0;
        }
        zero_attempt_times(&mut self.tree);
        for r in &mut self.restarts {
            r.elapsed_s = 0.0;
            zero_attempt_times(&mut r.tree);
        }
        self
    }
}

/// Sets every attempt's wall time in `tree` to zero.
fn zero_attempt_times<E>(tree: &mut Tree<E>) {
    let ids: Vec<NodeId> = tree.nodes().iter().map(|n| n.id).collect();
    for id in ids {
        if let Some(n) = tree.get_mut(id) {
            for a in &mut n.attempts {
                a.report.elapsed_s = 0.0;
            }
        }
    }
}

impl<E: Serialize> PlanResult<E> {
    /// The result as pretty-printed JSON.
    pub fn to_json(&self) -> serde_json::Result<String> {
        serde_json::to_string_pretty(self)
    }
}

impl<E: DeserializeOwned> PlanResult<E> {
    /// Reads a result written by [`PlanResult::to_json`].
    pub fn from_json(json: &str) -> serde_json::Result<Self> {
        serde_json::from_str(json)
    }
}
