//! Instruments the simulators with the Pylic transpiler, as the design asks: `sims/<case>` is
//! transpiled into `generated/<case>` (checked in, reviewed as a diff; CI fails when it is
//! stale), and the differential-test samples of `tests/samples` into `OUT_DIR`.

use std::path::Path;

const CASES: [&str; 3] = ["marble_maze", "marble_run", "password_locomotion"];

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for case in CASES {
        let input = root.join("sims").join(case);
        let output = root.join("generated").join(case);
        if let Err(e) = pylic_transpiler::Transpiler::new(&input, &output)
            .runtime_path(root.join("runtime"))
            .run()
        {
            panic!("transpiling sims/{case} failed:\n{e}");
        }
        println!("cargo::rerun-if-changed=sims/{case}");
    }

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
