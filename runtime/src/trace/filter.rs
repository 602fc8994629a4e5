//! The record filter: which records of a trace a set of predicates can read, so that a tracer
//! records only those ([`Tracer::with_filter`](super::Tracer::with_filter)).
//!
//! A predicate reads a trace only through its trace expressions, and every trace expression
//! starts at `input` and applies filters to it. For each trace expression the predicates use,
//! the nodes of `input` that can matter are those that every built-in filter of its chain
//! accepts (built-in filters test one node by its ID, kind and prog_state, so applying them in
//! turn is their conjunction); `if_or` reads only the IfNodes among them. A record that no such
//! test accepts is invisible to the predicates: every filter of theirs rejects it, wherever it
//! is in the trace. Kept records keep the loop iterations enclosing them (the tape sees to
//! that), so each one's prog_state, and therefore each filter's verdict and each robustness
//! value, is the same as on the whole trace: the robustness of the predicates on a filtered
//! trace equals, bit for bit, their robustness on the whole one.
//!
//! User functions and user filters can look at the whole trace (`TraceView::trace`), so a
//! predicate that uses one needs every record: [`RecordFilter::of`] then gives `None`.

use super::tape::LoopPlan;
use super::{NodeRef, Trace};
use crate::instrument::Capture;
use crate::predicate::node_test::{Conjuncts, lookup, mirror, same_name};
use crate::predicate::{
    Filter, Name, NodeComparison, NodeValue, Predicate, Real, TraceExpr, TraceView,
};
use crate::{NodeKind, Scalar};

/// The records a set of predicates can read: a record is kept when one of the tests accepts it
/// (a disjunction of built-in node filters).
#[derive(Clone, Debug, PartialEq)]
pub struct RecordFilter<S> {
    tests: Vec<Filter<S>>,
    /// The ID each test's top-level `&&` chain requires, if any (a fast reject).
    ids: Vec<Option<Name>>,
    /// Each test as a flat list of simple conjuncts, when it is one (Listing 2's shape: the
    /// record-time test then builds nothing).
    flat: Vec<Option<Vec<Simple>>>,
    /// Whether some test may keep a node of each kind (indexed by [`kind_index`]); a flat
    /// test that requires a kind keeps no other.
    kinds: [bool; 4],
}

/// The index of a node kind in [`RecordFilter`]'s table of kinds.
#[inline]
fn kind_index(kind: NodeKind) -> usize {
    match kind {
        NodeKind::If => 0,
        NodeKind::ForIterStart => 1,
        NodeKind::ForIterEnd => 2,
        NodeKind::Return => 3,
    }
}

/// A record filter's verdict on a record before the record is made
/// ([`RecordFilter::verdict`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Verdict {
    /// Some test keeps the record.
    Keep,
    /// No test can keep the record.
    Reject,
    /// A test that may keep it must see the record made.
    Unknown,
}

/// A conjunct of the common shapes, owned, tested without building anything.
#[derive(Clone, Debug, PartialEq)]
enum Simple {
    Id(Name),
    VarConst(NodeComparison, Name, f64),
    Kind(NodeKind),
    Const(bool),
}

/// `f`'s top-level `&&` chain as simple conjuncts, if every conjunct is one.
fn flatten<S>(f: &Filter<S>, out: &mut Vec<Simple>) -> bool {
    match f {
        Filter::And(g, h) => flatten(g, out) && flatten(h, out),
        Filter::Id(id) => {
            out.push(Simple::Id(id.clone()));
            true
        }
        Filter::Kind(k) => {
            out.push(Simple::Kind(*k));
            true
        }
        Filter::Const(b) => {
            out.push(Simple::Const(*b));
            true
        }
        Filter::Compare(op, NodeValue::Var(x), NodeValue::Const(c)) => {
            out.push(Simple::VarConst(*op, x.clone(), *c));
            true
        }
        Filter::Compare(op, NodeValue::Const(c), NodeValue::Var(x)) => {
            out.push(Simple::VarConst(mirror(*op), x.clone(), *c));
            true
        }
        _ => false,
    }
}

