//! The command line on whole crates: bad input gives file, line and column, a non-zero exit,
//! and leaves the previous output untouched; labels that name nothing or repeat are errors.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pylic-transpile"))
}

/// A scratch crate under the target directory, removed and recreated per test.
fn scratch(name: &str, files: &[(&str, &str)]) -> PathBuf {
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&root);
    for (rel, text) in files {
        let p = root.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    }
    root
}

const MANIFEST: &str = "[package]\nname = \"demo\"\nversion = \"0.1.0\"\nedition = \"2024\"\n";
const GOOD: &str = "pub fn relu(x: f64) -> f64 {\n    if x < 0.0 { // ID: col\n        return 0.0;\n    }\n    x\n}\n";

fn run(args: &[&Path]) -> (bool, String) {
    let out = bin().args(args).output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn help_explains_itself() {
    let out = bin().arg("--help").output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("// ID: name"), "{text}");
    assert!(text.contains("--runtime-path"), "{text}");
}

#[test]
fn transpiles_a_crate_and_is_idempotent() {
    let root = scratch(
        "good",
        &[("in/Cargo.toml", MANIFEST), ("in/src/lib.rs", GOOD)],
    );
    let (ok, err) = run(&[
        &root.join("in"),
        Path::new("--out"),
        &root.join("out"),
        Path::new("--standalone"),
    ]);
    assert!(ok, "{err}");
    let lib = std::fs::read_to_string(root.join("out/src/lib.rs")).unwrap();
    assert!(lib.contains("record_if!(\"col\""), "{lib}");
    let manifest = std::fs::read_to_string(root.join("out/Cargo.toml")).unwrap();
    assert!(manifest.contains("name = \"demo-traced\""), "{manifest}");
    assert!(manifest.contains("[workspace]"), "{manifest}");
    // a second run changes nothing; --check agrees
    let (ok, err) = run(&[
        &root.join("in"),
        Path::new("--out"),
        &root.join("out"),
        Path::new("--standalone"),
    ]);
    assert!(ok && err.contains("0 files changed"), "{err}");
    let (ok, err) = run(&[
        &root.join("in"),
        Path::new("--out"),
        &root.join("out"),
        Path::new("--standalone"),
        Path::new("--check"),
    ]);
    assert!(ok, "{err}");
}

#[test]
fn a_parse_error_names_file_line_column_and_writes_nothing() {
    let root = scratch(
        "bad",
        &[
            ("in/Cargo.toml", MANIFEST),
            ("in/src/lib.rs", "mod other;\npub use other::*;\n"),
            ("in/src/other.rs", GOOD),
        ],
    );
    let (ok, err) = run(&[&root.join("in"), Path::new("--out"), &root.join("out")]);
    assert!(ok, "{err}");
    let before = std::fs::read_to_string(root.join("out/src/other.rs")).unwrap();
    // break the file: an unclosed parenthesis on line 2
    std::fs::write(
        root.join("in/src/other.rs"),
        "pub fn f() -> f64 {\n    let x = (1.0;\n    x\n}\n",
    )
    .unwrap();
    let (ok, err) = run(&[&root.join("in"), Path::new("--out"), &root.join("out")]);
    assert!(!ok, "a parse error must fail");
    assert!(err.contains("src/other.rs:4:1: mismatched closing delimiter `}`: the `(` opened at line 2, column 13"), "{err}");
    assert_eq!(
        std::fs::read_to_string(root.join("out/src/other.rs")).unwrap(),
        before,
        "previous output untouched"
    );
}

#[test]
fn unattached_labels_are_errors() {
    let root = scratch(
        "unattached",
        &[
            ("in/Cargo.toml", MANIFEST),
            (
                "in/src/lib.rs",
                "pub fn f(x: f64) -> f64 {\n    let y = x * 2.0; // ID: nothing_here\n    if y > 1.0 { // ID: fine\n        return y;\n    }\n    0.0\n}\n",
            ),
        ],
    );
    let (ok, err) = run(&[&root.join("in"), Path::new("--out"), &root.join("out")]);
    assert!(!ok);
    assert!(
        err.contains("src/lib.rs:2:22: label `nothing_here` is not attached"),
        "{err}"
    );
    assert!(!root.join("out").exists(), "nothing written on error");
}

#[test]
fn duplicate_labels_are_errors() {
    let root = scratch(
        "duplicates",
        &[
            ("in/Cargo.toml", MANIFEST),
            (
                "in/src/lib.rs",
                "mod b;\npub fn f(x: f64) -> f64 {\n    if x > 1.0 { // ID: twice\n        return x;\n    }\n    0.0\n}\n",
            ),
            (
                "in/src/b.rs",
                "pub fn g(x: f64) {\n    // ID: twice\n    if x > 0.0 {}\n}\n",
            ),
        ],
    );
    let (ok, err) = run(&[&root.join("in"), Path::new("--out"), &root.join("out")]);
    assert!(!ok);
    // files are read in name order, so b.rs holds the first use
    assert!(
        err.contains("src/lib.rs:3:18: label `twice` is used twice in this crate (first at"),
        "{err}"
    );
    assert!(err.contains("src/b.rs:2:5)"), "{err}");
    assert!(!root.join("out").exists(), "nothing written on error");
}

#[test]
fn refuses_to_overwrite_a_directory_it_did_not_create() {
    let root = scratch(
        "foreign",
        &[
            ("in/Cargo.toml", MANIFEST),
            ("in/src/lib.rs", GOOD),
            ("out/precious.txt", "keep me"),
        ],
    );
    let (ok, err) = run(&[&root.join("in"), Path::new("--out"), &root.join("out")]);
    assert!(!ok);
    assert!(err.contains("refusing to write"), "{err}");
    assert_eq!(
        std::fs::read_to_string(root.join("out/precious.txt")).unwrap(),
        "keep me"
    );
}
