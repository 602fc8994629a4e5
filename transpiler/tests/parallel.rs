//! Whole crates are transpiled file by file in parallel (rayon): the copy, the report and the
//! errors must be the same on any number of threads (invariant 4), and the first error must name
//! the first failing file in walk order, with line and column (invariant 5).

use pylic_transpiler::Transpiler;
use std::path::{Path, PathBuf};

/// A scratch crate under the target directory, removed and recreated per test.
fn scratch(name: &str, files: &[(String, String)]) -> PathBuf {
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

fn on_threads<R: Send>(n: usize, f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .unwrap()
        .install(f)
}

/// A crate of many modules, each with a labelled `if`, a loop and returns.
fn many_modules(broken: &[usize]) -> Vec<(String, String)> {
    let n = 24;
    let mut lib = String::new();
    let mut files = vec![("Cargo.toml".to_string(), MANIFEST.to_string())];
    for i in 0..n {
        lib.push_str(&format!("pub mod m{i:02};\n"));
        let body = if broken.contains(&i) {
            format!("pub fn f{i}(x: f64) -> f64 {{\n    let y = (x + {i}.0;\n    y\n}}\n")
        } else {
            format!(
                "pub fn f{i}(v: &[f64]) -> f64 {{\n    let mut s = 0.0;\n    for x in v {{\n        if *x > {i}.0 {{ // ID: big_{i}\n            s += x;\n        }}\n    }}\n    if s < 0.0 {{\n        return 0.0;\n    }}\n    s\n}}\n"
            )
        };
        files.push((format!("src/m{i:02}.rs"), body));
    }
    files.push(("src/lib.rs".to_string(), lib));
    files.push(("README.md".to_string(), "demo\n".to_string()));
    files
}

fn read_tree(root: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out: Vec<(PathBuf, Vec<u8>)> = walkdir::WalkDir::new(root)
        .sort_by_file_name()
        .into_iter()
        .flatten()
        .filter(|e| e.file_type().is_file())
        .map(|e| {
            let rel = e.path().strip_prefix(root).unwrap().to_path_buf();
            (rel, std::fs::read(e.path()).unwrap())
        })
        .collect();
    out.sort();
    out
}

#[test]
fn the_copy_and_report_do_not_depend_on_the_thread_count() {
    let input = scratch("parallel-good", &many_modules(&[]));
    let mut copies = Vec::new();
    for threads in [1, 2, 4, 2] {
        let output = input.with_file_name(format!("parallel-good-out-{threads}"));
        let _ = std::fs::remove_dir_all(&output);
        let report = on_threads(threads, || Transpiler::new(&input, &output).run()).unwrap();
        assert_eq!(report.rust_files, 25);
        let sites: Vec<String> = report
            .sites
            .iter()
            .map(|(file, s)| format!("{}:{:?}", file.display(), s))
            .collect();
        copies.push((read_tree(&output), sites, report.lines, report.changed));
    }
    for c in &copies[1..] {
        assert!(c == &copies[0], "output differs between thread counts");
    }
}

#[test]
fn the_first_error_names_the_first_failing_file_on_any_thread_count() {
    let input = scratch("parallel-bad", &many_modules(&[5, 17, 20]));
    let mut messages = Vec::new();
    for threads in [1, 2, 4, 2, 1] {
        let output = input.with_file_name(format!("parallel-bad-out-{threads}"));
        let _ = std::fs::remove_dir_all(&output);
        let err = on_threads(threads, || Transpiler::new(&input, &output).run()).unwrap_err();
        assert!(!output.exists(), "nothing is written on error");
        let all: Vec<String> = err.iter().map(|e| e.to_string()).collect();
        assert_eq!(all.len(), 3, "{all:?}");
        assert!(all[0].contains("m05.rs:4:1:"), "{}", all[0]);
        assert!(all[1].contains("m17.rs:4:1:"), "{}", all[1]);
        assert!(all[2].contains("m20.rs:4:1:"), "{}", all[2]);
        messages.push(err.to_string());
    }
    for m in &messages[1..] {
        assert_eq!(m, &messages[0]);
    }
}
