//! FORLOOP: `for pat in obj { body }` records `ForIterStartNode` at the top of every iteration
//! and `ForIterEndNode` when it ends, by a guard whose drop records the end, so the end is
//! recorded however the body is left (`continue`, `break`, `return`, `?`).
//!
//! The outermost `for` loops of a function body are *versioned*: the loop is emitted twice,
//! as it is in the source and instrumented, and the flag that FUNCDEF reads once at function
//! entry picks one, so that with no tape active the hot loop runs the original code, without
//! guards or duplicated conditions:
//!
//! ```text
//! for i in 0..n {                      if !__pylic_tracing {
//!     body                                 for i in 0..n {
//! }                                            body                      // as in the source
//!                                          }
//!                              =>      } else {
//!                                          for i in 0..n {
//!                                              let __pylic_iter = ::pylic::iteration!(__pylic_tracing; "id"; i);
//!                                              body'                     // instrumented
//!                                          }
//!                                      }
//! ```
//!
//! The first copy is cloned from the parsed source before the loop or anything in it is
//! rewritten, and the rules never visit it, so `// ID:` labels attach to the instrumented copy
//! only. Loops nested in a versioned loop are not versioned again (in the instrumented copy
//! the flag is true, in the original copy nothing is instrumented); a loop nested in a loop
//! that is not versioned may be. A closure or async block has its own flag (read at its entry),
//! so the outermost loops of its body are versioned on that flag. Attributes of the loop go on
//! the generated `if`, so a `#[cfg]` removes both copies. The enclosing function gets
//! `#[allow(clippy::collapsible_if, clippy::collapsible_else_if)]`: the original copy has lost
//! the source's comments, which keep clippy from suggesting to collapse `if`s they separate.
//!
//! A loop is not versioned, and runs instrumented as before whatever the flag (counted as
//! `unversioned_loops` in the pass-through report), when duplicating it could change meaning
//! or fail to compile: when it contains, at any depth, an item (`fn`, `impl`, `static`,
//! `struct`, `use`, `macro_rules!`, ...: two copies of an impl conflict, a static would be
//! split in two), a macro invocation in statement position other than a few std macros that
//! expand to expressions ([`ALLOWED_MACROS`]; others may expand to items), or a closure or
//! async block (created with no tape active, it could be called later under one, and would
//! then record nothing).
//!
//! # Skipped iterations
//!
//! When the whole crate was read first (the crate transpiler and [`crate::transpile_sources`]
//! do that), a loop whose body may be emitted twice, and whose body the crate index can
//! summarise ([`crate::reach`]: every ID a record made inside may have, every name it may
//! bind, and nothing inside that could run without end or call a value), also keeps the
//! body as the source has it, inside the instrumented loop:
//!
//! ```text
//! {
//!     let __pylic_loop = ::pylic::for_loop!(__pylic_tracing; "id"; i; skip ids [..] names [..]);
//!     for i in 0..n {
//!         let __pylic_iter = ::pylic::iteration!(__pylic_tracing; "id"; i; loop __pylic_loop);
//!         if __pylic_iter.skips() {
//!             let __pylic_untraced = ::pylic::instrument::untraced();
//!             body                               // as in the source
//!         } else {
//!             body'                              // instrumented
//!         }
//!     }
//! }
//! ```
//!
//! The runtime says `skips()` when the tape's record filter would keep nothing made inside
//! this iteration (no test can match an ID inside, or a test's `variable <op> constant`
//! conjunct on a variable nothing inside binds fails for this iteration's value). The
//! `__pylic_loop` made before the loop asks the tape once per run of the loop, judges the
//! guards on enclosing iterations' variables then, and judges each iteration's own variables
//! inline, counting the records of the iterations it skips on the run's count itself; the
//! block keeps it to the loop, also where the loop is an expression (the loop's attributes go
//! on the block). The body
//! then runs untraced, so functions it calls take their untraced paths too: the records it
//! would have made and dropped are not made at all, and do not count against the step limit.
//! Without a filter, or when the filter may keep something inside, the instrumented body runs.
//!
//! The loop variables (every name the pattern binds, plus label captures) are captured once, at
//! the start, and shared by both records and by every record inside the iteration (the
//! runtime's loop scopes), so a body that moves a loop variable still compiles.

