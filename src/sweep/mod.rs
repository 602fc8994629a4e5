//! The sweep harness the bench binaries share: a sweep is a fixed list of rows (task, method,
//! planner seed, budget, config hash; see [`row`]); a process runs one shard of them
//! ([`shard`]: `--shard K/N` or a scheduler's array index), writes one JSON line per row to its
//! own file as soon as the row is done ([`file`](mod@file)), skips the rows already in that file when it
//! runs again (a killed or pre-empted job loses at most the row it was running; a half-written
//! last line is cut off and its row redone), and records with every row where and under what
//! load it ran and what it cost ([`record`], [`usage`]). `sweep merge` ([`merge`]) combines
//! the shard files; [`claims`] checks the figures the docs read from result files.
//!
//! A method is a plug-in ([`Method`]): its name, its configuration (hashed into the row key)
//! and a function that runs one row and returns its record; a bench binary lists its methods
//! and its tasks and hands them to [`run`].

pub mod args;
pub mod claims;
pub mod file;
pub mod found;
pub mod merge;
pub mod record;
pub mod row;
pub mod shard;
pub mod summary;
pub mod usage;

pub use args::SweepArgs;
pub use found::Found;
pub use record::{BenchLine, Outcome, Record};
pub use row::{Row, RowBudget, RowKey};
pub use shard::Shard;

use crate::cli::{load_average, methods as known_methods, thread_pool};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A method's run of one row: the row, and whether to hide progress bars.
pub type RunFn<'a, L> = Box<dyn Fn(&Row, bool) -> Result<Outcome<L>, String> + Sync + 'a>;

/// One method of a bench binary, as a plug-in.
pub struct Method<'a, L> {
    /// Its name in `--methods` and in the result lines.
    pub name: &'static str,
    /// Everything beside task, seed and budget that decides its results (settings, options),
    /// hashed into the row key with the thread count.
    pub settings: serde_json::Value,
    /// Runs one row (inside the sweep's thread pool).
    pub run: RunFn<'a, L>,
}

/// A bench binary's sweep: its tasks and the methods chosen by `--methods`.
pub struct Sweep<'a, L> {
    /// The binary's name, for messages.
    pub name: &'static str,
    /// `--out` when not given.
    pub default_out: &'static str,
    /// Task numbers, in order.
    pub tasks: Vec<u64>,
    /// Methods, in order.
    pub methods: Vec<Method<'a, L>>,
}

/// The methods named by `--methods` among `known`, each once, in the order first named; none is
/// an error.
pub fn chosen_methods(
    args: &SweepArgs,
    known: &[&'static str],
) -> Result<Vec<&'static str>, String> {
    let m = known_methods(&args.methods, known)?;
    if m.is_empty() {
        return Err("--methods names no method".into());
    }
    Ok(m)
}

/// `--out` with `{shard}` replaced; sharded sweeps need the placeholder (appends of several
/// processes to one file, on NFS above all, are not atomic).
pub fn shard_path(out: &Path, shard: &Shard) -> Result<PathBuf, String> {
    let text = out.to_string_lossy();
    if !text.contains("{shard}") {
        if shard.count > 1 {
            return Err(format!(
                "--out {text:?} has no {{shard}} placeholder, but this is shard {shard}: every \
                 shard needs its own file (e.g. --out results/run.{{shard}}.jsonl)"
            ));
        }
        return Ok(out.to_path_buf());
    }
    Ok(PathBuf::from(text.replace("{shard}", &shard.file_tag())))
}

