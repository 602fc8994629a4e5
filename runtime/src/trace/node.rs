//! Trace records: Grammar 1 of the paper.

use super::{Slot, Value, ValueRef};
use crate::Scalar;
use std::ops::Range;

/// Marks "no enclosing loop iteration" in [`Node::scope`].
pub(crate) const NO_SCOPE: u32 = u32::MAX;

/// The four record kinds of Grammar 1, with their kind-specific payload.
#[derive(Clone, Debug, PartialEq)]
pub enum Record<S> {
    /// An `if` (or `while`) condition was evaluated; `robustness > 0` exactly when it held.
    If {
        /// The condition's robustness value (Figure 6's RBST of the condition).
        robustness: S,
    },
    /// An iteration of a `for` loop began; the loop variables are the node's own variables.
    ForIterStart,
    /// An iteration of a `for` loop ended (also by `continue`, `break`, `return` or `?`).
    ForIterEnd,
    /// A function or closure returned (explicit `return`, tail expression, or `?` exit).
    Return {
        /// The returned value (opaque for types the runtime does not understand, and for `?`
        /// exits, whose residual is not observed).
        value: Value<S>,
    },
}

/// The kind of a record, without payload.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NodeKind {
    /// See [`Record::If`].
    If,
    /// See [`Record::ForIterStart`].
    ForIterStart,
    /// See [`Record::ForIterEnd`].
    ForIterEnd,
    /// See [`Record::Return`].
    Return,
}

/// A record's kind and payload as the tape stores it: reals by their index in
/// [`Trace::reals`], so that a record is a few words whatever the scalar type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Stored {
    If {
        robustness: u32,
    },
    /// `reals`: the length of the arena of scalars before the iteration's site captured its
    /// variables (what a record filter rolls back to).
    ForIterStart {
        reals: u32,
    },
    ForIterEnd,
    Return {
        value: Slot,
    },
}

/// One record on the tape.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Node {
    pub(crate) id: &'static str,
    pub(crate) record: Stored,
    /// This node's own captured variables, a range of [`Trace::vars`].
    pub(crate) vars: Range<u32>,
    /// Index of the innermost loop-iteration start node open when this node was recorded.
    pub(crate) scope: u32,
}

/// An execution trace: the sequence of records of one run, the paper's `tr(S, theta)`.
///
/// Records share one arena of captured variables and one of scalars (robustness values and real
/// variables), so recording allocates nothing per node once the arenas have grown, and a record
/// or an integer variable stays a few words even when the scalar is a dual number of hundreds
/// of bytes. A node's prog_state is its own captured variables followed by those of
/// the loop iterations enclosing it at run time (innermost first), so an `if` inside
/// `for i in ...` inside `for t in ...` sees `i` and `t`, also across function calls.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace<S> {
    pub(crate) nodes: Vec<Node>,
    pub(crate) vars: Vec<(&'static str, Slot)>,
    pub(crate) reals: Vec<S>,
}

impl<S: Scalar> Trace<S> {
    /// An empty trace.
    pub fn new() -> Self {
        Trace {
            nodes: Vec::new(),
            vars: Vec::new(),
            reals: Vec::new(),
        }
    }

    /// Number of records.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// True when nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The `index`-th record.
    ///
    /// # Panics
    /// When `index >= self.len()`.
    pub fn node(&self, index: usize) -> NodeRef<'_, S> {
        assert!(
            index < self.nodes.len(),
            "trace has {} nodes, asked for {index}",
            self.nodes.len()
        );
        NodeRef { trace: self, index }
    }

    /// The `index`-th record, or `None` past the end.
    pub fn get(&self, index: usize) -> Option<NodeRef<'_, S>> {
        (index < self.nodes.len()).then_some(NodeRef { trace: self, index })
    }

    /// All records in execution order.
    pub fn nodes(
        &self,
    ) -> impl ExactSizeIterator<Item = NodeRef<'_, S>> + DoubleEndedIterator + '_ {
        (0..self.nodes.len()).map(move |index| NodeRef { trace: self, index })
    }

    /// The records with the given ID, in execution order.
    pub fn with_id<'t>(&'t self, id: &'t str) -> impl Iterator<Item = NodeRef<'t, S>> + 't {
        self.nodes().filter(move |n| n.id() == id)
    }

    /// The `IfNode`s of the trace.
    pub fn if_nodes(&self) -> impl Iterator<Item = NodeRef<'_, S>> + '_ {
        self.nodes().filter(|n| n.kind() == NodeKind::If)
    }

    /// The distinct IDs that occur in the trace, in order of first occurrence.
    pub fn ids(&self) -> Vec<&'static str> {
        let mut seen: Vec<&'static str> = Vec::new();
        for n in &self.nodes {
            if !seen.contains(&n.id) {
                seen.push(n.id);
            }
        }
        seen
    }

    /// Bytes the trace's records, captured variables and scalars occupy (not counting spare
    /// capacity).
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<Node>()
            + self.vars.len() * std::mem::size_of::<(&'static str, Slot)>()
            + self.reals.len() * std::mem::size_of::<S>()
    }

    /// Clears the trace, keeping its allocations for reuse.
    pub fn clear(&mut self) {
        self.nodes.clear();
        self.vars.clear();
        self.reals.clear();
    }
}

