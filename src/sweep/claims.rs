//! Figures the docs state, checked against the result files they are read from.
//!
//! A claim is a figure in Markdown followed at once by an HTML comment (invisible when the
//! page is rendered) naming its kind, the result file and which of its rows it counts:
//!
//! ```text
//! solves **32 of 45**<!-- solved results/x.jsonl method=pylic --> rows
//! seed 1: 7 of 15<!-- solved results/x.jsonl method=pylic seed=1 -->
//! median 1.08 s<!-- median results/x.jsonl method=pylic -->, max 9.5 s<!-- max results/x.jsonl -->
//! CPU 166.0 s<!-- cpu results/x.jsonl -->, 120.5 M<!-- steps results/x.jsonl --> physics steps
//! (load 0.6 to 1.1<!-- load results/x.jsonl -->)
//! ```
//!
//! - `solved` states "N of M" (either number may be bold): N rows solved of the M selected. A
//!   password row that reached the target with the walls still closed (a simulator bug fixed on
//!   2026-12-17; BENCHMARKS.md, "Walls the robot climbed") is not counted as solved, the rule
//!   of `scripts/rows.py`.
//! - `median` states one number (an optional ` s` after it): the median time to solve
//!   (`elapsed_s`) of the selected rows that solved.
//! - `max` states one number (an optional ` s`): the longest time to solve of the selected rows
//!   that solved.
//! - `cpu` states one number (an optional ` s`): the process CPU seconds (`cpu_s`) of all the
//!   selected rows, summed.
//! - `steps` states one number: the simulated physics steps (`sim_steps`) of all the selected
//!   rows, summed, written whole (`697800` or `697,800`) or in millions with a ` M` after it
//!   (`120.5 M`).
//! - `load` states "A to B": the smallest and largest load average the selected rows record.
//! - `field` states one number: the value of field `key=` (required), which every selected row
//!   that records it must hold alike (a run's figure that each of its rows repeats:
//!   `20,500<!-- field results/x.jsonl key=sac_run_env_steps seed=0 -->`; at least one row must
//!   record it). Written whole (with `,` between groups of three allowed), in millions with
//!   ` M`, or with decimals (an optional ` s` after it).
//!
//! `within=S` counts as solved only the rows solved within `S` seconds (`elapsed_s <= S`), for
//! `solved`, `median` and `max`: "39 of 45 within 300 s" of a run whose rows may solve later.
//!
//! A number is compared as written: a median, a maximum, a CPU time, millions of steps or a
//! load to as many decimals as the doc gives it.
//! Filters `method=`, `seed=`, `task=` (a maze row's `maze`) and `budget=` (as the row's key
//! writes it, `60s` or `15000calls`) select rows; `seed=` and `task=` also take a list of
//! numbers and inclusive ranges (`task=1-5`, `task=14,15`, `seed=0,2`); a row without `method` is the planner's
//! (`pylic`), a row without `seed` is seed 0. `sweep claims DOC...` checks every claim of the
//! docs and with `--fix` rewrites the figures from the files; a test checks the README and
//! BENCHMARKS.md, so a count typed by hand that its file does not hold fails the suite.

use super::file::read_lines;
use super::summary::{load_range, loads_of_line};
use crate::cli::median;
use serde_json::Value;
use std::collections::HashMap;
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// What a claim states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// "N of M": solved rows of all selected rows.
    Solved,
    /// The median time to solve of the selected rows that solved.
    Median,
    /// "A to B": the load range the selected rows record.
    Load,
    /// The longest time to solve of the selected rows that solved.
    Max,
    /// The process CPU seconds of all selected rows, summed.
    Cpu,
    /// The simulated physics steps of all selected rows, summed.
    Steps,
    /// The one value a field (`key=`) takes on the selected rows that record it.
    Field,
}

impl Kind {
    fn parse(word: &str) -> Option<Kind> {
        match word {
            "solved" => Some(Kind::Solved),
            "median" => Some(Kind::Median),
            "load" => Some(Kind::Load),
            "max" => Some(Kind::Max),
            "cpu" => Some(Kind::Cpu),
            "steps" => Some(Kind::Steps),
            "field" => Some(Kind::Field),
            _ => None,
        }
    }
}

