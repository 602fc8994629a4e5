// Programs that panic on some inputs; the instrumented copy must panic at the same places.

/// Panics on an out-of-bounds index, on `divisor == 0` and on a negative total.
pub fn risky(v: &[i32], i: usize, divisor: i32, log: &mut Vec<bool>) -> i32 {
    let x = v[i];
    if x > 100 {
        log.push(true);
        panic!("too big: {x}");
    }
    log.push(false);
    let q = x / divisor;
    let total: i32 = v.iter().sum();
    if total < 0 {
        log.push(true);
        let none: Option<i32> = None;
        return none.unwrap();
    }
    log.push(false);
    q
}
