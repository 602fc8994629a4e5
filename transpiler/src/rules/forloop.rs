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
//! The loop variables (every name the pattern binds, plus label captures) are captured once, at
//! the start, and shared by both records and by every record inside the iteration (the
//! runtime's loop scopes), so a body that moves a loop variable still compiles.

use super::Rewriter;
use super::prog_state;
use crate::error::Position;
use crate::labels::Kind;
use syn::visit::{self, Visit};
use syn::{Block, Expr, ExprForLoop, Stmt};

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

    pub(super) fn rule_for(&mut self, f: &mut ExprForLoop) {
        let pos = Position::of(f.for_token.span);
        let vars = self.typed_only(prog_state::bindings(&f.pat));
        let (id, vars) = self.id_for(pos, Kind::For, &vars);
        let flag = self.flag();
        f.body.stmts.insert(
            0,
            syn::parse_quote!(
                let __pylic_iter = ::pylic::iteration!(#flag; #id; #(#vars),*);
            ),
        );
    }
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
