//! Invariant 3 on real builds: the regression cases of `tests/regressions/` (each found on a
//! real crate or by fuzzing, each file says where) are put into small crates that are checked
//! by cargo as they are and instrumented, under `#![deny(warnings)]`, in every configuration
//! they have; and their instrumented text is kept as snapshots in `snapshots/`.
//!
//! Cargo runs `--offline` in a target directory of its own under this package's target
//! temporary directory, starting from the workspace's `Cargo.lock`, so nothing is downloaded;
//! the first run builds the runtime's dependencies in the dev profile (a few minutes on two
//! cores), later runs only the scratch crates. The instrumented crate is built (not only
//! checked) in its default configuration, because rustc's const-propagation lints run only
//! when code is generated.

use pylic_transpiler::{Transpiler, transpile_source};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The regression cases: (module name, source).
const CASES: &[(&str, &str)] = &[
    (
        "cfg_attributes",
        include_str!("regressions/cfg_attributes.rs"),
    ),
    (
        "untyped_closure_params",
        include_str!("regressions/untyped_closure_params.rs"),
    ),
    (
        "diverging_tails",
        include_str!("regressions/diverging_tails.rs"),
    ),
    (
        "deny_unused_results",
        include_str!("regressions/deny_unused_results.rs"),
    ),
    (
        "constant_conditions",
        include_str!("regressions/constant_conditions.rs"),
    ),
    ("async_try", include_str!("regressions/async_try.rs")),
    (
        "closure_block_chains",
        include_str!("regressions/closure_block_chains.rs"),
    ),
    (
        "late_inferred_type",
        include_str!("regressions/late_inferred_type.rs"),
    ),
    (
        "macro_tail_block",
        include_str!("regressions/macro_tail_block.rs"),
    ),
    (
        "loop_positions",
        include_str!("regressions/loop_positions.rs"),
    ),
];

/// Cases that depend on the edition (closure captures, paths): each is built instrumented in
/// every edition a crate can use, in one workspace of one crate per edition.
const EDITION_CASES: &[(&str, &str)] = &[
    (
        "disjoint_field_borrow",
        include_str!("regressions/disjoint_field_borrow.rs"),
    ),
    (
        "closure_tail_impl_fn",
        include_str!("regressions/closure_tail_impl_fn.rs"),
    ),
    (
        "element_type_from_return",
        include_str!("regressions/element_type_from_return.rs"),
    ),
    ("try_in_loop", EDITION_2015),
];

/// The editions a crate can declare.
const EDITIONS: &[&str] = &["2015", "2018", "2021", "2024"];

/// In edition 2015 `::pylic::..` paths name the crate root, not the extern prelude.
const EDITION_2015: &str = r#"
pub fn parse_all(v: &[&str]) -> Result<f64, std::num::ParseFloatError> {
    let mut total = 0.0;
    for s in v {
        let x: f64 = s.parse()?;
        if x < 0.0 {
            return Ok(0.0);
        }
        total += x;
    }
    Ok(total)
}
"#;

/// A `#![no_std]` crate with strict crate-level lints: the generated code must need neither
/// `std` paths nor `unsafe`, and add no undocumented public items.
const STRICT_NO_STD: &str = r#"
/// The first index whose value exceeds `limit`.
pub fn first_above(v: &[f64], limit: f64) -> Option<usize> {
    for (i, x) in v.iter().enumerate() {
        if *x > limit {
            return Some(i);
        }
    }
    None
}

/// Sums the values that parse, stopping at the first that does not.
pub fn parse_sum(v: &[&str]) -> Result<i64, core::num::ParseIntError> {
    let mut total = 0;
    for s in v {
        total += s.parse::<i64>()?;
    }
    Ok(total)
}
"#;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn scratch() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("compiles")
}

/// Writes a crate with one module per case and returns its directory.
fn write_crate(name: &str, edition: &str, modules: &[(&str, &str)]) -> PathBuf {
    write_crate_with(name, edition, "#![deny(warnings)]\n", modules)
}

/// [`write_crate`] with the crate root's inner attributes given.
fn write_crate_with(
    name: &str,
    edition: &str,
    root_attrs: &str,
    modules: &[(&str, &str)],
) -> PathBuf {
    let dir = scratch().join(name);
    write_package(&dir, name, edition, root_attrs, modules);
    std::fs::OpenOptions::new()
        .append(true)
        .open(dir.join("Cargo.toml"))
        .and_then(|mut f| std::io::Write::write_all(&mut f, b"\n[workspace]\n"))
        .unwrap();
    dir
}

/// Writes a package (no `[workspace]` of its own) at `dir`, one module per case.
fn write_package(
    dir: &Path,
    name: &str,
    edition: &str,
    root_attrs: &str,
    modules: &[(&str, &str)],
) {
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir.join("src")).unwrap();
    let manifest = format!(
        "[package]\nname = \"{name}\"\nversion = \"0.1.0\"\nedition = \"{edition}\"\npublish = false\n\n\
         [features]\ndefault = [\"two\"]\ntwo = []\nthree = []\n"
    );
    std::fs::write(dir.join("Cargo.toml"), manifest).unwrap();
    let mut lib = String::from(root_attrs);
    for (module, source) in modules {
        lib.push_str(&format!("/// The `{module}` case.\npub mod {module};\n"));
        std::fs::write(dir.join(format!("src/{module}.rs")), source).unwrap();
    }
    std::fs::write(dir.join("src/lib.rs"), lib).unwrap();
}

