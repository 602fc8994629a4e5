//! Gradients of a [`Differentiable`] robustness: by reverse mode ([`gradient_reverse`], one
//! recorded run with [`Rev`](crate::reverse::Rev) whatever the number of free coordinates), by
//! chunked forward mode with num-dual ([`gradient`]), and the choice between them
//! ([`Ad::choose`], what gradient ascent uses).
//!
//! # Forward mode
//!
//! One pass runs the function on `DualSVec64<N>` numbers seeded with `N` unit directions, giving
//! `N` partial derivatives at once; a gradient over `d` free coordinates takes `ceil(d / N)`
//! passes (simulator calls), which run in parallel on rayon's pool. The results are the same
//! whatever the number of threads (every pass is independent and they are collected in order).
//! Coordinates that are not free are constants (num-dual stores no derivative for them).
//!
//! Choosing `N`: each dual operation costs about `N + 1` flops, so the arithmetic is nearly flat
//! in `N`, and larger chunks amortise the per-pass overhead (running and taping the simulator).
//! `cargo bench -p pylic --bench solve_tables -- gradient` prints a table. For a
//! taped 400-input function of about 25k operations (0.036 ms on `f64`), fastest of 7 runs on the
//! shared 2-core machine, 1 thread:
//!
//! | chunk N | passes | ms   | × f64 |
//! |---------|--------|------|-------|
//! | 1       | 400    | 72   | 2000  |
//! | 4       | 100    | 4.2–5.4 | 120–150 |
//! | 8       | 50     | 3.6–4.2 | 100–117 |
//! | 16      | 25     | 6.4–6.9 | 180–200 |
//! | 32      | 13     | 5.1–5.9 | 140–165 |
//! | 64      | 7      | 2.4  | 68    |
//! | 128     | 4      | 4.7  | 132   |
//! | `DualDVec64` (one pass) | 1 | 3.5–3.9 | 100 |
//!
//! Chunks 16 to 48 were consistently slower than 8 and 64 (code generation for those sizes).
//! [`DEFAULT_CHUNK`] is 8: close to the best for large free sets and never wasteful for small
//! ones (a chunk of 64 spends 65 lanes even on 10 free coordinates). With more than about 200
//! free coordinates `GradientAscent::<64>::with_chunk` was about 1.5 times faster; measure with
//! your simulator. `DualDVec64` is as fast as chunk 8 here, but it is not `Copy`, so simulators
//! written for `RealField + Copy` cannot use it, and one pass cannot use a second thread.

use super::Differentiable;
use super::objective::{Failure, guarded};
use crate::reverse::{self, Rev};
use num_dual::DualSVec64;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The chunk size [`GradientAscent`](super::GradientAscent) uses for forward mode unless told
/// otherwise.
pub const DEFAULT_CHUNK: usize = 8;

/// Most free coordinates for which [`Ad::Auto`] picks forward mode (one pass of
/// `DualSVec64<FORWARD_MAX_FREE>`); reverse mode above. Measured on the marble maze
/// (`cargo bench --bench solve -- gradient`, BENCHMARKS.md): forward mode wins only when the
/// free set is this small.
pub const FORWARD_MAX_FREE: usize = 4;

/// How gradients are computed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Ad {
    /// The solver's choice by the size of the free set (the default): forward mode for at most
    /// [`FORWARD_MAX_FREE`] coordinates, reverse mode otherwise.
    #[default]
    Auto,
    /// Chunked forward mode with the solver's chunk `N` (for comparisons).
    Forward,
    /// Reverse mode (for comparisons).
    Reverse,
}

impl Ad {
    /// The mode used for `free` free coordinates: `Forward` or `Reverse`, never `Auto`.
    pub fn choose(self, free: usize) -> Ad {
        match self {
            Ad::Auto if free <= FORWARD_MAX_FREE => Ad::Forward,
            Ad::Auto => Ad::Reverse,
            other => other,
        }
    }

    /// Simulator calls one gradient over `free` coordinates costs with forward chunk `n`.
    pub fn calls(self, free: usize, n: usize) -> u64 {
        match (self, self.choose(free)) {
            (_, Ad::Reverse) | (Ad::Auto, _) => 1,
            _ => passes(free, n),
        }
    }

    /// The gradient of `f` at `theta` over `free` in this mode, with forward chunk `N` when
    /// forward mode is forced (`Auto` uses one pass of `DualSVec64<FORWARD_MAX_FREE>` when it
    /// picks forward mode).
    pub fn gradient<const N: usize, D: Differentiable + ?Sized>(
        self,
        f: &D,
        theta: &[f64],
        free: &[usize],
    ) -> Result<Gradient, Failure> {
        match (self, self.choose(free.len())) {
            (_, Ad::Reverse) => gradient_reverse(f, theta, free),
            (Ad::Auto, _) => gradient::<FORWARD_MAX_FREE, D>(f, theta, free),
            _ => gradient::<N, D>(f, theta, free),
        }
    }
}

