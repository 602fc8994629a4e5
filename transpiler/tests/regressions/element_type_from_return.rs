//! Found on petgraph-style code (a Bellman-Ford relaxation): a vector whose element type is
//! known only from the function's return type, read in a loop condition. The instrumented
//! condition was type-checked before rustc had unified `d` with the return type, and failed
//! with "cannot add `W` to `&_`".

use std::ops::Add;

/// An edge weight with a neutral element and an infinite element.
pub trait Measure: Copy + PartialOrd + Add<Output = Self> {
    /// The infinite weight.
    fn infinite() -> Self;
    /// The zero weight.
    fn zero() -> Self;
}

impl Measure for f64 {
    fn infinite() -> Self {
        f64::INFINITY
    }
    fn zero() -> Self {
        0.0
    }
}

/// Distances along a chain of edges.
pub fn relax<W: Measure>(w: &[W]) -> Vec<W> {
    let mut d = vec![<_>::infinite(); w.len() + 1];
    d[0] = <_>::zero();
    for i in 0..w.len() {
        if d[i] + w[i] < d[i + 1] {
            d[i + 1] = d[i] + w[i];
        }
    }
    d
}