/// Tests a record not made yet against simple conjuncts, from its ID (`None`: the ID
/// conjuncts are known to hold), its kind and a lookup of its variables.
#[inline]
fn accepts_unmade(
    atoms: &[Simple],
    id: Option<&str>,
    kind: NodeKind,
    lookup: &impl Fn(&str) -> Option<f64>,
) -> bool {
    atoms.iter().all(|a| match a {
        Simple::Id(want) => id.is_none_or(|id| same_name(id, want)),
        Simple::Kind(k) => kind == *k,
        Simple::Const(b) => *b,
        Simple::VarConst(op, x, c) => lookup(x).is_some_and(|v| op.holds(v, *c)),
    })
}

/// Tests node `index` of `trace` against simple conjuncts (as `Conjuncts::accepts` does).
fn accepts_flat<S: Scalar>(atoms: &[Simple], trace: &Trace<S>, index: usize) -> bool {
    let node = trace.node(index);
    atoms.iter().all(|a| match a {
        Simple::Id(id) => same_name(node.id(), id),
        Simple::Kind(k) => node.kind() == *k,
        Simple::Const(b) => *b,
        Simple::VarConst(op, x, c) => lookup(trace, index, x)
            .and_then(|v| v.as_f64())
            .is_some_and(|v| op.holds(v, *c)),
    })
}

