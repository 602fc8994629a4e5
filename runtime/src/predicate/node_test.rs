//! Testing one node against a filter: the inner loop of every `filter(e, F)`.
//!
//! A filter's top-level `&&` chain (Listing 2's `id == ... && t >= 0 && t <= 60 && i == 3`) is
//! flattened once per filter application into a list of conjuncts tested in a loop, instead of
//! recursing through the left-nested `And` nodes for every node of the trace; the common shapes
//! (`id == "x"`, `x op c`, `kind == k`, constants) are tested without the general recursive
//! test. An `id == "x"` conjunct learns the address of the tape's `&'static str` for `x` at its
//! first match, after which it is an address comparison. Within one node, the last variable
//! looked up is remembered, so `t >= 0 && t <= 60` walks the prog_state once.
//!
//! Variables are looked up directly in the tape's records (the crate-internal fields of
//! [`Trace`]); everything else goes through the public trace API.

use super::ast::{Filter, NodeComparison, NodeValue};
use super::view::TraceView;
use crate::{NodeKind, NodeRef, Scalar, Trace, ValueRef};

/// Longest `&&` chain tested as a flat list; longer ones are tested as a tree.
const FLAT: usize = 16;

/// One conjunct, with the common shapes picked out so that the loop over nodes tests them
/// without going through the general recursive test.
enum Atom<'f, S> {
    /// `id == "x"`, with the address of a node ID string found equal to it (0 before): the
    /// tape's IDs are `&'static str`s, so after the first match the test is an address
    /// comparison even when the predicate was not bound to the trace.
    Id(&'f str, usize),
    /// `x op c` (also `c op x`, with the operator mirrored).
    VarConst(NodeComparison, &'f str, f64),
    /// `kind == k`.
    Kind(NodeKind),
    /// `true`, `false`.
    Const(bool),
    /// Anything else.
    General(&'f Filter<S>),
}

impl<'f, S> Clone for Atom<'f, S> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<'f, S> Copy for Atom<'f, S> {}

impl<'f, S> Atom<'f, S> {
    fn of(f: &'f Filter<S>) -> Self {
        match f {
            Filter::Id(id) => Atom::Id(id, 0),
            Filter::Kind(k) => Atom::Kind(*k),
            Filter::Const(b) => Atom::Const(*b),
            Filter::Compare(op, NodeValue::Var(x), NodeValue::Const(c)) => {
                Atom::VarConst(*op, x, *c)
            }
            Filter::Compare(op, NodeValue::Const(c), NodeValue::Var(x)) => {
                Atom::VarConst(mirror(*op), x, *c)
            }
            _ => Atom::General(f),
        }
    }
}

/// The comparison with its operands swapped: `c < x` is `x > c`.
pub(crate) fn mirror(op: NodeComparison) -> NodeComparison {
    match op {
        NodeComparison::Lt => NodeComparison::Gt,
        NodeComparison::Le => NodeComparison::Ge,
        NodeComparison::Gt => NodeComparison::Lt,
        NodeComparison::Ge => NodeComparison::Le,
        NodeComparison::Eq | NodeComparison::Ne => op,
    }
}

/// The conjuncts of a filter's top-level `&&` chain, in order.
pub(crate) struct Conjuncts<'f, S> {
    items: [Atom<'f, S>; FLAT],
    len: usize,
}

impl<'f, S: Scalar> Conjuncts<'f, S> {
    /// Flattens `f`'s top-level `&&` chain (or keeps `f` whole when it is longer than `FLAT`).
    pub(crate) fn of(f: &'f Filter<S>) -> Self {
        let mut c = Conjuncts {
            items: [Atom::General(f); FLAT],
            len: 0,
        };
        if !c.push_all(f) {
            c.items[0] = Atom::General(f);
            c.len = 1;
        }
        c
    }

    fn push_all(&mut self, f: &'f Filter<S>) -> bool {
        match f {
            Filter::And(g, h) => self.push_all(g) && self.push_all(h),
            _ if self.len < FLAT => {
                self.items[self.len] = Atom::of(f);
                self.len += 1;
                true
            }
            _ => false,
        }
    }

    /// Whether the filter accepts node `i` of `view`, which is `n`.
    #[inline(always)]
    pub(crate) fn accepts<'v>(
        &mut self,
        view: TraceView<'v, S>,
        i: usize,
        n: NodeRef<'v, S>,
    ) -> bool {
        // the last variable looked up, for `t >= 0 && t <= 60`
        let mut last: Option<(&'f str, Option<ValueRef<'v, S>>)> = None;
        for atom in &mut self.items[..self.len] {
            let ok = match *atom {
                Atom::Id(id, ref mut known) => {
                    let node_id = n.id();
                    let address = node_id.as_ptr() as usize;
                    if address == *known {
                        true
                    } else if same_name(node_id, id) {
                        *known = address;
                        true
                    } else {
                        false
                    }
                }
                Atom::VarConst(op, x, c) => {
                    let v = match last {
                        Some((name, v)) if same_name(name, x) => v,
                        _ => {
                            let v = lookup(view.trace(), n.index(), x);
                            last = Some((x, v));
                            v
                        }
                    };
                    v.and_then(|v| v.as_f64()).is_some_and(|v| op.holds(v, c))
                }
                Atom::Kind(k) => n.kind() == k,
                Atom::Const(b) => b,
                Atom::General(f) => NodeUnderTest { view, i, n, last }.accepts(f),
            };
            if !ok {
                return false;
            }
        }
        true
    }
}

/// The node being tested, with the last variable looked up in its prog_state.
struct NodeUnderTest<'f, 'v, S> {
    view: TraceView<'v, S>,
    i: usize,
    n: NodeRef<'v, S>,
    last: Option<(&'f str, Option<ValueRef<'v, S>>)>,
}

impl<'f, 'v, S: Scalar> NodeUnderTest<'f, 'v, S> {
    fn accepts(&mut self, f: &'f Filter<S>) -> bool {
        match f {
            Filter::Const(b) => *b,
            Filter::Id(id) => same_name(self.n.id(), id),
            Filter::Kind(k) => self.n.kind() == *k,
            Filter::Has(x) => self.var(x).is_some(),
            Filter::Compare(op, a, b) => match (self.value(a), self.value(b)) {
                (Some(a), Some(b)) => op.holds(a, b),
                _ => false,
            },
            Filter::Not(g) => !self.accepts(g),
            Filter::And(g, h) => self.accepts(g) && self.accepts(h),
            Filter::Or(g, h) => self.accepts(g) || self.accepts(h),
            Filter::User(u) => u.call(self.view, self.i),
        }
    }

    /// The value of `v` at the node, `None` when a variable it reads is unbound or not a number.
    fn value(&mut self, v: &'f NodeValue) -> Option<f64> {
        match v {
            NodeValue::Const(c) => Some(*c),
            NodeValue::Var(x) => self.var(x)?.as_f64(),
            NodeValue::Neg(a) => Some(-self.value(a)?),
            NodeValue::Arith(op, a, b) => {
                let a = self.value(a)?;
                Some(op.apply_f64(a, self.value(b)?))
            }
        }
    }

    #[inline]
    fn var(&mut self, x: &'f str) -> Option<ValueRef<'v, S>> {
        if let Some((name, v)) = self.last
            && same_name(name, x)
        {
            return v;
        }
        let v = lookup(self.view.trace(), self.n.index(), x);
        self.last = Some((x, v));
        v
    }
}

/// Name equality for IDs and variable names: length, then address (the tape stores
/// `&'static str`s, and [`Predicate::bind`](super::Predicate::bind) makes a predicate's names
/// point at the same strings), then the first byte, which tells most different names of the
/// same length apart without a `memcmp` call.
#[inline(always)]
pub(crate) fn same_name(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    a.len() == b.len()
        && (a.as_ptr() == b.as_ptr() || (a.first() == b.first() && (a.len() == 1 || a == b)))
}

/// The value of variable `x` in the prog_state of node `index` of `trace` (own variables, then
/// those of the enclosing loop iterations, innermost first): [`NodeRef::var`] with
/// [`same_name`], reading the tape's records directly (this is the innermost loop of filter
/// evaluation).
#[inline]
pub(crate) fn lookup<'t, S: Scalar>(
    trace: &'t Trace<S>,
    index: usize,
    x: &str,
) -> Option<ValueRef<'t, S>> {
    let (nodes, vars) = (&trace.nodes, &trace.vars);
    let mut index = index;
    // `scope` is `u32::MAX` past the outermost iteration: `get` ends the walk there.
    while let Some(node) = nodes.get(index) {
        let (mut k, end) = (node.vars.start as usize, node.vars.end as usize);
        while k < end {
            let (name, v) = vars.get(k)?;
            if same_name(name, x) {
                return Some(v.get(&trace.reals));
            }
            k += 1;
        }
        index = node.scope as usize;
    }
    None
}
