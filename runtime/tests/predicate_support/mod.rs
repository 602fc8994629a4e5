//! Hand-instrumented little programs that produce traces with exactly the records a test
//! wants, shaped like the transpiler's output (see tests/tape.rs).

#![allow(dead_code)]

use pylic::instrument::Iteration;
use pylic::{Trace, trace};

/// One step of a scripted run.
#[derive(Clone, Debug)]
pub enum Ev {
    /// An `if` with this ID whose robustness is `rob` (captures `x`, and `v = -rob`).
    If(&'static str, f64, f64),
    /// A `for` loop iteration with loop variable `k`, and what happens inside it.
    Loop(i64, Vec<Ev>),
    /// A `return` of `x` (captures `x`).
    Ret(f64),
}

/// Runs the script under a tape and returns its trace.
pub fn script(evs: &[Ev]) -> Trace<f64> {
    trace::<f64, _>(|| play(evs)).1
}

fn play(evs: &[Ev]) {
    for e in evs {
        match e {
            Ev::If(id, rob, x) => {
                let (x, v) = (*x, -*rob);
                // `v < 0` has robustness `0 - v = rob`.
                let _taken = ::pylic::site![x, v].record_if(id, ::pylic::lt!(v, 0.0));
            }
            Ev::Loop(k, body) => {
                let k = *k;
                let _it = Iteration::begin("loop", ::pylic::site![k]);
                play(body);
            }
            Ev::Ret(x) => {
                let x = *x;
                let _ = ::pylic::ret!("ret", x, ::pylic::site![x]);
            }
        }
    }
}

/// Listing 1's shape: `for t in 0..steps { for i in 0..obstacles { if v < 0 { // ID:
/// collision_check` } }`, with `v = dist(t, i)`; returns the final `x`.
pub fn maze(steps: i64, obstacles: i64, dist: impl Fn(i64, i64) -> f64) -> Trace<f64> {
    trace::<f64, _>(|| {
        let mut x = 0.0f64;
        for t in 0..steps {
            let _step = Iteration::begin("step", ::pylic::site![t]);
            x += 0.5;
            for i in 0..obstacles {
                let _obstacle = Iteration::begin("obstacle", ::pylic::site![i]);
                let v = dist(t, i);
                let c = if ::pylic::tracing() {
                    ::pylic::site![v].record_if("collision_check", ::pylic::lt!(v, 0.0))
                } else {
                    v < 0.0
                };
                if c {
                    x -= 0.25;
                }
            }
        }
        ::pylic::ret!("maze_ret", x, ::pylic::site![x])
    })
    .1
}
