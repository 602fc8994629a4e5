//! The tape: the trace being recorded on this thread, and the switch that makes it active.
//!
//! The design card's recommendation: an ambient tape per thread, made active by [`trace`], so that
//! instrumented functions keep their signatures. Instrumented code asks [`tracing`] first (one
//! thread-local read) and records nothing when no tape is active.
//!
//! # Step limit
//! A simulator may loop forever for some theta. [`Tracer::with_limit`] (or
//! [`Tracer::set_limit`]) bounds the number of records of one run: the record that would exceed
//! the limit is not stored, and the run is stopped by unwinding with a [`LimitExceeded`] payload
//! (through [`std::panic::resume_unwind`], so the panic hook prints nothing). A solver recognises
//! it after `catch_unwind` with [`LimitExceeded::from_panic`], or lets [`Tracer::run_limited`] do
//! the catching. Only instrumented constructs record, so a loop with no `if`, `while`, `for` or
//! `return` inside it (nor in what it calls) cannot be stopped this way. The limit counts every
//! record made, also those a record filter drops, but not those of an iteration skipped whole
//! (below): the transpiler summarises only loop bodies that cannot run without end.
//!
//! # Record filter
//! [`Tracer::with_filter`] makes the tape keep only the records a set of predicates can read
//! ([`RecordFilter`]). Where the filter's tests are flat conjunctions of simple tests (an ID, a
//! kind, a variable against a constant: Listing 2's shape), an `if` is judged before anything
//! of it is captured, from its ID and the values of its prog_state
//! ([`Site::capture_if`](crate::instrument::Site::capture_if)): a rejected `if` costs one call
//! and its condition is evaluated as in the original code. Loop iterations are opened lazily:
//! an iteration's loop variables are captured, but its node is pushed only when a record inside
//! it is kept (then every pending enclosing iteration is pushed first, in order), and an
//! iteration in which nothing was kept leaves nothing behind. Other records are made as usual,
//! tested, and removed again (with the variables and scalars their sites added) when the filter
//! rejects them. Kept records keep their enclosing iterations, so their prog_state is the same
//! as on the whole trace.
//!
//! A loop the transpiler summarised (the IDs and names the records inside its body may have,
//! [`Body`]) asks at the start of each iteration whether the filter keeps anything made inside
//! it ([`BodyPlan`], computed once per loop and filter); when it keeps nothing, the generated
//! code runs the source's body with tracing paused ([`Pause`]): its records are not made, nor
//! counted against the step limit. Generated code asks once per run of such a loop
//! ([`ErasedTape::loop_plan`]); the guards that read enclosing iterations are judged then, and
//! the [`Loop`](crate::instrument::Loop) judges each iteration on its own variables without
//! calling the tape, counting the start and end records of the iterations it skips itself
//! (never past the step limit: the iteration that would exceed it goes to the tape).

use super::filter::{Body, BodyPlan, LoopTemplate, RecordFilter, Verdict};
use super::node::{NO_SCOPE, Node, Stored};
use super::{Slot, Trace};
use crate::instrument::Capture;
use crate::predicate::node_test::same_name;
use crate::{NodeKind, Scalar};
use std::any::{Any, TypeId};
use std::cell::Cell;
use std::marker::PhantomData;
use std::ptr::NonNull;

/// A trace under construction.
///
/// The robustness values of a condition's atoms go straight into the trace's arena of scalars:
/// a condition's robustness is always one of its atoms' values (`&&` and `||` pick one, `!`
/// negates), so its IfNode refers to that atom's slot and no scalar is copied again (a dual
/// number of the gradient solver is hundreds of bytes).
pub(crate) struct Tape<S> {
    pub(crate) trace: Trace<S>,
    /// Innermost open loop-iteration start node.
    scope: u32,
    /// Most records one run may make (see [`Tracer::with_limit`]).
    limit: Option<usize>,
    /// Records the last run made, kept or not (what the step limit counts): while the tape is
    /// active, the count lives in the thread's [`Count`], and it is written back here when the
    /// run ends.
    records: usize,
    /// What to keep (see [`Tracer::with_filter`]); `None` keeps every record.
    filter: Option<RecordFilter<S>>,
    /// With a filter: the loop iterations open now, outermost first. The first `materialized`
    /// of them have their start node on the trace; the rest are pending (see the module docs).
    open: Vec<Open>,
    /// How many of `open` (a prefix) have their start node on the trace.
    materialized: usize,
    /// The filter's [`RecordFilter::id_mask`] of the IDs seen, by address.
    id_masks: IdMasks,
    /// The filter's [`RecordFilter::body_plan`] of the loop bodies seen, by the address of
    /// their [`Body`] (a handful of loops: searched in order).
    body_plans: Vec<(usize, BodyPlan)>,
    /// The filter's [`BodyPlan::for_site`] of the loop sites seen, by the addresses of their
    /// [`Body`] and of their list of own variables' names (a handful: searched in order).
    loop_templates: Vec<(usize, usize, LoopTemplate)>,
    /// Whether iterations the filter keeps nothing of may run untraced (see
    /// [`Tracer::with_skipping`]).
    skipping: bool,
}

/// What [`ErasedTape::begin_iteration_skipping`] gives for an iteration it did not open (its
/// guard then records nothing when dropped).
pub(crate) const SKIPPED_WHOLE: u32 = u32::MAX;

/// Slots of [`IdMasks`] (a power of two).
const ID_MASK_SLOTS: usize = 128;

/// A two-way cache of a record filter's [`RecordFilter::id_mask`] by the address and length of
/// the ID: a site's ID is a `&'static str` literal, so one comparison of its address replaces
/// comparing its text with every test's (two `memcmp` calls per record before). An ID may sit
/// in the two slots of its pair (a direct-mapped cache of 64 slots kept missing on two IDs of
/// the maze that shared a slot, each evicting the other on every step). Cleared whenever the
/// filter changes.
#[derive(Clone, Copy)]
struct IdMasks {
    /// `(address, length, mask)`; address 0 marks an empty slot.
    slots: [(usize, usize, u64); ID_MASK_SLOTS],
}

