//! `sweep`: what comes after the shards of a bench sweep have run.
//!
//! ```text
//! marble-maze-bench --budget 60 --planner-seeds 0,1,2 --list > rows.txt
//! sweep merge --rows rows.txt --out results/marble_maze_bench.jsonl results/marble_maze_bench.*-of-8.jsonl
//! marble-maze-bench --budget 60 --planner-seeds 0,1,2 --out results/marble_maze_bench.jsonl --table
//! sweep load results/marble_maze_bench.jsonl
//! sweep claims README.md BENCHMARKS.md
//! ```
//!
//! `merge` combines shard files: a row present twice with the same result (all but where,
//! when and how fast it ran) is kept once; two different results of one row are an error and
//! nothing is written; with `--rows` (a bench binary's `--list`) the output follows the sweep's
//! row order and the rows no file has are listed (exit status 2); the output is written
//! atomically. `load` prints the range of the load averages a results file records, for the
//! README. `claims` checks the figures a doc ties to result files
//! ([`pylic_cases::sweep::claims`]) and with `--fix` rewrites the wrong ones from the files.

use clap::{Parser, Subcommand};
use pylic_cases::sweep::claims::check;
use pylic_cases::sweep::merge::{merge, read_row_list};
use pylic_cases::sweep::summary::{load_range, loads_of_line};
use std::path::PathBuf;
use std::process::ExitCode;

/// Merge the shard files of a bench sweep, or report the load range of results files.
#[derive(Parser, Debug)]
#[command(name = "sweep", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Combine shard files into one results file.
    Merge {
        /// The sweep's row keys (a bench binary's `--list` output): sets the output order and
        /// lists the rows no input has.
        #[arg(long)]
        rows: Option<PathBuf>,
        /// The merged file (written atomically).
        #[arg(long)]
        out: PathBuf,
        /// The shard files.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
    },
    /// Print the smallest and largest load average recorded in each results file and over all.
    Load {
        /// Results files (JSON lines of the bench binaries).
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// Check the figures docs tie to result files (`<!-- solved results/x.jsonl ... -->` after
    /// "N of M"); exit status 1 when one is not what its file holds.
    Claims {
        /// Rewrite every wrong figure from its file (the doc is written in place).
        #[arg(long)]
        fix: bool,
        /// The repository root the result files are named from.
        #[arg(long, default_value = ".")]
        root: PathBuf,
        /// Markdown docs.
        #[arg(required = true)]
        docs: Vec<PathBuf>,
    },
}

fn run(cli: Cli) -> Result<ExitCode, String> {
    match cli.command {
        Command::Merge { rows, out, inputs } => {
            let rows = rows.as_deref().map(read_row_list).transpose()?;
            if inputs.contains(&out) {
                return Err(format!("--out {} is also an input", out.display()));
            }
            let report = merge(&inputs, rows.as_deref(), &out)?;
            for t in &report.torn {
                eprintln!("{t}");
            }
            eprintln!(
                "merged {} files into {}: {} rows, {} duplicates dropped",
                inputs.len(),
                out.display(),
                report.rows,
                report.duplicates
            );
            if !report.unlisted.is_empty() {
                eprintln!(
                    "{} rows are not in --rows (kept at the end):",
                    report.unlisted.len()
                );
                for k in &report.unlisted {
                    eprintln!("  {k}");
                }
            }
            if report.missing.is_empty() {
                return Ok(ExitCode::SUCCESS);
            }
            eprintln!("{} rows are missing:", report.missing.len());
            for k in &report.missing {
                eprintln!("  {k}");
            }
            Ok(ExitCode::from(2))
        }
        Command::Load { files } => {
            let mut all: Vec<f64> = Vec::new();
            for f in &files {
                if !f.is_file() {
                    return Err(format!("{}: no such file", f.display()));
                }
                let lines = pylic_cases::sweep::file::read_lines(f)?;
                let loads: Vec<f64> = lines
                    .values
                    .iter()
                    .flat_map(|(_, v)| loads_of_line(v))
                    .collect();
                match load_range(loads.iter().copied()) {
                    Some((a, b)) => println!(
                        "{}: load average {a:.2} to {b:.2} ({} rows)",
                        f.display(),
                        lines.values.len()
                    ),
                    None => println!("{}: no load recorded", f.display()),
                }
                all.extend(loads);
            }
            if let (true, Some((a, b))) = (files.len() > 1, load_range(all.into_iter())) {
                println!("all: load average {a:.2} to {b:.2}");
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Claims { fix, root, docs } => {
            let mut wrong = 0;
            for doc in &docs {
                let text = std::fs::read_to_string(doc)
                    .map_err(|e| format!("reading {}: {e}", doc.display()))?;
                let report = check(&text, &root).map_err(|e| format!("{}:{e}", doc.display()))?;
                for m in &report.wrong {
                    println!("{}:{m}", doc.display());
                }
                println!(
                    "{}: {} claims, {} not what their files hold{}",
                    doc.display(),
                    report.claims,
                    report.wrong.len(),
                    if fix && !report.wrong.is_empty() {
                        " (rewritten)"
                    } else {
                        ""
                    }
                );
                if fix && !report.wrong.is_empty() {
                    std::fs::write(doc, &report.fixed)
                        .map_err(|e| format!("writing {}: {e}", doc.display()))?;
                } else {
                    wrong += report.wrong.len();
                }
            }
            Ok(if wrong == 0 {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            })
        }
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("sweep: {e}");
            ExitCode::FAILURE
        }
    }
}
