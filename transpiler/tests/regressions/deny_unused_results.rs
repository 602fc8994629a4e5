//! Found on parry2d (`#![deny(unused_results)]` in its `lib.rs`): the records of `if let` were
//! statements that discard a `bool`.
#![deny(unused_results)]

pub fn first(v: &[f64]) -> f64 {
    if let Some(x) = v.first() {
        *x
    } else {
        0.0
    }
}
