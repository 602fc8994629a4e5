//! Transpiler throughput: whole registry crates transpiled through the public crate API
//! (`Transpiler::new(input, output).run()`), wall clock, on 1 and on 2 threads.
//!
//! ```sh
//! cargo bench -p pylic-transpiler --bench throughput                      # rapier2d and glam
//! cargo bench -p pylic-transpiler --bench throughput -- parry2d --rounds 9 --threads 1,2,4
//! ```
//!
//! The crates' sources are found in the cargo registry through `cargo metadata`, as the corpus
//! example does (nothing is downloaded). Every round transpiles each crate once per thread
//! count, into a fresh temporary directory (so every file of the copy is written), inside a
//! rayon pool of that many threads (`ThreadPool::install`); rounds are interleaved, so noise
//! from other work on the machine spreads over every configuration. The first run of each crate
//! warms the file cache and is not counted. Prints a markdown table: lines of `src/**/*.rs`
//! read, the median wall-clock seconds of a whole run (walk, read, transpile, manifest, write),
//! lines per second at the median, the fastest and slowest round, and the speed-up over the
//! first thread count.

#[path = "../examples/support/registry.rs"]
mod registry;

use pylic_transpiler::Transpiler;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// The crates measured when none are named.
const DEFAULT_CRATES: &[&str] = &["rapier2d", "glam"];

/// Command-line settings.
struct Args {
    crates: Vec<String>,
    rounds: usize,
    threads: Vec<usize>,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        crates: Vec::new(),
        rounds: 5,
        threads: vec![1, 2],
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--rounds" => {
                let v = it.next().ok_or("--rounds needs a number")?;
                args.rounds = v.parse().map_err(|_| format!("bad --rounds `{v}`"))?;
                if args.rounds == 0 {
                    return Err("--rounds must be at least 1".to_string());
                }
            }
            "--threads" => {
                let v = it.next().ok_or("--threads needs a list such as 1,2")?;
                args.threads = v
                    .split(',')
                    .map(|n| match n.trim().parse::<usize>() {
                        Ok(n) if n > 0 => Ok(n),
                        _ => Err(format!("bad thread count `{n}`")),
                    })
                    .collect::<Result<_, _>>()?;
            }
            // `cargo bench` passes `--bench` to harness-less benches.
            "--bench" => {}
            other if other.starts_with('-') => return Err(format!("unknown option `{other}`")),
            name => args.crates.push(name.to_string()),
        }
    }
    if args.crates.is_empty() {
        args.crates = DEFAULT_CRATES.iter().map(|s| s.to_string()).collect();
    }
    Ok(args)
}

/// One crate's measurements.
struct Measured {
    name: String,
    dir: PathBuf,
    files: usize,
    lines: usize,
    /// Seconds of every round, per thread count (in the order of `Args::threads`).
    seconds: Vec<Vec<f64>>,
}

/// Transpiles `input` into a fresh `output` once; returns (rust files, lines, seconds).
fn run_once(input: &Path, output: &Path) -> Result<(usize, usize, f64), String> {
    if output.exists() {
        std::fs::remove_dir_all(output).map_err(|e| format!("{}: {e}", output.display()))?;
    }
    let start = Instant::now();
    let report = Transpiler::new(input, output)
        .standalone(true)
        .run()
        .map_err(|e| e.to_string())?;
    let seconds = start.elapsed().as_secs_f64();
    Ok((report.rust_files, report.lines, seconds))
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        (s[n / 2 - 1] + s[n / 2]) / 2.0
    }
}

fn main() -> ExitCode {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("throughput: {e}");
            return ExitCode::FAILURE;
        }
    };
    let names: Vec<&str> = args.crates.iter().map(String::as_str).collect();
    let dirs = match registry::crate_dirs(&names, false) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("throughput: {e}");
            return ExitCode::FAILURE;
        }
    };
    let pools: Vec<rayon::ThreadPool> = match args
        .threads
        .iter()
        .map(|&n| rayon::ThreadPoolBuilder::new().num_threads(n).build())
        .collect::<Result<_, _>>()
    {
        Ok(p) => p,
        Err(e) => {
            eprintln!("throughput: cannot build a thread pool: {e}");
            return ExitCode::FAILURE;
        }
    };
    let out_root = std::env::temp_dir().join(format!("pylic-throughput-{}", std::process::id()));
    let mut measured: Vec<Measured> = Vec::new();
    for (name, dir) in dirs {
        // Warm-up (file cache, allocator): not counted.
        let out = out_root.join("warm-up");
        match pools[0].install(|| run_once(&dir, &out)) {
            Ok((files, lines, _)) => measured.push(Measured {
                name,
                dir,
                files,
                lines,
                seconds: vec![Vec::new(); pools.len()],
            }),
            Err(e) => {
                eprintln!("throughput: {name}: {e}");
                let _ = std::fs::remove_dir_all(&out_root);
                return ExitCode::FAILURE;
            }
        }
    }
    for round in 0..args.rounds {
        eprintln!("throughput: round {} of {}", round + 1, args.rounds);
        for m in &mut measured {
            for (i, pool) in pools.iter().enumerate() {
                let out = out_root.join(format!("{}-{}", m.name.replace(' ', "-"), i));
                match pool.install(|| run_once(&m.dir, &out)) {
                    Ok((_, _, s)) => m.seconds[i].push(s),
                    Err(e) => {
                        eprintln!("throughput: {}: {e}", m.name);
                        let _ = std::fs::remove_dir_all(&out_root);
                        return ExitCode::FAILURE;
                    }
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&out_root);

    println!(
        "| crate | files | lines | threads | seconds (median of {}) | lines/s | fastest..slowest (s) | speed-up |",
        args.rounds
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|");
    for m in &measured {
        let base = median(&m.seconds[0]);
        for (i, &threads) in args.threads.iter().enumerate() {
            let s = &m.seconds[i];
            let med = median(s);
            let lo = s.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = s.iter().copied().fold(0.0, f64::max);
            println!(
                "| {} | {} | {} | {threads} | {med:.3} | {:.0} | {lo:.3}..{hi:.3} | {:.2} |",
                m.name,
                m.files,
                m.lines,
                m.lines as f64 / med,
                base / med
            );
        }
    }
    ExitCode::SUCCESS
}
