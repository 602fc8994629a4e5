//! The per-thread tape of reverse-mode operations, and the recording that owns it.
//!
//! Every operation on a [`Rev`] that depends on an input pushes one [`Entry`]: the indices of
//! its (at most two) operands and the partial derivatives with respect to them. Operations on
//! constants never touch the tape. Entry 0 is a sink: operands that are constants point at it
//! with a zero partial.

use super::Rev;
use std::cell::{Cell, RefCell};

/// One recorded operation: `out = f(a, b)` with `da = ∂f/∂a`, `db = ∂f/∂b` (24 bytes).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Entry {
    pub(crate) a: u32,
    pub(crate) b: u32,
    pub(crate) da: f64,
    pub(crate) db: f64,
}

/// The index of the sink entry, which constant operands point at.
pub(crate) const SINK: u32 = 0;

/// The tape of an open recording.
pub(crate) struct AdTape {
    pub(crate) entries: Vec<Entry>,
    /// The adjoints of the backward sweep, kept between recordings (a fresh zeroed buffer of a
    /// long tape costs page faults on every gradient).
    adjoints: Vec<f64>,
    /// The recording's generation (never 0: constants carry 0).
    pub(crate) generation: u32,
}

thread_local! {
    /// The open recording's tape, or null. A plain pointer in a `Cell` (no destructor, no lazy
    /// initialisation), so that an operation reaches the tape with one thread-local load: this
    /// is on the path of every arithmetic operation of a recorded run.
    static ACTIVE: Cell<*mut AdTape> = const { Cell::new(std::ptr::null_mut()) };
    /// The generation the next recording on this thread gets.
    static NEXT: Cell<u32> = const { Cell::new(1) };
    /// A tape kept between recordings, with its allocations.
    static SPARE: RefCell<Option<Box<AdTape>>> = const { RefCell::new(None) };
}

/// Runs `f` on the open recording's tape.
///
/// # Panics
/// When no recording is open on this thread (a recorded value of generation `generation` used
/// after its recording ended).
#[inline(always)]
pub(crate) fn with<R>(generation: u32, f: impl FnOnce(&mut AdTape) -> R) -> R {
    let tape = ACTIVE.with(Cell::get);
    if tape.is_null() {
        stale(generation, 0);
    }
    // SAFETY: `ACTIVE` points at the tape a live `Recording` owns on this thread (it is reset
    // before that tape is dropped or moved), and `f` is one of this module's short closures,
    // which never reach `ACTIVE` again while the reference lives.
    f(unsafe { &mut *tape })
}

/// The panic of an operation on a value of another (or no longer open) recording.
#[cold]
#[inline(never)]
fn stale(generation: u32, open: u32) -> ! {
    if open == 0 {
        panic!(
            "pylic::reverse::Rev: arithmetic on a recorded value outside its recording \
             (recording {generation} has ended; values taken from a recording must not be used \
             after it)"
        )
    }
    panic!(
        "pylic::reverse::Rev: a value of recording {generation} used in recording {open} \
         (values must not outlive the recording they were made in)"
    )
}

impl AdTape {
    /// Pushes an entry; returns its index.
    #[inline(always)]
    fn push(&mut self, e: Entry) -> u32 {
        let i = self.entries.len() as u32;
        self.entries.push(e);
        i
    }

    /// `f(x)` with derivative `d` with respect to a recorded `x`.
    ///
    /// With `d == 1` (`x + c`, `x - c`, `x * 1`, ...) nothing is pushed: the result shares
    /// `x`'s entry, since an adjoint that would flow into `x` through an entry of partial 1
    /// is the same adjoint added to `x`'s entry directly. The gradient is the same up to the
    /// order of floating-point additions into `x`'s adjoint.
    #[inline(always)]
    pub(crate) fn unary(&mut self, x: Rev, value: f64, d: f64) -> Rev {
        if x.generation != self.generation {
            stale(x.generation, self.generation);
        }
        if d == 1.0 {
            return Rev {
                value,
                index: x.index,
                generation: self.generation,
            };
        }
        let index = self.push(Entry {
            a: x.index,
            b: SINK,
            da: d,
            db: 0.0,
        });
        Rev {
            value,
            index,
            generation: self.generation,
        }
    }

