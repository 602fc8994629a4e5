//! The transpiler on real code it has never seen: every `.rs` file of several crates this
//! workspace depends on, one file at a time through `transpile_source`.
//!
//! ```sh
//! cargo run --release -p pylic-transpiler --example corpus            # the default crates
//! cargo run --release -p pylic-transpiler --example corpus -- syn glam # chosen ones
//! cargo run --release -p pylic-transpiler --example corpus -- --all-versions
//! ```
//!
//! The crates' sources are found through `cargo metadata` (their manifest paths in the cargo
//! registry), so nothing is downloaded; by default only the newest version of a crate that is in
//! the graph more than once is run (`--all-versions` runs each). For every file that syn parses, the run checks that the
//! transpiler does not panic (each file runs under `catch_unwind`), that it returns output, that
//! the output parses again, and that a second run gives byte-identical output. It prints one row
//! per crate (files, lines, seconds, lines per second, failures) and what was copied through
//! uninstrumented, lists every failure with its file, and exits with status 1 when there is one.
//! Files that syn itself cannot parse are counted as skipped, not as failures.

#[path = "support/registry.rs"]
mod registry;

use pylic_transpiler::{PassThrough, transpile_source};
use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// The crates transpiled when none are named (package names in `cargo metadata`).
const DEFAULT_CRATES: &[&str] = &[
    "rapier2d",
    "parry2d",
    "nalgebra",
    "syn",
    "clap_builder",
    "glam",
    "proptest",
    "serde_json",
    "regex-automata",
];

/// One crate's results.
#[derive(Default)]
struct Row {
    files: usize,
    lines: usize,
    skipped: usize,
    time: Duration,
    failures: Vec<String>,
    passed: PassThrough,
    sites: usize,
}

fn main() -> ExitCode {
    let mut wanted: Vec<String> = std::env::args().skip(1).collect();
    let all_versions = wanted.iter().any(|a| a == "--all-versions");
    wanted.retain(|a| a != "--all-versions");
    let wanted: Vec<&str> = if wanted.is_empty() {
        DEFAULT_CRATES.to_vec()
    } else {
        wanted.iter().map(String::as_str).collect()
    };
    let dirs = match registry::crate_dirs(&wanted, all_versions) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("corpus: {e}");
            return ExitCode::FAILURE;
        }
    };
    std::panic::set_hook(Box::new(|_| {})); // panics are reported per file below
    let mut rows: Vec<(String, Row)> = Vec::new();
    for (name, dir) in &dirs {
        eprintln!("corpus: {name} ({})", dir.display());
        rows.push((name.clone(), run_crate(dir)));
    }
    let _ = std::panic::take_hook();
    print_table(&rows);
    let failures: usize = rows.iter().map(|(_, r)| r.failures.len()).sum();
    for (name, row) in &rows {
        for f in &row.failures {
            println!("FAIL {name}: {f}");
        }
    }
    if failures == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = walkdir::WalkDir::new(dir)
        .sort_by_file_name()
        .into_iter()
        .filter_entry(|e| e.file_name() != "target")
        .flatten()
        .filter(|e| e.file_type().is_file() && e.path().extension().is_some_and(|x| x == "rs"))
        .map(|e| e.into_path())
        .collect();
    files.sort();
    files
}

/// The module path a file would have, for position-based IDs (approximate for files outside
/// `src/`, which only changes the IDs).
fn module_of(rel: &Path) -> String {
    let mut parts: Vec<String> = rel
        .iter()
        .skip(1)
        .map(|c| c.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    if parts.len() == 1 && matches!(parts[0].as_str(), "lib" | "main") {
        parts.pop();
    }
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    parts.join("::")
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "non-string panic payload".to_string())
}

fn run_crate(dir: &Path) -> Row {
    let mut row = Row::default();
    for path in rust_files(dir) {
        let Ok(source) = std::fs::read_to_string(&path) else {
            continue;
        };
        if syn::parse_file(&source).is_err() {
            row.skipped += 1;
            continue;
        }
        let rel = path.strip_prefix(dir).unwrap_or(&path).to_path_buf();
        let module = module_of(&rel);
        row.files += 1;
        row.lines += source.lines().count();
        let start = Instant::now();
        let first = catch_unwind(AssertUnwindSafe(|| {
            transpile_source(&source, &rel, &module)
        }));
        row.time += start.elapsed();
        let out = match first {
            Err(p) => {
                row.failures
                    .push(format!("{}: panic: {}", rel.display(), panic_message(&*p)));
                continue;
            }
            Ok(Err(e)) => {
                row.failures
                    .push(format!("{}: error on parseable input: {e}", rel.display()));
                continue;
            }
            Ok(Ok(out)) => out,
        };
        if let Err(e) = syn::parse_file(&out.text) {
            let lc = e.span().start();
            row.failures.push(format!(
                "{}: output does not re-parse at {}:{}: {e}",
                rel.display(),
                lc.line,
                lc.column + 1
            ));
            continue;
        }
        match catch_unwind(AssertUnwindSafe(|| {
            transpile_source(&source, &rel, &module)
        })) {
            Ok(Ok(again)) if again.text == out.text => {}
            _ => row.failures.push(format!(
                "{}: a second run gives other output",
                rel.display()
            )),
        }
        row.sites += out.sites.len();
        row.passed += out.passed_through;
    }
    row
}

fn print_table(rows: &[(String, Row)]) {
    println!(
        "| crate | files | lines | seconds | lines/s | sites | failures | skipped (syn cannot parse) |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|");
    let mut total = Row::default();
    for (name, r) in rows {
        print_row(name, r);
        total.files += r.files;
        total.lines += r.lines;
        total.skipped += r.skipped;
        total.time += r.time;
        total.sites += r.sites;
        total.passed += r.passed;
        total.failures.extend(r.failures.iter().cloned());
    }
    print_row("**total**", &total);
    println!();
    println!("Copied through uninstrumented (all crates):");
    println!();
    let counts: BTreeMap<&str, usize> = total.passed.counts().into_iter().collect();
    println!("| construct | count |");
    println!("|---|---:|");
    for (what, n) in counts {
        println!("| {what} | {n} |");
    }
}

fn print_row(name: &str, r: &Row) {
    let secs = r.time.as_secs_f64();
    let rate = if secs > 0.0 {
        r.lines as f64 / secs
    } else {
        0.0
    };
    println!(
        "| {name} | {} | {} | {secs:.2} | {rate:.0} | {} | {} | {} |",
        r.files,
        r.lines,
        r.sites,
        r.failures.len(),
        r.skipped
    );
}
