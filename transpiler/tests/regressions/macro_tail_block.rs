//! Found on memchr 2.8.4 (`src/arch/x86_64/memchr.rs:63`): a function whose tail is a call of a
//! crate's own macro that expands to a block with an inner attribute (`{ #![allow(..)] .. }`).
//! In the tail (statement position) that is fine; moved into `let __pylic_v: T = mac!(..);`
//! (expression position) rustc rejects it: "attributes on expressions are experimental".
//! Tails that call macros other than the standard expression macros are now copied through.

macro_rules! guarded {
    ($x:expr) => {{
        #![allow(unused_unsafe)]
        let v = $x;
        if v > 0.0 { v } else { 0.0 }
    }};
}

/// The positive part of `x`, through the macro.
pub fn positive(x: f64) -> f64 {
    guarded!(x)
}

/// A standard expression macro in the tail is still recorded.
pub fn listed(x: f64) -> Vec<f64> {
    vec![x, x]
}
