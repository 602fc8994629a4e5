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
//! through `::pylic::instrument::returned`, which records it by type name; a value that holds a
//! closure is then copied through unrecorded (counted as `returned_closures`): inside the call
//! the closure would lose the expected type (`impl FnMut(&T, &T) -> Ordering`) from which rustc
//! makes its signature higher-ranked, and fail with "implementation of `FnMut` is not general
//! enough". Variables a label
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

/// True when `e` is a closure, or holds one where the type expected of `e` reaches it: through
/// parentheses, references, tuples, arrays, struct fields, arguments of calls by path (`Some`,
/// `Box::new`), block tails and the branches of `if` and `match`. A closure passed to a method
/// (`it.map(|x| ..)`) gets its signature from the method's bounds and is not counted.
fn holds_closure(e: &Expr) -> bool {
    let tail = |b: &syn::Block| match b.stmts.last() {
        Some(Stmt::Expr(e, None)) => holds_closure(e),
        _ => false,
    };
    match e {
        Expr::Closure(_) => true,
        Expr::Paren(p) => holds_closure(&p.expr),
        Expr::Group(g) => holds_closure(&g.expr),
        Expr::Reference(r) => holds_closure(&r.expr),
        Expr::Tuple(t) => t.elems.iter().any(holds_closure),
        Expr::Array(a) => a.elems.iter().any(holds_closure),
        Expr::Struct(s) => s.fields.iter().any(|f| holds_closure(&f.expr)),
        Expr::Call(c) => matches!(*c.func, Expr::Path(_)) && c.args.iter().any(holds_closure),
        Expr::Block(b) => tail(&b.block),
        Expr::Unsafe(u) => tail(&u.block),
        Expr::If(i) => {
            tail(&i.then_branch)
                || i.else_branch
                    .as_ref()
                    .is_some_and(|(_, e)| holds_closure(e))
        }
        Expr::Match(m) => m.arms.iter().any(|a| holds_closure(&a.body)),
        _ => false,
    }
}

impl Rewriter<'_> {
    /// Statements that evaluate `value`, record it as returned from the current function and
    /// end with the value as their tail expression.
    pub(super) fn record_return(&mut self, id: LitStr, vars: Vec<Expr>, value: Expr) -> Vec<Stmt> {
        let Some(ctx) = self.current() else {
            return vec![Stmt::Expr(value, None)];
        };
        match ctx.returns {
            Returns::Skip => return vec![Stmt::Expr(value, None)],
            Returns::Untyped if holds_closure(&value) => {
                self.pass(|p| p.returned_closures += 1);
                return vec![Stmt::Expr(value, None)];
            }
            _ => {}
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
