//! The record `D` of Algorithm 1: every SOLVE outcome, in order.

use super::tree::NodeId;
use serde::{Deserialize, Serialize};

/// One SOLVE outcome: node `node`'s attempt number `attempt` succeeded or failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Entry {
    /// The node.
    pub node: NodeId,
    /// Index into the node's attempts.
    pub attempt: usize,
    /// Whether the event happened at the solver's theta.
    pub solved: bool,
}

/// The record of successes and failures (the paper's `D`), in the order they happened; the
/// thetas and reports are in the tree's [`Attempt`](super::Attempt)s.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Dataset {
    /// The outcomes, oldest first.
    pub entries: Vec<Entry>,
}

impl Dataset {
    /// The successful outcomes.
    pub fn successes(&self) -> impl Iterator<Item = &Entry> + '_ {
        self.entries.iter().filter(|e| e.solved)
    }

    /// The failed outcomes.
    pub fn failures(&self) -> impl Iterator<Item = &Entry> + '_ {
        self.entries.iter().filter(|e| !e.solved)
    }

    /// Number of outcomes.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// True before the first SOLVE.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}
