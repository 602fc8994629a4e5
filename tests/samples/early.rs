// Early returns inside loops, `?` exits, labelled `break`/`continue`, `while` and `if let`.

/// First index (in row-major order) of a value above `limit`, skipping rows that start
/// negative.
pub fn find(rows: &[Vec<i32>], limit: i32, log: &mut Vec<bool>) -> Option<(usize, usize)> {
    'rows: for (r, row) in rows.iter().enumerate() {
        for (c, &x) in row.iter().enumerate() {
            if c == 0 && x < 0 {
                log.push(true);
                continue 'rows;
            }
            log.push(false);
            if x > limit {
                log.push(true);
                return Some((r, c));
            }
            log.push(false);
            if x == limit - 1 {
                log.push(true);
                break 'rows;
            }
            log.push(false);
        }
    }
    None
}

/// Parses comma-separated integers; `?` exits on the first bad one.
pub fn parse_all(s: &str, log: &mut Vec<bool>) -> Result<i64, std::num::ParseIntError> {
    let mut total = 0i64;
    for part in s.split(',') {
        let x: i64 = part.trim().parse()?;
        if x < 0 {
            log.push(true);
            return Ok(-1);
        }
        log.push(false);
        total = total.wrapping_add(x);
    }
    Ok(total)
}

/// Counts down with `while` and matches with `if let`.
pub fn countdown(mut n: u32, o: Option<u32>, log: &mut Vec<bool>) -> u32 {
    let mut steps = 0;
    while n > 3 {
        log.push(true);
        n -= 2;
        steps += 1;
    }
    log.push(false);
    if let Some(k) = o {
        log.push(true);
        steps += k;
    } else {
        log.push(false);
    }
    steps
}