/// `cargo check` of the crate at `dir` with the given feature arguments; panics with the
/// compiler's output when it fails.
fn check(dir: &Path, features: &[&str]) {
    cargo(dir, "check", features)
}

/// `cargo build`: rustc's const-propagation lints (`unconditional_panic`, `arithmetic_overflow`)
/// run only when code is generated, not under `cargo check`.
fn build(dir: &Path, features: &[&str]) {
    cargo(dir, "build", features)
}

fn cargo(dir: &Path, command: &str, features: &[&str]) {
    let lock = dir.join("Cargo.lock");
    if !lock.exists() {
        std::fs::copy(workspace().join("Cargo.lock"), &lock).unwrap();
    }
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    // Not `--offline`: with `cargo test -p pylic-transpiler` on a fresh machine the registry
    // cache lacks the runtime's dependencies (nalgebra and the rest), and cargo must fetch them.
    let out = Command::new(cargo)
        .args([command, "--quiet", "--lib"])
        .args(features)
        .current_dir(dir)
        .env("CARGO_TARGET_DIR", scratch().join("target"))
        .env_remove("RUSTFLAGS")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "cargo {command} {features:?} failed in {}:\n{}",
        dir.display(),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn instrument(original: &Path) -> PathBuf {
    let name = original.file_name().unwrap().to_string_lossy();
    let out = scratch().join(format!("{name}-traced"));
    let _ = std::fs::remove_dir_all(&out);
    Transpiler::new(original, &out)
        .runtime_path(workspace().join("runtime"))
        .standalone(true)
        .run()
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    out
}

const CONFIGS: &[&[&str]] = &[&[], &["--no-default-features", "--features", "three"]];

#[test]
fn regression_cases_build_instrumented_in_every_configuration() {
    let original = write_crate("regressions", "2024", CASES);
    for config in CONFIGS {
        check(&original, config);
    }
    let traced = instrument(&original);
    // The crate was read whole, so the loops of `loop_positions` are summarised: each is in a
    // block with its `Loop` (what that case is for).
    let looped = std::fs::read_to_string(traced.join("src/loop_positions.rs")).unwrap();
    assert_eq!(looped.matches("::pylic::for_loop!(").count(), 6, "{looped}");
    build(&traced, CONFIGS[0]);
    for config in &CONFIGS[1..] {
        check(&traced, config);
    }
}

/// Writes a workspace at `dir` with the given member directories and the workspace's lock file.
fn write_workspace(dir: &Path, members: &[String]) {
    let list: Vec<String> = members.iter().map(|m| format!("{m:?}")).collect();
    let manifest = format!(
        "[workspace]\nmembers = [{}]\nresolver = \"2\"\n",
        list.join(", ")
    );
    std::fs::write(dir.join("Cargo.toml"), manifest).unwrap();
}

#[test]
fn edition_cases_build_instrumented_in_every_edition() {
    let root = scratch().join("editions");
    let traced = scratch().join("editions-traced");
    let _ = std::fs::remove_dir_all(&root);
    let _ = std::fs::remove_dir_all(&traced);
    let mut members = Vec::new();
    for edition in EDITIONS {
        let name = format!("edition{edition}");
        write_package(
            &root.join(&name),
            &name,
            edition,
            "#![deny(warnings)]\n",
            EDITION_CASES,
        );
        members.push(name);
    }
    write_workspace(&root, &members);
    cargo(&root, "check", &["--workspace"]);
    std::fs::create_dir_all(&traced).unwrap();
    for name in &members {
        Transpiler::new(root.join(name), traced.join(name))
            .runtime_path(workspace().join("runtime"))
            .run()
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    write_workspace(&traced, &members);
    build(&traced, &["--workspace"]);
}

#[test]
fn a_no_std_crate_with_strict_lints_builds_instrumented() {
    let attrs = "//! Strict.\n#![no_std]\n#![forbid(unsafe_code)]\n#![deny(warnings, missing_docs, unused_results, unused_qualifications, rust_2018_idioms)]\n";
    let original = write_crate_with("strict", "2021", attrs, &[("queries", STRICT_NO_STD)]);
    check(&original, &[]);
    build(&instrument(&original), &[]);
}

#[test]
fn regression_snapshots() {
    for (name, source) in CASES.iter().chain(&EDITION_CASES[..3]) {
        let file = format!("regressions/{name}.rs");
        let out = transpile_source(source, Path::new(&file), name)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        syn::parse_file(&out.text).unwrap();
        insta::with_settings!({
            snapshot_path => "../../snapshots",
            prepend_module_to_snapshot => false,
            omit_expression => true,
            description => format!("transpiler/tests/{file}"),
        }, {
            insta::assert_snapshot!(format!("regression_{name}"), out.text);
        });
    }
}
