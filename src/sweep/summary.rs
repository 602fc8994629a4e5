//! What a sweep prints about its rows: a line per finished row on stderr, a summary per method
//! and budget, and the load range of results files.

use super::record::{BenchLine, Record};
use crate::cli::median;

/// The stderr line about a finished row.
pub fn row_message<L: BenchLine>(r: &Record<L>) -> String {
    format!(
        "task {} {} seed {}: {} in {:.2} s (row: wall {:.2} s, cpu {:.2} s), {} calls, {} steps, progress {:.0}% (load {} -> {})",
        r.task,
        r.method,
        r.seed,
        if r.line.found().solved {
            "solved"
        } else {
            "NOT solved"
        },
        r.line.found().elapsed_s,
        r.wall_s,
        r.cpu_s,
        r.line.found().calls,
        r.sim_steps.map_or("uncounted".into(), |s| s.to_string()),
        100.0 * r.line.found().progress,
        fmt_load(r.load_start),
        fmt_load(r.load_end),
    )
}

fn fmt_load(l: Option<f64>) -> String {
    l.map_or("?".into(), |l| format!("{l:.1}"))
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

/// Per method and budget: solved over task x seed rows, the median and maximum time and calls
/// to solve, the medians of the rows' wall time, CPU time and simulated steps, the median final
/// progress, and the load range.
pub fn print_summary<L: BenchLine>(records: &[Record<L>]) {
    let mut groups: Vec<(&str, &str)> = Vec::new();
    for r in records {
        if !groups.contains(&(r.method.as_str(), r.budget.as_str())) {
            groups.push((&r.method, &r.budget));
        }
    }
    for (method, budget) in groups {
        let of: Vec<&Record<L>> = records
            .iter()
            .filter(|r| r.method == method && r.budget == budget)
            .collect();
        let solved: Vec<&&Record<L>> = of.iter().filter(|r| r.line.found().solved).collect();
        let times = sorted(solved.iter().map(|r| r.line.found().elapsed_s).collect());
        let calls = sorted(solved.iter().map(|r| r.line.found().calls as f64).collect());
        let wall = sorted(of.iter().map(|r| r.wall_s).collect());
        let cpu = sorted(of.iter().map(|r| r.cpu_s).collect());
        let steps: Vec<f64> = of
            .iter()
            .filter_map(|r| r.sim_steps)
            .map(|s| s as f64)
            .collect();
        let counted = steps.len();
        let steps = sorted(steps);
        let progress = sorted(of.iter().map(|r| r.line.found().progress).collect());
        let loads = load_range(of.iter().flat_map(|r| [r.load_start, r.load_end]).flatten());
        println!(
            "{method} ({budget}): solved {}/{} (task x seed); to solve: time median {:.2} s, max {:.2} s, simulator calls median {:.0}, max {:.0}; per row: wall median {:.2} s, cpu median {:.2} s, simulated steps median {} ({counted} of {} rows count them); final progress median {:.2}; load {}",
            solved.len(),
            of.len(),
            crate::cli::median(&times),
            times.last().copied().unwrap_or(f64::NAN),
            median(&calls),
            calls.last().copied().unwrap_or(f64::NAN),
            median(&wall),
            median(&cpu),
            if counted == 0 {
                "-".to_string()
            } else {
                format!("{:.0}", median(&steps))
            },
            of.len(),
            median(&progress),
            loads.map_or("unknown".into(), |(a, b)| format!("{a:.2} to {b:.2}")),
        );
    }
}

/// Prints a Markdown table's header and rule for `columns`, each a name and its alignment
/// (`'<'` left, `'>'` right, `'^'` centred).
pub fn print_header(columns: &[(&str, char)]) {
    let names: Vec<&str> = columns.iter().map(|c| c.0).collect();
    let rule: Vec<String> = columns
        .iter()
        .map(|&(name, align)| {
            let dashes = "-".repeat(name.len().max(3) - 1);
            match align {
                '<' => format!(":{dashes}"),
                '^' => format!(":{}:", &dashes[1..]),
                _ => format!("{dashes}:"),
            }
        })
        .collect();
    println!("| {} |", names.join(" | "));
    println!("|{}|", rule.join("|"));
}

/// The smallest and largest of `loads` (`None` for none).
pub fn load_range(loads: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    loads.fold(None, |acc, l| match acc {
        None => Some((l, l)),
        Some((a, b)) => Some((a.min(l), b.max(l))),
    })
}

/// The load averages a results line records: `load_start` and `load_end` (sweep harness), or
/// `load` (files from before it).
pub fn loads_of_line(line: &serde_json::Value) -> Vec<f64> {
    ["load_start", "load_end", "load"]
        .iter()
        .filter_map(|k| line.get(*k).and_then(serde_json::Value::as_f64))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn load_range_reads_old_and_new_lines() {
        let lines = [
            json!({"load": 0.5}),
            json!({"load_start": 2.0, "load_end": 3.5}),
            json!({"load": null}),
        ];
        let r = load_range(lines.iter().flat_map(loads_of_line));
        assert_eq!(r, Some((0.5, 3.5)));
        assert_eq!(load_range(std::iter::empty()), None);
    }
}