/// A borrowed view of one record: its ID, kind, robustness and prog_state.
#[derive(Debug)]
pub struct NodeRef<'t, S> {
    trace: &'t Trace<S>,
    index: usize,
}

impl<S> Clone for NodeRef<'_, S> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<S> Copy for NodeRef<'_, S> {}

impl<'t, S: Scalar> NodeRef<'t, S> {
    fn node(&self) -> &'t Node {
        &self.trace.nodes[self.index]
    }

    /// Position of this record in its trace.
    pub fn index(&self) -> usize {
        self.index
    }

    /// The record's ID: the `// ID:` label, or a position-based ID.
    pub fn id(&self) -> &'static str {
        self.node().id
    }

    /// The record's kind.
    pub fn kind(&self) -> NodeKind {
        match self.node().record {
            Stored::If { .. } => NodeKind::If,
            Stored::ForIterStart { .. } => NodeKind::ForIterStart,
            Stored::ForIterEnd => NodeKind::ForIterEnd,
            Stored::Return { .. } => NodeKind::Return,
        }
    }

    /// The record with its payload (an owned copy: see [`NodeRef::robustness`] and
    /// [`NodeRef::returned`] for borrows).
    pub fn record(&self) -> Record<S> {
        match self.node().record {
            Stored::If { robustness } => Record::If {
                robustness: self.trace.reals[robustness as usize].clone(),
            },
            Stored::ForIterStart { .. } => Record::ForIterStart,
            Stored::ForIterEnd => Record::ForIterEnd,
            Stored::Return { value } => Record::Return {
                value: value.get(&self.trace.reals).to_value(),
            },
        }
    }

    /// The robustness of an `IfNode`; `None` for other kinds.
    #[inline]
    pub fn robustness(&self) -> Option<&'t S> {
        match self.node().record {
            Stored::If { robustness } => Some(&self.trace.reals[robustness as usize]),
            _ => None,
        }
    }

    /// The returned value of a `ReturnNode`; `None` for other kinds.
    pub fn returned(&self) -> Option<ValueRef<'t, S>> {
        match self.node().record {
            Stored::Return { value } => Some(value.get(&self.trace.reals)),
            _ => None,
        }
    }

    /// The node's own captured variables (for loop nodes: the loop variables).
    pub fn own_vars(
        &self,
    ) -> impl ExactSizeIterator<Item = (&'static str, ValueRef<'t, S>)> + DoubleEndedIterator + use<'t, S>
    {
        let r = &self.node().vars;
        let reals = &self.trace.reals;
        self.trace.vars[r.start as usize..r.end as usize]
            .iter()
            .map(move |(name, slot)| (*name, slot.get(reals)))
    }

    /// The loop-iteration start node enclosing this record at run time, if any.
    pub fn enclosing_iteration(&self) -> Option<NodeRef<'t, S>> {
        let s = self.node().scope;
        (s != NO_SCOPE).then_some(NodeRef {
            trace: self.trace,
            index: s as usize,
        })
    }

    /// The whole prog_state: own variables, then those of the enclosing loop iterations,
    /// innermost first. A name may occur more than once (shadowing); [`NodeRef::var`] returns the
    /// first.
    pub fn prog_state(&self) -> impl Iterator<Item = (&'static str, ValueRef<'t, S>)> + use<'t, S> {
        let mut current = Some(*self);
        std::iter::from_fn(move || {
            let n = current?;
            current = n.enclosing_iteration();
            Some(n.own_vars())
        })
        .flatten()
    }

    /// The value of variable `name` in this record's prog_state (innermost binding wins).
    pub fn var(&self, name: &str) -> Option<ValueRef<'t, S>> {
        let mut n = *self;
        loop {
            if let Some((_, v)) = n.own_vars().find(|(k, _)| *k == name) {
                return Some(v);
            }
            n = n.enclosing_iteration()?;
        }
    }
}
