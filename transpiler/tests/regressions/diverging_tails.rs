//! Found on parry2d (`bvh_traverse.rs`, `gjk.rs`): a body whose tail is a `loop` left only by
//! `return` has no value to record; recording one gave "unreachable expression" warnings, which
//! a `#![deny(warnings)]` crate turns into errors.

pub fn first_above(v: &[f64], limit: f64) -> usize {
    let mut i = 0;
    loop {
        if v[i] > limit {
            return i;
        }
        i += 1;
    }
}

pub fn first_above_with_break(v: &[f64], limit: f64) -> usize {
    let mut i = 0;
    'scan: loop {
        for _ in 0..1 {
            if v[i] > limit {
                break 'scan i;
            }
        }
        i += 1;
    }
}