use super::Rewriter;
use super::prog_state;
use crate::error::Position;
use crate::labels::Kind;
use crate::reach::{BodySummary, Uses};
use syn::visit::{self, Visit};
use syn::{Block, Expr, ExprForLoop, LitStr, Stmt};

/// Macros that may stand in statement position in a versioned loop: std macros that expand to
/// an expression, never to an item. Matched on the last path segment, for a path of one
/// segment or one starting with `std`, `core` or `alloc`.
pub(crate) const ALLOWED_MACROS: &[&str] = &[
    "println",
    "eprintln",
    "print",
    "eprint",
    "assert",
    "assert_eq",
    "assert_ne",
    "debug_assert",
    "debug_assert_eq",
    "debug_assert_ne",
    "panic",
    "unreachable",
    "todo",
    "write",
    "writeln",
    "dbg",
];

fn allowed_macro(path: &syn::Path) -> bool {
    let segments = &path.segments;
    let std_path = match segments.len() {
        1 => path.leading_colon.is_none(),
        _ => ["std", "core", "alloc"]
            .iter()
            .any(|root| segments[0].ident == root),
    };
    std_path
        && segments
            .last()
            .is_some_and(|s| s.arguments.is_none() && ALLOWED_MACROS.iter().any(|m| s.ident == m))
}

/// Finds what makes a loop unsafe to duplicate (see the module docs).
struct Duplicable(bool);

impl<'ast> Visit<'ast> for Duplicable {
    fn visit_item(&mut self, _: &'ast syn::Item) {
        self.0 = false;
    }
    fn visit_stmt_macro(&mut self, m: &'ast syn::StmtMacro) {
        if !allowed_macro(&m.mac.path) {
            self.0 = false;
        }
    }
    fn visit_expr_closure(&mut self, _: &'ast syn::ExprClosure) {
        self.0 = false;
    }
    fn visit_expr_async(&mut self, _: &'ast syn::ExprAsync) {
        self.0 = false;
    }
    fn visit_expr(&mut self, e: &'ast Expr) {
        if self.0 {
            visit::visit_expr(self, e);
        }
    }
}

/// True when `f` (its iterated expression and its body) may be emitted twice.
fn duplicable(f: &ExprForLoop) -> bool {
    let mut d = Duplicable(true);
    d.visit_expr_for_loop(f);
    d.0
}

/// `{ e }`, with `e` as the block's tail.
fn block_of(e: Expr) -> Block {
    Block {
        brace_token: Default::default(),
        stmts: vec![Stmt::Expr(e, None)],
    }
}

