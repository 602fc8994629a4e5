//! Whole real crates, instrumented: a crate from this workspace's dependency graph (parry2d,
//! the geometry under rapier2d, about 80k lines, by default) transpiled with [`Transpiler`]
//! into a standalone copy that depends on the runtime by path, then built and tested with its
//! own unit and integration tests. For parry2d one test is added, which traces a distance and a
//! contact query and checks that records come from inside parry2d; for strsim (edition 2015)
//! one that traces `jaro` and `levenshtein` (`-- strsim`).
//!
//! ```sh
//! cargo run --release -p pylic-transpiler --example whole_crate                 # parry2d, tests
//! cargo run --release -p pylic-transpiler --example whole_crate -- --baseline   # also the original
//! cargo run --release -p pylic-transpiler --example whole_crate -- glam --build-only
//! ```
//!
//! The copy goes to `$PYLIC_WHOLE_CRATE_DIR/<crate>/crate` (default `/tmp/pylic-whole-crate`)
//! and builds in `.../<crate>/target` (or `$PYLIC_WHOLE_CRATE_TARGET`, to share one between
//! crates). Its sources come from the cargo registry (found through
//! `cargo metadata`); it builds `--offline` with this workspace's `Cargo.lock` as its starting
//! lock file, so nothing is downloaded. Test-harness edits are made to the copy's manifest, and
//! to the original's in the baseline: the examples and the dev-dependencies only they use
//! (parry2d's kiss3d and ptree: a 3-D viewer and a tree printer) are removed, and so are the
//! optional dependencies that the default features do not enable (encase, rkyv, serde, ...),
//! and the features the default ones do not reach are emptied: cargo resolves optional
//! dependencies even when they are off, and several are not in the registry cache. With `--build-only` the library is built
//! (`cargo build --lib`, which also runs the lints that `cargo check` skips) and not tested,
//! for crates whose dev-dependencies are not in the cache.
//!
//! Prints what was instrumented and what was copied through uninstrumented, the build and test
//! times, and the test counts; exits with status 1 when the copy does not build, a test fails,
//! or (parry2d, strsim) the trace test finds no records from inside the crate.

#[path = "support/registry.rs"]
mod registry;

use pylic_transpiler::Transpiler;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Instant;

/// Dev-dependencies used only by examples (parry2d's).
const EXAMPLE_ONLY_DEV_DEPS: &[&str] = &["kiss3d", "ptree"];

/// The test added to the instrumented copy of strsim (edition 2015): traces of its string
/// metrics, which must record `if`s and loops from inside strsim and give the untraced values.
const STRSIM_TRACE_TEST: &str = r#"//! Added by pylic-transpiler's whole_crate example: traces of strsim, instrumented.
extern crate pylic;
extern crate strsim;

#[test]
fn jaro_and_levenshtein_record_inside_strsim() {
    let (j, tr) = pylic::trace::<f64, _>(|| strsim::jaro("martha", "marhta"));
    assert!(!pylic::tracing());
    assert_eq!(j, strsim::jaro("martha", "marhta"), "tracing must not change the result");
    assert!((j - 0.9444).abs() < 1e-3, "{}", j);
    println!("jaro: {} records, {} distinct IDs", tr.len(), tr.ids().len());
    assert!(tr.if_nodes().count() > 0, "no IfNode recorded");
    assert!(tr.ids().iter().any(|id| id.contains("jaro")), "{:?}", tr.ids());
    let (d, tr) = pylic::trace::<f64, _>(|| strsim::levenshtein("kitten", "sitting") as f64);
    assert_eq!(d, 3.0);
    assert!(tr.ids().iter().any(|id| id.contains("levenshtein")), "{:?}", tr.ids());
    for n in tr.if_nodes().take(5) {
        println!("  {:?} {} robustness {:?}", n.kind(), n.id(), n.robustness());
    }
    println!("PYLIC_TRACE_OK strsim");
}
"#;

