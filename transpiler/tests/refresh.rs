//! A self-refreshing copy (`Transpiler::refresh_on_build`) in a workspace of its own: after an
//! edit of a labelled condition in the source, one `cargo run` compiles the freshly
//! instrumented copy and the trace shows the new behaviour; a source error fails the build with
//! file:line:column; and without its source the copy builds as it is.
//!
//! Cargo runs `--offline` in the target directory `tests/compiles.rs` uses (the runtime's
//! dependencies are built there once, in the dev profile), from the workspace's `Cargo.lock`.

use pylic_transpiler::{Dependency, Transpiler};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn scratch() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("refresh")
}

const SOURCE: &str = r#"//! A one-branch simulator.

/// True when `x` is below the threshold.
pub fn below(x: f64) -> bool {
    // ID: threshold
    if x < 1.0 { true } else { false }
}
"#;

const APP: &str = r#"fn main() {
    let (below, trace) = pylic::trace::<f64, _>(|| tiny::below(2.0));
    let node = trace.with_id("threshold").next().expect("the labelled if is on the trace");
    println!("below {below} robustness {}", node.robustness().expect("an IfNode"));
}
"#;

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

/// `cargo run -p app` in the scratch workspace.
fn run(ws: &Path) -> Output {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    Command::new(cargo)
        .args(["run", "--quiet", "--offline", "-p", "app"])
        .current_dir(ws)
        .env(
            "CARGO_TARGET_DIR",
            Path::new(env!("CARGO_TARGET_TMPDIR"))
                .join("compiles")
                .join("target"),
        )
        .env_remove("RUSTFLAGS")
        .env_remove("OUT_DIR")
        .output()
        .unwrap()
}

fn stdout_of(out: &Output) -> String {
    assert!(
        out.status.success(),
        "cargo run failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).trim().to_string()
}

#[test]
fn an_edit_of_the_source_is_compiled_by_the_next_build() {
    let ws = scratch();
    let _ = std::fs::remove_dir_all(&ws);
    write(
        &ws.join("Cargo.toml"),
        "[workspace]\nresolver = \"3\"\nmembers = [\"generated/tiny\", \"app\"]\nexclude = [\"sims\"]\n",
    );
    std::fs::copy(workspace().join("Cargo.lock"), ws.join("Cargo.lock")).unwrap();
    write(
        &ws.join("sims/tiny/Cargo.toml"),
        "[package]\nname = \"tiny\"\nversion = \"0.1.0\"\nedition = \"2024\"\n",
    );
    let lib = ws.join("sims/tiny/src/lib.rs");
    write(&lib, SOURCE);
    write(
        &ws.join("app/Cargo.toml"),
        &format!(
            "[package]\nname = \"app\"\nversion = \"0.1.0\"\nedition = \"2024\"\n\n[dependencies]\ntiny = {{ package = \"tiny-traced\", path = \"../generated/tiny\" }}\npylic = {{ path = \"{}\" }}\n",
            workspace().join("runtime").display()
        ),
    );
    write(&ws.join("app/src/main.rs"), APP);
    Transpiler::new(ws.join("sims/tiny"), ws.join("generated/tiny"))
        .runtime_path(workspace().join("runtime"))
        .refresh_on_build(Dependency::Path(workspace().join("transpiler")))
        .run()
        .unwrap();
    let copy = ws.join("generated/tiny/src/lib.rs");

    assert_eq!(stdout_of(&run(&ws)), "below false robustness -1");

    // The labelled condition changes; one build later the trace shows it.
    write(&lib, &SOURCE.replace("x < 1.0", "x < 3.0"));
    assert_eq!(stdout_of(&run(&ws)), "below true robustness 1");
    let copied = std::fs::read_to_string(&copy).unwrap();
    assert!(copied.contains("3.0"), "{copied}");

    // A source error fails the build, naming the file, line and column.
    write(&lib, &SOURCE.replace("x < 1.0 {", "x < 1.0 {{"));
    let out = run(&ws);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stderr}");
    assert!(stderr.contains("sims/tiny/src/lib.rs:"), "{stderr}");
    assert!(
        stderr.contains("pylic-transpiler") || stderr.contains("error"),
        "{stderr}"
    );

    // Without its source the copy builds as it is (a packaged or moved copy).
    write(&lib, &SOURCE.replace("x < 1.0", "x < 3.0"));
    std::fs::rename(ws.join("sims"), ws.join("moved")).unwrap();
    assert_eq!(stdout_of(&run(&ws)), "below true robustness 1");
    assert_eq!(std::fs::read_to_string(&copy).unwrap(), copied);
}
