//! The properties the fuzz targets check, shared with the regression tests: a crashing input
//! found by a target is kept as a normal `cargo test` test (in `transpiler/tests/` and
//! `runtime/tests/`) that calls the same public API.
//!
//! Targets (see `README.md` for how to run them on a stable toolchain):
//! - `transpile_text`: arbitrary source text;
//! - `transpile_generated`: syntactically valid Rust from [`generate::file`];
//! - `predicate_roundtrip`: the predicate parser on arbitrary text.

pub mod generate;

use std::collections::BTreeMap;
use std::path::Path;
use syn::visit::Visit;

/// Invariant 3 on one source text. Panics (the fuzzer's crash) when:
/// - the transpiler panics;
/// - syn parses the text but the transpiler rejects it (unless it has `// ID:` labels, whose
///   mistakes are errors by design), or the transpiler accepts what syn rejects;
/// - the output does not parse again;
/// - an item, a macro invocation or a `fn` of the input is missing from the output;
/// - a second run gives other output (invariant 4).
pub fn check_transpile(source: &str) {
    let parsed = syn::parse_file(source);
    let out = pylic_transpiler::transpile_source(source, Path::new("fuzz.rs"), "fuzz");
    let out = match (parsed, out) {
        (Ok(_), Err(e)) => {
            assert!(
                source.contains("ID:"),
                "syn parses the input but the transpiler rejects it: {e}"
            );
            return;
        }
        (Err(_), Ok(_)) => panic!("the transpiler accepts input that syn rejects"),
        (Err(_), Err(_)) => return,
        (Ok(file), Ok(out)) => (file, out),
    };
    let (input, out) = out;
    let output = match syn::parse_file(&out.text) {
        Ok(f) => f,
        Err(e) => panic!(
            "output does not re-parse at {:?}: {e}\n{}",
            e.span().start(),
            out.text
        ),
    };
    let (before, after) = (Census::of(&input), Census::of(&output));
    for (what, n) in &before.0 {
        let m = after.0.get(what).copied().unwrap_or(0);
        assert!(m >= *n, "{what}: {n} in the input, {m} in the output");
    }
    let again = pylic_transpiler::transpile_source(source, Path::new("fuzz.rs"), "fuzz")
        .expect("a second run fails");
    assert_eq!(again.text, out.text, "a second run gives other output");
}

/// How many of each named item, and of each macro, a file has (conditions are duplicated by
/// IFTHEN, so the output may have more, never fewer).
struct Census(BTreeMap<String, usize>);

impl Census {
    fn of(f: &syn::File) -> Census {
        let mut c = Census(BTreeMap::new());
        c.visit_file(f);
        c
    }

    fn add(&mut self, key: String) {
        *self.0.entry(key).or_insert(0) += 1;
    }
}

impl<'ast> Visit<'ast> for Census {
    fn visit_item(&mut self, i: &'ast syn::Item) {
        let name = match i {
            syn::Item::Fn(f) => format!("fn {}", f.sig.ident),
            syn::Item::Struct(s) => format!("struct {}", s.ident),
            syn::Item::Enum(e) => format!("enum {}", e.ident),
            syn::Item::Mod(m) => format!("mod {}", m.ident),
            syn::Item::Trait(t) => format!("trait {}", t.ident),
            syn::Item::Const(c) => format!("const {}", c.ident),
            syn::Item::Static(s) => format!("static {}", s.ident),
            syn::Item::Impl(_) => "impl".to_string(),
            syn::Item::Use(_) => "use".to_string(),
            _ => "other item".to_string(),
        };
        self.add(name);
        syn::visit::visit_item(self, i);
    }

    fn visit_impl_item_fn(&mut self, f: &'ast syn::ImplItemFn) {
        self.add(format!("method {}", f.sig.ident));
        syn::visit::visit_impl_item_fn(self, f);
    }

    fn visit_trait_item_fn(&mut self, f: &'ast syn::TraitItemFn) {
        self.add(format!("trait fn {}", f.sig.ident));
        syn::visit::visit_trait_item_fn(self, f);
    }

    fn visit_macro(&mut self, m: &'ast syn::Macro) {
        let path: Vec<String> = m
            .path
            .segments
            .iter()
            .map(|s| s.ident.to_string())
            .collect();
        self.add(format!("macro {}!", path.join("::")));
    }
}

/// The predicate parser on one text. Panics (the fuzzer's crash) when parsing panics, or when
/// a predicate that parsed prints to text that does not parse, or parses to another predicate,
/// or prints differently the second time.
pub fn check_predicate(text: &str) {
    let functions = pylic::predicate::Functions::<f64>::new();
    let Ok(p) = pylic::predicate::parse::<f64>(text, &functions) else {
        return;
    };
    let printed = p.to_string();
    let q = match pylic::predicate::parse::<f64>(&printed, &functions) {
        Ok(q) => q,
        Err(e) => panic!("{text:?} printed as {printed:?}, which does not parse: {e}"),
    };
    let reprinted = q.to_string();
    assert_eq!(
        printed, reprinted,
        "printing is not a fixed point for {text:?}"
    );
    // NaN constants compare unequal to themselves; the printed forms are compared above.
    if !printed.contains("nan") {
        assert!(
            p == q,
            "{text:?} printed as {printed:?}, which parses to another predicate"
        );
    }
}