impl IdMasks {
    const EMPTY: IdMasks = IdMasks {
        slots: [(0, 0, 0); ID_MASK_SLOTS],
    };

    /// The first slot of `id`'s pair.
    #[inline]
    fn pair(id: &'static str) -> usize {
        address_slot(id, ID_MASK_SLOTS) & !1
    }
}

/// A loop iteration open on a tape with a record filter.
#[derive(Clone, Copy, Debug)]
struct Open {
    id: &'static str,
    /// Its loop variables, a range of the trace's variables.
    vars: (u32, u32),
    /// Length of the arena of scalars before its variables were captured.
    reals: u32,
    /// Its start node, once materialized.
    node: u32,
    /// Its loop variable and its value, when it has exactly one (the common case: a lookup
    /// then reads no arena).
    single: Option<(&'static str, Option<f64>)>,
}

/// The lengths of a trace's arenas when a site was opened, and the site's captured variables:
/// what a record made from the site rolls back to when the record filter drops it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Mark {
    /// The site's own variables, a range of the trace's variables.
    pub(crate) vars: (u32, u32),
    /// Length of the arena of scalars before the site's variables were captured.
    pub(crate) reals: u32,
    /// Number of nodes when the site was opened.
    pub(crate) nodes: u32,
    /// [`Mark::KEPT`] and [`Mark::INACTIVE`] (a `u32`, not `bool`s: a mark is returned and
    /// copied by value on the hot path, and whole-word fields copy without partial loads).
    pub(crate) flags: u32,
}

impl Mark {
    /// The mark of a site of no tape.
    pub(crate) const EMPTY: Mark = Mark {
        vars: (0, 0),
        reals: 0,
        nodes: 0,
        flags: Mark::INACTIVE,
    };

    /// Flag: the record filter already kept the record made from this site (its verdict was
    /// given before the site was opened).
    pub(crate) const KEPT: u32 = 1;

    /// Flag: the site records nothing (no tape, or the filter rejected its record before it
    /// was made).
    pub(crate) const INACTIVE: u32 = 2;

    /// True when the filter kept the record made from this site before it was made.
    #[inline(always)]
    pub(crate) fn kept(&self) -> bool {
        self.flags & Mark::KEPT != 0
    }

    /// True when the site records to a tape.
    #[inline(always)]
    pub(crate) fn active(&self) -> bool {
        self.flags & Mark::INACTIVE == 0
    }
}

/// The payload a run is stopped with when its trace would exceed the tracer's step limit
/// ([`Tracer::with_limit`]). The trace keeps the first `limit` records.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LimitExceeded {
    /// The limit that was exceeded (the number of records the trace holds).
    pub limit: usize,
}

impl LimitExceeded {
    /// The step-limit payload of a caught panic, if that is what stopped the run:
    /// `catch_unwind(..).map_err(|p| LimitExceeded::from_panic(&*p).is_some())`.
    pub fn from_panic(payload: &(dyn Any + Send)) -> Option<&LimitExceeded> {
        payload.downcast_ref::<LimitExceeded>()
    }
}

impl std::fmt::Display for LimitExceeded {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the run exceeded the step limit of {} trace records",
            self.limit
        )
    }
}

impl std::error::Error for LimitExceeded {}

/// A captured value that is not a real number.
pub(crate) enum Plain {
    Int(i64),
    Bool(bool),
    Opaque(&'static str),
}

/// A robustness value held by instrumented code: either a constant or a slot of the trace's
/// arena of scalars (so that the value keeps the tape's scalar type, derivatives included).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Held {
    Const(f64),
    Slot { slot: u32, negated: bool },
}

/// A reference to a real of the instrumented code's own type, with that type erased: the type's
/// `TypeId` is taken where the type is known, as a reference to a constant, so that the tape
/// tells "this is my scalar" by comparing two ids instead of a virtual `Any::type_id` call per
/// value. The id is behind a `&'static` rather than inline: an inline 16-byte id sat at an
/// offset that straddled the two 16-byte stores a caller copies the value with, and every
/// comparison then waited for a failed store-to-load forward (a third of `record_return`'s time
/// on the marble maze).
#[derive(Clone, Copy)]
pub(crate) struct ErasedReal<'a> {
    ptr: *const (),
    ty: &'static TypeId,
    _borrow: PhantomData<&'a ()>,
}

impl<'a> ErasedReal<'a> {
    #[inline(always)]
    pub(crate) fn new<T: 'static>(x: &'a T) -> Self {
        ErasedReal {
            ptr: (x as *const T).cast(),
            ty: const { &TypeId::of::<T>() },
            _borrow: PhantomData,
        }
    }

    /// The value, when it is of type `S`.
    #[inline(always)]
    fn downcast<S: 'static>(&self) -> Option<&'a S> {
        // SAFETY: `ptr` came from a `&'a T` with `TypeId::of::<T>() == *ty`; equal ids mean
        // `T == S`, and the borrow lives for `'a`.
        (*self.ty == TypeId::of::<S>()).then(|| unsafe { &*self.ptr.cast::<S>() })
    }
}

/// A captured value with its type erased: a real, as a reference to the instrumented code's own
/// real type (kept as is when that is the tape's scalar) and as `f64` (lifted otherwise); or a
/// plain value.
pub(crate) enum Captured<'a> {
    Real(ErasedReal<'a>, f64),
    Plain(Plain),
}

impl Captured<'_> {
    /// The value as `f64`, as a trace holding it gives it back (`ValueRef::as_f64`).
    #[inline]
    pub(crate) fn as_f64(&self) -> Option<f64> {
        match *self {
            Captured::Real(_, re) => Some(re),
            Captured::Plain(Plain::Int(i)) => Some(i as f64),
            Captured::Plain(Plain::Bool(b)) => Some(if b { 1.0 } else { 0.0 }),
            Captured::Plain(Plain::Opaque(_)) => None,
        }
    }
}

