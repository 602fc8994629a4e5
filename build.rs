//! Instruments the differential-test samples of `tests/samples` into `OUT_DIR`.
//!
//! The simulators are not instrumented here: each `generated/<case>` re-instruments
//! `sims/<case>` from its own build script (`pylic_transpiler::refresh`), which cargo runs
//! before it compiles that crate. This build script runs only after this package's
//! dependencies, `generated/<case>` among them, were compiled: a copy written here would be
//! compiled stale on the first build after an edit.

use std::path::Path;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));

    let out = Path::new(&std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR")).join("samples");
    std::fs::create_dir_all(&out).expect("create OUT_DIR/samples");
    let samples = root.join("tests").join("samples");
    let mut entries: Vec<_> = std::fs::read_dir(&samples)
        .expect("tests/samples exists")
        .map(|e| e.expect("readable tests/samples").path())
        .filter(|p| p.extension().is_some_and(|x| x == "rs"))
        .collect();
    entries.sort();
    for path in entries {
        let source = std::fs::read_to_string(&path).expect("readable sample");
        let rel = path.strip_prefix(root).unwrap_or(&path);
        let module = path.file_stem().unwrap().to_string_lossy().into_owned();
        let output = pylic_transpiler::transpile_source(&source, rel, &module)
            .unwrap_or_else(|e| panic!("transpiling {} failed:\n{e}", rel.display()));
        std::fs::write(out.join(path.file_name().unwrap()), output.text).expect("write sample");
    }
    println!("cargo::rerun-if-changed=tests/samples");
}
