//! What the planner and bench binaries share: their thread pool, reading back a JSON lines
//! results file, the summary line of a planner run, and the machine's load.

use pylic::plan::{PlanResult, PlanStop};
use serde::de::DeserializeOwned;
use std::path::Path;

/// A rayon pool of `threads` workers (default: one per core); `Some(0)` is an error.
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, String> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 {
            return Err("--threads must be at least 1".into());
        }
        builder = builder.num_threads(n);
    }
    builder.build().map_err(|e| e.to_string())
}

/// The records of a JSON lines file (blank lines skipped); an error names the file and the bad
/// line.
pub fn read_json_lines<T: DeserializeOwned>(path: &Path) -> Result<Vec<T>, String> {
    let text =
        std::fs::read_to_string(path).map_err(|e| format!("reading {}: {e}", path.display()))?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(k, l)| {
            serde_json::from_str(l)
                .map_err(|e| format!("{}:{}: bad line {l:?}: {e}", path.display(), k + 1))
        })
        .collect()
}

/// The line the planner binaries print about a run: `TITLE: STATUS in T s, N simulator calls,
/// M nodes (S solved, F failed, U unexplored), best progress P%`, with `, R restarts` after the
/// nodes (counted over every round's tree) when the planner restarted.
pub fn plan_summary<E>(title: &str, result: &PlanResult<E>) -> String {
    let (unexplored, solved, failed) = result.census();
    let restarts = match result.restarts.len() {
        0 => String::new(),
        1 => ", 1 restart".to_string(),
        n => format!(", {n} restarts"),
    };
    let status = match &result.stop {
        PlanStop::Solved => "solved".to_string(),
        PlanStop::Budget(e) => format!("budget ran out ({e:?})"),
        other => format!("not solved ({other:?})"),
    };
    format!(
        "{title}: {status} in {:.2} s, {} simulator calls, {} nodes ({solved} solved, {failed} failed, {unexplored} unexplored){restarts}, best progress {:.0}%",
        result.elapsed_s,
        result.calls,
        result.nodes(),
        100.0 * result.best_progress()
    )
}

/// The methods named by a bench binary's `--methods`, each once, in the order first named;
/// an unknown name is an error that lists the `known` ones.
pub fn methods(named: &[String], known: &[&'static str]) -> Result<Vec<&'static str>, String> {
    let mut out: Vec<&'static str> = Vec::new();
    for m in named {
        let Some(k) = known.iter().find(|k| **k == m.trim()) else {
            return Err(format!(
                "unknown method {m:?}; methods are {}",
                known.join(", ")
            ));
        };
        if !out.contains(k) {
            out.push(k);
        }
    }
    Ok(out)
}

/// The median of sorted `v` (the mean of the middle two for an even count; NaN when empty):
/// the bench binaries' summaries.
pub fn median(v: &[f64]) -> f64 {
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[n / 2],
        n => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// The 1-minute load average (Linux), recorded beside benchmark results: other work on the
/// machine slows a planner down.
pub fn load_average() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_threads_is_an_error_and_a_bad_line_is_named() {
        assert!(thread_pool(Some(0)).is_err());
        assert_eq!(thread_pool(Some(2)).unwrap().current_num_threads(), 2);
        let path = std::env::temp_dir().join(format!("pylic-cli-{}.jsonl", std::process::id()));
        std::fs::write(&path, "1\n\n2\nx\n").unwrap();
        let err = read_json_lines::<u32>(&path).unwrap_err();
        assert!(err.contains(":4: bad line \"x\""), "{err}");
        std::fs::write(&path, "1\n\n2\n").unwrap();
        assert_eq!(read_json_lines::<u32>(&path).unwrap(), vec![1, 2]);
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn methods_are_known_unique_and_in_order() {
        let named = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let known = ["pylic", "cem"];
        assert_eq!(
            methods(&named(&["cem", " pylic", "cem"]), &known).unwrap(),
            vec!["cem", "pylic"]
        );
        let e = methods(&named(&["sac"]), &known).unwrap_err();
        assert!(e.contains("\"sac\"") && e.contains("pylic, cem"), "{e}");
        assert!(methods(&[], &known).unwrap().is_empty());
    }

    #[test]
    fn median_of_odd_even_and_no_values() {
        assert_eq!(median(&[1.0, 2.0, 9.0]), 2.0);
        assert_eq!(median(&[1.0, 2.0, 4.0, 9.0]), 3.0);
        assert!(median(&[]).is_nan());
    }
}