    /// `f(x, y)` with partials `dx`, `dy`; at least one of `x`, `y` is recorded.
    #[inline(always)]
    pub(crate) fn binary(&mut self, x: Rev, y: Rev, value: f64, dx: f64, dy: f64) -> Rev {
        let g = self.generation;
        let (a, da) = if x.generation == 0 {
            (SINK, 0.0)
        } else if x.generation == g {
            (x.index, dx)
        } else {
            stale(x.generation, g)
        };
        let (b, db) = if y.generation == 0 {
            (SINK, 0.0)
        } else if y.generation == g {
            (y.index, dy)
        } else {
            stale(y.generation, g)
        };
        let index = self.push(Entry { a, b, da, db });
        Rev {
            value,
            index,
            generation: g,
        }
    }
}

/// An open recording on this thread: made by [`Recording::open`], closed when dropped (also
/// while unwinding from a panic), so a recording is never left open.
pub(crate) struct Recording {
    /// Always `Some` until dropped (then it goes back to `SPARE`).
    tape: Option<Box<AdTape>>,
}

impl Recording {
    /// Opens a recording with `inputs` independent variables at `values`; returns it and the
    /// inputs (entries `1..=inputs`).
    ///
    /// # Panics
    /// When a recording is already open on this thread (recordings do not nest).
    pub(crate) fn open(values: &[f64]) -> (Recording, Vec<Rev>) {
        assert!(
            !recording(),
            "pylic::reverse: a recording is already open on this thread (recordings do not nest)"
        );
        let generation = NEXT.with(|n| {
            let g = n.get();
            n.set(g.wrapping_add(1).max(1));
            g
        });
        let mut tape = SPARE.with(|s| s.borrow_mut().take()).unwrap_or_else(|| {
            Box::new(AdTape {
                entries: Vec::new(),
                adjoints: Vec::new(),
                generation,
            })
        });
        tape.generation = generation;
        tape.entries.clear();
        tape.entries.push(Entry {
            a: SINK,
            b: SINK,
            da: 0.0,
            db: 0.0,
        });
        let inputs = values
            .iter()
            .map(|&value| {
                let index = tape.push(Entry {
                    a: SINK,
                    b: SINK,
                    da: 0.0,
                    db: 0.0,
                });
                Rev {
                    value,
                    index,
                    generation,
                }
            })
            .collect();
        let mut recording = Recording { tape: Some(tape) };
        let ptr: *mut AdTape = recording.tape();
        ACTIVE.with(|a| a.set(ptr));
        (recording, inputs)
    }

    fn tape(&mut self) -> &mut AdTape {
        self.tape.as_mut().expect("an open recording has its tape")
    }

    /// The adjoints of the first `inputs` recorded inputs for output `y` (zero when `y` is a
    /// constant or of another recording).
    pub(crate) fn adjoints(&mut self, y: Rev, inputs: usize) -> Vec<f64> {
        let t = self.tape();
        if y.generation != t.generation {
            return vec![0.0; inputs];
        }
        let AdTape {
            entries, adjoints, ..
        } = t;
        adjoints.clear();
        adjoints.resize(entries.len(), 0.0);
        let adj = &mut adjoints[..];
        adj[y.index as usize] = 1.0;
        for k in (inputs + 1..=y.index as usize).rev() {
            let g = adj[k];
            if g == 0.0 {
                continue;
            }
            let e = entries[k];
            adj[e.a as usize] += g * e.da;
            // Unary entries point `b` at the sink: skipping them keeps the sink's adjoint from
            // becoming a chain of dependent read-modify-writes.
            if e.b != SINK {
                adj[e.b as usize] += g * e.db;
            }
        }
        adj[1..=inputs].to_vec()
    }

    /// Entries recorded so far (the sink and the inputs included).
    pub(crate) fn len(&self) -> usize {
        self.tape.as_ref().map_or(0, |t| t.entries.len())
    }
}

impl Drop for Recording {
    fn drop(&mut self) {
        ACTIVE.with(|a| a.set(std::ptr::null_mut()));
        if let Some(tape) = self.tape.take() {
            SPARE.with(|s| *s.borrow_mut() = Some(tape));
        }
    }
}

/// True when a recording is open on this thread.
pub fn recording() -> bool {
    !ACTIVE.with(Cell::get).is_null()
}
