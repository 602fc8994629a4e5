// Short-circuit guards, nested boolean conditions and comparisons of every kind. Every `if`
// logs its outcome, so a test can check each IfNode's robustness sign against the branch.

/// `i < v.len() && v[i] > 0.0` must not index out of bounds.
pub fn guarded_sum(v: &[f64], idx: &[usize], log: &mut Vec<bool>) -> f64 {
    let mut total = 0.0;
    for &i in idx {
        if i < v.len() && v[i] > 0.0 {
            log.push(true);
            total += v[i];
        } else {
            log.push(false);
        }
        if i >= v.len() || v[i] <= -1.0 {
            log.push(true);
            total -= 1.0;
        } else {
            log.push(false);
        }
    }
    total
}

/// Nesting of `&&`, `||`, `!` and parentheses, with ties possible on integer inputs.
pub fn classify(a: i64, b: i64, c: bool, log: &mut Vec<bool>) -> u8 {
    if !(a < b && (b < 10 || !c)) || a == b {
        log.push(true);
        return 1;
    }
    log.push(false);
    if a <= b && b <= a {
        log.push(true);
        return 2;
    }
    log.push(false);
    if a != b && (a > 0 || b >= 0) && !(c && a >= b) {
        log.push(true);
        return 3;
    }
    log.push(false);
    0
}

/// Floats, including ties (`x == y` or `x <= y` with equal values).
pub fn compare(x: f64, y: f64, log: &mut Vec<bool>) -> i32 {
    let mut score = 0;
    if x < y {
        log.push(true);
        score += 1;
    } else {
        log.push(false);
    }
    if x <= y {
        log.push(true);
        score += 2;
    } else {
        log.push(false);
    }
    if x > y {
        log.push(true);
        score += 4;
    } else {
        log.push(false);
    }
    if x >= y {
        log.push(true);
        score += 8;
    } else {
        log.push(false);
    }
    if x == y {
        log.push(true);
        score += 16;
    } else {
        log.push(false);
    }
    if x != y {
        log.push(true);
        score += 32;
    } else {
        log.push(false);
    }
    let label = if score > 20 { "high" } else { "low" };
    log.push(score > 20);
    if label == "high" {
        log.push(true);
        score += 64;
    } else {
        log.push(false);
    }
    score
}

/// A condition with side effects: each operand must run exactly once.
pub fn side_effects(limit: u32, log: &mut Vec<bool>) -> (u32, u32) {
    let mut calls = 0u32;
    let mut bump = || {
        calls += 1;
        calls
    };
    let mut hits = 0;
    for _ in 0..4 {
        if bump() < limit && bump() % 2 == 0 {
            log.push(true);
            hits += 1;
        } else {
            log.push(false);
        }
    }
    (hits, calls)
}
