//! What instrumented code calls: Figure 6's `record_if`, `record_for_begin`/`record_for_end` and
//! `record_return`, plus the robustness helpers of the boolean rules.
//!
//! Generated code uses these through the macros at the crate root (`site!`, `lt!`, `ret!`, ...)
//! and [`tracing`](crate::tracing); a reader of generated code sees, for Listing 3,
//!
//! ```text
//! let __pylic_tracing = ::pylic::tracing(); // once, at function entry
//! let __pylic_c = if !__pylic_tracing {
//!     x < 0
//! } else {
//!     ::pylic::instrument::traced(|| ::pylic::record_if!("col", [x], x < 0, ::pylic::lt!(x, 0)))
//! };
//! if __pylic_c { ... }
//! ```
//!
//! Nothing here allocates per record once the tape's buffers have grown, and everything is a
//! no-op when no tape is active.

pub mod capture;
pub mod for_loop;
pub mod robustness;

pub use capture::{Capture, Probe};
pub use for_loop::Loop;
pub use robustness::{BOOL_MAGNITUDE, Cmp, Cond, TIE_MARGIN};

pub use crate::trace::filter::Body;
use crate::trace::tape::{
    Captured, Mark, Pause, Plain, SKIPPED_WHOLE, count_record, rejected, with_tape, with_tape_or,
};
use std::cell::Cell;

/// Marks the path it is called on as rarely taken: the recording branches of instrumented
/// code, so that the compiler lays out and optimises the untraced path as the original code.
#[doc(hidden)]
#[inline(always)]
pub fn cold_path() {
    core::hint::cold_path();
}

/// Runs the recording of a condition out of line: instrumented functions then stay as small as
/// the originals on their untraced path, so the compiler inlines and optimises them the same
/// way. (`#[cold]` also tells it the branch that calls this is rarely taken.)
#[doc(hidden)]
#[cold]
#[inline(never)]
pub fn traced<R>(f: impl FnOnce() -> R) -> R {
    f()
}

/// The captured variables of one record, taken before its condition (or returned expression)
/// is evaluated, so that a condition that moves a variable cannot invalidate the capture.
#[derive(Clone, Copy, Debug)]
pub struct Site {
    mark: Mark,
}

impl Site {
    /// The site of instrumented code running with no tape active: records nothing.
    #[doc(hidden)]
    pub const INACTIVE: Site = Site { mark: Mark::EMPTY };

    /// Opens a site on the active tape with these captured variables (inert when no tape is
    /// active).
    #[doc(hidden)]
    #[inline(never)]
    pub fn capture(vars: &[(&'static str, Capture<'_>)]) -> Site {
        Site {
            mark: with_tape_or(Mark::EMPTY, |t| t.open_site(vars)),
        }
    }

    /// Opens the site of the `if` (or `while`) labelled `id` on the active tape: like
    /// [`Site::capture`], but a tape with a record filter that can tell from `id` and the
    /// variables' values that the record would be dropped captures nothing and gives an
    /// inactive site (the record still counts against the step limit). Instrumented code then
    /// evaluates the condition as the original code does.
    ///
    /// Out of line, so that instrumented functions keep their size; an `if` whose ID the
    /// filter rejects outright is judged here without calling the tape.
    #[doc(hidden)]
    #[inline(never)]
    pub fn capture_if(id: &'static str, vars: &[(&'static str, Capture<'_>)]) -> Site {
        if rejected(id) {
            count_record();
            return Site::INACTIVE;
        }
        Site {
            mark: with_tape_or(Mark::EMPTY, |t| t.open_if_site(id, vars)),
        }
    }

    /// True when the site records to a tape.
    #[inline]
    pub fn is_active(&self) -> bool {
        self.mark.active()
    }

    /// IFTHEN: records an `IfNode` with the condition's robustness and returns the outcome the
    /// branch must take (the original boolean).
    #[inline]
    pub fn record_if(self, id: &'static str, cond: Cond) -> bool {
        if self.mark.active() {
            with_tape(|t| t.record_if(id, self.mark, cond.held()));
        }
        cond.taken()
    }