/// The tape behind a type-erased pointer: instrumented code does not know the scalar type.
pub(crate) trait ErasedTape {
    /// Pushes the variables of a new site; returns their range and the arenas' lengths before.
    fn open_site(&mut self, vars: &[(&'static str, Capture<'_>)]) -> Mark;
    /// Opens the site of the `if` (or `while`) `id` with these variables, or gives an inactive
    /// mark (having counted the record) when the record filter rejects it before it is made.
    fn open_if_site(&mut self, id: &'static str, vars: &[(&'static str, Capture<'_>)]) -> Mark;
    /// Pushes a real atom robustness value (`x` is of the instrumented code's real type `T`;
    /// kept as is when `T` is the tape's scalar, else lifted from `re`). Returns its slot.
    fn push_atom(&mut self, x: ErasedReal<'_>, re: f64) -> u32;
    fn record_if(&mut self, id: &'static str, site: Mark, rob: Held);
    /// `site` is `None` for a return without captured variables.
    fn record_return(&mut self, id: &'static str, site: Option<Mark>, value: &Captured<'_>);
    fn begin_iteration(&mut self, id: &'static str, site: Mark) -> u32;
    /// `begin_iteration` on a site opened with `vars` (one call instead of two).
    fn begin_iteration_with(
        &mut self,
        id: &'static str,
        vars: &[(&'static str, Capture<'_>)],
    ) -> u32;
    /// `begin_iteration_with`, and whether the record filter keeps nothing made inside this
    /// iteration of a loop whose body is `body` (the caller then runs the body untraced).
    fn begin_iteration_skipping(
        &mut self,
        id: &'static str,
        vars: &[(&'static str, Capture<'_>)],
        body: &'static Body,
    ) -> (u32, bool);
    fn end_iteration(&mut self, id: &'static str, start: u32);
    /// How one run of loop `id`, summarised in `body`, whose site captures variables named
    /// `own`, judges its iterations (see [`LoopPlan`]); asked before the run's first iteration.
    fn loop_plan(
        &mut self,
        id: &'static str,
        own: &[&'static str],
        body: &'static Body,
    ) -> LoopPlan;
    /// Keeps the count of records of the run that ends (see [`Count`]).
    fn set_records(&mut self, n: usize);
}

/// How instrumented code judges the iterations of one run of a summarised loop
/// ([`ErasedTape::loop_plan`]).
#[derive(Clone, Copy, Debug)]
pub(crate) enum LoopPlan {
    /// No tape is active: nothing is recorded.
    Inactive,
    /// No iteration is skipped: each begins as an unsummarised loop's does.
    Keep,
    /// The tape judges each iteration ([`ErasedTape::begin_iteration_skipping`]): the filter
    /// may keep an iteration's own records, or its guards do not fit inline.
    Tape,
    /// An iteration whose own variables these guards reject keeps nothing and is skipped
    /// whole, by the caller (the tape's filter keeps no record of this loop's own nodes).
    Guards(super::filter::LoopGuards),
}

impl<S: Scalar> Tape<S> {
    pub(crate) fn new(trace: Trace<S>) -> Self {
        Tape {
            trace,
            scope: NO_SCOPE,
            limit: None,
            records: 0,
            filter: None,
            open: Vec::new(),
            materialized: 0,
            id_masks: IdMasks::EMPTY,
            body_plans: Vec::new(),
            loop_templates: Vec::new(),
            skipping: true,
        }
    }

    /// Sets the record filter (and forgets the ID masks of the previous one).
    fn set_filter(&mut self, filter: Option<RecordFilter<S>>) {
        self.filter = filter;
        self.id_masks = IdMasks::EMPTY;
        self.body_plans.clear();
        self.loop_templates.clear();
    }

    /// The index in `body_plans` of the record filter's plan for a loop whose body is `body`
    /// (computed on first use); `None` without a filter or with skipping off.
    #[inline]
    fn body_plan_at<'n>(
        &mut self,
        body: &'static Body,
        own: impl IntoIterator<Item = &'n str>,
    ) -> Option<usize> {
        if self.filter.is_none() || !self.skipping {
            return None;
        }
        let address = body as *const Body as usize;
        Some(
            match self.body_plans.iter().position(|(a, _)| *a == address) {
                Some(at) => at,
                None => self.add_body_plan(body, own.into_iter().collect()),
            },
        )
    }

    /// Computes and keeps the record filter's plan for a loop whose body is `body` (once per
    /// loop and filter, kept out of line); its index in `body_plans`.
    #[cold]
    #[inline(never)]
    fn add_body_plan(&mut self, body: &'static Body, own: Vec<&str>) -> usize {
        let plan = match &self.filter {
            Some(filter) => filter.body_plan(body, &own),
            None => BodyPlan::Never,
        };
        self.body_plans.push((body as *const Body as usize, plan));
        self.body_plans.len() - 1
    }

    /// Lays out and keeps the record filter's plan for a loop site (once per site and filter,
    /// kept out of line); its index in `loop_templates`.
    #[cold]
    #[inline(never)]
    fn add_loop_template(
        &mut self,
        id: &'static str,
        own: &[&'static str],
        body: &'static Body,
    ) -> usize {
        let template = match self.body_plan_at(body, own.iter().copied()) {
            None => LoopTemplate::Keep,
            Some(_) if !self.never_keeps_iteration_nodes(id) => LoopTemplate::Tape,
            Some(at) => self.body_plans[at].1.for_site(own),
        };
        let key = (body as *const Body as usize, own.as_ptr() as usize);
        self.loop_templates.push((key.0, key.1, template));
        self.loop_templates.len() - 1
    }

    /// `begin_iteration_with` out of line, for `begin_iteration_skipping`: the judging of an
    /// iteration that is skipped (the common case inside a predicate's window) then saves and
    /// restores only the registers it needs itself.
    #[inline(never)]
    fn begin_kept_iteration(
        &mut self,
        id: &'static str,
        vars: &[(&'static str, Capture<'_>)],
    ) -> u32 {
        self.begin_iteration_with(id, vars)
    }

    /// True when the record filter rejects both the start and the end node of an iteration
    /// of loop `id` not begun yet, at depth `depth`, whose own variables are `vars`.
    #[inline]
    fn rejects_iteration_nodes(
        &mut self,
        id: &'static str,
        depth: usize,
        vars: &[(&'static str, Capture<'_>)],
    ) -> bool {
        const KINDS: [NodeKind; 2] = [NodeKind::ForIterStart, NodeKind::ForIterEnd];
        if self.filter.is_none() {
            return false;
        }
        if self.never_keeps_iteration_nodes(id) {
            return true;
        }
        let mask = self.id_mask(id);
        let Some(filter) = &self.filter else {
            unreachable!("the filter was checked above");
        };
        let lookup = |x: &str| self.site_value(depth, vars, x);
        KINDS.into_iter().all(|kind| {
            !filter.may_keep_kind(kind)
                || match mask {
                    Some(0) => true,
                    Some(mask) => filter.verdict_masked(mask, kind, lookup) == Verdict::Reject,
                    None => filter.verdict(id, kind, lookup) == Verdict::Reject,
                }
        })
    }

    /// True when the record filter keeps no start or end node of an iteration of loop `id`,
    /// whatever its variables (so that an iteration it keeps nothing inside of is skipped
    /// whole).
    fn never_keeps_iteration_nodes(&mut self, id: &'static str) -> bool {
        let Some(filter) = &self.filter else {
            return false;
        };
        let kinds = [NodeKind::ForIterStart, NodeKind::ForIterEnd];
        kinds.iter().all(|&kind| !filter.may_keep_kind(kind)) || self.id_mask(id) == Some(0)
    }

    /// The filter's [`RecordFilter::id_mask`] of `id`, cached by the ID's address; `None`
    /// without a filter or when the filter has too many tests for a mask.
    #[inline]
    fn id_mask(&mut self, id: &'static str) -> Option<u64> {
        let (address, len) = (id.as_ptr() as usize, id.len());
        let at = IdMasks::pair(id);
        let pair = &mut self.id_masks.slots[at..at + 2];
        for slot in pair.iter() {
            if slot.0 == address && slot.1 == len {
                return Some(slot.2);
            }
        }
        let mask = self.filter.as_ref()?.id_mask(id)?;
        // The newest in the first slot, the one it displaces in the second.
        let pair = &mut self.id_masks.slots[at..at + 2];
        pair[1] = pair[0];
        pair[0] = (address, len, mask);
        Some(mask)
    }

    /// Clears the trace and the run's state, for a new run.
    fn reset(&mut self) {
        self.trace.clear();
        self.scope = NO_SCOPE;
        self.records = 0;
        self.open.clear();
        self.materialized = 0;
    }

    /// The value of variable `x` as `f64` in the loop variables of the open iterations
    /// `open[..depth]`: the first binding of `x`, innermost first, as a predicate's lookup of
    /// a record's prog_state finds it past the record's own variables.
    #[inline]
    fn scope_value(&self, depth: usize, x: &str) -> Option<f64> {
        for e in self.open[..depth].iter().rev() {
            if let Some((name, v)) = e.single {
                if same_name(name, x) {
                    return v;
                }
                continue;
            }
            for k in e.vars.0..e.vars.1 {
                let (name, slot) = self.trace.vars[k as usize];
                if same_name(name, x) {
                    return slot.get(&self.trace.reals).as_f64();
                }
            }
        }
        None
    }

    /// The value of variable `x` as `f64` for a record not made yet at depth `depth` whose
    /// own variables are `vars`: theirs first, then the open iterations' (as `scope_value`).
    #[inline]
    fn site_value(
        &self,
        depth: usize,
        vars: &[(&'static str, Capture<'_>)],
        x: &str,
    ) -> Option<f64> {
        match vars.iter().find(|(name, _)| same_name(name, x)) {
            Some((_, c)) => c.0.as_f64(),
            None => self.scope_value(depth, x),
        }
    }

    /// The value of variable `x` as `f64` among the trace variables `vars`: `Some(value)` when
    /// one of them is named `x` (the value itself `None` when it is not a number).
    #[inline]
    fn own_value(&self, vars: (u32, u32), x: &str) -> Option<Option<f64>> {
        (vars.0..vars.1).find_map(|k| {
            let (name, slot) = self.trace.vars[k as usize];
            same_name(name, x).then(|| slot.get(&self.trace.reals).as_f64())
        })
    }

    /// Pushes the start nodes of the pending open iterations, outermost first.
    #[inline(always)]
    fn materialize(&mut self) {
        if self.materialized < self.open.len() {
            self.materialize_pending();
        }
    }

    #[inline(never)]
    fn materialize_pending(&mut self) {
        while self.materialized < self.open.len() {
            let e = self.open[self.materialized];
            let index = self.trace.nodes.len() as u32;
            self.trace.nodes.push(Node {
                id: e.id,
                record: Stored::ForIterStart { reals: e.reals },
                vars: e.vars.0..e.vars.1,
                scope: self.scope,
            });
            self.scope = index;
            self.open[self.materialized].node = index;
            self.materialized += 1;
        }
    }

    /// The filter's verdict on the start or end node of the open iteration `open[depth]`.
    #[inline]
    fn iteration_verdict(&mut self, depth: usize, kind: NodeKind) -> Verdict {
        match &self.filter {
            None => return Verdict::Keep,
            Some(filter) if !filter.may_keep_kind(kind) => return Verdict::Reject,
            Some(_) => {}
        }
        let e = self.open[depth];
        let mask = self.id_mask(e.id);
        let Some(filter) = &self.filter else {
            unreachable!("the filter was checked above");
        };
        let lookup = |x: &str| match self.own_value(e.vars, x) {
            Some(v) => v,
            None => self.scope_value(depth, x),
        };
        match mask {
            Some(0) => Verdict::Reject,
            Some(mask) => filter.verdict_masked(mask, kind, lookup),
            None => filter.verdict(e.id, kind, lookup),
        }
    }

    /// The arenas' lengths now, with no variables: the mark of a record without a site.
    fn here(&self) -> Mark {
        let vars = self.trace.vars.len() as u32;
        Mark {
            vars: (vars, vars),
            reals: self.trace.reals.len() as u32,
            nodes: self.trace.nodes.len() as u32,
            flags: 0,
        }
    }

    /// Applies the record filter to the node just pushed, made from a site with mark `site`:
    /// keeps it, or removes it together with what its site added to the arenas (when nothing
    /// was kept after the site was opened; otherwise only the node goes).
    #[inline]
    fn settle(&mut self, site: Mark) {
        let Some(filter) = &self.filter else {
            return;
        };
        let index = self.trace.nodes.len() - 1;
        if filter.keeps(&self.trace, index) {
            return;
        }
        if index == site.nodes as usize {
            self.rollback(site);
        } else {
            self.trace.nodes.pop();
        }
    }

    /// Truncates the trace to the lengths of `mark`.
    fn rollback(&mut self, mark: Mark) {
        self.trace.nodes.truncate(mark.nodes as usize);
        self.trace.vars.truncate(mark.vars.0 as usize);
        self.trace.reals.truncate(mark.reals as usize);
    }

    /// Puts a captured real into the trace's arena: cloned straight into place when it is of the
    /// tape's scalar type, lifted from its `f64` value otherwise. Returns its index.
    #[inline]
    fn push_lifted(&mut self, x: ErasedReal<'_>, re: f64) -> u32 {
        match x.downcast::<S>() {
            // `extend_from_slice` clones into the buffer: one copy, not a clone and a move.
            Some(s) => self.trace.reals.extend_from_slice(std::slice::from_ref(s)),
            None => self.trace.reals.push(S::constant(re)),
        }
        (self.trace.reals.len() - 1) as u32
    }

    /// Puts a scalar into the trace's arena; returns its index.
    #[inline]
    fn push_real(&mut self, x: S) -> u32 {
        self.trace.reals.push(x);
        (self.trace.reals.len() - 1) as u32
    }

    /// With a record filter, true when a record `id` made from `site` cannot be kept: the
    /// record is counted and what its site added is removed, so the caller records nothing.
    #[inline]
    fn rejects_id(&mut self, id: &'static str, site: Option<Mark>) -> bool {
        if self.filter.is_none() {
            return false;
        }
        let may_keep = match self.id_mask(id) {
            Some(0) => {
                note_rejected(id);
                false
            }
            Some(_) => true,
            None => self.filter.as_ref().is_some_and(|f| f.may_keep_id(id)),
        };
        if may_keep {
            return false;
        }
        count_record();
        if let Some(site) = site
            && self.trace.nodes.len() == site.nodes as usize
        {
            self.rollback(site);
        }
        true
    }

    fn push_node(&mut self, id: &'static str, record: Stored, vars: (u32, u32)) -> u32 {
        let index = self.trace.nodes.len() as u32;
        count_record();
        self.trace.nodes.push(Node {
            id,
            record,
            vars: vars.0..vars.1,
            scope: self.scope,
        });
        index
    }
}

impl<S: Scalar> Tape<S> {
    /// Stores a captured value: reals into the arena of scalars, the rest in the slot itself.
    #[inline]
    fn slot(&mut self, c: &Captured<'_>) -> Slot {
        match c {
            Captured::Real(x, re) => Slot::Real(self.push_lifted(*x, *re)),
            Captured::Plain(Plain::Int(i)) => Slot::Int(*i),
            Captured::Plain(Plain::Bool(b)) => Slot::Bool(*b),
            Captured::Plain(Plain::Opaque(t)) => Slot::Opaque(t),
        }
    }

    /// A variable range made by a site of this tape, or an empty one (a site opened on another
    /// tape, e.g. across a nested `trace`, must not index out of this one's arena).
    fn checked(&self, vars: (u32, u32)) -> (u32, u32) {
        let len = self.trace.vars.len() as u32;
        if vars.0 <= vars.1 && vars.1 <= len {
            vars
        } else {
            (len, len)
        }
    }
}

impl<S: Scalar> ErasedTape for Tape<S> {
    fn open_site(&mut self, vars: &[(&'static str, Capture<'_>)]) -> Mark {
        let nodes = self.trace.nodes.len() as u32;
        let reals = self.trace.reals.len() as u32;
        let start = self.trace.vars.len() as u32;
        for (name, c) in vars {
            let slot = self.slot(&c.0);
            self.trace.vars.push((name, slot));
        }
        let end = self.trace.vars.len() as u32;
        Mark {
            vars: (start, end),
            reals,
            nodes,
            flags: 0,
        }
    }

    fn open_if_site(&mut self, id: &'static str, vars: &[(&'static str, Capture<'_>)]) -> Mark {
        if self.filter.is_none() {
            return self.open_site(vars);
        }
        let depth = self.open.len();
        let mask = self.id_mask(id);
        let Some(filter) = &self.filter else {
            unreachable!("the filter was checked above");
        };
        let lookup = |x: &str| self.site_value(depth, vars, x);
        let verdict = match mask {
            Some(0) => {
                note_rejected(id);
                Verdict::Reject
            }
            Some(mask) => filter.verdict_masked(mask, NodeKind::If, lookup),
            None => filter.verdict(id, NodeKind::If, lookup),
        };
        match verdict {
            Verdict::Reject => {
                count_record();
                Mark::EMPTY
            }
            Verdict::Keep | Verdict::Unknown => {
                self.materialize();
                let mut mark = self.open_site(vars);
                if verdict == Verdict::Keep {
                    mark.flags |= Mark::KEPT;
                }
                mark
            }
        }
    }

    fn push_atom(&mut self, x: ErasedReal<'_>, re: f64) -> u32 {
        self.push_lifted(x, re)
    }

    fn record_if(&mut self, id: &'static str, site: Mark, rob: Held) {
        if !site.kept() && self.rejects_id(id, Some(site)) {
            return;
        }
        self.materialize();
        let reals = &self.trace.reals;
        let robustness = match rob {
            Held::Slot { slot, negated } if (slot as usize) < reals.len() => {
                if negated {
                    let s = -reals[slot as usize].clone();
                    self.push_real(s)
                } else {
                    slot
                }
            }
            Held::Slot { .. } => self.push_real(S::constant(f64::NAN)),
            Held::Const(c) => self.push_real(S::constant(c)),
        };
        let vars = self.checked(site.vars);
        self.push_node(id, Stored::If { robustness }, vars);
        if !site.kept() {
            self.settle(site);
        }
    }

    fn record_return(&mut self, id: &'static str, site: Option<Mark>, value: &Captured<'_>) {
        if self.rejects_id(id, site) {
            return;
        }
        self.materialize();
        let site = site.unwrap_or_else(|| self.here());
        let value = self.slot(value);
        let vars = self.checked(site.vars);
        self.push_node(id, Stored::Return { value }, vars);
        self.settle(site);
    }

    fn begin_iteration(&mut self, id: &'static str, site: Mark) -> u32 {
        let vars = self.checked(site.vars);
        if self.filter.is_some() {
            // Lazily: the start node is pushed when something inside is kept (`materialize`).
            count_record();
            let single = (vars.1 == vars.0 + 1).then(|| {
                let (name, slot) = self.trace.vars[vars.0 as usize];
                (name, slot.get(&self.trace.reals).as_f64())
            });
            self.open.push(Open {
                id,
                vars,
                reals: site.reals,
                node: NO_SCOPE,
                single,
            });
            let depth = self.open.len() - 1;
            if self.iteration_verdict(depth, NodeKind::ForIterStart) != Verdict::Reject {
                self.materialize();
            }
            return depth as u32;
        }
        let index = self.push_node(id, Stored::ForIterStart { reals: site.reals }, vars);
        self.scope = index;
        index
    }

    fn begin_iteration_with(
        &mut self,
        id: &'static str,
        vars: &[(&'static str, Capture<'_>)],
    ) -> u32 {
        let site = self.open_site(vars);
        self.begin_iteration(id, site)
    }

    fn begin_iteration_skipping(
        &mut self,
        id: &'static str,
        vars: &[(&'static str, Capture<'_>)],
        body: &'static Body,
    ) -> (u32, bool) {
        let Some(at) = self.body_plan_at(body, vars.iter().map(|(name, _)| *name)) else {
            return (self.begin_kept_iteration(id, vars), false);
        };
        // Judged before anything of the iteration is captured: its variables are read from
        // `vars`, the enclosing ones from the open iterations.
        let depth = self.open.len();
        if !self.body_plans[at].1.rejects(
            vars,
            |c: &Capture<'_>| c.0.as_f64(),
            |x| self.site_value(depth, vars, x),
        ) {
            return (self.begin_kept_iteration(id, vars), false);
        }
        if self.rejects_iteration_nodes(id, depth, vars) {
            // Nothing of the iteration is kept, not even its own nodes: it is not opened. Its
            // start and end still count, as they do when an iteration is opened and dropped.
            count_record();
            count_record();
            return (SKIPPED_WHOLE, true);
        }
        (self.begin_kept_iteration(id, vars), true)
    }

    fn end_iteration(&mut self, id: &'static str, start: u32) {
        let start = if self.filter.is_some() {
            // `start` is the iteration's depth in `open`. Guards drop in LIFO order, but check
            // anyway: a stale guard must not corrupt the tape.
            let depth = start as usize;
            match self.open.last() {
                Some(e) if depth + 1 == self.open.len() && same_name(e.id, id) => {}
                _ => return,
            }
            if depth >= self.materialized {
                if self.iteration_verdict(depth, NodeKind::ForIterEnd) == Verdict::Reject {
                    // Nothing inside was kept (it would have materialized this iteration), and
                    // every record rejected after the iteration began left nothing behind.
                    let e = self.open.pop().expect("checked above");
                    count_record();
                    self.trace.vars.truncate(e.vars.0 as usize);
                    self.trace.reals.truncate(e.reals as usize);
                    return;
                }
                self.materialize();
            }
            let e = self.open.pop().expect("checked above");
            self.materialized = depth;
            e.node
        } else {
            start
        };
        // Guards drop in LIFO order, but check anyway: a stale guard must not corrupt the tape.
        let Some(node) = self.trace.nodes.get(start as usize) else {
            return;
        };
        // The same literal is almost always the same address: skip the byte comparison then.
        let same_id = std::ptr::eq(node.id, id) || node.id == id;
        let Stored::ForIterStart { reals } = node.record else {
            return;
        };
        if !same_id {
            return;
        }
        let (vars, parent) = ((node.vars.start, node.vars.end), node.scope);
        self.scope = parent;
        self.push_node(id, Stored::ForIterEnd, vars);
        let Some(filter) = &self.filter else {
            return;
        };
        let end = self.trace.nodes.len() - 1;
        if filter.keeps(&self.trace, end) {
            return;
        }
        if end == start as usize + 1 && !filter.keeps(&self.trace, start as usize) {
            // An iteration that holds no kept record (and whose end is not kept either) is
            // needed by nothing: drop it whole.
            self.rollback(Mark {
                vars,
                reals,
                nodes: start,
                flags: 0,
            });
        } else {
            self.trace.nodes.pop();
        }
    }

    fn loop_plan(
        &mut self,
        id: &'static str,
        own: &[&'static str],
        body: &'static Body,
    ) -> LoopPlan {
        if self.filter.is_none() || !self.skipping {
            return LoopPlan::Keep;
        }
        let key = (body as *const Body as usize, own.as_ptr() as usize);
        let at = match self
            .loop_templates
            .iter()
            .position(|(b, o, _)| (*b, *o) == key)
        {
            Some(at) => at,
            None => self.add_loop_template(id, own, body),
        };
        let depth = self.open.len();
        self.loop_templates[at]
            .2
            .for_run(|x| self.scope_value(depth, x))
    }

    fn set_records(&mut self, n: usize) {
        self.records = n;
    }
}

thread_local! {
    static ACTIVE: Cell<Option<NonNull<dyn ErasedTape>>> = const { Cell::new(None) };
    static COUNT: Cell<Count> = const { Cell::new(Count::NONE) };
    /// IDs the active tape's record filter rejects whatever their record holds: `(address,
    /// length, run)` by the ID's address (see [`rejected`]).
    static REJECTED: [Cell<(usize, usize, u64)>; REJECTED_SLOTS] =
        const { [const { Cell::new((0, 0, 0)) }; REJECTED_SLOTS] };
    /// Runs begun on this thread, the tag of the next one's entries in `REJECTED`.
    static RUNS: Cell<u64> = const { Cell::new(0) };
}

/// Slots of the thread's cache of rejected IDs (a power of two).
const REJECTED_SLOTS: usize = 64;

/// The slot of an ID among `slots` (a power of two) of a cache keyed by the ID's address,
/// hashed: literals lie side by side, so their low bits alone would crowd a few slots.
#[inline(always)]
fn address_slot(id: &'static str, slots: usize) -> usize {
    let h = (id.as_ptr() as usize as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    (h >> (64 - slots.trailing_zeros())) as usize
}

/// The slot of `id` in `REJECTED`.
#[inline(always)]
fn rejected_slot(id: &'static str) -> usize {
    address_slot(id, REJECTED_SLOTS)
}

/// True when the active run's record filter rejects every record with ID `id`, whatever it
/// holds, as its tape found (its ID mask is empty; the tape notes the ID the first time it
/// finds so in this run, [`note_rejected`]). Instrumented code asks before it calls the tape:
/// such a record then costs two thread-local reads and the count ([`count_record`]), not a
/// dynamic call. Entries are tagged with the run that noted them, so a new run, or a nested
/// one, never reads another filter's.
#[inline(always)]
pub(crate) fn rejected(id: &'static str) -> bool {
    let run = COUNT.with(|c| c.get().run);
    let entry = REJECTED.with(|r| r[rejected_slot(id)].get());
    entry == (id.as_ptr() as usize, id.len(), run) && run != 0
}

/// Notes that the active run's record filter rejects every record with ID `id`.
#[inline]
fn note_rejected(id: &'static str) {
    let run = COUNT.with(|c| c.get().run);
    REJECTED.with(|r| r[rejected_slot(id)].set((id.as_ptr() as usize, id.len(), run)));
}

/// The active tape's count of records and its step limit, kept beside the pointer to it, so
/// that instrumented code can count the records of an iteration it skips whole without calling
/// the tape ([`try_count`]). [`Activation`] sets it when a tape becomes active and gives the
/// count back to the tape when the run ends.
#[derive(Clone, Copy, Debug)]
struct Count {
    /// Records the run has made, kept or not.
    made: usize,
    /// The step limit (`usize::MAX` for none).
    limit: usize,
    /// The run's tag in the cache of rejected IDs (0: no run).
    run: u64,
}

impl Count {
    const NONE: Count = Count {
        made: 0,
        limit: usize::MAX,
        run: 0,
    };
}

/// Counts a record of the active run against its step limit, unwinding when it is exceeded.
#[inline]
pub(crate) fn count_record() {
    let limit = COUNT.with(|c| {
        let mut count = c.get();
        count.made += 1;
        c.set(count);
        (count.made > count.limit).then_some(count.limit)
    });
    if let Some(limit) = limit
        && !std::thread::panicking()
    {
        // Unwinds out of the run; `Activation` restores the previous tape on the way.
        std::panic::resume_unwind(Box::new(LimitExceeded { limit }));
    }
}

/// Counts `n` records of the active run when they fit within its step limit, and says whether
/// they did (when not, nothing is counted: the caller lets the tape count them one by one).
#[inline(always)]
pub(crate) fn try_count(n: usize) -> bool {
    COUNT.with(|c| {
        let mut count = c.get();
        let fits = count.made + n <= count.limit;
        if fits {
            count.made += n;
            c.set(count);
        }
        fits
    })
}

/// True when a tape is recording on this thread (inside [`trace`]).
///
/// Instrumented code calls this before doing any tracing work; it is one thread-local read.
#[inline(always)]
pub fn tracing() -> bool {
    ACTIVE.with(|a| a.get().is_some())
}

/// Makes no tape active on this thread for its lifetime, restoring the active one on drop (also
/// when unwinding): instrumented code run meanwhile takes its untraced path.
#[must_use = "tracing resumes when this guard is dropped"]
pub(crate) struct Pause {
    tape: Option<NonNull<dyn ErasedTape>>,
}

impl Pause {
    #[inline]
    pub(crate) fn new() -> Pause {
        Pause {
            tape: ACTIVE.with(|a| a.replace(None)),
        }
    }
}

impl Drop for Pause {
    #[inline]
    fn drop(&mut self) {
        ACTIVE.with(|a| a.set(self.tape));
    }
}

/// Runs `f` on the active tape, or gives `default` when none is active (`f`'s result is
/// returned in place, with no `Option` around it to copy).
#[inline]
pub(crate) fn with_tape_or<R>(default: R, f: impl FnOnce(&mut dyn ErasedTape) -> R) -> R {
    ACTIVE.with(|a| match a.get() {
        // SAFETY: as in `with_tape`.
        Some(mut ptr) => f(unsafe { ptr.as_mut() }),
        None => default,
    })
}

/// Runs `f` on the active tape, if any.
///
/// The tape stays installed while `f` runs (detaching and reattaching it would cost two
/// thread-local writes per record). That is sound because every `f` is runtime code that never
/// calls back into instrumented code: the only foreign code it runs is the scalar type's own
/// `Clone`, conversions and arithmetic, which must not be instrumented themselves. A step-limit
/// unwind from inside `f` leaves the tape installed, as it should.
#[inline]
pub(crate) fn with_tape<R>(f: impl FnOnce(&mut dyn ErasedTape) -> R) -> Option<R> {
    ACTIVE.with(|a| {
        let mut ptr = a.get()?;
        // SAFETY: the pointer was installed by `Activation::new` from a `&mut Tape` that outlives
        // the activation, which is still in place (it restores the previous pointer on drop), and
        // nothing else dereferences it while `f` runs (see above).
        Some(f(unsafe { ptr.as_mut() }))
    })
}

/// Makes a tape active for its lifetime, restoring the previous one (nested traces) on drop,
/// also when unwinding.
struct Activation {
    tape: NonNull<dyn ErasedTape>,
    previous: Option<NonNull<dyn ErasedTape>>,
    /// The previous tape's count (a nested run counts apart).
    count: Count,
}

impl Activation {
    /// Makes `tape`, reset for a new run, active.
    fn new<S: Scalar>(tape: &mut Tape<S>) -> Self {
        let run = RUNS.with(|r| {
            r.set(r.get() + 1);
            r.get()
        });
        let fresh = Count {
            made: 0,
            limit: tape.limit.unwrap_or(usize::MAX),
            run,
        };
        let ptr: NonNull<dyn ErasedTape> = NonNull::from(tape as &mut dyn ErasedTape);
        let previous = ACTIVE.with(|a| a.replace(Some(ptr)));
        let count = COUNT.with(|c| c.replace(fresh));
        Activation {
            tape: ptr,
            previous,
            count,
        }
    }
}

impl Drop for Activation {
    fn drop(&mut self) {
        let made = COUNT.with(|c| c.replace(self.count)).made;
        // SAFETY: the tape outlives its activation (`Tracer::run` borrows it for the run), and
        // nothing else dereferences the pointer now: the run is over.
        unsafe { self.tape.as_mut() }.set_records(made);
        ACTIVE.with(|a| a.set(self.previous));
    }
}

/// Runs `f` with a fresh tape active on this thread and returns its result with the trace:
/// the paper's `tr(S, theta)` is `trace(|| simulate(theta)).1`.
///
/// `S` is the scalar type the trace stores robustness values and real variables in; use the
/// simulator's scalar (f64, or an AD type to differentiate predicates). Panics in `f` propagate
/// after the previous tape (if any) is restored.
pub fn trace<S: Scalar, R>(f: impl FnOnce() -> R) -> (R, Trace<S>) {
    let mut tracer = Tracer::new();
    let r = tracer.run(f);
    (r, tracer.into_trace())
}

/// A reusable tracer: runs closures under a tape and keeps the trace's allocations between runs,
/// so that a solver evaluating thousands of candidates does not allocate per run.
pub struct Tracer<S> {
    tape: Tape<S>,
}

impl<S: Scalar> Default for Tracer<S> {
    fn default() -> Self {
        Self::new()
    }
}

impl<S: Scalar> Tracer<S> {
    /// A tracer with an empty trace.
    pub fn new() -> Self {
        Tracer {
            tape: Tape::new(Trace::new()),
        }
    }

    /// This tracer with a step limit: a run that would record more than `max_records` records
    /// is stopped by unwinding with a [`LimitExceeded`] payload (see the module docs).
    pub fn with_limit(mut self, max_records: usize) -> Self {
        self.tape.limit = Some(max_records);
        self
    }

    /// Sets (`Some`) or removes (`None`) the step limit for the following runs.
    pub fn set_limit(&mut self, max_records: Option<usize>) {
        self.tape.limit = max_records;
    }

    /// The step limit, if any.
    pub fn limit(&self) -> Option<usize> {
        self.tape.limit
    }

    /// This tracer with a record filter: the following runs record only the records `filter`
    /// keeps (those its predicates can read) and the loop iterations enclosing them, so that
    /// those predicates have exactly the robustness they have on the whole trace (see
    /// [`RecordFilter`]).
    pub fn with_filter(mut self, filter: RecordFilter<S>) -> Self {
        self.tape.set_filter(Some(filter));
        self
    }

    /// Sets (`Some`) or removes (`None`, the default: every record of Grammar 1) the record
    /// filter for the following runs.
    pub fn set_filter(&mut self, filter: Option<RecordFilter<S>>) {
        self.tape.set_filter(filter);
    }

    /// Whether an iteration of a loop the transpiler summarised runs untraced when the record
    /// filter keeps nothing made inside it (the default: `true`). The robustness of the
    /// filter's predicates is the same either way, bit for bit; only the records of skipped
    /// iterations go unmade and uncounted against the step limit. `false` traces every
    /// iteration, to compare or to count every record.
    pub fn with_skipping(mut self, yes: bool) -> Self {
        self.tape.skipping = yes;
        self
    }

    /// Sets whether iterations may be skipped (see [`Tracer::with_skipping`]).
    pub fn set_skipping(&mut self, yes: bool) {
        self.tape.skipping = yes;
    }

    /// Whether iterations may be skipped (see [`Tracer::with_skipping`]).
    pub fn skipping(&self) -> bool {
        self.tape.skipping
    }

    /// The record filter, if any.
    pub fn filter(&self) -> Option<&RecordFilter<S>> {
        self.tape.filter.as_ref()
    }

    /// Records the last run made, kept or not (with no filter, the trace's length; the records
    /// of iterations skipped whole, see [`Tracer::with_skipping`], are not made and not counted).
    pub fn records(&self) -> usize {
        self.tape.records
    }

    /// Like [`Tracer::run`], but a run stopped by the step limit gives `Err(LimitExceeded)`
    /// instead of unwinding; every other panic propagates as it was. The trace keeps the records
    /// made before the limit.
    pub fn run_limited<R>(&mut self, f: impl FnOnce() -> R) -> Result<R, LimitExceeded> {
        let run = std::panic::AssertUnwindSafe(|| self.run(f));
        match std::panic::catch_unwind(run) {
            Ok(r) => Ok(r),
            Err(payload) => match LimitExceeded::from_panic(&*payload) {
                Some(e) => Err(*e),
                None => std::panic::resume_unwind(payload),
            },
        }
    }

    /// Clears the previous trace and runs `f` with this tracer's tape active.
    ///
    /// # Panics
    /// Propagates the panics of `f`; with a step limit, unwinds with [`LimitExceeded`] when the
    /// run would exceed it.
    pub fn run<R>(&mut self, f: impl FnOnce() -> R) -> R {
        self.tape.reset();
        let _active = Activation::new(&mut self.tape);
        f()
    }

    /// The trace of the last run.
    pub fn trace(&self) -> &Trace<S> {
        &self.tape.trace
    }

    /// Takes the trace of the last run.
    pub fn into_trace(self) -> Trace<S> {
        self.tape.trace
    }
}