/// One figure of a doc and where it is read from.
#[derive(Clone, Debug, PartialEq)]
pub struct Claim {
    /// 1-based line of the marker in the doc.
    pub line: usize,
    /// 1-based column (in characters) of the marker's `<!--`.
    pub column: usize,
    /// What the figure states.
    pub kind: Kind,
    /// The result file, relative to the repository root, as the marker writes it.
    pub source: String,
    /// `(key, value)` row filters, as written.
    pub filters: Vec<(String, String)>,
    /// Byte ranges in the doc of the figure's numbers (two for `solved` and `load`, one for
    /// the others; a `steps` figure's range includes its ` M`), in order.
    pub numbers: Vec<Range<usize>>,
}

/// A claim whose figure is not what its file holds.
#[derive(Clone, Debug, PartialEq)]
pub struct Mismatch {
    /// The claim.
    pub claim: Claim,
    /// The numbers as the doc writes them.
    pub written: Vec<String>,
    /// The numbers the file gives, formatted as the doc writes them.
    pub actual: Vec<String>,
}

impl fmt::Display for Mismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let c = &self.claim;
        write!(
            f,
            "{}:{}: says {}, {} holds {}",
            c.line,
            c.column,
            self.written.join(" / "),
            c.source,
            self.actual.join(" / ")
        )
    }
}

/// The outcome of checking one doc.
#[derive(Debug)]
pub struct Report {
    /// How many claims the doc has.
    pub claims: usize,
    /// The claims that do not hold, in doc order.
    pub wrong: Vec<Mismatch>,
    /// The doc with every figure rewritten from its file.
    pub fixed: String,
}

const OPEN: &str = "<!--";
/// The row filters a claim may name (see [`selected`]), and its options: `within` (seconds)
/// and `key` (the field a `sum` adds up).
const FILTERS: [&str; 6] = ["method", "seed", "task", "budget", "within", "key"];
const CLOSE: &str = "-->";

/// Finds the claims of `doc`. An HTML comment whose first word is not a claim kind is not a
/// claim; one whose first word is, but that names no file, has an unknown filter or follows no
/// figure of its kind, is an error naming its line and column.
pub fn parse(doc: &str) -> Result<Vec<Claim>, String> {
    let mut claims = Vec::new();
    let mut line_start = 0usize;
    for (index, line) in doc.split_inclusive('\n').enumerate() {
        let mut from = 0usize;
        while let Some(at) = line[from..].find(OPEN).map(|p| from + p) {
            let body_start = at + OPEN.len();
            let Some(body_len) = line[body_start..].find(CLOSE) else {
                break;
            };
            from = body_start + body_len + CLOSE.len();
            let body = &line[body_start..body_start + body_len];
            let mut words = body.split_whitespace();
            let Some(kind) = words.next().and_then(Kind::parse) else {
                continue;
            };
            let column = line[..at].chars().count() + 1;
            let here = format!("{}:{column}", index + 1);
            let source = words
                .next()
                .ok_or_else(|| format!("{here}: the claim names no result file"))?
                .to_string();
            let mut filters = Vec::new();
            for w in words {
                let (k, v) = w
                    .split_once('=')
                    .filter(|(k, _)| FILTERS.contains(k))
                    .ok_or_else(|| {
                        format!("{here}: `{w}` is not a filter ({}=)", FILTERS.join("=, "))
                    })?;
                if matches!(k, "seed" | "task") && number_set(v).is_none() {
                    return Err(format!(
                        "{here}: `{w}` is not a list of numbers and ranges (`{k}=1-5,7`)"
                    ));
                }
                if k == "within" && v.parse::<f64>().is_err() {
                    return Err(format!("{here}: `{w}` is not a number of seconds"));
                }
                filters.push((k.to_string(), v.to_string()));
            }
            let has_key = filters.iter().any(|(k, _)| k == "key");
            if has_key != (kind == Kind::Field) {
                return Err(format!(
                    "{here}: `key=` names the field of a `field` claim, and only of one"
                ));
            }
            let numbers = figure_before(&line[..at], kind).ok_or_else(|| {
                format!(
                    "{here}: the claim follows no figure of its kind ({})",
                    match kind {
                        Kind::Solved => "`N of M`",
                        Kind::Median | Kind::Max | Kind::Cpu => "a number",
                        Kind::Steps => "a whole number, or millions with ` M`",
                        Kind::Field => "a number",
                        Kind::Load => "`A to B`",
                    }
                )
            })?;
            let numbers = numbers
                .into_iter()
                .map(|r| line_start + r.start..line_start + r.end)
                .collect();
            claims.push(Claim {
                line: index + 1,
                column,
                kind,
                source,
                filters,
                numbers,
            });
        }
        line_start += line.len();
    }
    Ok(claims)
}