/// The trace test added to the instrumented copy of `krate` and the markers its passing run
/// prints, for the crates that have one.
fn trace_test(krate: &str) -> Option<(&'static str, &'static [&'static str])> {
    match krate {
        "parry2d" => Some((
            TRACE_TEST,
            &["PYLIC_TRACE_OK distance", "PYLIC_TRACE_OK contact"],
        )),
        "strsim" => Some((STRSIM_TRACE_TEST, &["PYLIC_TRACE_OK strsim"])),
        _ => None,
    }
}

/// The test added to the instrumented copy: a trace of parry2d's own query functions.
const TRACE_TEST: &str = r#"//! Added by pylic-transpiler's parry2d example: traces of parry2d queries, instrumented.

use parry2d::math::{Pose, Vector};
use parry2d::query;
use parry2d::shape::{Ball, Cuboid};

fn show(name: &str, tr: &pylic::Trace<f64>) {
    println!("{name}: {} records, {} distinct IDs; the numeric comparisons:", tr.len(), tr.ids().len());
    // Comparisons of numbers (not the fixed +-1 of `if let` and boolean conditions).
    let numeric = tr.if_nodes().filter(|n| n.robustness().is_some_and(|r| r.abs() != 1.0));
    for n in numeric.take(10) {
        let rob = n.robustness().map(|r| format!(" robustness {r:+.4}")).unwrap_or_default();
        let vars: Vec<String> = n.own_vars().map(|(k, v)| format!("{k}={v}")).collect();
        println!("  {:?} {}{rob} [{}]", n.kind(), n.id(), vars.join(", "));
    }
}

#[test]
fn distance_between_cuboids_records_inside_parry2d() {
    let a = Cuboid::new(Vector::new(1.0, 1.0));
    let b = Cuboid::new(Vector::new(0.5, 2.0));
    let pa = Pose::identity();
    let pb = Pose::new(Vector::new(3.0, 0.5), 0.4);
    let (d, tr) = pylic::trace::<f64, _>(|| query::distance(&pa, &a, &pb, &b).unwrap().distance);
    let (plain, untraced) = (query::distance(&pa, &a, &pb, &b).unwrap().distance, pylic::tracing());
    assert!(!untraced);
    assert_eq!(d, plain, "tracing must not change the result");
    show("distance(cuboid, cuboid)", &tr);
    assert!(d > 0.0);
    assert!(tr.if_nodes().count() > 0, "no IfNode recorded");
    assert!(tr.ids().iter().any(|id| id.starts_with("query::")), "{:?}", tr.ids());
    println!("PYLIC_TRACE_OK distance");
}

#[test]
fn contact_between_ball_and_cuboid_records_inside_parry2d() {
    let ball = Ball::new(1.0);
    let cuboid = Cuboid::new(Vector::new(1.0, 1.0));
    let pb = Pose::translation(0.0, 1.5);
    let pc = Pose::identity();
    let (c, tr) = pylic::trace::<f64, _>(|| query::contact(&pb, &ball, &pc, &cuboid, 0.1).unwrap());
    let c = c.expect("the shapes overlap");
    show("contact(ball, cuboid)", &tr);
    assert!(c.dist < 0.0, "penetration gives a negative distance");
    assert!(!tr.is_empty());
    let returns: Vec<_> = tr.nodes().filter(|n| n.kind() == pylic::NodeKind::Return).collect();
    assert!(!returns.is_empty(), "no ReturnNode recorded");
    println!("PYLIC_TRACE_OK contact");
}
"#;

struct Options {
    krate: String,
    root: PathBuf,
    baseline: bool,
    build_only: bool,
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let krate = args
        .iter()
        .find(|a| !a.starts_with("--"))
        .cloned()
        .unwrap_or_else(|| "parry2d".to_string());
    let root = std::env::var_os("PYLIC_WHOLE_CRATE_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/tmp/pylic-whole-crate"))
        .join(&krate);
    let opts = Options {
        krate,
        root,
        baseline: args.iter().any(|a| a == "--baseline"),
        build_only: args.iter().any(|a| a == "--build-only"),
    };
    match run(&opts) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("{}: {e}", opts.krate);
            ExitCode::FAILURE
        }
    }
}