    /// RETURN: records a `ReturnNode` with this site's variables and the returned value.
    #[doc(hidden)]
    #[inline(never)]
    pub fn record_return(self, id: &'static str, value: Capture<'_>) {
        if self.mark.active() {
            with_tape(|t| t.record_return(id, Some(self.mark), &value.0));
        }
    }

    /// RETURN without captured variables (the common case: one tape access, none when the
    /// record filter rejects the ID outright). Out of line, so that instrumented functions keep
    /// their size.
    #[doc(hidden)]
    #[inline(never)]
    pub fn record_return_now(id: &'static str, value: Capture<'_>) {
        if rejected(id) {
            count_record();
            return;
        }
        with_tape(|t| t.record_return(id, None, &value.0));
    }
}

/// FORLOOP: records `ForIterStartNode` when created at the top of an iteration and
/// `ForIterEndNode` when dropped, so the end is recorded however the body is left (`continue`,
/// `break`, `return`, `?`). Nothing is recorded while unwinding from a panic.
#[must_use = "the iteration ends when this guard is dropped"]
pub struct Iteration {
    id: &'static str,
    start: u32,
    active: bool,
    /// The record filter keeps nothing made inside this iteration (see
    /// [`Iteration::begin_skipping`]).
    skip: bool,
}

impl Iteration {
    /// Records the start of an iteration of loop `id`, whose loop variables are captured in
    /// `site`.
    #[inline]
    pub fn begin(id: &'static str, site: Site) -> Iteration {
        if !site.mark.active() {
            return Iteration::inactive(id);
        }
        Iteration::begin_recorded(id, site)
    }

    /// An iteration of loop `id` that records nothing (no tape active).
    #[doc(hidden)]
    #[inline(always)]
    pub fn inactive(id: &'static str) -> Iteration {
        Iteration {
            id,
            start: 0,
            active: false,
            skip: false,
        }
    }

    /// The guard of an iteration the tape began at `start` (inactive without a tape).
    #[inline(always)]
    fn started(id: &'static str, start: Option<u32>) -> Iteration {
        match start {
            Some(start) => Iteration {
                id,
                start,
                active: true,
                skip: false,
            },
            None => Iteration::inactive(id),
        }
    }

    /// Records the start of an iteration of loop `id` whose loop variables are `vars`: one
    /// call for [`Iteration::begin`] and the site's capture (what `iteration!` expands to).
    #[doc(hidden)]
    #[inline(never)]
    pub fn begin_with(id: &'static str, vars: &[(&'static str, Capture<'_>)]) -> Iteration {
        Iteration::started(id, with_tape(|t| t.begin_iteration_with(id, vars)))
    }

    /// [`Iteration::begin_with`] for a loop whose body the transpiler summarised in `body`:
    /// the guard also tells ([`Iteration::skips`]) whether the tape's record filter keeps
    /// nothing made inside this iteration, whatever the body does. Generated code then runs
    /// the body as the source has it, with tracing paused ([`untraced`]): the iteration's
    /// records are neither made nor counted against the step limit, and every robustness
    /// value the filter's predicates read is the same, bit for bit.
    #[doc(hidden)]
    #[inline(never)]
    pub fn begin_skipping(
        id: &'static str,
        vars: &[(&'static str, Capture<'_>)],
        body: &'static Body,
    ) -> Iteration {
        match with_tape(|t| t.begin_iteration_skipping(id, vars, body)) {
            Some((SKIPPED_WHOLE, _)) => Iteration::skipped(id),
            Some((start, skip)) => Iteration {
                id,
                start,
                active: true,
                skip,
            },
            None => Iteration::inactive(id),
        }
    }

    /// An iteration of loop `id` skipped whole, judged by a [`Loop`]: nothing of it is
    /// recorded.
    #[inline(always)]
    pub(crate) fn skipped(id: &'static str) -> Iteration {
        Iteration {
            id,
            start: 0,
            active: false,
            skip: true,
        }
    }

