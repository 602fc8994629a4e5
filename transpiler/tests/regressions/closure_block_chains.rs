//! Found by fuzzing (`transpile_generated`, crash-df452a09): a closure whose body is a chain
//! starting with a block, `|| { let a = ..; a }.max(2)`. Printed over several lines,
//! prettyplease braced the body, `|| { { .. }.max(2) }`, where the inner block is a statement
//! and `.max` does not parse.

pub fn chains(v: &[f64]) -> f64 {
    let f = || {
        let a = v.len();
        let b = a * 2;
        b
    }
    .max(2);
    let g = |x: f64| {
        if x > 0.0 {
            let y = x * 2.0;
            y
        } else {
            0.0
        }
        .max(1.0)
            + 1.0
    };
    f() as f64 + g(1.0)
}
