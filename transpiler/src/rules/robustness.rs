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
/// the rest of the chain and the branch, so it cannot be re-evaluated as a `Cond`.
pub(crate) fn has_let(e: &Expr) -> bool {
    match e {
        Expr::Let(_) => true,
        Expr::Paren(p) => has_let(&p.expr),
        Expr::Group(g) => has_let(&g.expr),
        Expr::Binary(b) if matches!(b.op, BinOp::And(_) | BinOp::Or(_)) => {
            has_let(&b.left) || has_let(&b.right)
        }
        _ => false,
    }
}
