//! Summarised loops (their iterations may be skipped under a record filter) wherever a `for`
//! may stand: a `let`'s value, a match arm, a labelled loop left from an inner one, a loop
//! under `#[cfg]`, a function's tail. Each is emitted in a block of its own with the `Loop`
//! that judges its iterations (2026-12-18), which must compile in every one of these places.

/// One step of the loops below: an instrumented `if` and a return.
pub fn step(x: f64, i: usize) -> f64 {
    if x > i as f64 { // ID: above
        return x - 1.0;
    }
    x + 0.5
}

/// Loops as a `let`'s value, as a match arm, labelled, and under `#[cfg]`.
pub fn positions(n: usize, which: u8) -> f64 {
    let mut x = 0.0;
    let unit = for i in 0..n {
        x = step(x, i);
    };
    let () = unit;
    match which {
        0 => for i in 0..n {
            x = step(x, i);
        },
        _ => x += 1.0,
    }
    'outer: for t in 0..n {
        for i in 0..n {
            if i > t { // ID: past
                continue 'outer;
            }
            x = step(x, i + t);
        }
    }
    #[cfg(feature = "three")]
    for i in 0..n {
        x = step(x, i);
    }
    x
}

/// A loop as the function's tail.
pub fn fill(v: &mut [f64]) {
    for i in 0..v.len() {
        v[i] = step(v[i], i);
    }
}