impl<S: Scalar> RecordFilter<S> {
    /// The filter of `predicates`, or `None` when one of them may read every record (it uses a
    /// user function or a user filter).
    pub fn of<'a>(predicates: impl IntoIterator<Item = &'a Predicate<S>>) -> Option<Self>
    where
        S: 'a,
    {
        let mut tests = Vec::new();
        for p in predicates {
            if !predicate_uses(p, &mut tests) {
                return None;
            }
        }
        tests.dedup();
        let ids = tests.iter().map(required_id).collect();
        let flat = tests
            .iter()
            .map(|t| {
                let mut atoms = Vec::new();
                flatten(t, &mut atoms).then_some(atoms)
            })
            .collect();
        let mut kinds = [false; 4];
        for atoms in &flat {
            let atoms: &Option<Vec<Simple>> = atoms;
            let required = atoms.as_ref().and_then(|a| {
                a.iter().find_map(|s| match s {
                    Simple::Kind(k) => Some(*k),
                    _ => None,
                })
            });
            match required {
                Some(k) => kinds[kind_index(k)] = true,
                None => kinds = [true; 4],
            }
        }
        Some(RecordFilter {
            tests,
            ids,
            flat,
            kinds,
        })
    }

    /// False when no record of this kind can be kept.
    #[inline]
    pub(crate) fn may_keep_kind(&self, kind: NodeKind) -> bool {
        self.kinds[kind_index(kind)]
    }

    /// The tests, one per trace expression the predicates use (a record is kept when one
    /// accepts it).
    pub fn tests(&self) -> &[Filter<S>] {
        &self.tests
    }

    /// False when no record with this ID can be kept (a test with no required ID may keep any).
    #[inline]
    pub(crate) fn may_keep_id(&self, id: &str) -> bool {
        self.ids
            .iter()
            .any(|r| r.as_ref().is_none_or(|r| same_name(id, r)))
    }

    /// The tests that may keep a record with ID `id`, as a bit set (bit `k`: test `k`): those
    /// whose required ID, and every ID conjunct of whose flat form, accept `id`. `None` when
    /// there are more than 64 tests. A tape computes it once per ID and run (see
    /// [`RecordFilter::verdict_masked`]), so the verdict compares no ID text per record.
    pub(crate) fn id_mask(&self, id: &str) -> Option<u64> {
        if self.tests.len() > 64 {
            return None;
        }
        let mut mask = 0u64;
        for k in 0..self.tests.len() {
            let required = self.ids[k].as_ref().is_none_or(|r| same_name(id, r));
            let flat_ids = self.flat[k].as_ref().is_none_or(|atoms| {
                atoms.iter().all(|a| match a {
                    Simple::Id(want) => same_name(id, want),
                    _ => true,
                })
            });
            if required && flat_ids {
                mask |= 1 << k;
            }
        }
        Some(mask)
    }

    /// [`RecordFilter::verdict`] on a record whose ID gave `mask` ([`RecordFilter::id_mask`]):
    /// only the tests in `mask` are tried, and their ID conjuncts are not tested again.
    #[inline]
    pub(crate) fn verdict_masked(
        &self,
        mut mask: u64,
        kind: NodeKind,
        lookup: impl Fn(&str) -> Option<f64>,
    ) -> Verdict {
        let tests = std::iter::from_fn(move || {
            (mask != 0).then(|| {
                let k = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                k
            })
        });
        self.verdict_of(tests, None, kind, &lookup)
    }

    /// The verdict on a record before it is made, from its ID, its kind and a lookup of the
    /// variables of its prog_state (as `f64`): [`Verdict::Unknown`] when a test that may keep
    /// this ID is not a flat conjunction of simple tests (it then needs the record itself).
    /// Agrees with [`RecordFilter::keeps`] on the record once made whenever it is not `Unknown`.
    #[inline]
    pub(crate) fn verdict(
        &self,
        id: &str,
        kind: NodeKind,
        lookup: impl Fn(&str) -> Option<f64>,
    ) -> Verdict {
        let tests = (0..self.tests.len())
            .filter(|&k| self.ids[k].as_ref().is_none_or(|r| same_name(id, r)));
        self.verdict_of(tests, Some(id), kind, &lookup)
    }

    /// The verdict of the tests `tests` (whose required IDs accept the record's) on a record
    /// not made yet; `id: None` when their ID conjuncts are known to hold.
    #[inline]
    fn verdict_of(
        &self,
        tests: impl Iterator<Item = usize>,
        id: Option<&str>,
        kind: NodeKind,
        lookup: &impl Fn(&str) -> Option<f64>,
    ) -> Verdict {
        let mut unknown = false;
        for k in tests {
            match &self.flat[k] {
                Some(atoms) if accepts_unmade(atoms, id, kind, lookup) => return Verdict::Keep,
                Some(_) => {}
                None => unknown = true,
            }
        }
        if unknown {
            Verdict::Unknown
        } else {
            Verdict::Reject
        }
    }

    /// Whether record `index` of `trace` (whose enclosing iterations are in `trace`) is kept.
    #[inline]
    pub(crate) fn keeps(&self, trace: &Trace<S>, index: usize) -> bool {
        let node: NodeRef<'_, S> = trace.node(index);
        let id = node.id();
        (0..self.tests.len()).any(|k| {
            self.ids[k].as_ref().is_none_or(|r| same_name(id, r))
                && match &self.flat[k] {
                    Some(atoms) => accepts_flat(atoms, trace, index),
                    None => {
                        Conjuncts::of(&self.tests[k]).accepts(TraceView::all(trace), index, node)
                    }
                }
        })
    }
}

/// What the transpiler found that the records made while one iteration of a loop's body runs
/// can be, in the whole crate (the body itself, every crate function it may call, every
/// closure): the IDs they may have and the variable names they may bind (their sites'
/// captures and the loop variables of loops inside). Generated code passes one per loop to
/// [`Iteration::begin_skipping`](crate::instrument::Iteration::begin_skipping).
#[derive(Debug)]
pub struct Body {
    /// Every ID a record made inside the body may have.
    pub ids: &'static [&'static str],
    /// Every variable name a record made inside the body may bind, or that a loop inside it
    /// binds (what shadows an enclosing iteration's variable in a prog_state lookup).
    pub names: &'static [&'static str],
}

/// When a record filter keeps nothing made inside an iteration of a loop ([`Body`]): a test
/// of the filter keeps nothing inside when it requires an ID no record inside has, or when one
/// of its `variable <op> constant` conjuncts, on a variable nothing inside binds, fails for the
/// value the iteration's records would read (the iteration's own or an enclosing one's).
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum BodyPlan {
    /// Some test may keep a record inside whatever the variables' values are.
    Never,
    /// The guards of each test that may keep a record inside: the iteration keeps nothing
    /// when every test has a guard that fails. Each test's guards on the loop's own variables
    /// come first, so that the common rejection (`i == 4` on obstacle 7) reads no enclosing
    /// iteration.
    Guards(Vec<Vec<Guard>>),
}