fn run(opts: &Options) -> Result<bool, String> {
    let (name, source) = registry::crate_dirs(&[opts.krate.as_str()], false)?
        .into_iter()
        .next()
        .ok_or("crate not found")?;
    let traced_test = trace_test(&opts.krate).filter(|_| !opts.build_only);
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .ok_or("no workspace")?
        .to_path_buf();
    let copy = opts.root.join("crate");
    // One target directory may serve several crates (their shared dependencies build once).
    let target = std::env::var_os("PYLIC_WHOLE_CRATE_TARGET")
        .map(PathBuf::from)
        .unwrap_or_else(|| opts.root.join("target"));
    println!("{name}: {}", source.display());

    let start = Instant::now();
    let report = Transpiler::new(&source, &copy)
        .runtime_path(workspace.join("runtime"))
        .standalone(true)
        .run()
        .map_err(|e| format!("transpiling failed:\n{e}"))?;
    let secs = start.elapsed().as_secs_f64();
    println!(
        "transpiled {} files, {} lines in {secs:.1} s into {}",
        report.rust_files,
        report.lines,
        copy.display()
    );
    print_sites(&report);
    prepare(&copy, &workspace, traced_test.map(|t| t.0), opts.build_only)?;

    let mut ok = true;
    if opts.baseline {
        let original = opts.root.join("original");
        copy_dir(&source, &original)?;
        prepare(&original, &workspace, None, opts.build_only)?;
        println!("\n== the original {name}, same harness");
        ok &= cargo_test(
            &original,
            &opts.root.join("target-original"),
            opts.build_only,
        )?
        .0;
    }
    println!("\n== the instrumented copy");
    let (passed, log) = cargo_test(&copy, &target, opts.build_only)?;
    ok &= passed;
    let traced = traced_test.is_none_or(|(_, markers)| markers.iter().all(|m| log.contains(m)));
    if !traced {
        println!("the trace test did not pass");
    }
    Ok(ok && traced)
}

fn print_sites(report: &pylic_transpiler::Report) {
    let mut kinds = std::collections::BTreeMap::new();
    for (_, s) in &report.sites {
        *kinds.entry(s.kind.as_str()).or_insert(0usize) += 1;
    }
    println!("\ninstrumented ({} sites):", report.sites.len());
    println!("| construct | count |\n|---|---:|");
    for (k, n) in kinds {
        println!("| {k} | {n} |");
    }
    println!("\ncopied through uninstrumented:");
    println!("| construct | count |\n|---|---:|");
    for (k, n) in report.passed_through.counts() {
        println!("| {k} | {n} |");
    }
}

