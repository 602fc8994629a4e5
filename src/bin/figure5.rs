//! `figure5`: the paper's Figure 5 (success rate and progress against planning time, per case
//! study and method) drawn from the JSON lines the bench binaries write.
//!
//! ```text
//! cargo run --release --bin figure5 -- \
//!     --case "Marble maze=results/marble_maze_bench.jsonl,results/marble_maze_cem.jsonl" \
//!     --case "Marble run=results/marble_run_bench.jsonl,results/marble_run_cem.jsonl" \
//!     --out docs/figure5.svg
//! ```

use clap::Parser;
use pylic_cases::cli::read_json_lines;
use pylic_cases::figure::{CaseStudy, RunRecord, render};
use pylic_cases::output::write_atomic;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Draw Figure 5 (success rate and median progress over planning time) from bench results.
#[derive(Parser, Debug)]
#[command(name = "figure5", version, about, long_about = None)]
struct Cli {
    /// A case study as `NAME=FILE[,FILE...]`: its panel title and the JSON lines files of its
    /// methods (records of one method on one task may come from any of the files; a later
    /// record of the same method, task and seed replaces an earlier one; a merged sweep file,
    /// `sweep merge`, holds one record per task, method, seed and budget). `FILE#OLD=NEW[;..]` renames
    /// that file's methods. Repeat for more rows.
    #[arg(long = "case", required = true)]
    cases: Vec<String>,
    /// Where to write the SVG.
    #[arg(long, default_value = "docs/figure5.svg")]
    out: PathBuf,
}

fn case(spec: &str) -> Result<CaseStudy, String> {
    let (name, files) = spec
        .split_once('=')
        .ok_or_else(|| format!("--case {spec:?}: expected NAME=FILE[,FILE...]"))?;
    let mut runs: Vec<RunRecord> = Vec::new();
    for file in files.split(',').filter(|f| !f.is_empty()) {
        // `FILE#old=new;old2=new2` renames methods of that file (two variants of one method
        // from different files get their own lines)
        let (file, renames) = file.split_once('#').unwrap_or((file, ""));
        let renames: Vec<(&str, &str)> = renames
            .split(';')
            .filter(|r| !r.is_empty())
            .map(|r| {
                r.split_once('=')
                    .ok_or_else(|| format!("--case {spec:?}: expected #OLD=NEW, got {r:?}"))
            })
            .collect::<Result<_, _>>()?;
        for mut r in read_json_lines::<RunRecord>(Path::new(file))? {
            if let Some((_, new)) = renames.iter().find(|(old, _)| *old == r.method) {
                r.method = new.to_string();
            }
            runs.retain(|o| {
                (o.method.as_str(), o.task, o.seed) != (r.method.as_str(), r.task, r.seed)
            });
            runs.push(r);
        }
    }
    if runs.is_empty() {
        return Err(format!("--case {spec:?}: no records"));
    }
    Ok(CaseStudy {
        name: name.to_string(),
        runs,
    })
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let run = || -> Result<(), String> {
        let cases = cli
            .cases
            .iter()
            .map(|s| case(s))
            .collect::<Result<Vec<_>, _>>()?;
        let svg = render(&cases)?;
        write_atomic(&cli.out, svg.as_bytes())
            .map_err(|e| format!("writing {}: {e}", cli.out.display()))?;
        for c in &cases {
            for m in c.methods() {
                let n = c.runs.iter().filter(|r| r.method == m).count();
                println!(
                    "{}: {m}: {} of {n} solved within {} s",
                    c.name,
                    c.solved_by(&m, c.budget()),
                    c.budget()
                );
            }
        }
        println!("wrote {}", cli.out.display());
        Ok(())
    };
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("figure5: {e}");
            ExitCode::FAILURE
        }
    }
}
