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
//! `return` inside it (nor in what it calls) cannot be stopped this way.

use super::node::{NO_SCOPE, Node, Stored};
use super::{Slot, Trace};
use crate::Scalar;
use crate::instrument::Capture;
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

/// The tape behind a type-erased pointer: instrumented code does not know the scalar type.
pub(crate) trait ErasedTape {
    /// Pushes the variables of a new site; returns their range.
    fn open_site(&mut self, vars: &[(&'static str, Capture<'_>)]) -> (u32, u32);
    /// Pushes a real atom robustness value (`x` is of the instrumented code's real type `T`;
    /// kept as is when `T` is the tape's scalar, else lifted from `re`). Returns its slot.
    fn push_atom(&mut self, x: ErasedReal<'_>, re: f64) -> u32;
    fn record_if(&mut self, id: &'static str, vars: (u32, u32), rob: Held);
    fn record_return(&mut self, id: &'static str, vars: (u32, u32), value: &Captured<'_>);
    fn begin_iteration(&mut self, id: &'static str, vars: (u32, u32)) -> u32;
    fn end_iteration(&mut self, id: &'static str, start: u32);
}

impl<S: Scalar> Tape<S> {
    pub(crate) fn new(trace: Trace<S>) -> Self {
        Tape {
            trace,
            scope: NO_SCOPE,
            limit: None,
        }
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

    fn push_node(&mut self, id: &'static str, record: Stored, vars: (u32, u32)) -> u32 {
        let index = self.trace.nodes.len() as u32;
        if let Some(limit) = self.limit
            && self.trace.nodes.len() >= limit
            && !std::thread::panicking()
        {
            // Unwinds out of the run; `Activation` restores the previous tape on the way.
            std::panic::resume_unwind(Box::new(LimitExceeded { limit }));
        }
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
    fn open_site(&mut self, vars: &[(&'static str, Capture<'_>)]) -> (u32, u32) {
        let start = self.trace.vars.len() as u32;
        for (name, c) in vars {
            let slot = self.slot(&c.0);
            self.trace.vars.push((name, slot));
        }
        let end = self.trace.vars.len() as u32;
        (start, end)
    }

    fn push_atom(&mut self, x: ErasedReal<'_>, re: f64) -> u32 {
        self.push_lifted(x, re)
    }

    fn record_if(&mut self, id: &'static str, vars: (u32, u32), rob: Held) {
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
        let vars = self.checked(vars);
        self.push_node(id, Stored::If { robustness }, vars);
    }

    fn record_return(&mut self, id: &'static str, vars: (u32, u32), value: &Captured<'_>) {
        let value = self.slot(value);
        let vars = self.checked(vars);
        self.push_node(id, Stored::Return { value }, vars);
    }

    fn begin_iteration(&mut self, id: &'static str, vars: (u32, u32)) -> u32 {
        let vars = self.checked(vars);
        let index = self.push_node(id, Stored::ForIterStart, vars);
        self.scope = index;
        index
    }

    fn end_iteration(&mut self, id: &'static str, start: u32) {
        // Guards drop in LIFO order, but check anyway: a stale guard must not corrupt the tape.
        let Some(node) = self.trace.nodes.get(start as usize) else {
            return;
        };
        // The same literal is almost always the same address: skip the byte comparison then.
        let same_id = std::ptr::eq(node.id, id) || node.id == id;
        if !same_id || node.record != Stored::ForIterStart {
            return;
        }
        let (vars, parent) = ((node.vars.start, node.vars.end), node.scope);
        self.scope = parent;
        self.push_node(id, Stored::ForIterEnd, vars);
    }
}

thread_local! {
    static ACTIVE: Cell<Option<NonNull<dyn ErasedTape>>> = const { Cell::new(None) };
}

/// True when a tape is recording on this thread (inside [`trace`]).
///
/// Instrumented code calls this before doing any tracing work; it is one thread-local read.
#[inline(always)]
pub fn tracing() -> bool {
    ACTIVE.with(|a| a.get().is_some())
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
    previous: Option<NonNull<dyn ErasedTape>>,
}

impl Activation {
    fn new<S: Scalar>(tape: &mut Tape<S>) -> Self {
        let ptr: NonNull<dyn ErasedTape> = NonNull::from(tape as &mut dyn ErasedTape);
        let previous = ACTIVE.with(|a| a.replace(Some(ptr)));
        Activation { previous }
    }
}

impl Drop for Activation {
    fn drop(&mut self) {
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
        self.tape.trace.clear();
        self.tape.scope = NO_SCOPE;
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
