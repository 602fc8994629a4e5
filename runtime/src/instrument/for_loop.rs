//! One run of a loop whose body the transpiler summarised: the iterations a record filter
//! keeps nothing of are judged, and skipped, without calling the tape.
//!
//! Generated code makes a [`Loop`] before the loop (`for_loop!`) and begins each iteration
//! from it (`iteration!(..; loop __pylic_loop)`):
//!
//! ```text
//! {
//!     let __pylic_loop = ::pylic::for_loop!(__pylic_tracing; "id"; i; skip ids [..] names [..]);
//!     for i in 0..n {
//!         let __pylic_iter = ::pylic::iteration!(__pylic_tracing; "id"; i; loop __pylic_loop);
//!         if __pylic_iter.skips() { /* the source's body, untraced */ } else { /* instrumented */ }
//!     }
//! }
//! ```
//!
//! The tape makes the plan once per run of the loop ([`Loop::plan`]): a guard of the record
//! filter on a variable of an enclosing iteration (`t <= 99` for the obstacle loop) holds one
//! value while the loop runs, so it is judged then, and what is left are guards on the loop's
//! own variables (`i == 4`), which [`Loop::begin`] tests inline. A skipped iteration's start
//! and end records are counted on the thread's count of the active run, not past the step
//! limit: the iteration that would exceed it is judged, and counted, by the tape, which stops
//! the run there. Every iteration is judged as [`Iteration::begin_skipping`] judges it, so the
//! records kept, the robustness of the filter's predicates and the count of records are the
//! same either way, also where the step limit stops the run. The block around the loop keeps
//! `__pylic_loop` to the loop.

use super::Iteration;
use crate::instrument::Capture;
use crate::trace::filter::Body;
use crate::trace::tape::{LoopPlan, try_count, with_tape_or};

/// The summary of a loop that [`Loop::inactive`] never hands to a tape.
static NO_BODY: Body = Body {
    ids: &[],
    names: &[],
};

/// One run of a summarised loop (see the module docs).
#[must_use = "a loop's iterations begin from it"]
pub struct Loop {
    id: &'static str,
    body: &'static Body,
    plan: LoopPlan,
}

impl Loop {
    /// A run of loop `id` with no tape active: its iterations record nothing.
    #[doc(hidden)]
    #[inline(always)]
    pub fn inactive(id: &'static str) -> Loop {
        Loop {
            id,
            body: &NO_BODY,
            plan: LoopPlan::Inactive,
        }
    }

    /// Asks the active tape how this run of loop `id`, whose body is summarised in `body` and
    /// whose site captures variables named `own`, judges its iterations.
    #[doc(hidden)]
    #[inline(never)]
    pub fn plan(id: &'static str, own: &'static [&'static str], body: &'static Body) -> Loop {
        with_tape_or(Loop::inactive(id), |t| Loop {
            id,
            body,
            plan: t.loop_plan(id, own, body),
        })
    }

    /// Begins an iteration whose own variables are `vars` (in the order `own` named them): a
    /// skipped one when the plan's guards reject it and the step limit leaves room for its two
    /// records, otherwise through the tape.
    #[doc(hidden)]
    #[inline(always)]
    pub fn begin(&self, vars: &[(&'static str, Capture<'_>)]) -> Iteration {
        if let LoopPlan::Guards(guards) = &self.plan
            && guards.rejects(vars)
            && try_count(2)
        {
            return Iteration::skipped(self.id);
        }
        self.begin_on_tape(vars)
    }

    /// [`Loop::begin`] for an iteration the tape begins (or judges).
    #[inline(never)]
    fn begin_on_tape(&self, vars: &[(&'static str, Capture<'_>)]) -> Iteration {
        match self.plan {
            LoopPlan::Inactive => Iteration::inactive(self.id),
            // Kept: the tape's own judging would say so too (the guards are its plan's).
            LoopPlan::Keep => Iteration::begin_with(self.id, vars),
            LoopPlan::Guards(guards) if !guards.rejects(vars) => {
                Iteration::begin_with(self.id, vars)
            }
            // Skipped, at the step limit: the tape counts its records and stops the run.
            LoopPlan::Guards(_) | LoopPlan::Tape => {
                Iteration::begin_skipping(self.id, vars, self.body)
            }
        }
    }
}
