//! The tape: the trace being recorded on this thread, and the switch that makes it active.
//!
//! The design card's recommendation: an ambient tape per thread, made active by [`trace`], so that
//! instrumented functions keep their signatures. Instrumented code asks [`tracing`] first (one
//! thread-local read) and records nothing when no tape is active.

use super::node::{NO_SCOPE, Node, Record};
use super::{Trace, Value};
use crate::Scalar;
use std::any::Any;
use std::cell::Cell;
use std::ptr::NonNull;

/// A trace under construction, with the scratch space the robustness helpers use.
pub(crate) struct Tape<S> {
    pub(crate) trace: Trace<S>,
    /// Robustness values of the atoms of the condition(s) being evaluated.
    scratch: Vec<S>,
    /// Innermost open loop-iteration start node.
    scope: u32,
}

/// Where a site's captured variables and scratch values begin on the tape.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Mark {
    pub(crate) vars: u32,
    pub(crate) scratch: u32,
}

/// A captured value that is not a real number (those go through [`ErasedTape::push_var_real`]).
pub(crate) enum Plain {
    Int(i64),
    Bool(bool),
    Opaque(&'static str),
}

impl Plain {
    fn into_value<S>(self) -> Value<S> {
        match self {
            Plain::Int(i) => Value::Int(i),
            Plain::Bool(b) => Value::Bool(b),
            Plain::Opaque(t) => Value::Opaque(t),
        }
    }
}

/// A robustness value held by instrumented code: either a constant or a slot of the tape's
/// scratch (so that the value keeps the tape's scalar type, derivatives included).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Held {
    Const(f64),
    Slot { slot: u32, negated: bool },
}

/// The tape behind a type-erased pointer: instrumented code does not know the scalar type.
pub(crate) trait ErasedTape {
    fn mark(&self) -> Mark;
    /// Pushes a real atom robustness value (`x` is of the instrumented code's real type `T`;
    /// kept as is when `T` is the tape's scalar, else lifted from `re`). Returns its slot.
    fn push_atom(&mut self, x: &dyn Any, re: f64) -> u32;
    fn push_var_real(&mut self, name: &'static str, x: &dyn Any, re: f64);
    fn push_var(&mut self, name: &'static str, v: Plain);
    fn vars_len(&self) -> u32;
    fn record_if(&mut self, id: &'static str, vars: (u32, u32), scratch: u32, rob: Held);
    fn record_return_real(&mut self, id: &'static str, vars: (u32, u32), x: &dyn Any, re: f64);
    fn record_return(&mut self, id: &'static str, vars: (u32, u32), v: Plain);
    fn begin_iteration(&mut self, id: &'static str, vars: (u32, u32)) -> u32;
    fn end_iteration(&mut self, id: &'static str, start: u32);
}

impl<S: Scalar> Tape<S> {
    pub(crate) fn new(trace: Trace<S>) -> Self {
        Tape {
            trace,
            scratch: Vec::new(),
            scope: NO_SCOPE,
        }
    }

    fn lift(x: &dyn Any, re: f64) -> S {
        match x.downcast_ref::<S>() {
            Some(s) => s.clone(),
            None => S::constant(re),
        }
    }

    fn push_node(&mut self, id: &'static str, record: Record<S>, vars: (u32, u32)) -> u32 {
        let index = self.trace.nodes.len() as u32;
        self.trace.nodes.push(Node {
            id,
            record,
            vars: vars.0..vars.1,
            scope: self.scope,
        });
        index
    }
}

impl<S: Scalar> ErasedTape for Tape<S> {
    fn mark(&self) -> Mark {
        Mark {
            vars: self.trace.vars.len() as u32,
            scratch: self.scratch.len() as u32,
        }
    }

    fn push_atom(&mut self, x: &dyn Any, re: f64) -> u32 {
        self.scratch.push(Self::lift(x, re));
        (self.scratch.len() - 1) as u32
    }

    fn push_var_real(&mut self, name: &'static str, x: &dyn Any, re: f64) {
        self.trace.vars.push((name, Value::Real(Self::lift(x, re))));
    }

    fn push_var(&mut self, name: &'static str, v: Plain) {
        self.trace.vars.push((name, v.into_value()));
    }

    fn vars_len(&self) -> u32 {
        self.trace.vars.len() as u32
    }

    fn record_if(&mut self, id: &'static str, vars: (u32, u32), scratch: u32, rob: Held) {
        let robustness = match rob {
            Held::Const(c) => S::constant(c),
            Held::Slot { slot, negated } => match self.scratch.get(slot as usize) {
                Some(s) if negated => -s.clone(),
                Some(s) => s.clone(),
                None => S::constant(f64::NAN),
            },
        };
        self.scratch.truncate(scratch as usize);
        self.push_node(id, Record::If { robustness }, vars);
    }

    fn record_return_real(&mut self, id: &'static str, vars: (u32, u32), x: &dyn Any, re: f64) {
        let value = Value::Real(Self::lift(x, re));
        self.push_node(id, Record::Return { value }, vars);
    }

    fn record_return(&mut self, id: &'static str, vars: (u32, u32), v: Plain) {
        let value = v.into_value();
        self.push_node(id, Record::Return { value }, vars);
    }

    fn begin_iteration(&mut self, id: &'static str, vars: (u32, u32)) -> u32 {
        let index = self.push_node(id, Record::ForIterStart, vars);
        self.scope = index;
        index
    }

    fn end_iteration(&mut self, id: &'static str, start: u32) {
        // Guards drop in LIFO order, but check anyway: a stale guard must not corrupt the tape.
        let Some(node) = self.trace.nodes.get(start as usize) else {
            return;
        };
        if node.id != id || node.record != Record::ForIterStart {
            return;
        }
        let (vars, parent) = ((node.vars.start, node.vars.end), node.scope);
        self.scope = parent;
        self.push_node(id, Record::ForIterEnd, vars);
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

/// Runs `f` on the active tape, if any. The tape is detached while `f` runs, so a reentrant call
/// sees no tape instead of aliasing it.
#[inline]
pub(crate) fn with_tape<R>(f: impl FnOnce(&mut dyn ErasedTape) -> R) -> Option<R> {
    ACTIVE.with(|a| {
        let mut ptr = a.take()?;
        // SAFETY: the pointer was installed by `Activation::new` from a `&mut Tape` that outlives
        // the activation, which is still in place (it restores the previous pointer on drop).
        // The tape is detached from the thread-local while `f` runs, so no other `&mut` to it
        // exists meanwhile.
        let r = f(unsafe { ptr.as_mut() });
        a.set(Some(ptr));
        Some(r)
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

    /// Clears the previous trace and runs `f` with this tracer's tape active.
    pub fn run<R>(&mut self, f: impl FnOnce() -> R) -> R {
        self.tape.trace.clear();
        self.tape.scratch.clear();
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
