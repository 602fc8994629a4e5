//! The transpiler on syntactically valid Rust generated from the fuzzer's bytes (so the fuzzer
//! gets past the parser): no panic, output re-parses, nothing dropped, deterministic.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let source = pylic_fuzz::generate::file(data);
    pylic_fuzz::check_transpile(&source);
});