/// Runs the sweep's rows of this process's shard (or lists them, or prints the table of
/// `--out`), writing one line per row to the shard's file as it goes, then prints `table` of
/// the shard's rows and the per-method summary.
pub fn run<L>(
    args: &SweepArgs,
    sweep: Sweep<'_, L>,
    table: &dyn Fn(&[Record<L>]),
) -> Result<(), String>
where
    L: Serialize + DeserializeOwned + BenchLine + Send,
{
    let budgets = args.budgets()?;
    let seeds = args.seeds();
    let pool = thread_pool(args.threads)?;
    let threads = pool.current_num_threads();
    let settings: Vec<serde_json::Value> = sweep
        .methods
        .iter()
        .map(|m| serde_json::json!({"settings": m.settings, "threads": threads}))
        .collect();
    let configs: Vec<(&'static str, String)> = sweep
        .methods
        .iter()
        .zip(&settings)
        .map(|(m, s)| (m.name, row::config_hash(s)))
        .collect();
    let rows = row::enumerate(&sweep.tasks, &seeds, &budgets, &configs);
    if args.list {
        for r in &rows {
            println!("{}", r.key());
        }
        return Ok(());
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(sweep.default_out));
    let by_name: HashMap<&str, (usize, &Method<'_, L>)> = sweep
        .methods
        .iter()
        .enumerate()
        .map(|(k, m)| (m.name, (k, m)))
        .collect();
    if args.table {
        let path = shard_path(&out, &Shard::whole())?;
        let done = read_done::<L>(&path, &rows, false)?;
        let missing: Vec<&Row> = rows
            .iter()
            .filter(|r| !done.contains_key(&r.key()))
            .collect();
        finish(&rows, done, table);
        if !missing.is_empty() {
            eprintln!(
                "{}: {} rows are not in {}:",
                sweep.name,
                missing.len(),
                path.display()
            );
            for r in missing {
                eprintln!("  {}", r.key());
            }
        }
        return Ok(());
    }
    let shard = Shard::resolve(args.shard.as_deref(), args.shard_count, &|k| {
        std::env::var(k).ok()
    })?;
    let host = usage::host_name();
    let path = shard_path(&out, &shard)?;
    file::check_writable(&path)?;
    if args.overwrite && path.exists() {
        file::truncate(&path, 0)?;
    }
    let mine: Vec<Row> = rows
        .iter()
        .filter(|r| shard.owns(r.index))
        .cloned()
        .collect();
    let mut done = read_done::<L>(&path, &mine, true)?;
    let todo = mine.iter().filter(|r| !done.contains_key(&r.key())).count();
    eprintln!(
        "{}: shard {shard} (from {}) on {host}: {} of {} rows, {} already in {}, {todo} to run",
        sweep.name,
        shard.source,
        mine.len(),
        rows.len(),
        mine.len() - todo,
        path.display()
    );
    for r in &mine {
        if done.contains_key(&r.key()) {
            continue;
        }
        let (k, method) = by_name[r.method];
        let load_start = load_average();
        let cpu = usage::cpu_seconds();
        let clock = Instant::now();
        let outcome = pool.install(|| (method.run)(r, args.quiet))?;
        let record = Record {
            task: r.task,
            method: r.method.to_string(),
            seed: r.seed,
            budget_s: r.budget.seconds,
            budget_calls: r.budget.calls,
            budget: r.budget.key(),
            config: r.config.clone(),
            settings: settings[k].clone(),
            line: outcome.line,
            sim_steps: outcome.sim_steps,
            threads: outcome.threads,
            wall_s: clock.elapsed().as_secs_f64(),
            cpu_s: usage::cpu_seconds() - cpu,
            load_start,
            load_end: load_average(),
            shard: shard.to_string(),
            host: host.clone(),
        };
        let value = serde_json::to_value(&record).map_err(|e| e.to_string())?;
        file::append_line(&path, &value)?;
        eprintln!("{}", summary::row_message(&record));
        done.insert(r.key(), record);
    }
    finish(&mine, done, table);
    Ok(())
}

/// Prints `table` and the summary of the `rows` found in `done`, in row order.
fn finish<L: BenchLine>(
    rows: &[Row],
    mut done: HashMap<RowKey, Record<L>>,
    table: &dyn Fn(&[Record<L>]),
) {
    let records: Vec<Record<L>> = rows.iter().filter_map(|r| done.remove(&r.key())).collect();
    table(&records);
    println!();
    summary::print_summary(&records);
}

/// The records of `path` that are rows among `rows`, by key. A half-written last line is
/// reported and, when `repair`, cut off so that its row runs again; lines of other rows (other
/// settings, other shards, files from before the harness) are kept in the file and counted on
/// stderr.
fn read_done<L: DeserializeOwned>(
    path: &Path,
    rows: &[Row],
    repair: bool,
) -> Result<HashMap<RowKey, Record<L>>, String> {
    let lines = file::read_lines(path)?;
    if let Some(msg) = &lines.torn {
        eprintln!("{msg}");
        if repair {
            file::truncate(path, lines.good_len)?;
        }
    }
    let wanted: HashMap<RowKey, ()> = rows.iter().map(|r| (r.key(), ())).collect();
    let mut done = HashMap::new();
    let mut other = 0usize;
    let mut legacy = 0usize;
    for (number, value) in lines.values {
        let key = match row::RowKey::of_line(&value) {
            Ok(k) if wanted.contains_key(&k) => k,
            Ok(_) => {
                other += 1;
                continue;
            }
            Err(_) => {
                legacy += 1;
                continue;
            }
        };
        let record: Record<L> = serde_json::from_value(value).map_err(|e| {
            format!(
                "{}:{number}: a line of row {key} that does not read: {e}",
                path.display()
            )
        })?;
        done.entry(key).or_insert(record);
    }
    if legacy > 0 && repair {
        return Err(format!(
            "{} holds {legacy} lines written before the sweep harness (no row key); new rows \
             are not appended to it: give another --out, or --overwrite to replace it \
             (figure5 reads the old file as it is)",
            path.display()
        ));
    }
    if other + legacy > 0 {
        eprintln!(
            "{}: {} lines are not rows of this sweep (other settings or shards, or written \
             before the sweep harness); they stay in the file",
            path.display(),
            other + legacy
        );
    }
    Ok(done)
}
