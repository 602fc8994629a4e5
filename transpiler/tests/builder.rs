//! `Builder`: a module tree of one's own crate into one file, children inlined; the problems of
//! every file reported with file:line:column.

use pylic_transpiler::Builder;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("builder")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

#[test]
fn children_are_inlined_and_instrumented() {
    let dir = scratch("inline");
    write(
        &dir.join("src/sim.rs"),
        "//! The simulator.\nmod physics;\n#[path = \"extra/geometry.rs\"]\nmod geometry;\n\npub fn run(x: f64) -> f64 {\n    physics::step(x) + geometry::area(x)\n}\n",
    );
    write(
        &dir.join("src/sim/physics.rs"),
        "mod inner {\n    pub mod deep;\n}\n\npub fn step(x: f64) -> f64 {\n    // ID: contact\n    if x < 0.0 { -x } else { inner::deep::id(x) }\n}\n",
    );
    write(
        &dir.join("src/sim/physics/inner/deep.rs"),
        "pub fn id(x: f64) -> f64 {\n    x\n}\n",
    );
    write(
        &dir.join("src/extra/geometry.rs"),
        "#![allow(dead_code)]\npub fn area(x: f64) -> f64 {\n    x * x\n}\n",
    );
    let out = Builder::new()
        .out_dir(dir.join("out"))
        .emit_rerun_if_changed(false)
        .instrument(dir.join("src/sim.rs"))
        .unwrap();
    assert_eq!(out, dir.join("out/sim.rs"));
    let text = std::fs::read_to_string(&out).unwrap();
    let file = syn::parse_file(&text).unwrap();
    assert!(
        file.attrs.is_empty(),
        "root inner attributes are dropped:\n{text}"
    );
    for needle in [
        "mod physics {",
        "mod geometry {",
        "pub mod deep {",
        "\"contact\"",
        "#![allow(dead_code)]",
    ] {
        assert!(text.contains(needle), "no `{needle}` in:\n{text}");
    }
    assert!(!text.contains("mod physics;"), "{text}");
    // Deterministic, and not rewritten when unchanged.
    let before = std::fs::metadata(&out).unwrap().modified().unwrap();
    Builder::new()
        .out_dir(dir.join("out"))
        .emit_rerun_if_changed(false)
        .instrument(dir.join("src/sim.rs"))
        .unwrap();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), text);
    assert_eq!(std::fs::metadata(&out).unwrap().modified().unwrap(), before);
}

#[test]
fn problems_name_file_line_and_column() {
    let dir = scratch("errors");
    let root = dir.join("src/sim.rs");
    write(
        &root,
        "#![allow(unused)]\nmod missing;\nmod child;\nfn f() -> u8 {\n    crate::sim::g()\n}\n",
    );
    write(
        &dir.join("src/sim/child.rs"),
        "fn g(x: f64) {\n    if x < 0.0 {\n}\n",
    );
    let err = Builder::new()
        .out_dir(dir.join("out"))
        .emit_rerun_if_changed(false)
        .instrument(&root)
        .unwrap_err()
        .to_string();
    let shown = root.display().to_string();
    for needle in [
        format!("{shown}:1:1: an inner attribute"),
        format!("{shown}:2:1: file not found for module `sim::missing`"),
        format!("{shown}:5:5: `crate::sim` names the plain module"),
        format!("{}:", dir.join("src/sim/child.rs").display()),
    ] {
        assert!(err.contains(&needle), "no `{needle}` in:\n{err}");
    }
    assert!(!dir.join("out/sim.rs").exists());
}

/// The `skip ids [..] names [..]` summaries of `text`, whitespace removed, in order.
fn summaries(text: &str) -> Vec<String> {
    let text: String = text.split_whitespace().collect();
    text.match_indices("skipids")
        .map(|(at, _)| {
            let end = text[at..].find(')').unwrap_or(text.len() - at);
            text[at..at + end].to_string()
        })
        .collect()
}

/// Instruments the tree rooted at `dir/src/sim.rs` into `dir/out`, and returns the copy.
fn build(dir: &Path) -> String {
    let out = Builder::new()
        .out_dir(dir.join("out"))
        .emit_rerun_if_changed(false)
        .instrument(dir.join("src/sim.rs"))
        .unwrap();
    std::fs::read_to_string(out).unwrap()
}

const ROOT: &str = "mod physics;\n\npub fn run(v: &[f64]) -> f64 {\n    let mut s = 0.0;\n    for &x in v {\n        s += physics::push(x);\n    }\n    s\n}\n";

const PHYSICS: &str = "pub fn push(x: f64) -> f64 {\n    // ID: wall\n    if x < 0.0 {\n        return -x;\n    }\n    clamp(x)\n}\n\nfn clamp(y: f64) -> f64 {\n    if y > 9.0 { 9.0 } else { y }\n}\n";

#[test]
fn loops_reach_what_they_call_in_other_files_of_the_tree_and_skip() {
    let dir = scratch("skip");
    write(&dir.join("src/sim.rs"), ROOT);
    write(&dir.join("src/sim/physics.rs"), PHYSICS);
    let text = build(&dir);
    let found = summaries(&text);
    assert_eq!(found.len(), 1, "{text}");
    // The child's label, and (through what it calls) position-based IDs under the tree's
    // module paths.
    for want in [
        "\"wall\"",
        "\"sim::physics::push::tail@",
        "\"sim::physics::clamp::if@",
    ] {
        assert!(found[0].contains(want), "{want} in {}", found[0]);
    }
    assert!(found[0].contains("names[\"x\",\"y\"]"), "{}", found[0]);
    assert!(text.contains("if __pylic_iter.skips() {"), "{text}");
    assert_eq!(text.matches("::pylic::instrument::untraced()").count(), 1);
    // Still one file, the child inlined, the IDs it had before.
    assert!(text.contains("mod physics {") && !text.contains("mod physics;"));
    assert!(syn::parse_file(&text).is_ok());
}

#[test]
fn a_trait_impl_that_may_not_end_keeps_every_loop_of_the_tree_traced() {
    let dir = scratch("no_skip");
    let looping = format!(
        "{PHYSICS}pub struct W;\nimpl Iterator for W {{\n    type Item = u8;\n    fn next(&mut self) -> Option<u8> {{\n        let mut n = 3u8;\n        while n > 1 {{ n -= 1; }}\n        Some(n)\n    }}\n}}\n"
    );
    write(&dir.join("src/sim.rs"), ROOT);
    write(&dir.join("src/sim/physics.rs"), &looping);
    let text = build(&dir);
    assert!(summaries(&text).is_empty(), "{text}");
    assert!(!text.contains("__pylic_iter.skips()"), "{text}");
    assert!(text.contains("::pylic::iteration!"), "{text}");
    // The same impl without its `while`: the loop skips again.
    write(
        &dir.join("src/sim/physics.rs"),
        &looping.replace("while n > 1 { n -= 1; }", "n -= 1;"),
    );
    let text = build(&dir);
    assert_eq!(summaries(&text).len(), 1, "{text}");
}