    /// True when the record filter keeps nothing made inside this iteration (only an
    /// iteration begun by [`Iteration::begin_skipping`] or a [`Loop`] can say so).
    #[inline(always)]
    pub fn skips(&self) -> bool {
        self.skip
    }

    #[inline(never)]
    fn begin_recorded(id: &'static str, site: Site) -> Iteration {
        Iteration::started(id, with_tape(|t| t.begin_iteration(id, site.mark)))
    }

    /// Takes the guard's fields by value, not `&self`: a reference passed to an out-of-line call
    /// would make every guard live in memory, so that the untraced path stored it on each
    /// iteration.
    #[inline(never)]
    fn end_recorded(id: &'static str, start: u32) {
        if !std::thread::panicking() {
            with_tape(|t| t.end_iteration(id, start));
        }
    }
}

impl Drop for Iteration {
    #[inline]
    fn drop(&mut self) {
        if self.active {
            Iteration::end_recorded(self.id, self.start);
        }
    }
}

/// Pauses tracing on this thread until dropped: instrumented code run meanwhile takes its
/// untraced path and records nothing. Generated code holds one while it runs the source's body
/// of an iteration that [`Iteration::skips`].
#[must_use = "tracing resumes when this guard is dropped"]
pub struct Untraced {
    _pause: Pause,
}

/// Pauses tracing until the returned guard is dropped (also when unwinding).
#[doc(hidden)]
#[inline]
pub fn untraced() -> Untraced {
    Untraced {
        _pause: Pause::new(),
    }
}

/// The `?` exits of one function or closure: a `?` arms the frame with its ID before it may
/// exit and disarms it when it did not; a frame dropped while armed records a `ReturnNode` for
/// that `?` (with an opaque value, since the residual is not observed).
pub struct Frame {
    armed: Cell<Option<&'static str>>,
    returned: Cell<bool>,
    active: bool,
}

impl Frame {
    /// Enters a function or closure that contains `?`.
    #[inline]
    pub fn enter() -> Frame {
        Frame::new(crate::tracing())
    }

    /// Enters a function or closure that contains `?`; `active` is whether a tape is active
    /// (the function's `__pylic_tracing`).
    #[inline]
    pub fn new(active: bool) -> Frame {
        Frame {
            armed: Cell::new(None),
            returned: Cell::new(false),
            active,
        }
    }

    /// Marks the frame as left by an explicit, already recorded, return.
    #[doc(hidden)]
    #[inline]
    pub fn returned(&self) {
        self.returned.set(true);
    }

    /// Marks the frame as returned and passes `value` through.
    #[doc(hidden)]
    #[inline(always)]
    pub fn returning<T>(&self, value: T) -> T {
        self.returned.set(true);
        value
    }

    /// Arms the frame with the ID of the `?` about to be applied to `value`.
    #[doc(hidden)]
    #[inline(always)]
    pub fn arm<T>(&self, id: &'static str, value: T) -> T {
        self.armed.set(Some(id));
        value
    }

    /// Disarms the frame: the `?` applied to the result of [`Frame::arm`] did not exit.
    #[doc(hidden)]
    #[inline(always)]
    pub fn passed<T>(&self, value: T) -> T {
        self.armed.set(None);
        value
    }
}

impl Drop for Frame {
    #[inline]
    fn drop(&mut self) {
        if self.active
            && !self.returned.get()
            && !std::thread::panicking()
            && let Some(id) = self.armed.get()
        {
            with_tape(|t| t.record_return(id, None, &Captured::Plain(Plain::Opaque("?"))));
        }
    }
}

/// RETURN for values whose type cannot be named in the generated code (closures without a
/// return type, `impl Trait`): records the return with the value's type name.
#[doc(hidden)]
#[inline]
pub fn returned<T>(id: &'static str, site: Site, value: T) -> T {
    if site.mark.active() {
        let name = std::any::type_name::<T>();
        with_tape(|t| t.record_return(id, Some(site.mark), &Captured::Plain(Plain::Opaque(name))));
    }
    value
}
