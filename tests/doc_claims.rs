//! Every figure the README and BENCHMARKS.md tie to a result file (an HTML comment after it;
//! `src/sweep/claims.rs`) is what that file holds: a count typed by hand, or a file re-run
//! without the docs updated, fails here. `cargo run --release --bin sweep -- claims --fix
//! README.md BENCHMARKS.md` rewrites them from the files.

use pylic_cases::sweep::claims::check;
use std::path::Path;

#[test]
fn the_docs_state_what_their_result_files_hold() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut failures = Vec::new();
    for (doc, at_least) in [("README.md", 30), ("BENCHMARKS.md", 1)] {
        let text = std::fs::read_to_string(root.join(doc)).unwrap();
        let report = check(&text, root).unwrap_or_else(|e| panic!("{doc}:{e}"));
        assert!(
            report.claims >= at_least,
            "{doc} ties only {} figures to result files (the glance table alone has more)",
            report.claims
        );
        failures.extend(report.wrong.iter().map(|m| format!("{doc}:{m}")));
    }
    assert!(
        failures.is_empty(),
        "figures that are not what their files hold (fix with `sweep claims --fix`):\n{}",
        failures.join("\n")
    );
}
