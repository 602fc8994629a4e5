//! The command-line options every bench binary shares (flattened into its own `clap` parser).

use super::row::RowBudget;
use clap::Args;
use std::path::PathBuf;

/// Rows, shards, resuming and output: the options of the sweep harness.
#[derive(Args, Debug, Clone)]
pub struct SweepArgs {
    /// Wall-time budget per row, in seconds (comma-separated for several budgets: each is a row).
    #[arg(long, value_delimiter = ',', default_value = "60")]
    pub budget: Vec<f64>,
    /// Simulator-call budget per row as well (rows that stop on calls are deterministic).
    #[arg(long)]
    pub calls: Option<u64>,
    /// Planner (and baseline) seed, one; see `--planner-seeds` for several.
    #[arg(long, conflicts_with = "planner_seeds")]
    pub seed: Option<u64>,
    /// Planner (and baseline) seeds, comma-separated: every task and method runs on each
    /// (default: 0).
    #[arg(long, value_delimiter = ',')]
    pub planner_seeds: Vec<u64>,
    /// Worker threads (default: one per core); part of every row's config hash.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Methods to run, comma-separated (see the binary's help for the names).
    #[arg(long, value_delimiter = ',', default_value = "pylic")]
    pub methods: Vec<String>,
    /// JSON lines file, one line per row; `{shard}` is replaced by `K-of-N` (required when the
    /// sweep is sharded: one file per shard). An existing file is resumed: its rows are skipped.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Skip the rows already in `--out` (the default; kept for old command lines).
    #[arg(long, conflicts_with = "overwrite")]
    pub resume: bool,
    /// Start `--out` afresh instead of resuming it.
    #[arg(long)]
    pub overwrite: bool,
    /// Run shard K of N (0-based): the rows K, K+N, K+2N, ... of the fixed row order (see
    /// `--list`). Absent, taken from a scheduler's array variables (Slurm, Kubernetes with
    /// `--shard-count`, AWS Batch, Google Batch), else the whole sweep.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// The shard count for a Kubernetes Indexed Job (`JOB_COMPLETION_INDEX` gives only K).
    #[arg(long, value_name = "N")]
    pub shard_count: Option<usize>,
    /// Print the sweep's row keys, one a line, in order, and run nothing.
    #[arg(long)]
    pub list: bool,
    /// Print the table of the rows in `--out` (e.g. a merged file) and list the missing ones;
    /// run nothing.
    #[arg(long, conflicts_with = "list")]
    pub table: bool,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

impl SweepArgs {
    /// The planner seeds: `--planner-seeds`, else `--seed`, else 0.
    pub fn seeds(&self) -> Vec<u64> {
        match (&self.seed, self.planner_seeds.is_empty()) {
            (_, false) => {
                let mut v: Vec<u64> = Vec::new();
                for s in &self.planner_seeds {
                    if !v.contains(s) {
                        v.push(*s);
                    }
                }
                v
            }
            (Some(s), true) => vec![*s],
            (None, true) => vec![0],
        }
    }

    /// The row budgets, checked: every `--budget` positive and finite, `--calls` at least 1.
    pub fn budgets(&self) -> Result<Vec<RowBudget>, String> {
        if self.calls == Some(0) {
            return Err("--calls must be at least 1".into());
        }
        let mut out: Vec<RowBudget> = Vec::new();
        for &b in &self.budget {
            if !(b.is_finite() && b > 0.0) {
                return Err(format!(
                    "--budget must be a positive, finite number of seconds, got {b}"
                ));
            }
            let rb = RowBudget {
                seconds: b,
                calls: self.calls,
            };
            if !out.contains(&rb) {
                out.push(rb);
            }
        }
        if out.is_empty() {
            return Err("--budget names no budget".into());
        }
        Ok(out)
    }
}
