//! RETURN: `return e`, the tail expression of a function with a declared return type, and
//! exits through `?`.
//!
//! ```text
//! return e;   =>  return {
//!                     let __pylic_v: T = e;
//!                     ::pylic::returned!(__pylic_tracing, "id", __pylic_v);
//!                     __pylic_v
//!                 };
//! tail        =>  let __pylic_v: T = tail;
//!                 ::pylic::returned!(__pylic_tracing, "id", __pylic_v);
//!                 __pylic_v
//! e?          =>  match e { __pylic_t => __pylic_frame.passed(__pylic_frame.arm("id", __pylic_t)?) }
//! ```
//!
//! `T` is the function's declared return type, so the value keeps its inference and coercions;
//! where it cannot be named (`impl Trait`, closures without a declared type) the value goes
//! through `::pylic::instrument::returned`, which records it by type name. Variables a label
//! names are captured in a site before the expression is evaluated. A `?` arms the frame while
//! it may exit, and the frame records the `ReturnNode` when it does.

use super::funcdef::FRAME_VAR;
use super::{Returns, Rewriter};
use crate::error::Position;
use crate::labels::Kind;
use syn::{Expr, ExprReturn, ExprTry, Ident, LitStr, Stmt};

fn ident(name: &str) -> Ident {
    Ident::new(name, proc_macro2::Span::call_site())
}

/// `match scrutinee { arm }`, built as a tree rather than parsed from tokens: a scrutinee such
/// as a struct literal (`S { a: 1 }?`) needs parentheses there, which the printer adds.
fn match_on(attrs: Vec<syn::Attribute>, scrutinee: Expr, arm: syn::Arm) -> Expr {
    Expr::Match(syn::ExprMatch {
        attrs,
        match_token: Default::default(),
        expr: Box::new(scrutinee),
        brace_token: Default::default(),
        arms: vec![arm],
    })
}

impl Rewriter<'_> {
    /// Statements that evaluate `value`, record it as returned from the current function and
    /// end with the value as their tail expression.
    pub(super) fn record_return(&self, id: LitStr, vars: Vec<Expr>, value: Expr) -> Vec<Stmt> {
        let Some(ctx) = self.current() else {
            return vec![Stmt::Expr(value, None)];
        };
        if matches!(ctx.returns, Returns::Skip) {
            return vec![Stmt::Expr(value, None)];
        }
        let flag = self.flag();
        let ctx = self.current().expect("checked above");
        let frame = ctx.frame.then(|| ident(FRAME_VAR));
        let site_var = ident("__pylic_site");
        let v = ident("__pylic_v");
        let mut stmts: Vec<Stmt> = Vec::new();
        let site: Option<Expr> = (!vars.is_empty()).then(|| {
            stmts.push(syn::parse_quote!(let #site_var = ::pylic::site![#flag; #(#vars),*];));
            super::local_expr("__pylic_site")
        });
        let frame_arg = frame.iter();
        let ty: Option<syn::Type> = match &ctx.returns {
            Returns::Typed(ty) => Some((**ty).clone()),
            Returns::Unit => Some(syn::parse_quote!(())),
            _ => None,
        };
        match ty {
            Some(ty) => {
                // The value (often a function's whole tail) is moved into the template.
                stmts.push(super::templates::typed_local(ty, value));
                stmts.push(super::templates::returned(match &site {
                    Some(site) => quote::quote!(site #site, #id, #v #(, frame #frame_arg)*),
                    None => quote::quote!(#flag, #id, #v #(, frame #frame_arg)*),
                }));
                stmts.push(Stmt::Expr(super::local_expr("__pylic_v"), None));
            }
            None => {
                let site: Expr = site.unwrap_or_else(|| syn::parse_quote!(::pylic::site![#flag;]));
                let tail: Expr = match frame {
                    // As for `?`: the value (which may `.await`) first, then the frame.
                    Some(f) => match_on(
                        Vec::new(),
                        value,
                        syn::parse_quote!(
                            __pylic_r => #f.returning(::pylic::instrument::returned(#id, #site, __pylic_r))
                        ),
                    ),
                    None => {
                        let hole = ident(super::HOLE);
                        let mut call: Expr =
                            syn::parse_quote!(::pylic::instrument::returned(#id, #site, #hole));
                        if let Expr::Call(c) = &mut call
                            && let Some(last) = c.args.last_mut()
                        {
                            *last = value;
                        }
                        call
                    }
                };
                stmts.push(Stmt::Expr(tail, None));
            }
        }
        stmts
    }

    pub(super) fn rule_return(&mut self, r: &mut ExprReturn) {
        match self.current() {
            None
            | Some(super::FnCtx {
                returns: Returns::Skip,
                ..
            }) => return,
            _ => {}
        }
        let pos = Position::of(r.return_token.span);
        let (id, vars) = self.id_for(pos, Kind::Return, &[]);
        let value = r
            .expr
            .take()
            .map(|b| *b)
            .unwrap_or_else(|| syn::parse_quote!(()));
        let stmts = self.record_return(id, vars, value);
        let expr: Expr = match <[Stmt; 1]>::try_from(stmts) {
            Ok([Stmt::Expr(e, None)]) => e,
            Ok([other]) => super::block_expr(vec![other]),
            Err(stmts) => super::block_expr(stmts),
        };
        r.expr = Some(Box::new(expr));
    }

    pub(super) fn rule_try(&mut self, t: &mut ExprTry) -> Option<Expr> {
        if !self.current()?.frame {
            return None;
        }
        let pos = Position::of(t.question_token.span);
        let (id, _) = self.id_for(pos, Kind::Try, &[]);
        let frame = ident(FRAME_VAR);
        // The operand is evaluated before the frame is borrowed: an `.await` in it must not
        // hold a `&Frame` (not `Sync`), which would make an async fn's future lose `Send`. A
        // `match` keeps the operand's temporaries alive as long as `e?` does.
        let value = ident("__pylic_t");
        let arm: syn::Arm = syn::parse_quote!(#value => #frame.passed(#frame.arm(#id, #value)?));
        let inner = std::mem::replace(&mut *t.expr, Expr::PLACEHOLDER);
        Some(match_on(std::mem::take(&mut t.attrs), inner, arm))
    }
}
