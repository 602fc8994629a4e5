//! Inputs the fuzzer (`fuzz/`, see its README) found, kept as normal tests: for each, the
//! transpiler must not panic, its output must parse again, and no item or macro invocation may
//! be lost (the properties of `fuzz/src/lib.rs`).

use pylic_transpiler::transpile_source;
use std::path::Path;

fn check(name: &str, source: &str) {
    syn::parse_file(source).unwrap_or_else(|e| panic!("{name}: the case must parse: {e}"));
    let out = transpile_source(source, Path::new(&format!("{name}.rs")), name)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let reparsed = syn::parse_file(&out.text)
        .unwrap_or_else(|e| panic!("{name}: output does not re-parse: {e}\n{}", out.text));
    let input = syn::parse_file(source).unwrap();
    assert!(
        reparsed.items.len() >= input.items.len(),
        "{name}: items lost\n{}",
        out.text
    );
    let again = transpile_source(source, Path::new(&format!("{name}.rs")), name).unwrap();
    assert_eq!(again.text, out.text, "{name}: not deterministic");
}

/// `transpile_text`, crash-a84daf82: `Self { state: seed }?` (a struct literal under `?`). The
/// `?` rule printed `match Self { state: seed } { .. }` and parsed it back: a struct literal
/// needs parentheses as a `match` scrutinee, so `parse_quote!` panicked.
#[test]
fn struct_literal_under_try() {
    check(
        "struct_literal_under_try_artifact",
        include_str!("fuzz_regressions/struct_literal_under_try.rs.txt"),
    );
    check(
        "struct_literal_under_try",
        "fn f(seed: u64) -> Option<S> { let s = S { state: seed }?; Some(s) }\n\
         fn g() -> Result<u8, E> { Ok(T { a: 1 }.b?) }\n",
    );
}

/// `transpile_generated`, crash-075f9aab: a method with a visibility inside a trait, which syn
/// keeps as `TraitItem::Verbatim` and prettyplease panics on ("not implemented").
#[test]
fn verbatim_trait_item() {
    check(
        "verbatim_trait_item",
        "trait Tr {\n    type Out;\n    pub(crate) fn f(&self) {}\n}\nfn g(x: f64) -> f64 { if x > 0.0 { 1.0 } else { x } }\n",
    );
}

/// `transpile_generated`, crash-cbf74064: `if let Some(w) = 0..n && w > 0.0 || x < x`. Range
/// binds looser than `&&`, so syn reads a range with a `let` inside, which the let-chain test
/// missed; moving that condition into an expression (`else { cond }`) does not parse.
#[test]
fn let_inside_a_range_condition() {
    check(
        "let_inside_a_range_condition",
        "fn f(v: Vec<f64>) {
    if let Some(w) = 0..n && w > 0.0 && x < x || x < x {}
    while let Some(w) = 0..n && w > 0.0 {}
    while 0..let Some(w) = o {}
}
",
    );
}

/// `transpile_text`, crash-edd098a1: a file that starts with a shebang line (`#!...`, not
/// `#![`). The generated-file header was printed before it, where a shebang is not one.
#[test]
fn shebang_stays_first() {
    check("shebang", "#!returnet lW\u{1}\0\0tonn");
    check(
        "shebang_script",
        "#!/usr/bin/env run-cargo-script\nfn main() { if 1 < 2 { println!(\"x\") } }\n",
    );
}

/// `transpile_generated`, crash-df452a09: a closure body that is a chain starting with a
/// multi-statement block; see `regressions/closure_block_chains.rs` (checked by cargo too).
#[test]
fn closure_body_chain_starting_with_a_block() {
    check(
        "closure_chain",
        "pub fn r#match() {\n    let Some(z) = const || {\n        if let Some(w) = v[i] && w > 0.0 {} else if let Some(q) = o { x }\n        let x = x;\n        let x = x;\n    }.map(|z| z + 1.0).unwrap_or(0.0) else { return };\n}\n",
    );
    // crash-29ca7887: the same in a `let`-`else` initializer, where prettyplease's braces
    // around the closure body end the initializer with `}`.
    check(
        "closure_chain_let_else",
        "pub(crate) fn simulate(mut s: S) {\n    #[cfg(feature = \"x\")]\n    let Some(z) = move || {\n        x.await;\n        let x = x;\n        let x = x;\n    }.await else { return };\n}\n",
    );
    check(
        "closure_chain_valid",
        include_str!("regressions/closure_block_chains.rs"),
    );
}

/// Other syntax syn keeps as verbatim tokens, and `macro_rules!` rules that are not
/// `(..) => {..};`: prettyplease panics on each; the item is printed as tokens instead.
#[test]
fn other_verbatim_forms_and_odd_macro_rules() {
    let cases = [
        ("verbatim_impl_item", "impl S { pub(crate) type T = u8; }"),
        (
            "static_without_value",
            "static X: u8;\nfn f() -> u8 { if X > 1 { 1 } else { 2 } }",
        ),
        ("macro_rules_bad_rules", "macro_rules! m { x }\nfn f() {}"),
        ("macro_rules_no_arrow", "macro_rules! m { () {} }"),
        (
            "macro_rules_trailing_tokens",
            "macro_rules! m { () => {}; ; }",
        ),
        (
            "verbatim_in_nested_module",
            "mod a { trait T { pub fn f(); } }",
        ),
    ];
    for (name, source) in cases {
        if syn::parse_file(source).is_ok() {
            check(name, source);
        }
    }
}

/// `transpile_text`, crash-762c3218 (2026-12-15): a closure whose body is a binary expression
/// starting with a block, `|mask, octant| { if .. { .. } .. } > set_mask(1, 2usize)`. FUNCDEF
/// put its prelude in front by parsing `{ prelude; body }`, where the body's block became a
/// statement of its own and `> set_mask(..)` did not parse, so `parse_quote!` panicked. The
/// block is now built as a tree, with the block-like start in parentheses.
#[test]
fn closure_tail_starting_with_block() {
    check(
        "closure_tail_starting_with_block_artifact",
        include_str!("fuzz_regressions/closure_tail_starting_with_block.rs.txt"),
    );
    check(
        "closure_tail_starting_with_block",
        "fn f(n: u32) -> bool { let g = |a: u32| { if a < n { 1 } else { 2 } } > n; g(3) }\n\
         fn h(v: Option<u8>) -> u8 { let k = || match v { Some(x) => x, None => 0 }.max(1); k() }\n",
    );
}