impl Rewriter<'_> {
    /// Whether the loop about to be rewritten is versioned: inside a function, not inside a
    /// versioned loop of that function, and [`duplicable`]. When it is, returns the copy to
    /// keep as it is (taken before anything in the loop is rewritten) and marks the function
    /// as being inside a versioned loop until [`Rewriter::end_versioned`].
    pub(super) fn begin_versioned(&mut self, f: &ExprForLoop) -> Option<ExprForLoop> {
        let ctx = self.current()?;
        if ctx.versioned.get() > 0 {
            return None;
        }
        if !duplicable(f) {
            self.pass(|p| p.unversioned_loops += 1);
            return None;
        }
        ctx.versioned.set(ctx.versioned.get() + 1);
        self.versioned_loops += 1;
        Some(f.clone())
    }

    /// Ends a loop that [`Rewriter::begin_versioned`] versioned: `if !flag { original } else
    /// { instrumented }`, with the loop's attributes on the `if`.
    pub(super) fn end_versioned(&mut self, mut original: ExprForLoop, e: &mut Expr) {
        let flag = self.flag();
        if let Some(ctx) = self.current() {
            ctx.versioned.set(ctx.versioned.get() - 1);
        }
        let attrs = super::attrs::take(e);
        original.attrs.clear();
        let instrumented = std::mem::replace(e, Expr::PLACEHOLDER);
        *e = Expr::If(syn::ExprIf {
            attrs,
            if_token: Default::default(),
            cond: Box::new(Expr::Unary(syn::ExprUnary {
                attrs: Vec::new(),
                op: syn::UnOp::Not(Default::default()),
                expr: Box::new(flag),
            })),
            then_branch: block_of(Expr::ForLoop(original)),
            else_branch: Some((
                Default::default(),
                Box::new(Expr::Block(syn::ExprBlock {
                    attrs: Vec::new(),
                    label: None,
                    block: block_of(instrumented),
                })),
            )),
        });
    }

    /// Whether the loop about to be rewritten may skip iterations (see the module docs): the
    /// crate was read first, the loop is in a function and its body may be emitted twice. When
    /// it may, returns the body to keep as it is, taken before anything in it is rewritten.
    pub(super) fn begin_skippable(&mut self, f: &ExprForLoop) -> Option<Skippable> {
        self.index?;
        self.current()?;
        if !matches!(self.mode, super::Mode::Rewrite(_)) {
            return None;
        }
        let mut d = Duplicable(true);
        d.visit_block(&f.body);
        if !d.0 {
            return None;
        }
        Some(Skippable {
            uses: Uses::of(quote::ToTokens::to_token_stream(&f.body)),
            body: f.body.clone(),
        })
    }

    /// The original body and the summary of what its records may be, once the body was
    /// rewritten (its sites are `self.sites[first_site..]`); `None` when the crate index finds
    /// that the body may not run untraced.
    pub(super) fn end_skippable(
        &mut self,
        s: Skippable,
        first_site: usize,
    ) -> Option<(Block, BodySummary)> {
        let summary = self.index?.summary(&s.uses, &self.sites[first_site..])?;
        self.skippable_loops += 1;
        Some((s.body, summary))
    }

    /// Instruments loop `f`; for a loop that may skip iterations, returns the statement that
    /// makes its `::pylic::instrument::Loop` before it ([`wrap_in_loop`] puts both in a block).
    pub(super) fn rule_for(
        &mut self,
        f: &mut ExprForLoop,
        skip: Option<(Block, BodySummary)>,
    ) -> Option<Stmt> {
        let pos = Position::of(f.for_token.span);
        let vars = self.typed_only(prog_state::bindings(&f.pat));
        let (id, vars) = self.id_for(pos, Kind::For, &vars);
        let flag = self.flag();
        self.loops += 1;
        let Some((original, summary)) = skip else {
            f.body.stmts.insert(
                0,
                syn::parse_quote!(
                    let __pylic_iter = ::pylic::iteration!(#flag; #id; #(#vars),*);
                ),
            );
            return None;
        };
        let lit = |s: &String| LitStr::new(s, proc_macro2::Span::call_site());
        let ids = summary.ids.iter().map(lit);
        let names = summary.names.iter().map(lit);
        let plan: Stmt = syn::parse_quote!(
            let __pylic_loop = ::pylic::for_loop!(
                #flag; #id; #(#vars),*; skip ids [#(#ids),*] names [#(#names),*]
            );
        );
        let mut untraced: Vec<Stmt> = vec![syn::parse_quote!(
            let __pylic_untraced = ::pylic::instrument::untraced();
        )];
        untraced.extend(original.stmts);
        let instrumented = std::mem::take(&mut f.body.stmts);
        f.body.stmts = vec![
            syn::parse_quote!(
                let __pylic_iter = ::pylic::iteration!(#flag; #id; #(#vars),*; loop __pylic_loop);
            ),
            Stmt::Expr(
                Expr::If(syn::ExprIf {
                    attrs: Vec::new(),
                    if_token: Default::default(),
                    cond: Box::new(syn::parse_quote!(__pylic_iter.skips())),
                    then_branch: Block {
                        brace_token: Default::default(),
                        stmts: untraced,
                    },
                    else_branch: Some((
                        Default::default(),
                        Box::new(super::block_expr(instrumented)),
                    )),
                }),
                None,
            ),
        ];
        Some(plan)
    }
}

/// `{ plan; e }`: the loop `e` after the statement that makes its `Loop`, in a block of their
/// own (a loop may stand where an expression must, as a match arm or a `let`'s value). The
/// loop's attributes go on the block, so a `#[cfg]` removes both.
pub(super) fn wrap_in_loop(e: &mut Expr, plan: Stmt) {
    let attrs = super::attrs::take(e);
    let inner = std::mem::replace(e, Expr::PLACEHOLDER);
    *e = Expr::Block(syn::ExprBlock {
        attrs,
        label: None,
        block: Block {
            brace_token: Default::default(),
            stmts: vec![plan, Stmt::Expr(inner, None)],
        },
    });
}

/// A loop body kept as the source has it, for the iterations a record filter skips, and what
/// it may call (see [`crate::reach`]).
pub(super) struct Skippable {
    body: Block,
    uses: Uses,
}

#[cfg(test)]
mod tests {
    use crate::transpile_source;
    use std::path::Path;

    fn run(source: &str) -> crate::FileOutput {
        transpile_source(source, Path::new("t.rs"), "").unwrap()
    }

    /// Counts versioned loops: `if !__pylic_tracing { for .. } else { .. }` (conditions have
    /// the same head, with a condition as the first branch).
    struct Versioned(usize);

    impl<'ast> syn::visit::Visit<'ast> for Versioned {
        fn visit_expr_if(&mut self, i: &'ast syn::ExprIf) {
            let on_flag = matches!(&*i.cond, syn::Expr::Unary(u)
                if quote::quote!(#u).to_string() == "! __pylic_tracing");
            let loop_first = matches!(
                i.then_branch.stmts.first(),
                Some(syn::Stmt::Expr(syn::Expr::ForLoop(_), _))
            );
            if on_flag && loop_first {
                self.0 += 1;
            }
            syn::visit::visit_expr_if(self, i);
        }
    }

    /// How many versioned loops the output holds, how many loops are not versioned, and how
    /// many loop records the output holds.
    fn counts(source: &str) -> (usize, usize, usize) {
        let out = run(source);
        let file = syn::parse_file(&out.text).unwrap();
        let mut v = Versioned(0);
        syn::visit::Visit::visit_file(&mut v, &file);
        (
            v.0,
            out.passed_through.unversioned_loops,
            out.text.matches("::pylic::iteration!(").count(),
        )
    }

    #[test]
    fn outermost_loops_are_versioned_once() {
        let src = "fn f(v: &[Vec<f64>]) -> f64 { let mut s = 0.0; \
                   for r in v { for x in r { for _ in 0..2 { if *x < 0.0 { s += 1.0; } } } } \
                   for x in v { s += x.len() as f64; } s }";
        assert_eq!(counts(src), (2, 0, 4));
        let out = run(src);
        // The flag is read once, before the loops.
        assert_eq!(out.text.matches("::pylic::tracing()").count(), 1);
        // The original copy is the source's, uninstrumented.
        assert!(out.text.contains("if *x < 0.0 {"));
    }

    #[test]
    fn loops_that_cannot_be_duplicated_are_not_versioned() {
        // An item, a statement macro, a closure, an async block.
        for body in [
            "struct P; s += x;",
            "impl Drop for Q { fn drop(&mut self) {} } s += x;",
            "static N: u8 = 0; s += x;",
            "my_macro!(x); s += x;",
            "thread_local!(static T: u8 = 0); s += x;",
            "let g = |y: f64| y + x; s += g(1.0);",
            "let _fut = async { 1 }; s += x;",
            "if x > 0.0 { let _m = vec![0].iter().map(|k| k + 1).count(); } s += x;",
        ] {
            let src =
                format!("fn f(v: &[f64]) -> f64 {{ let mut s = 0.0; for &x in v {{ {body} }} s }}");
            assert_eq!(counts(&src), (0, 1, 1), "{body}");
        }
        // A closure in the iterated expression counts too.
        let src = "fn f(v: &[f64]) -> f64 { let mut s = 0.0; for x in v.iter().map(|x| x + 1.0) { s += x; } s }";
        assert_eq!(counts(src), (0, 1, 1));
    }

    #[test]
    fn std_macros_and_expression_macros_are_duplicable() {
        for body in [
            "println!(\"{x}\"); s += x;",
            "std::assert!(x > 0.0); s += x;",
            "::core::debug_assert_eq!(x, x); s += x;",
            "s += vec![x][0];",
            "let _ = format!(\"{x}\");",
        ] {
            let src =
                format!("fn f(v: &[f64]) -> f64 {{ let mut s = 0.0; for &x in v {{ {body} }} s }}");
            assert_eq!(counts(&src), (1, 0, 1), "{body}");
        }
        // A user macro that shares a std name is not trusted.
        let src = "fn f(v: &[f64]) { for x in v { my::println!(x); } }";
        assert_eq!(counts(src), (0, 1, 1));
    }

    #[test]
    fn a_loop_nested_in_an_unversioned_loop_may_be_versioned() {
        let src = "fn f(v: &[f64]) -> f64 { let mut s = 0.0; \
                   for &x in v { let g = |y: f64| y * x; for k in 0..3 { s += g(k as f64); } } s }";
        assert_eq!(counts(src), (1, 1, 2));
    }

    #[test]
    fn closures_version_their_loops_on_their_own_flag() {
        let src = "fn f(v: &[f64]) -> impl Fn(f64) -> f64 + '_ { \
                   move |lim| { let mut s = 0.0; for x in v { if *x < lim { s += x; } } s } }";
        let out = run(src);
        assert_eq!(counts(src), (1, 0, 1));
        // The closure reads its own flag, at its entry.
        let closure = out.text.find("move |lim|").unwrap();
        let flag = out
            .text
            .rfind("let __pylic_tracing = ::pylic::tracing();")
            .unwrap();
        assert!(flag > closure, "{}", out.text);
    }

    #[test]
    fn labels_attach_to_the_instrumented_copy() {
        let src = "fn f(v: &[f64]) -> usize { let mut n = 0;\n\
                   for x in v { // ID: each\n\
                   if *x < 0.0 { // ID: neg\n\
                   n += 1;\n}\n}\nn\n}\n";
        let out = run(src);
        let ids: Vec<_> = out.sites.iter().map(|s| s.id.as_str()).collect();
        assert!(ids.contains(&"each") && ids.contains(&"neg"), "{ids:?}");
        assert_eq!(out.text.matches("\"neg\"").count(), 1);
        assert_eq!(out.text.matches("\"each\"").count(), 1);
    }

    /// The crate of `files` (`(module, source)`), transpiled with its index: each file's text.
    fn crate_texts(files: &[(&str, &str)]) -> Vec<String> {
        let paths: Vec<std::path::PathBuf> = files
            .iter()
            .map(|(m, _)| std::path::PathBuf::from(format!("{m}.rs")))
            .collect();
        let input: Vec<(&Path, &str, &str)> = files
            .iter()
            .zip(&paths)
            .map(|((m, src), p)| (p.as_path(), *m, *src))
            .collect();
        crate::transpile_sources(&input)
            .unwrap()
            .into_iter()
            .map(|o| o.text)
            .collect()
    }

    /// The `skip ids [..] names [..]` summaries in `text`, in order, as written.
    fn summaries(text: &str) -> Vec<String> {
        let text = text.split_whitespace().collect::<Vec<_>>().join(" ");
        text.match_indices("skip ids")
            .map(|(at, _)| {
                let end = text[at..].find(')').unwrap();
                text[at..at + end]
                    .split_whitespace()
                    .collect::<Vec<_>>()
                    .join(" ")
            })
            .collect()
    }

    const PHYSICS: &str = "pub fn push(x: f64, k: usize) -> f64 {\n\
        if x < 0.0 { // ID: wall\n\
        return -x;\n}\n\
        helper(x) + k as f64\n}\n\
        fn helper(y: f64) -> f64 { if y > 9.0 { 9.0 } else { y } }\n\
        pub fn unused(z: f64) -> f64 { let mut n = z; while n > 1.0 { n -= 1.0; } n }\n";

    #[test]
    fn a_loop_body_gets_the_ids_and_names_of_what_it_calls_in_other_files() {
        let sim = "use crate::physics::push;\n\
            pub fn run(v: &[f64]) -> f64 { let mut s = 0.0;\n\
            for t in 0..v.len() {\n\
            for i in 0..3 { let d = v[t] - i as f64;\n\
            if d < s { // ID: hit\n\
            s = push(d, i); } }\n\
            }\n s }\n";
        let texts = crate_texts(&[("physics", PHYSICS), ("sim", sim)]);
        let found = summaries(&texts[1]);
        assert_eq!(found.len(), 2, "{}", texts[1]);
        // Inner loop: its own `if` (captures `d`, `s`), `push` and what `push` calls, never the
        // unreached `unused`; no name of the loop variables.
        let inner = &found[1];
        for want in [
            "\"hit\"",
            "\"wall\"",
            "\"physics::push::tail@",
            "\"physics::helper::if@",
        ] {
            assert!(inner.contains(want), "{want} in {inner}");
        }
        assert!(!inner.contains("unused"), "{inner}");
        assert!(
            inner.contains("names[\"d\", \"s\", \"x\", \"y\"]"),
            "{inner}"
        );
        // Outer loop: the inner loop's variable is bound inside it.
        assert!(found[0].contains("\"i\""), "{}", found[0]);
        assert!(!found[0].contains("\"t\""), "{}", found[0]);
        // The skipped body is the source's, paused.
        assert_eq!(
            texts[1].matches("::pylic::instrument::untraced()").count(),
            2
        );
        assert!(texts[1].contains("if __pylic_iter.skips() {"));
    }

    #[test]
    fn a_trait_impl_that_may_not_end_stops_every_loop_of_the_crate_from_skipping() {
        // Every body may reach a trait-impl function: one that may loop without end leaves no
        // loop of the crate a summary, and the first pass's text is final (no second pass).
        let sim = "pub fn run(v: &[f64]) -> f64 { let mut s = 0.0; \
            for &x in v { if x < 0.0 { s += 1.0; } } s }\n";
        let looping = "pub struct W;\n\
            impl Iterator for W { type Item = u8; fn next(&mut self) -> Option<u8> { \
            let mut n = 3u8; while n > 1 { n -= 1; } Some(n) } }\n";
        let alone = transpile_source(sim, Path::new("sim.rs"), "sim")
            .unwrap()
            .text;
        let ends = looping.replace("while n > 1 { n -= 1; }", "n -= 1;");
        let with_index = crate_texts(&[("w", &ends), ("sim", sim)]);
        assert_eq!(summaries(&with_index[1]).len(), 1, "{}", with_index[1]);
        let texts = crate_texts(&[("w", looping), ("sim", sim)]);
        assert!(summaries(&texts[1]).is_empty(), "{}", texts[1]);
        assert_eq!(texts[1], alone);
    }

    #[test]
    fn loops_that_may_not_end_or_call_values_never_skip() {
        for body in [
            // The body or a function it calls may loop without end.
            "let mut n = x; while n > 1.0 { n -= 1.0; } s += n;",
            "s += physics::unused(x);",
            // A call of a value the index cannot see into.
            "s += f(x);",
            "s += (g)(x);",
        ] {
            let sim = format!(
                "pub fn run(v: &[f64], f: fn(f64) -> f64, g: fn(f64) -> f64) -> f64 {{ \
                 let mut s = 0.0; for &x in v {{ if x < 0.0 {{ s += 1.0; }} {body} }} s }}"
            );
            let texts = crate_texts(&[("physics", PHYSICS), ("sim", &sim)]);
            assert!(summaries(&texts[1]).is_empty(), "{body}: {}", texts[1]);
        }
        // A file transpiled alone does not know its calls: no loop skips.
        let alone = run(
            "fn f(v: &[f64]) -> f64 { let mut s = 0.0; for &x in v { if x < s { s = x; } } s }",
        );
        assert!(summaries(&alone.text).is_empty());
        assert_eq!(alone.skippable_loops, 0);
    }

    #[test]
    fn trait_impls_and_free_closures_are_reached_from_every_body() {
        let other = "pub struct P(pub f64);\n\
            impl Clone for P { fn clone(&self) -> P { if self.0 < 0.0 { P(0.0) } else { P(self.0) } } }\n\
            pub fn make() -> impl Fn(f64) -> f64 { |q: f64| { if q > 1.0 { return 1.0; } q } }\n";
        let sim = "pub fn run(v: &[f64]) -> f64 { let mut s = 0.0; for &x in v { if x < s { s = x; } } s }";
        let texts = crate_texts(&[("other", other), ("sim", sim)]);
        let found = summaries(&texts[1]);
        assert_eq!(found.len(), 1, "{}", texts[1]);
        assert!(found[0].contains("\"other::P::clone::if@"), "{}", found[0]);
        assert!(
            found[0].contains("\"other::make::{closure}::if@"),
            "{}",
            found[0]
        );
        assert!(found[0].contains("\"q\""), "{}", found[0]);
    }

    #[test]
    fn attributes_go_on_the_versioned_if() {
        let src = "fn f(v: &[f64]) { #[cfg(feature = \"x\")] for x in v { let _ = x; } }";
        let out = run(src);
        assert_eq!(
            out.text.matches("#[cfg(feature = \"x\")]").count(),
            1,
            "{}",
            out.text
        );
        let cfg = out.text.find("#[cfg(").unwrap();
        let version = out.text.find("if !__pylic_tracing").unwrap();
        assert!(cfg < version, "{}", out.text);
    }
}
