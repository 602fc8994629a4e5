//! Figure 6(b): the boolean rules RBSTAND, RBSTOR, RBSTNOT and RBSTLT, extended to every
//! comparison operator.
//!
//! A condition becomes an expression of type `::pylic::Cond` that evaluates every operand
//! exactly once and in the original order, keeps `&&` and `||` short-circuit (the right operand
//! is evaluated only when the original evaluates it), and carries the original boolean, on
//! which the branch is taken. The rule table (with the tie rule) is in the runtime's
//! `pylic::instrument::robustness` and repeated in this crate's documentation.

use proc_macro2::TokenStream;
use quote::quote;
use syn::visit::{self, Visit};
use syn::{BinOp, Expr, UnOp};

/// The `Cond`-typed expression for a boolean condition.
pub(crate) fn cond(e: &Expr) -> TokenStream {
    match e {
        Expr::Paren(p) => cond(&p.expr),
        Expr::Group(g) => cond(&g.expr),
        Expr::Unary(u) if matches!(u.op, UnOp::Not(_)) => {
            let inner = cond(&u.expr);
            quote!((#inner).not())
        }
        Expr::Binary(b) => {
            let (l, r) = (&b.left, &b.right);
            match b.op {
                BinOp::And(_) => {
                    let (l, r) = (cond(l), cond(r));
                    quote!({
                        let __pylic_a = #l;
                        if __pylic_a.taken() { __pylic_a.and(#r) } else { __pylic_a }
                    })
                }
                BinOp::Or(_) => {
                    let (l, r) = (cond(l), cond(r));
                    quote!({
                        let __pylic_a = #l;
                        if __pylic_a.taken() { __pylic_a } else { __pylic_a.or(#r) }
                    })
                }
                BinOp::Lt(_) => quote!(::pylic::lt!(#l, #r)),
                BinOp::Le(_) => quote!(::pylic::le!(#l, #r)),
                BinOp::Gt(_) => quote!(::pylic::gt!(#l, #r)),
                BinOp::Ge(_) => quote!(::pylic::ge!(#l, #r)),
                BinOp::Eq(_) => quote!(::pylic::eq!(#l, #r)),
                BinOp::Ne(_) => quote!(::pylic::ne!(#l, #r)),
                _ => quote!(::pylic::Cond::from_bool(#e)),
            }
        }
        _ => quote!(::pylic::Cond::from_bool(#e)),
    }
}

/// True when a condition contains `let` (an `if let` or a let-chain), whose bindings scope over
/// the rest of the chain and the branch, so it cannot be re-evaluated as a `Cond`. Found at any
/// depth outside complete sub-expressions (blocks, closures, nested `if`s, loops, `match`):
/// syn also accepts a `let` where rustc does not (`let Some(w) = 0..n && ..` parses as a range
/// with a `let` inside), and such a condition cannot be moved into an expression either.
pub(crate) fn has_let(e: &Expr) -> bool {
    struct Finder(bool);
    impl<'ast> Visit<'ast> for Finder {
        fn visit_expr(&mut self, e: &'ast Expr) {
            match e {
                Expr::Let(_) => self.0 = true,
                Expr::Block(_)
                | Expr::Closure(_)
                | Expr::Async(_)
                | Expr::Const(_)
                | Expr::Unsafe(_)
                | Expr::If(_)
                | Expr::While(_)
                | Expr::Loop(_)
                | Expr::ForLoop(_)
                | Expr::Match(_)
                | Expr::TryBlock(_)
                | Expr::Macro(_) => {}
                _ if !self.0 => visit::visit_expr(self, e),
                _ => {}
            }
        }
        fn visit_item(&mut self, _: &'ast syn::Item) {}
    }
    let mut f = Finder(false);
    f.visit_expr(e);
    f.0
}

/// True when a condition can be evaluated inside a closure with the same meaning: it has no
/// `?`, `return`, `break`, `continue`, `.await` or `yield` (which would leave the closure rather
/// than the function), and no macro call (which might expand to one of them). Nested closures
/// and async blocks are fine: their control flow is their own.
pub(crate) fn closure_safe(e: &Expr) -> bool {
    use syn::visit::Visit;
    struct Finder(bool);
    impl<'ast> Visit<'ast> for Finder {
        fn visit_expr(&mut self, e: &'ast Expr) {
            match e {
                Expr::Try(_)
                | Expr::Return(_)
                | Expr::Break(_)
                | Expr::Continue(_)
                | Expr::Await(_)
                | Expr::Yield(_)
                | Expr::Macro(_) => self.0 = false,
                Expr::Closure(_) | Expr::Async(_) => {}
                _ => syn::visit::visit_expr(self, e),
            }
        }
        fn visit_macro(&mut self, _: &'ast syn::Macro) {
            self.0 = false;
        }
    }
    let mut f = Finder(true);
    f.visit_expr(e);
    f.0
}