/// One `variable <op> constant` conjunct of a [`BodyPlan`], with where the loop's own
/// variables held that variable when the plan was made (judging an iteration then compares no
/// names in the common case).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Guard {
    op: NodeComparison,
    name: Name,
    c: f64,
    /// The index of the first of the loop's own variables named `name`, at the site the plan
    /// was made for (checked again on every use: sites may share a summary).
    own: Option<usize>,
}

impl Guard {
    /// False when the guard fails for the value `lookup` finds (none: fails), the loop's own
    /// variables `own` tried first at the remembered index.
    #[inline]
    fn holds<V>(
        &self,
        own: &[(&'static str, V)],
        value: impl Fn(&V) -> Option<f64>,
        lookup: &impl Fn(&str) -> Option<f64>,
    ) -> bool {
        let v = match self.own.and_then(|k| own.get(k)) {
            Some((n, v)) if same_name(n, &self.name) => value(v),
            _ => lookup(&self.name),
        };
        v.is_some_and(|v| self.op.holds(v, self.c))
    }
}

impl BodyPlan {
    /// True when no test can keep a record made inside the iteration, given the loop's own
    /// variables `own` (read as numbers by `value`) and a lookup of the variables its records
    /// read past their own (as a record's lookup finds them: `own` first, then the enclosing
    /// iterations'; `own` is only a shortcut to the same values).
    #[inline]
    pub(crate) fn rejects<V>(
        &self,
        own: &[(&'static str, V)],
        value: impl Fn(&V) -> Option<f64> + Copy,
        lookup: impl Fn(&str) -> Option<f64>,
    ) -> bool {
        match self {
            BodyPlan::Never => false,
            BodyPlan::Guards(tests) => tests
                .iter()
                .all(|guards| guards.iter().any(|g| !g.holds(own, value, &lookup))),
        }
    }
}

/// Most tests a [`LoopGuards`] holds inline (a maze event and the hit it keeps: two).
const LOOP_TESTS: usize = 3;
/// Most guards, over all its tests, a [`LoopGuards`] holds inline.
const LOOP_GUARDS: usize = 4;

/// A [`BodyPlan`] made for one run of one loop, judged by instrumented code itself at each
/// iteration (see [`Loop`](crate::instrument::Loop)): the guards on the variables of the
/// enclosing iterations have been judged once, since those hold one value while the loop runs
/// (the tests they fail are no longer `alive`), and only the guards on the loop's own
/// variables are left, each with the index of its variable among the variables this loop's
/// site captures.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LoopGuards {
    /// Each guard's variable, as an index among the loop's own variables, test after test.
    vars: [u8; LOOP_GUARDS],
    /// Each guard's operator.
    ops: [NodeComparison; LOOP_GUARDS],
    /// Each guard's constant.
    consts: [f64; LOOP_GUARDS],
    /// Where the guards of each test end in `vars` (test `k`'s start where `k - 1`'s ends).
    ends: [u8; LOOP_TESTS],
    /// How many tests there are.
    tests: u8,
    /// The tests that may still keep a record inside, as a bit set (bit `k`: test `k`).
    alive: u8,
}

impl LoopGuards {
    /// True when no test can keep a record made inside an iteration whose own variables are
    /// `own` (as [`BodyPlan::rejects`] says for them): every live test has a guard that fails.
    #[inline(always)]
    pub(crate) fn rejects(&self, own: &[(&'static str, Capture<'_>)]) -> bool {
        let mut start = 0;
        for k in 0..self.tests as usize {
            let end = self.ends[k] as usize;
            let alive = self.alive & (1 << k) != 0
                && (start..end).all(|g| {
                    own.get(self.vars[g] as usize)
                        .and_then(|(_, v)| v.0.as_f64())
                        .is_some_and(|v| self.ops[g].holds(v, self.consts[g]))
                });
            if alive {
                return false;
            }
            start = end;
        }
        true
    }
}

/// A [`BodyPlan`] laid out for one loop site ([`BodyPlan::for_site`]), once per site and
/// filter; [`LoopTemplate::for_run`] judges it for each run of the loop.
#[derive(Clone, Debug)]
pub(crate) enum LoopTemplate {
    /// Some test may keep a record inside whatever the variables' values are.
    Keep,
    /// More guards than [`LoopGuards`] holds: the tape judges each iteration.
    Tape,
    /// The guards on the loop's own variables, and those on other variables.
    Guards {
        /// Every test's guards on the loop's own variables (every test alive).
        own: LoopGuards,
        /// `(test, variable, operator, constant)` for every other guard.
        enclosing: Vec<(u8, Name, NodeComparison, f64)>,
        /// The tests with no guard on the loop's own variables.
        unguarded: u8,
    },
}

impl BodyPlan {
    /// This plan laid out for a loop site that captures variables named `own`.
    pub(crate) fn for_site(&self, own: &[&str]) -> LoopTemplate {
        let BodyPlan::Guards(tests) = self else {
            return LoopTemplate::Keep;
        };
        if tests.len() > LOOP_TESTS {
            return LoopTemplate::Tape;
        }
        let mut out = LoopGuards {
            vars: [0; LOOP_GUARDS],
            ops: [NodeComparison::Eq; LOOP_GUARDS],
            consts: [0.0; LOOP_GUARDS],
            ends: [0; LOOP_TESTS],
            tests: tests.len() as u8,
            alive: ((1u16 << tests.len()) - 1) as u8,
        };
        let (mut enclosing, mut unguarded, mut len) = (Vec::new(), 0u8, 0);
        for (k, guards) in tests.iter().enumerate() {
            let start = len;
            for g in guards {
                match own.iter().position(|n| same_name(n, &g.name)) {
                    Some(var) => {
                        let (Ok(var), true) = (u8::try_from(var), len < LOOP_GUARDS) else {
                            return LoopTemplate::Tape;
                        };
                        out.vars[len] = var;
                        out.ops[len] = g.op;
                        out.consts[len] = g.c;
                        len += 1;
                    }
                    None => enclosing.push((k as u8, g.name.clone(), g.op, g.c)),
                }
            }
            if len == start {
                unguarded |= 1 << k;
            }
            out.ends[k] = len as u8;
        }
        LoopTemplate::Guards {
            own: out,
            enclosing,
            unguarded,
        }
    }
}

impl LoopTemplate {
    /// The plan of one run of the loop, inside enclosing iterations whose variables `lookup`
    /// reads (as a record's lookup finds them past its own variables; they keep their values
    /// while the loop runs).
    #[inline]
    pub(crate) fn for_run(&self, lookup: impl Fn(&str) -> Option<f64>) -> LoopPlan {
        let (own, enclosing, unguarded) = match self {
            LoopTemplate::Keep => return LoopPlan::Keep,
            LoopTemplate::Tape => return LoopPlan::Tape,
            LoopTemplate::Guards {
                own,
                enclosing,
                unguarded,
            } => (own, enclosing, *unguarded),
        };
        let mut alive = own.alive;
        for (k, name, op, c) in enclosing {
            let bit = 1 << k;
            if alive & bit != 0 && !lookup(name).is_some_and(|v| op.holds(v, *c)) {
                alive &= !bit;
            }
        }
        if alive & unguarded != 0 {
            // A live test with nothing left to fail may keep a record inside every iteration.
            return LoopPlan::Keep;
        }
        LoopPlan::Guards(LoopGuards { alive, ..*own })
    }
}

/// True when `x` is an identifier (letters, digits, `_`; not starting with a digit).
fn plain_name(x: &str) -> bool {
    !x.is_empty()
        && !x.starts_with(|c: char| c.is_ascii_digit())
        && x.chars().all(|c| c.is_alphanumeric() || c == '_')
}

impl<S: Scalar> RecordFilter<S> {
    /// The plan of this filter for a loop whose body is summarised by `body` and whose own
    /// variables are named `own` (in the order the site captures them).
    pub(crate) fn body_plan(&self, body: &Body, own: &[&str]) -> BodyPlan {
        let inside = |id: &str| body.ids.iter().any(|b| same_name(b, id));
        let mut tests = Vec::new();
        for k in 0..self.tests.len() {
            if self.ids[k].as_ref().is_some_and(|r| !inside(r)) {
                continue;
            }
            let Some(atoms) = &self.flat[k] else {
                return BodyPlan::Never;
            };
            let impossible = atoms.iter().any(|a| match a {
                Simple::Id(id) => !inside(id),
                Simple::Const(b) => !*b,
                _ => false,
            });
            if impossible {
                continue;
            }
            let mut guards: Vec<_> = atoms
                .iter()
                .filter_map(|a| match a {
                    // A capture is named by its expression's text, a loop variable by its
                    // name: only a plain name is surely not bound under another spelling.
                    Simple::VarConst(op, x, c)
                        if plain_name(x) && !body.names.iter().any(|n| same_name(n, x)) =>
                    {
                        Some(Guard {
                            op: *op,
                            name: x.clone(),
                            c: *c,
                            own: own.iter().position(|n| same_name(n, x)),
                        })
                    }
                    _ => None,
                })
                .collect();
            if guards.is_empty() {
                return BodyPlan::Never;
            }
            // A conjunction: any order gives the same verdict; the loop's own first is cheaper.
            guards.sort_by_key(|g| g.own.is_none());
            tests.push(guards);
        }
        BodyPlan::Guards(tests)
    }
}

/// Adds to `out` the tests of the trace expressions `p` uses; false when `p` may read every
/// record.
fn predicate_uses<S: Scalar>(p: &Predicate<S>, out: &mut Vec<Filter<S>>) -> bool {
    match p {
        Predicate::Not(q) => predicate_uses(q, out),
        Predicate::And(a, b) | Predicate::Or(a, b) => {
            predicate_uses(a, out) && predicate_uses(b, out)
        }
        Predicate::Compare(_, x, y) => real_uses(x, out) && real_uses(y, out),
        Predicate::IfOr(e) => match chain(e) {
            Some(f) => {
                out.push(and(f, Filter::Kind(NodeKind::If)));
                true
            }
            None => false,
        },
    }
}

fn real_uses<S: Scalar>(r: &Real<S>, out: &mut Vec<Filter<S>>) -> bool {
    match r {
        Real::Const(_) => true,
        Real::Neg(x) => real_uses(x, out),
        Real::Arith(_, x, y) => real_uses(x, out) && real_uses(y, out),
        Real::Aggregate(_, e) => match chain(e) {
            Some(f) => {
                out.push(f);
                true
            }
            None => false,
        },
        Real::User(..) => false,
    }
}

/// The conjunction of the filters of a trace expression's chain, or `None` when one of them is
/// (or holds) a user filter.
fn chain<S: Scalar>(e: &TraceExpr<S>) -> Option<Filter<S>> {
    match e {
        TraceExpr::Input => Some(Filter::Const(true)),
        TraceExpr::Filter(inner, f) => {
            if has_user(f) {
                return None;
            }
            Some(and(chain(inner)?, f.clone()))
        }
    }
}

fn has_user<S>(f: &Filter<S>) -> bool {
    match f {
        Filter::User(_) => true,
        Filter::Not(g) => has_user(g),
        Filter::And(g, h) | Filter::Or(g, h) => has_user(g) || has_user(h),
        _ => false,
    }
}

/// `f && g`, without a leading `true`.
fn and<S>(f: Filter<S>, g: Filter<S>) -> Filter<S> {
    match f {
        Filter::Const(true) => g,
        f => Filter::And(Box::new(f), Box::new(g)),
    }
}

/// The ID that `f`'s top-level `&&` chain requires, if any.
fn required_id<S>(f: &Filter<S>) -> Option<Name> {
    match f {
        Filter::Id(id) => Some(id.clone()),
        Filter::And(g, h) => required_id(g).or_else(|| required_id(h)),
        _ => None,
    }
}
