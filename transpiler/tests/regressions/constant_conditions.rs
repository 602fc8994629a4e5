//! Conditions that are compile-time constants: instrumented, the branch the constant rules out
//! looks reachable to rustc's const-propagation lints (`unconditional_panic`,
//! `arithmetic_overflow`, both deny by default), which then reject an index or a shift that can
//! never run.

pub const DIM: usize = 2;

pub fn last(v: [f64; DIM]) -> f64 {
    if DIM == 3 { v[2] } else { v[1] }
}

pub fn shift(x: u8) -> u8 {
    if DIM > 8 { x << 9 } else { x }
}