/// The byte ranges of the numbers of a figure of `kind` that `text` ends with (bold marks
/// and spaces around them allowed).
fn figure_before(text: &str, kind: Kind) -> Option<Vec<Range<usize>>> {
    let decoration = |c: char| c == '*' || c == ' ';
    let decimals = kind != Kind::Solved;
    let mut end = text.trim_end_matches(decoration).len();
    if matches!(kind, Kind::Median | Kind::Max | Kind::Cpu) {
        if let Some(s) = text[..end].strip_suffix(" s") {
            end = s.trim_end_matches(decoration).len();
        }
        return Some(vec![number_ending_at(text, end, decimals)?]);
    }
    if kind == Kind::Steps {
        return Some(vec![steps_ending_at(text, end)?]);
    }
    if kind == Kind::Field {
        if text[..end].ends_with(" M") {
            return Some(vec![steps_ending_at(text, end)?]);
        }
        if let Some(s) = text[..end].strip_suffix(" s") {
            end = s.trim_end_matches(decoration).len();
        }
        // The longer reading: `20,500` whole, `427.0` with its decimals.
        let figure = match (
            number_ending_at(text, end, true),
            steps_ending_at(text, end),
        ) {
            (Some(d), Some(w)) => Some(if w.start <= d.start { w } else { d }),
            (d, w) => d.or(w),
        };
        return Some(vec![figure?]);
    }
    let second = number_ending_at(text, end, decimals)?;
    let word = if kind == Kind::Solved { "of" } else { "to" };
    let before = &text[..second.start];
    let trimmed = before.trim_end_matches(decoration);
    if trimmed.len() == before.len() {
        return None;
    }
    let rest = trimmed.strip_suffix(word)?;
    let first_end = rest.trim_end_matches(decoration).len();
    if first_end == rest.len() {
        return None;
    }
    let first = number_ending_at(text, first_end, decimals)?;
    Some(vec![first, second])
}

/// The range of the number (digits, and a decimal point where `decimals`) ending at `end`.
fn number_ending_at(text: &str, end: usize, decimals: bool) -> Option<Range<usize>> {
    let bytes = text.as_bytes();
    let mut start = end;
    while start > 0 && (bytes[start - 1].is_ascii_digit() || (decimals && bytes[start - 1] == b'.'))
    {
        start -= 1;
    }
    let n = &text[start..end];
    (n.starts_with(|c: char| c.is_ascii_digit()) && n.ends_with(|c: char| c.is_ascii_digit()))
        .then_some(start..end)
}

/// The range of a step count ending at `end`: a whole number (digits, with `,` between groups
/// of three allowed) or millions (`120.5 M`, the range taking in the ` M`).
fn steps_ending_at(text: &str, end: usize) -> Option<Range<usize>> {
    if let Some(m) = text[..end].strip_suffix(" M") {
        let r = number_ending_at(text, m.len(), true)?;
        return Some(r.start..end);
    }
    let bytes = text.as_bytes();
    let mut start = end;
    while start > 0 && (bytes[start - 1].is_ascii_digit() || bytes[start - 1] == b',') {
        start -= 1;
    }
    let n = &text[start..end];
    let mut groups = n.split(',');
    let first = groups.next()?;
    let grouped = groups.all(|g| g.len() == 3);
    (grouped
        && !first.is_empty()
        && first.len() <= if n.contains(',') { 3 } else { usize::MAX }
        && n.ends_with(|c: char| c.is_ascii_digit()))
    .then_some(start..end)
}