/// The test-harness edits: drop the examples and their dev-dependencies, seed the lock file,
/// and (for the instrumented copy) add the trace test.
fn prepare(
    dir: &Path,
    workspace: &Path,
    trace_test: Option<&str>,
    build_only: bool,
) -> Result<(), String> {
    let manifest = dir.join("Cargo.toml");
    let text = std::fs::read_to_string(&manifest).map_err(|e| e.to_string())?;
    let mut doc: toml_edit::DocumentMut = text.parse().map_err(|e| format!("{e}"))?;
    doc.remove("example");
    if let Some(dev) = doc
        .get_mut("dev-dependencies")
        .and_then(|d| d.as_table_like_mut())
    {
        for dep in EXAMPLE_ONLY_DEV_DEPS {
            dev.remove(dep);
        }
    }
    drop_optional_deps_off_by_default(&mut doc);
    if build_only {
        // Building the library only: dev-dependencies need not resolve.
        doc.remove("dev-dependencies");
        if let Some(targets) = doc.get_mut("target").and_then(|t| t.as_table_like_mut()) {
            for (_, t) in targets.iter_mut() {
                if let Some(t) = t.as_table_like_mut() {
                    t.remove("dev-dependencies");
                }
            }
        }
    }
    if let Some(test) = trace_test {
        // In edition 2015 a declared `[[test]]` turns off the discovery of `tests/*.rs`; the
        // crate's own integration tests must still run.
        if let Some(package) = doc.get_mut("package").and_then(|p| p.as_table_like_mut()) {
            package.insert("autotests", toml_edit::value(true));
        }
        let mut t = toml_edit::Table::new();
        t["name"] = toml_edit::value("pylic_trace");
        t["path"] = toml_edit::value("tests/pylic_trace.rs");
        let tests = doc
            .entry("test")
            .or_insert(toml_edit::Item::ArrayOfTables(Default::default()));
        if let Some(arr) = tests.as_array_of_tables_mut()
            && !arr
                .iter()
                .any(|t| t.get("name").and_then(|n| n.as_str()) == Some("pylic_trace"))
        {
            arr.push(t);
        }
        std::fs::create_dir_all(dir.join("tests")).map_err(|e| e.to_string())?;
        std::fs::write(dir.join("tests/pylic_trace.rs"), test).map_err(|e| e.to_string())?;
    }
    if doc.get("workspace").is_none() {
        doc["workspace"] = toml_edit::Item::Table(toml_edit::Table::new());
    }
    std::fs::write(&manifest, doc.to_string()).map_err(|e| e.to_string())?;
    // The workspace's lock file (the crate's own, if it ships one, names versions that may not
    // be in the registry cache).
    std::fs::copy(workspace.join("Cargo.lock"), dir.join("Cargo.lock"))
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// Removes the optional dependencies that the default features do not enable, empties the
/// features the default ones do not reach, and drops from the others the values that name
/// what was removed.
fn drop_optional_deps_off_by_default(doc: &mut toml_edit::DocumentMut) {
    use std::collections::BTreeSet;
    let features: Vec<(String, Vec<String>)> = doc
        .get("features")
        .and_then(|f| f.as_table_like())
        .map(|t| {
            t.iter()
                .map(|(k, v)| {
                    let vals = v
                        .as_array()
                        .map(|a| {
                            a.iter()
                                .filter_map(|x| x.as_str().map(String::from))
                                .collect()
                        })
                        .unwrap_or_default();
                    (k.to_string(), vals)
                })
                .collect()
        })
        .unwrap_or_default();
    let optional: BTreeSet<String> = doc
        .get("dependencies")
        .and_then(|d| d.as_table_like())
        .map(|t| {
            t.iter()
                .filter(|(_, v)| v.get("optional").and_then(|o| o.as_bool()) == Some(true))
                .map(|(k, _)| k.to_string())
                .collect()
        })
        .unwrap_or_default();
    // The optional dependencies enabled by the default features, transitively.
    let mut enabled = BTreeSet::new();
    let mut todo = vec!["default".to_string()];
    let mut seen = BTreeSet::new();
    while let Some(f) = todo.pop() {
        if !seen.insert(f.clone()) {
            continue;
        }
        if optional.contains(&f) {
            enabled.insert(f.clone());
        }
        for v in features
            .iter()
            .filter(|(k, _)| *k == f)
            .flat_map(|(_, v)| v)
        {
            if let Some(dep) = v.strip_prefix("dep:") {
                enabled.insert(dep.to_string());
            } else if let Some((dep, _)) = v.split_once('/') {
                if !dep.ends_with('?') {
                    enabled.insert(dep.to_string());
                }
            } else {
                todo.push(v.clone());
            }
        }
    }
    // Features the default set does not reach go too: a workspace member's lock file covers
    // every feature, and a feature may switch on an optional dependency of a dependency.
    let unreachable: Vec<String> = features
        .iter()
        .map(|(k, _)| k.clone())
        .filter(|k| !seen.contains(k))
        .collect();
    let removed: BTreeSet<&String> = optional.difference(&enabled).collect();
    if let Some(deps) = doc
        .get_mut("dependencies")
        .and_then(|d| d.as_table_like_mut())
    {
        for dep in &removed {
            deps.remove(dep);
        }
    }
    let dropped: BTreeSet<String> = unreachable.into_iter().collect();
    let names_removed = |v: &str| {
        let name = v.trim_start_matches("dep:");
        let name = name.split('/').next().unwrap_or(name).trim_end_matches('?');
        removed.iter().any(|r| r.as_str() == name) || dropped.contains(name)
    };
    // Unreachable features stay, empty, so that `#[cfg(feature = "..")]` on them is not an
    // "unexpected cfg" warning; so do the implicit features of removed optional dependencies.
    // Reachable ones lose only their values that name what was removed (weak `dep?/feature`
    // forwards to optional dependencies that are off).
    if doc.get("features").is_none() && !removed.is_empty() {
        doc["features"] = toml_edit::Item::Table(toml_edit::Table::new());
    }
    if let Some(table) = doc.get_mut("features").and_then(|d| d.as_table_like_mut()) {
        for (k, vals) in &features {
            if dropped.contains(k) {
                continue;
            }
            let kept: toml_edit::Array = vals
                .iter()
                .filter(|v| !names_removed(v))
                .map(String::as_str)
                .collect();
            table.insert(k, toml_edit::value(kept));
        }
        let names = dropped.iter().chain(removed.iter().copied());
        for f in names {
            table.insert(f, toml_edit::value(toml_edit::Array::new()));
        }
    }
}

/// `cargo test --tests --offline` in `dir`; whether it passed, and its output.
fn cargo_test(dir: &Path, target: &Path, build_only: bool) -> Result<(bool, String), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    let jobs = std::env::var("PYLIC_WHOLE_CRATE_JOBS").unwrap_or_else(|_| "2".to_string());
    let build_start = Instant::now();
    let build_args: &[&str] = if build_only {
        &["build", "--lib", "--offline"]
    } else {
        &["test", "--tests", "--offline", "--no-run"]
    };
    let build = Command::new(&cargo)
        .args(build_args)
        .args(["-j", &jobs])
        .current_dir(dir)
        .env("CARGO_TARGET_DIR", target)
        .env_remove("RUSTFLAGS")
        .output()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    let build_secs = build_start.elapsed().as_secs_f64();
    let stderr = String::from_utf8_lossy(&build.stderr).into_owned();
    let warnings = stderr.matches("\nwarning: ").count() + stderr.starts_with("warning: ") as usize;
    println!(
        "build (cargo {}): {build_secs:.0} s, {warnings} warnings",
        build_args.join(" ")
    );
    let log = target.with_extension("build.log");
    let _ = std::fs::write(&log, &stderr);
    if !build.status.success() {
        let errors: Vec<&str> = stderr
            .lines()
            .filter(|l| l.starts_with("error") || l.trim_start().starts_with("--> "))
            .collect();
        println!(
            "BUILD FAILED; the errors and where (whole log: {}):",
            log.display()
        );
        for l in errors.iter().take(60) {
            println!("  {l}");
        }
        return Ok((false, stderr));
    }
    if build_only {
        return Ok((true, stderr));
    }
    let test_start = Instant::now();
    let test = Command::new(&cargo)
        .args(["test", "--tests", "--offline", "-j", &jobs])
        .arg("--")
        .args(["--nocapture", "--test-threads=1"])
        .current_dir(dir)
        .env("CARGO_TARGET_DIR", target)
        .env_remove("RUSTFLAGS")
        .output()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    let test_secs = test_start.elapsed().as_secs_f64();
    let stdout = String::from_utf8_lossy(&test.stdout).into_owned();
    let (mut passed, mut failed, mut ignored) = (0, 0, 0);
    for line in stdout.lines().filter(|l| l.starts_with("test result:")) {
        let num = |word: &str| -> usize {
            line.split(';')
                .find(|p| p.contains(word))
                .and_then(|p| p.split_whitespace().rev().nth(1)?.parse().ok())
                .unwrap_or(0)
        };
        passed += num("passed");
        failed += num("failed");
        ignored += num("ignored");
    }
    println!(
        "tests: {test_secs:.0} s, {passed} passed, {failed} failed, {ignored} ignored{}",
        if test.status.success() {
            ""
        } else {
            " (cargo test failed)"
        }
    );
    for l in stdout
        .lines()
        .filter(|l| l.contains("FAILED") || l.contains("panicked"))
    {
        println!("  {l}");
    }
    // With --nocapture and one test thread a test's output follows its `test name ... ` line.
    let mut trace_part = String::new();
    let mut inside = false;
    for l in stdout.lines() {
        if let Some(at) = l.find("distance(cuboid").or_else(|| l.find("contact(ball")) {
            inside = true;
            trace_part.push_str(&format!("  {}\n", &l[at..]));
        } else if inside && l.starts_with("  ") {
            trace_part.push_str(&format!("  {l}\n"));
        } else {
            inside = false;
        }
    }
    if !trace_part.is_empty() {
        println!("trace excerpts:\n{trace_part}");
    }
    Ok((test.status.success(), stdout))
}

fn copy_dir(from: &Path, to: &Path) -> Result<(), String> {
    for entry in walkdir::WalkDir::new(from).into_iter().flatten() {
        let rel = entry.path().strip_prefix(from).map_err(|e| e.to_string())?;
        let dest = to.join(rel);
        if entry.file_type().is_dir() {
            std::fs::create_dir_all(&dest).map_err(|e| e.to_string())?;
        } else if entry.file_type().is_file() && !dest.exists() {
            std::fs::copy(entry.path(), &dest).map_err(|e| e.to_string())?;
        }
    }
    Ok(())
}
