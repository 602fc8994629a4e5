//! A result line: the harness's fields (the row's key, where and under what load it ran, what
//! it cost) around the method's own record.

use serde::{Deserialize, Serialize};

/// What a method reports about one row beside its own fields.
#[derive(Clone, Debug)]
pub struct Outcome<L> {
    /// The method's record (flattened into the line).
    pub line: L,
    /// Simulated steps, every step any simulator ran for this row, where the method counts
    /// them; `None` where it does not count them yet.
    pub sim_steps: Option<u64>,
    /// Worker threads the method used.
    pub threads: usize,
}

/// What the harness reads from a method's record: for the per-row message and the per-method
/// summary.
pub trait BenchLine {
    /// The part every method reports.
    fn found(&self) -> &super::found::Found;
}

/// One line of a results file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Record<L> {
    /// Task number (the maze seed for the marble maze).
    pub task: u64,
    /// Method name.
    pub method: String,
    /// Planner (or baseline) seed.
    pub seed: u64,
    /// The row's wall-time budget, seconds.
    pub budget_s: f64,
    /// The row's simulator-call budget, if any.
    #[serde(default)]
    pub budget_calls: Option<u64>,
    /// The budget as it appears in the row key (`60s`, `60s+500calls`).
    pub budget: String,
    /// Hash of the method's configuration and thread count (the row key's last part).
    pub config: String,
    /// The configuration that was hashed.
    #[serde(default)]
    pub settings: serde_json::Value,
    /// The method's own fields.
    #[serde(flatten)]
    pub line: L,
    /// Simulated steps, where the method counts them.
    #[serde(default)]
    pub sim_steps: Option<u64>,
    /// Worker threads.
    pub threads: usize,
    /// Wall seconds of the whole row (the method, replaying its result, writing it).
    pub wall_s: f64,
    /// Process CPU seconds spent on the row (all threads).
    pub cpu_s: f64,
    /// The 1-minute load average when the row started.
    pub load_start: Option<f64>,
    /// The 1-minute load average when the row ended.
    pub load_end: Option<f64>,
    /// `K/N`: the shard that ran the row.
    pub shard: String,
    /// The host that ran the row.
    pub host: String,
}

/// The fields of a line that say where, when and how fast a row ran, not what it found: two
/// runs of one row that differ only in these are the same result.
pub const MEASURED: [&str; 9] = [
    "shard",
    "host",
    "load_start",
    "load_end",
    "load",
    "wall_s",
    "cpu_s",
    "elapsed_s",
    "progress_series",
];

/// `line` without the [`MEASURED`] fields: what must agree between two runs of a row.
pub fn result_part(line: &serde_json::Value) -> serde_json::Value {
    let mut v = line.clone();
    if let Some(m) = v.as_object_mut() {
        for k in MEASURED {
            m.remove(k);
        }
    }
    v
}
