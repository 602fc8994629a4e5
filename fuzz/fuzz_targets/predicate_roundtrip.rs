//! The predicate parser on arbitrary text: no panic; what parses prints to text that parses
//! again to the same predicate.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        pylic_fuzz::check_predicate(text);
    }
});
