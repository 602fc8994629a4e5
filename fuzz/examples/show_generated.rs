//! Prints the Rust source that `transpile_generated` builds from a fuzzer input, to read a
//! crash: `cargo run --example show_generated -- artifacts/transpile_generated/crash-...`
//! (a plain build, no fuzzer needed).

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: show_generated <fuzzer input file>");
        std::process::exit(2);
    };
    let data = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    print!("{}", pylic_fuzz::generate::file(&data));
}