/// `steps` written as `like` writes a step count: in millions with as many decimals, grouped by
/// commas, or plain.
fn format_steps(steps: u64, like: &str) -> String {
    if let Some(m) = like.strip_suffix(" M") {
        return format!("{:.*} M", decimals_of(m), steps as f64 / 1e6);
    }
    let plain = steps.to_string();
    if !like.contains(',') {
        return plain;
    }
    let mut out = String::new();
    for (k, c) in plain.chars().enumerate() {
        if k > 0 && (plain.len() - k).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// A password row solved although the robot reached the target with the walls closed (the
/// simulator's own verdict where the row records it, else its `opened_at`/`reached_at`, else
/// a press order that never contains the password): the rule of `scripts/rows.py`.
pub fn walls_closed_at_goal(row: &Value) -> bool {
    let Some(password) = row.get("password").and_then(Value::as_array) else {
        return false;
    };
    if row.get("solved").and_then(Value::as_bool) != Some(true) || password.is_empty() {
        return false;
    }
    if let Some(v) = row.get("walls_closed_at_goal").and_then(Value::as_bool) {
        return v;
    }
    if let Some(opened) = row.get("opened_at") {
        return match opened.as_u64() {
            None => true,
            Some(o) => row.get("reached_at").and_then(Value::as_u64).unwrap_or(0) < o,
        };
    }
    let presses = row
        .get("presses")
        .and_then(Value::as_array)
        .cloned()
        .unwrap_or_default();
    !presses
        .windows(password.len())
        .any(|w| w == password.as_slice())
}

/// Whether `row` passes every filter. Not [`super::RowKey::of_line`]: claims also cite files
/// written before the sweep harness, whose lines lack its fields (no `method`: the planner's;
/// no `seed`: 0; a maze's `maze` for `task`; `budget_s` for `budget`).
fn selected(row: &Value, filters: &[(String, String)]) -> bool {
    let filters = filters
        .iter()
        .filter(|(k, _)| !matches!(k.as_str(), "within" | "key"));
    filters.into_iter().all(|(k, v)| {
        let field = match k.as_str() {
            "method" => row
                .get("method")
                .and_then(Value::as_str)
                .unwrap_or("pylic")
                .to_string(),
            "seed" => row
                .get("seed")
                .and_then(Value::as_u64)
                .unwrap_or(0)
                .to_string(),
            "task" => row
                .get("task")
                .or_else(|| row.get("maze"))
                .map(|t| t.to_string())
                .unwrap_or_default(),
            _ => match (row.get("budget"), row.get("budget_s")) {
                (Some(Value::String(b)), _) => b.clone(),
                (_, Some(s)) => format!("{}s", s.as_f64().unwrap_or(f64::NAN)),
                _ => String::new(),
            },
        };
        match k.as_str() {
            "seed" | "task" => field
                .parse::<u64>()
                .is_ok_and(|n| number_set(v).is_some_and(|set| set.iter().any(|r| r.contains(&n)))),
            _ => &field == v,
        }
    })
}

/// The numbers a `seed=` or `task=` filter names: comma-separated numbers and inclusive
/// ranges `a-b` (`a <= b`); `None` when it is neither.
fn number_set(v: &str) -> Option<Vec<std::ops::RangeInclusive<u64>>> {
    v.split(',')
        .map(|part| match part.split_once('-') {
            Some((a, b)) => {
                let (a, b) = (a.parse::<u64>().ok()?, b.parse::<u64>().ok()?);
                (a <= b).then_some(a..=b)
            }
            None => part.parse::<u64>().ok().map(|n| n..=n),
        })
        .collect()
}

fn decimals_of(written: &str) -> usize {
    written.split_once('.').map_or(0, |(_, d)| d.len())
}

/// The rows of result files, read once each.
#[derive(Default)]
pub struct Files {
    root: PathBuf,
    rows: HashMap<String, Vec<(usize, Value)>>,
}

impl Files {
    /// Result files named relative to `root` (the repository).
    pub fn new(root: &Path) -> Files {
        Files {
            root: root.to_path_buf(),
            rows: HashMap::new(),
        }
    }

    fn rows(&mut self, source: &str) -> Result<&[(usize, Value)], String> {
        if !self.rows.contains_key(source) {
            let path = self.root.join(source);
            if !path.is_file() {
                return Err(format!("{source}: no such result file"));
            }
            let lines = read_lines(&path)?;
            if let Some(torn) = lines.torn {
                return Err(torn);
            }
            self.rows.insert(source.to_string(), lines.values);
        }
        Ok(&self.rows[source])
    }

    /// The numbers `claim` should state, formatted like `written` (the doc's numbers).
    pub fn actual(&mut self, claim: &Claim, written: &[String]) -> Result<Vec<String>, String> {
        let rows: Vec<&(usize, Value)> = self
            .rows(&claim.source)?
            .iter()
            .filter(|(_, r)| selected(r, &claim.filters))
            .collect();
        let where_ = format!("{}:{}", claim.line, claim.column);
        if rows.is_empty() {
            return Err(format!(
                "{where_}: no row of {} matches {:?}",
                claim.source, claim.filters
            ));
        }
        let option = |name: &str| {
            claim
                .filters
                .iter()
                .find(|(k, _)| k == name)
                .map(|(_, v)| v.as_str())
        };
        let within: Option<f64> = option("within").and_then(|w| w.parse().ok());
        let mut solved = Vec::new();
        for (n, r) in &rows {
            let s = r
                .get("solved")
                .and_then(Value::as_bool)
                .ok_or_else(|| format!("{}:{n}: the row records no `solved`", claim.source))?;
            let in_time = within.is_none_or(|w| {
                r.get("elapsed_s")
                    .and_then(Value::as_f64)
                    .is_some_and(|t| t <= w)
            });
            if s && !walls_closed_at_goal(r) && in_time {
                solved.push(r);
            }
        }
        Ok(match claim.kind {
            Kind::Solved => vec![solved.len().to_string(), rows.len().to_string()],
            Kind::Median => {
                let mut t: Vec<f64> = solved
                    .iter()
                    .filter_map(|r| r.get("elapsed_s").and_then(Value::as_f64))
                    .collect();
                if t.len() != solved.len() || t.is_empty() {
                    return Err(format!(
                        "{where_}: {} solved rows, {} with a time to solve",
                        solved.len(),
                        t.len()
                    ));
                }
                t.sort_by(f64::total_cmp);
                vec![format!("{:.*}", decimals_of(&written[0]), median(&t))]
            }
            Kind::Max => {
                let t = solved
                    .iter()
                    .map(|r| r.get("elapsed_s").and_then(Value::as_f64))
                    .collect::<Option<Vec<f64>>>()
                    .filter(|t| !t.is_empty())
                    .ok_or_else(|| {
                        format!("{where_}: no solved row, or one without a time to solve")
                    })?;
                let max = t.into_iter().fold(f64::NEG_INFINITY, f64::max);
                vec![format!("{:.*}", decimals_of(&written[0]), max)]
            }
            Kind::Cpu => {
                let cpu: f64 = field_sum(&rows, &claim.source, "cpu_s", Value::as_f64)?;
                vec![format!("{:.*}", decimals_of(&written[0]), cpu)]
            }
            Kind::Steps => {
                let steps: u64 = field_sum(&rows, &claim.source, "sim_steps", Value::as_u64)?;
                vec![format_steps(steps, &written[0])]
            }
            Kind::Field => {
                let key = option("key").unwrap_or_default();
                let mut values = rows
                    .iter()
                    .filter_map(|(n, r)| Some((n, r.get(key).and_then(Value::as_f64)?)));
                let Some((_, value)) = values.next() else {
                    return Err(format!("{where_}: no selected row records `{key}`"));
                };
                if let Some((n, other)) = values.find(|(_, v)| *v != value) {
                    return Err(format!(
                        "{where_}: the selected rows disagree on `{key}` ({value}, and {other} on line {n})"
                    ));
                }
                let like = &written[0];
                if like.contains('.') && !like.ends_with(" M") {
                    vec![format!("{:.*}", decimals_of(like), value)]
                } else {
                    vec![format_steps(value.round() as u64, like)]
                }
            }
            Kind::Load => {
                let (a, b) = load_range(rows.iter().flat_map(|(_, r)| loads_of_line(r)))
                    .ok_or_else(|| format!("{where_}: the rows record no load"))?;
                vec![
                    format!("{:.*}", decimals_of(&written[0]), a),
                    format!("{:.*}", decimals_of(&written[1]), b),
                ]
            }
        })
    }
}

/// The sum of field `key` over `rows` of file `source`; a row without it is an error naming
/// its line, not a zero.
fn field_sum<T: std::iter::Sum<T>>(
    rows: &[&(usize, Value)],
    source: &str,
    key: &str,
    get: fn(&Value) -> Option<T>,
) -> Result<T, String> {
    rows.iter()
        .map(|(n, r)| {
            r.get(key)
                .and_then(get)
                .ok_or_else(|| format!("{source}:{n}: the row records no `{key}`"))
        })
        .sum()
}

/// Checks every claim of `doc` against the files under `root`; errors (a bad marker, a missing
/// file, a filter no row matches) name the doc's line and column.
pub fn check(doc: &str, root: &Path) -> Result<Report, String> {
    let claims = parse(doc)?;
    let mut files = Files::new(root);
    let mut wrong = Vec::new();
    for claim in &claims {
        let written: Vec<String> = claim
            .numbers
            .iter()
            .map(|r| doc[r.clone()].to_string())
            .collect();
        let actual = files.actual(claim, &written)?;
        if actual != written {
            wrong.push(Mismatch {
                claim: claim.clone(),
                written,
                actual,
            });
        }
    }
    let mut fixed = doc.to_string();
    for m in wrong.iter().rev() {
        for (range, new) in m.claim.numbers.iter().zip(&m.actual).rev() {
            fixed.replace_range(range.clone(), new);
        }
    }
    Ok(Report {
        claims: claims.len(),
        wrong,
        fixed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn scratch(name: &str, lines: &[Value]) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("pylic-claims-{}-{name}", std::process::id()));
        std::fs::create_dir_all(dir.join("results")).unwrap();
        let text: String = lines.iter().map(|l| format!("{l}\n")).collect();
        std::fs::write(dir.join("results/r.jsonl"), text).unwrap();
        dir
    }

    fn rows() -> Vec<Value> {
        vec![
            json!({"method": "pylic", "seed": 0, "task": 1, "solved": true, "elapsed_s": 2.0, "load_start": 0.5, "load_end": 1.25}),
            json!({"method": "pylic", "seed": 1, "task": 1, "solved": true, "elapsed_s": 4.0, "load_start": 0.26, "load_end": 1.0}),
            json!({"method": "pylic", "seed": 1, "task": 2, "solved": false, "elapsed_s": 60.0, "load_start": 1.0, "load_end": 2.0}),
            json!({"method": "cem", "seed": 0, "task": 1, "solved": false, "elapsed_s": 60.0}),
            // reached the target with the walls closed: not counted as solved
            json!({"method": "pylic", "seed": 2, "task": 1, "solved": true, "elapsed_s": 1.0,
                   "password": [1, 0], "presses": [0, 1], "opened_at": null}),
        ]
    }

    #[test]
    fn sums_and_counts_within_a_time_are_checked() {
        let mut lines = rows();
        for k in [0, 3] {
            lines[k]["sac_run_env_steps"] = json!(20500);
            lines[k]["sac_run_wall_s"] = json!(427.0011);
        }
        lines[1]["sac_run_env_steps"] = json!(13000);
        let root = scratch("field", &lines);
        let doc = "2 of 3<!-- solved results/r.jsonl method=pylic seed=0,1 within=4 --> \
                   1 of 3<!-- solved results/r.jsonl method=pylic seed=0,1 within=3 --> \
                   max 2.0 s<!-- max results/r.jsonl method=pylic seed=0,1 within=3 --> \
                   20,500<!-- field results/r.jsonl key=sac_run_env_steps seed=0 --> segments, \
                   13000<!-- field results/r.jsonl key=sac_run_env_steps seed=1 --> on seed 1, \
                   427 s<!-- field results/r.jsonl key=sac_run_wall_s --> and 427.00 s<!-- field results/r.jsonl key=sac_run_wall_s -->\n";
        let report = check(doc, &root).unwrap();
        assert_eq!(report.claims, 7);
        assert!(report.wrong.is_empty(), "{:?}", report.wrong);
        let wrong = doc
            .replace("20,500<", "20,400<")
            .replace("2 of 3<", "3 of 3<");
        let report = check(&wrong, &root).unwrap();
        assert_eq!(report.wrong.len(), 2, "{:?}", report.wrong);
        assert_eq!(report.fixed, doc);
        // A field without its key, a key elsewhere, a field no row records or rows disagreeing
        // on it: errors, not zeros.
        for (bad, says) in [
            ("1<!-- field results/r.jsonl -->", "`key=`"),
            ("1 of 3<!-- solved results/r.jsonl key=x -->", "`key=`"),
            (
                "1 of 3<!-- solved results/r.jsonl within=soon -->",
                "seconds",
            ),
        ] {
            let err = parse(bad).unwrap_err();
            assert!(err.starts_with("1:") && err.contains(says), "{bad}: {err}");
        }
        let err = check("1<!-- field results/r.jsonl key=nothing -->", &root).unwrap_err();
        assert!(err.contains("records `nothing`"), "{err}");
        let err = check(
            "1<!-- field results/r.jsonl key=sac_run_env_steps -->",
            &root,
        )
        .unwrap_err();
        assert!(err.contains("disagree"), "{err}");
    }

    fn numbers<'a>(doc: &'a str, c: &Claim) -> Vec<&'a str> {
        c.numbers.iter().map(|r| &doc[r.clone()]).collect()
    }

    #[test]
    fn figures_are_found_in_their_forms() {
        let doc = "a **3 of 5**<!-- solved results/r.jsonl method=pylic --> b\n\
                   | **2** of 4<!-- solved results/r.jsonl seed=1 --> | 2.50 s<!-- median results/r.jsonl -->\n\
                   load 0.26 to 2.0<!-- load results/r.jsonl --> <!-- a comment -->\n";
        let claims = parse(doc).unwrap();
        assert_eq!(claims.len(), 4);
        let text = |c: &Claim| numbers(doc, c);
        assert_eq!(text(&claims[0]), ["3", "5"]);
        assert_eq!((claims[0].line, claims[0].column), (1, 13));
        assert_eq!(
            claims[0].filters,
            [("method".to_string(), "pylic".to_string())]
        );
        assert_eq!(text(&claims[1]), ["2", "4"]);
        assert_eq!(claims[1].line, 2);
        assert_eq!(text(&claims[2]), ["2.50"]);
        assert_eq!(claims[2].kind, Kind::Median);
        assert_eq!(text(&claims[3]), ["0.26", "2.0"]);
    }

    #[test]
    fn a_bad_marker_is_an_error_at_its_position() {
        let e = parse("x\nno figure <!-- solved results/r.jsonl -->\n").unwrap_err();
        assert!(e.starts_with("2:11: the claim follows no figure"), "{e}");
        let e = parse("1 of 2<!-- solved -->").unwrap_err();
        assert!(e.starts_with("1:7: the claim names no result file"), "{e}");
        let e = parse("1 of 2<!-- solved results/r.jsonl maze=3 -->").unwrap_err();
        assert!(e.contains("`maze=3` is not a filter"), "{e}");
        // "of" must stand between the numbers as a word
        assert!(parse("1 off 2<!-- solved results/r.jsonl -->").is_err());
    }

    #[test]
    fn true_claims_hold_and_false_ones_are_fixed() {
        let root = scratch("hold", &rows());
        let doc = "3 of 5<!-- solved results/r.jsonl -->, pylic **2 of 4**<!-- solved results/r.jsonl method=pylic -->, \
                   seed 1: 1 of 2<!-- solved results/r.jsonl seed=1 -->, median 3.0 s<!-- median results/r.jsonl method=pylic -->, \
                   load 0.2 to 2.0<!-- load results/r.jsonl method=pylic -->\n";
        let r = check(doc, &root).unwrap();
        assert_eq!(r.claims, 5);
        // the first is wrong twice over: the cem row counts, the closed-walls row does not
        assert_eq!(r.wrong.len(), 2, "{:?}", r.wrong);
        assert_eq!(r.wrong[0].written, ["3", "5"]);
        assert_eq!(r.wrong[0].actual, ["2", "5"]);
        assert_eq!(r.wrong[1].written, ["0.2", "2.0"]);
        assert_eq!(r.wrong[1].actual, ["0.3", "2.0"]);
        assert!(r.fixed.starts_with("2 of 5<!--"), "{}", r.fixed);
        assert!(r.fixed.contains("load 0.3 to 2.0<!--"), "{}", r.fixed);
        let again = check(&r.fixed, &root).unwrap();
        assert!(again.wrong.is_empty(), "{:?}", again.wrong);
        std::fs::remove_dir_all(root).unwrap();
    }

    #[test]
    fn maxima_cpu_and_steps_are_read_and_fixed_in_their_forms() {
        let mut lines = rows();
        for (k, l) in lines.iter_mut().enumerate() {
            let o = l.as_object_mut().unwrap();
            o.insert("cpu_s".into(), json!(1.25 * (k + 1) as f64));
            o.insert("sim_steps".into(), json!(400_000 * (k as u64 + 1)));
        }
        let root = scratch("sums", &lines);
        let doc = "max 4.0 s<!-- max results/r.jsonl -->, | 9.5<!-- max results/r.jsonl seed=0 --> |\n\
                   CPU 18.8 s<!-- cpu results/r.jsonl -->, **3.75**<!-- cpu results/r.jsonl seed=1 -->\n\
                   6.0 M<!-- steps results/r.jsonl --> steps, | 2,000,000<!-- steps results/r.jsonl seed=1 --> |, \
                   400000<!-- steps results/r.jsonl seed=0 method=pylic -->\n";
        let claims = parse(doc).unwrap();
        let text: Vec<Vec<&str>> = claims.iter().map(|c| numbers(doc, c)).collect();
        assert_eq!(
            text,
            [
                vec!["4.0"],
                vec!["9.5"],
                vec!["18.8"],
                vec!["3.75"],
                vec!["6.0 M"],
                vec!["2,000,000"],
                vec!["400000"]
            ]
        );
        let r = check(doc, &root).unwrap();
        // seed 0 solved in 2.0 s at most; all rows: 1.25 * 15 = 18.75 s CPU, 6 M steps; seed 1
        // (rows 2 and 3): 2.5 + 3.75 s, 800,000 + 1,200,000 steps.
        let wrong: Vec<(&[String], &[String])> = r
            .wrong
            .iter()
            .map(|m| (m.written.as_slice(), m.actual.as_slice()))
            .collect();
        assert_eq!(
            wrong,
            [
                (&["9.5".to_string()][..], &["2.0".to_string()][..]),
                (&["3.75".to_string()][..], &["6.25".to_string()][..]),
            ]
        );
        assert!(r.fixed.contains("| 2.0<!-- max"), "{}", r.fixed);
        assert!(check(&r.fixed, &root).unwrap().wrong.is_empty());
        // Written otherwise, the same sums.
        assert_eq!(format_steps(123_456_789, "1,000"), "123,456,789");
        assert_eq!(format_steps(123_456_789, "0.00 M"), "123.46 M");
        assert_eq!(format_steps(999, "1,000"), "999");
        // A row without the field is an error, not a zero.
        let e = check(
            "1.0 s<!-- cpu results/r.jsonl -->",
            &scratch("nocpu", &rows()),
        )
        .unwrap_err();
        assert!(e.contains("records no `cpu_s`"), "{e}");
        // A number grouped wrongly is not a step count.
        assert!(parse("12,34<!-- steps results/r.jsonl -->").is_err());
        std::fs::remove_dir_all(root).unwrap();
    }

    #[test]
    fn seed_and_task_filters_take_lists_and_ranges() {
        let root = scratch("sets", &rows());
        // pylic on tasks 1-2: four rows, two solved (the closed-walls row of seed 2 is not)
        let doc = "2 of 4<!-- solved results/r.jsonl method=pylic task=1-2 -->, \
                   1 of 2<!-- solved results/r.jsonl seed=0,2 task=1 -->, \
                   2 of 3<!-- solved results/r.jsonl method=pylic seed=0-1 -->, \
                   1 of 1<!-- solved results/r.jsonl task=2,7 -->\n";
        let r = check(doc, &root).unwrap();
        assert_eq!(r.claims, 4);
        let wrong: Vec<_> = r.wrong.iter().map(|m| m.actual.clone()).collect();
        // seed 0 or 2 of task 1: pylic seed 0 (solved), cem seed 0 (not), pylic seed 2 (walls)
        assert_eq!(
            wrong,
            [
                vec!["1".to_string(), "3".to_string()],
                vec!["0".to_string(), "1".to_string()]
            ]
        );
        for bad in ["task=5-1", "seed=a", "task=1,,2", "seed=1-"] {
            let e = parse(&format!("1 of 2<!-- solved results/r.jsonl {bad} -->")).unwrap_err();
            assert!(
                e.starts_with("1:7:") && e.contains("not a list of numbers"),
                "{e}"
            );
        }
        std::fs::remove_dir_all(root).unwrap();
    }

    #[test]
    fn a_claim_on_nothing_is_an_error_not_a_zero() {
        let root = scratch("nothing", &rows());
        let e = check("0 of 0<!-- solved results/r.jsonl seed=7 -->", &root).unwrap_err();
        assert!(e.starts_with("1:7: no row"), "{e}");
        let e = check("0 of 0<!-- solved results/none.jsonl -->", &root).unwrap_err();
        assert!(e.contains("no such result file"), "{e}");
        std::fs::remove_dir_all(root).unwrap();
    }

    #[test]
    fn walls_closed_follows_the_scripts_rule() {
        let row = |extra: Value| {
            let mut r = json!({"solved": true, "password": [2, 0], "presses": [1, 2, 0]});
            r.as_object_mut()
                .unwrap()
                .extend(extra.as_object().unwrap().clone());
            r
        };
        assert!(!walls_closed_at_goal(&row(json!({}))));
        assert!(walls_closed_at_goal(&row(json!({"presses": [0, 2]}))));
        assert!(walls_closed_at_goal(&row(
            json!({"opened_at": 900, "reached_at": 800})
        )));
        assert!(!walls_closed_at_goal(&row(
            json!({"opened_at": 900, "reached_at": 1000})
        )));
        assert!(walls_closed_at_goal(&row(
            json!({"walls_closed_at_goal": true})
        )));
        assert!(!walls_closed_at_goal(&json!({"solved": true, "maze": 3})));
    }
}
