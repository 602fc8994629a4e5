//! `pylic-transpile`: the command line over the transpiler library.

use clap::Parser;
use pylic_transpiler::{Dependency, Error, Transpiler, transpile_source};
use std::path::PathBuf;
use std::process::ExitCode;

/// Instruments a Rust crate for Pylic: writes a copy in which every executed `if`, `while`,
/// `for`, `return` and `?` records a node (with its program state and, for conditions, a
/// robustness value) on the pylic runtime's tape.
///
/// Label control flow in the source with `// ID: name` comments (optionally
/// `// ID: name [expr, ...]` to capture more variables) to give records stable names.
#[derive(Parser, Debug)]
#[command(name = "pylic-transpile", version, after_help = EXAMPLES)]
struct Cli {
    /// The crate to instrument (a directory with a Cargo.toml), or a single .rs file with --file.
    input: PathBuf,

    /// Where to write the instrumented crate (created if missing; must be empty or a previous
    /// output of this tool).
    #[arg(short, long, required_unless_present = "file")]
    out: Option<PathBuf>,

    /// Transpile one .rs file and print the result to standard output.
    #[arg(long, conflicts_with = "out")]
    file: bool,

    /// Depend on the runtime crate at this path (default: the crates.io version of this tool).
    #[arg(long, value_name = "DIR", conflicts_with = "runtime_version")]
    runtime_path: Option<PathBuf>,

    /// Depend on the runtime by this crates.io version requirement.
    #[arg(long, value_name = "VERSION")]
    runtime_version: Option<String>,

    /// Give the copy its own `[workspace]` so that it builds outside any workspace.
    #[arg(long)]
    standalone: bool,

    /// Suffix for the copy's package name.
    #[arg(long, default_value = "-traced")]
    suffix: String,

    /// Give the copy a build script that re-instruments the source before cargo compiles the
    /// copy, whenever the source changed (the copy then depends on the transpiler by
    /// --transpiler-path, or by this tool's crates.io version).
    #[arg(long)]
    refresh_on_build: bool,

    /// With --refresh-on-build: the transpiler crate's directory for the copy's build script.
    #[arg(long, value_name = "DIR", requires = "refresh_on_build")]
    transpiler_path: Option<PathBuf>,

    /// Write nothing; exit with status 1 when the output on disk is not what would be written.
    #[arg(long)]
    check: bool,

    /// Print every instrumented construct (file, position, kind, ID, captured variables).
    #[arg(long)]
    sites: bool,
}

const EXAMPLES: &str = "Examples:
  pylic-transpile sims/marble_maze --out generated/marble_maze --runtime-path runtime
  pylic-transpile sims/marble_maze --out generated/marble_maze --runtime-path runtime \\
      --refresh-on-build --transpiler-path transpiler
  pylic-transpile --file sims/marble_maze/src/sim.rs
  pylic-transpile sims/marble_maze --out generated/marble_maze --check";

fn print_errors(e: &Error) {
    for e in e.iter() {
        eprintln!("error: {e}");
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if cli.file {
        let source = match std::fs::read_to_string(&cli.input) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("error: {}: {e}", cli.input.display());
                return ExitCode::FAILURE;
            }
        };
        return match transpile_source(&source, &cli.input, "") {
            Ok(out) => {
                print!("{}", out.text);
                ExitCode::SUCCESS
            }
            Err(e) => {
                print_errors(&e);
                ExitCode::FAILURE
            }
        };
    }
    let out = cli.out.expect("clap requires --out without --file");
    let mut t = Transpiler::new(&cli.input, &out)
        .package_suffix(cli.suffix)
        .standalone(cli.standalone);
    if let Some(p) = cli.runtime_path {
        t = t.runtime_path(p);
    }
    if let Some(v) = cli.runtime_version {
        t = t.runtime_version(v);
    }
    if cli.refresh_on_build {
        t = t.refresh_on_build(match cli.transpiler_path {
            Some(p) => Dependency::Path(p),
            None => Dependency::Version(env!("CARGO_PKG_VERSION").to_string()),
        });
    }
    let started = std::time::Instant::now();
    let result = if cli.check { t.check() } else { t.run() };
    let report = match result {
        Ok(r) => r,
        Err(e) => {
            print_errors(&e);
            return ExitCode::FAILURE;
        }
    };
    let secs = started.elapsed().as_secs_f64();
    if cli.sites {
        for (file, s) in &report.sites {
            println!(
                "{}:{}:{}\t{}\t{}\t[{}]",
                file.display(),
                s.position.line,
                s.position.column,
                s.kind.as_str(),
                s.id,
                s.captures.join(", ")
            );
        }
    }
    let verb = if cli.check { "would change" } else { "changed" };
    eprintln!(
        "{} Rust files, {} lines, {} instrumented constructs in {:.3} s ({:.0} lines/s); {} files {verb}, {} removed",
        report.rust_files,
        report.lines,
        report.sites.len(),
        secs,
        report.lines as f64 / secs.max(1e-9),
        report.changed.len(),
        report.removed.len()
    );
    if cli.check && !report.is_fresh() {
        for f in report.changed.iter().chain(&report.removed) {
            eprintln!("stale: {}", out.join(f).display());
        }
        return ExitCode::FAILURE;
    }
    ExitCode::SUCCESS
}
