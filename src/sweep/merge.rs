//! Combining the shard files of a sweep into one results file: duplicates dropped, conflicting
//! duplicates an error, missing rows listed, the output sorted and written atomically.

use super::file::read_lines;
use super::record::result_part;
use super::row::RowKey;
use crate::output::write_atomic;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// What a merge found.
#[derive(Debug, Default)]
pub struct MergeReport {
    /// Rows written.
    pub rows: usize,
    /// Lines dropped because an equal run of the same row was already in.
    pub duplicates: usize,
    /// Rows of the row list that no input has.
    pub missing: Vec<RowKey>,
    /// Rows in the inputs that the row list does not name (kept, after the listed ones).
    pub unlisted: Vec<RowKey>,
    /// Half-written last lines found in the inputs (not results; their rows are missing).
    pub torn: Vec<String>,
}

/// Merges the results files `inputs` into `out`. Lines with the same [`RowKey`] are one row:
/// when their [`result_part`]s agree the later is dropped, otherwise the merge fails naming both
/// places. With `rows` (the sweep's `--list`), the output follows its order and the rows no input
/// has are reported; without, the output is sorted by key. `out` is written atomically, and only
/// when there is no conflict.
pub fn merge(
    inputs: &[PathBuf],
    rows: Option<&[RowKey]>,
    out: &Path,
) -> Result<MergeReport, String> {
    let mut report = MergeReport::default();
    let mut seen: HashMap<RowKey, (String, serde_json::Value)> = HashMap::new();
    for path in inputs {
        if !path.is_file() {
            return Err(format!("{}: no such file", path.display()));
        }
        let lines = read_lines(path)?;
        report.torn.extend(lines.torn);
        for (number, value) in lines.values {
            let place = format!("{}:{number}", path.display());
            let key = RowKey::of_line(&value).map_err(|e| format!("{place}: {e}"))?;
            match seen.get(&key) {
                Some((first, old)) => {
                    if result_part(old) != result_part(&value) {
                        return Err(format!(
                            "{place} and {first} are two different results of the row {key}"
                        ));
                    }
                    report.duplicates += 1;
                }
                None => {
                    seen.insert(key, (place, value));
                }
            }
        }
    }
    let order: HashMap<&RowKey, usize> = rows
        .unwrap_or(&[])
        .iter()
        .enumerate()
        .map(|(k, r)| (r, k))
        .collect();
    if let Some(rows) = rows {
        report.missing = rows
            .iter()
            .filter(|r| !seen.contains_key(r))
            .cloned()
            .collect();
    }
    let mut merged: Vec<(RowKey, serde_json::Value)> =
        seen.into_iter().map(|(k, (_, v))| (k, v)).collect();
    merged.sort_by(|(a, _), (b, _)| {
        let pos = |k: &RowKey| order.get(k).copied().unwrap_or(usize::MAX);
        pos(a).cmp(&pos(b)).then_with(|| a.cmp(b))
    });
    if rows.is_some() {
        report.unlisted = merged
            .iter()
            .filter(|(k, _)| !order.contains_key(k))
            .map(|(k, _)| k.clone())
            .collect();
    }
    let mut text = String::new();
    for (_, v) in &merged {
        text.push_str(&v.to_string());
        text.push('\n');
    }
    write_atomic(out, text.as_bytes()).map_err(|e| format!("writing {}: {e}", out.display()))?;
    report.rows = merged.len();
    Ok(report)
}

/// The row keys of a `--list` file, one a line (blank lines skipped); errors name `file:line`.
pub fn read_row_list(path: &Path) -> Result<Vec<RowKey>, String> {
    let text =
        std::fs::read_to_string(path).map_err(|e| format!("reading {}: {e}", path.display()))?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(k, l)| RowKey::parse(l).map_err(|e| format!("{}:{}: {e}", path.display(), k + 1)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn line(task: u64, solved: bool, host: &str) -> String {
        json!({"task": task, "method": "pylic", "seed": 0, "budget": "1s", "config": "c",
               "solved": solved, "host": host, "wall_s": task as f64})
        .to_string()
            + "\n"
    }

    #[test]
    fn merge_drops_duplicates_lists_missing_and_sorts() {
        let dir = std::env::temp_dir().join(format!("pylic-merge-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let a = dir.join("a.jsonl");
        let b = dir.join("b.jsonl");
        std::fs::write(&a, line(3, true, "x") + &line(1, false, "x")).unwrap();
        // the same row again, run elsewhere: a duplicate; and a torn line
        std::fs::write(&b, line(1, false, "y") + "{\"task\": 2, \"met").unwrap();
        let key = |t: u64| {
            RowKey::parse(&format!("task={t} method=pylic seed=0 budget=1s config=c")).unwrap()
        };
        let rows = vec![key(1), key(2), key(3)];
        let out = dir.join("m.jsonl");
        let r = merge(&[a.clone(), b.clone()], Some(&rows), &out).unwrap();
        assert_eq!((r.rows, r.duplicates), (2, 1));
        assert_eq!(r.missing, vec![key(2)]);
        assert!(r.unlisted.is_empty());
        assert_eq!(r.torn.len(), 1);
        let text = std::fs::read_to_string(&out).unwrap();
        let tasks: Vec<u64> = text
            .lines()
            .map(|l| {
                serde_json::from_str::<serde_json::Value>(l).unwrap()["task"]
                    .as_u64()
                    .unwrap()
            })
            .collect();
        assert_eq!(tasks, vec![1, 3]);
        // a different result for the same row is an error, and nothing is written
        std::fs::write(&b, line(1, true, "y")).unwrap();
        std::fs::remove_file(&out).unwrap();
        let e = merge(&[a.clone(), b.clone()], Some(&rows), &out).unwrap_err();
        assert!(
            e.contains("two different results") && e.contains("b.jsonl:1"),
            "{e}"
        );
        assert!(!out.exists());
        let e = merge(&[dir.join("none")], None, &out).unwrap_err();
        assert!(e.contains("no such file"), "{e}");
        std::fs::write(&b, "{\"maze\": 1, \"solved\": true}\n").unwrap();
        let e = merge(&[b], None, &out).unwrap_err();
        assert!(e.contains("b.jsonl:1") && e.contains("\"task\""), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
