//! [`TraceView`]: the value of a trace expression, a subsequence of a trace's records.

use crate::{NodeRef, Scalar, Trace, ValueRef};

/// A trace as a trace expression sees it: all records of a [`Trace`] (`input`), or the
/// subsequence of them that a filter kept. This is what user functions mu(trace) and user filters
/// F(trace, i) receive.
///
/// Records keep their whole prog_state when filtered (a node's enclosing loop variables stay
/// visible through [`NodeRef::var`]). Indices are positions in this view, `0..len()`.
#[derive(Debug)]
pub struct TraceView<'t, S> {
    trace: &'t Trace<S>,
    /// Indices into `trace` of the selected records, or `None` for all of them.
    selection: Option<&'t [u32]>,
}

impl<S> Clone for TraceView<'_, S> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<S> Copy for TraceView<'_, S> {}

impl<'t, S: Scalar> TraceView<'t, S> {
    /// The whole trace (`input`).
    pub fn all(trace: &'t Trace<S>) -> Self {
        TraceView {
            trace,
            selection: None,
        }
    }

    /// The records of `trace` at `indices` (positions in the whole trace, increasing).
    ///
    /// Indices past the end of the trace are a logic error: [`TraceView::node`] panics on them.
    pub fn selected(trace: &'t Trace<S>, indices: &'t [u32]) -> Self {
        TraceView {
            trace,
            selection: Some(indices),
        }
    }

    pub(crate) fn new(trace: &'t Trace<S>, selection: Option<&'t [u32]>) -> Self {
        TraceView { trace, selection }
    }

    /// The whole trace this view selects from.
    pub fn trace(&self) -> &'t Trace<S> {
        self.trace
    }

    /// Number of records in the view.
    #[inline]
    pub fn len(&self) -> usize {
        match self.selection {
            None => self.trace.len(),
            Some(s) => s.len(),
        }
    }

    /// True when the view has no record.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The `i`-th record of the view.
    ///
    /// # Panics
    /// When `i >= self.len()`.
    #[inline]
    pub fn node(&self, i: usize) -> NodeRef<'t, S> {
        match self.selection {
            None => self.trace.node(i),
            Some(s) => self.trace.node(s[i] as usize),
        }
    }

    /// The `i`-th record of the view, or `None` past the end.
    pub fn get(&self, i: usize) -> Option<NodeRef<'t, S>> {
        (i < self.len()).then(|| self.node(i))
    }

    /// The records of the view, in order.
    pub fn nodes(
        &self,
    ) -> impl ExactSizeIterator<Item = NodeRef<'t, S>> + DoubleEndedIterator + 't {
        let view = *self;
        (0..view.len()).map(move |i| view.node(i))
    }

    /// The first record, if any.
    pub fn first(&self) -> Option<NodeRef<'t, S>> {
        self.get(0)
    }

    /// The last record, if any.
    pub fn last(&self) -> Option<NodeRef<'t, S>> {
        self.len().checked_sub(1).map(|i| self.node(i))
    }

    /// The value of variable `name` at the last record that binds it (what the built-in
    /// `last(e, name)` reads).
    pub fn last_var(&self, name: &str) -> Option<ValueRef<'t, S>> {
        self.nodes().rev().find_map(|n| n.var(name))
    }

    /// The value of variable `name` at the first record that binds it.
    pub fn first_var(&self, name: &str) -> Option<ValueRef<'t, S>> {
        self.nodes().find_map(|n| n.var(name))
    }
}

impl<'t, S: Scalar> From<&'t Trace<S>> for TraceView<'t, S> {
    fn from(trace: &'t Trace<S>) -> Self {
        TraceView::all(trace)
    }
}