/// A robustness value and its gradient with respect to the free coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct Gradient {
    /// The robustness (finite).
    pub rho: f64,
    /// Partial derivatives, one per free coordinate, in the order given. Non-finite partials are
    /// replaced by zero.
    pub grad: Vec<f64>,
    /// How many partials were not finite (and were zeroed).
    pub nonfinite: usize,
    /// Simulator calls spent: 1 in reverse mode, `max(1, ceil(free / N))` in forward mode.
    pub calls: u64,
}

impl Gradient {
    /// The robustness and the gradient.
    pub fn into_parts(self) -> (f64, Vec<f64>) {
        (self.rho, self.grad)
    }
}

/// The robustness of `f` at `theta` and its partial derivatives with respect to the coordinates
/// `free`, by reverse mode: one run of `f` on [`Rev`] numbers recording onto this thread's AD
/// tape, then one backward sweep. Costs one simulator call whatever the number of free
/// coordinates, and runs on the calling thread.
///
/// A panic (the recording is closed on the way out) or a robustness that is not finite makes
/// the evaluation fail with that [`Failure`]; non-finite partials are zeroed and counted.
pub fn gradient_reverse<D: Differentiable + ?Sized>(
    f: &D,
    theta: &[f64],
    free: &[usize],
) -> Result<Gradient, Failure> {
    let free: Vec<usize> = free.iter().copied().filter(|&i| i < theta.len()).collect();
    let (rho, mut grad, _) = guarded(|| reverse::gradient(theta, &free, |x| f.eval::<Rev>(x)))?;
    let rho = Failure::check(rho)?;
    let nonfinite = zero_nonfinite(&mut grad);
    Ok(Gradient {
        rho,
        grad,
        nonfinite,
        calls: 1,
    })
}

/// Replaces the partials that are not finite by zero; returns how many there were.
fn zero_nonfinite(grad: &mut [f64]) -> usize {
    let mut nonfinite = 0;
    for g in grad {
        if !g.is_finite() {
            *g = 0.0;
            nonfinite += 1;
        }
    }
    nonfinite
}

/// Simulator calls that one forward-mode gradient over `free` coordinates takes with chunk `n`.
pub fn passes(free: usize, n: usize) -> u64 {
    free.div_ceil(n.max(1)).max(1) as u64
}

/// The robustness of `f` at `theta` and its partial derivatives with respect to the coordinates
/// `free` (indices into `theta`), by `ceil(free.len() / N)` forward-mode passes with
/// `DualSVec64<N>`.
///
/// A pass that panics, or a robustness that is not finite, makes the whole evaluation fail with
/// that [`Failure`]. Free indices beyond `theta` are ignored; `N == 0` is treated as 1. With no
/// free coordinate the function is evaluated once on `f64`.
pub fn gradient<const N: usize, D: Differentiable + ?Sized>(
    f: &D,
    theta: &[f64],
    free: &[usize],
) -> Result<Gradient, Failure> {
    let free: Vec<usize> = free.iter().copied().filter(|&i| i < theta.len()).collect();
    if free.is_empty() {
        let rho = guarded(|| f.eval::<f64>(theta)).and_then(Failure::check)?;
        return Ok(Gradient {
            rho,
            grad: Vec::new(),
            nonfinite: 0,
            calls: 1,
        });
    }
    if N == 0 {
        return gradient::<1, D>(f, theta, &free);
    }
    let chunks: Vec<&[usize]> = free.chunks(N).collect();
    let base: Vec<DualSVec64<N>> = theta.iter().map(|&x| DualSVec64::from_re(x)).collect();
    let passes: Vec<Result<(f64, Vec<f64>), Failure>> = chunks
        .par_iter()
        .map(|chunk| {
            let mut x = base.clone();
            for (k, &i) in chunk.iter().enumerate() {
                x[i] = DualSVec64::from_re(theta[i]).derivative(k);
            }
            let y = guarded(|| f.eval(&x))?;
            let rho = Failure::check(y.re)?;
            let partials = match y.eps.0 {
                Some(v) => v.iter().take(chunk.len()).copied().collect(),
                None => vec![0.0; chunk.len()],
            };
            Ok((rho, partials))
        })
        .collect();
    let mut grad = Vec::with_capacity(free.len());
    let mut rho = f64::NAN;
    for (k, p) in passes.into_iter().enumerate() {
        let (r, g) = p?;
        if k == 0 {
            rho = r;
        }
        grad.extend(g);
    }
    let nonfinite = zero_nonfinite(&mut grad);
    Ok(Gradient {
        rho,
        grad,
        nonfinite,
        calls: chunks.len() as u64,
    })
}
