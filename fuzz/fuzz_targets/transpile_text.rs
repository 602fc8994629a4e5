//! The transpiler on arbitrary source text: no panic; output of parseable input re-parses.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        pylic_fuzz::check_transpile(text);
    }
});
