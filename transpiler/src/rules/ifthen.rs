//! IFTHEN: `if` (with `else if` chains and `else`), `while` conditions, and `if let`.
//!
//! ```text
//! if c { a } else { b }   =>   let __pylic_c = if !__pylic_tracing {
//!                                  c
//!                              } else {
//!                                  ::pylic::record_if!("id", [vars], c, RBST(c))
//!                              };
//!                              if __pylic_c { a } else { b }
//! ```
//!
//! The branch is taken on the original boolean, which `RBST(c)` computes alongside the
//! robustness, evaluating each operand once and keeping short-circuits (see `robustness`).
//! With no tape active only the original condition runs; so it does when the tape's record
//! filter rejects the record before it is made (`record_if!` then captures nothing). In statement position the two
//! statements are spliced into the enclosing block; elsewhere they form a block expression.
//! `while c` gets the same condition, evaluated (and recorded) on every test.
//!
//! The record runs out of line, in a closure passed to `::pylic::instrument::traced`, unless the
//! condition holds control flow a closure would change (`?`, `return`, `.await`, macros). When
//! the condition or a capture reads a field, the closure is spelt by the runtime's
//! `::pylic::traced!(..)` macro, so that it captures fields disjointly (edition 2021 rules)
//! whatever the edition of the instrumented crate. A condition that reads a local whose type only later code fixes (see
//! `prog_state`) records a fixed magnitude of the right sign instead of a comparison's value.
//!
//! Conditions with `let` (`if let`, let-chains) cannot be re-evaluated, since their bindings
//! scope over the branch; they are kept as they are and the record is made inside the branches
//! with robustness `+BOOL_MAGNITUDE` (matched) or `-BOOL_MAGNITUDE` (not matched). `while let`,
//! `match` (and match guards) and `loop` are copied through untouched.

use super::robustness;
use super::{Rewriter, prog_state};
use crate::error::Position;
use crate::labels::Kind;
use syn::{Expr, ExprIf, ExprWhile, Ident, LitStr, Stmt};

/// Name of the variable holding a condition's outcome.
pub(crate) const COND_VAR: &str = "__pylic_c";

/// Name of the variable holding the record site of an `if let`.
pub(crate) const SITE_VAR: &str = "__pylic_site";

impl Rewriter<'_> {
    /// The instrumented condition; `None` when its text would not parse back (syntax that syn
    /// accepts and rustc rejects), in which case the condition is copied through as it is.
    fn traced_condition(&mut self, id: &LitStr, vars: &[Expr], cond: &Expr) -> Option<Expr> {
        let reads = prog_state::reads(cond);
        let inferred = reads
            .iter()
            .filter_map(prog_state::root)
            .any(|r| self.inferred.contains(&r));
        let traced = if inferred {
            // The operands' type is fixed only by later code: a comparison's robustness, which
            // dispatches on that type, would make rustc pick a wrong one (see `prog_state`).
            self.pass(|p| p.inferred_type_conditions += 1);
            quote::quote!(::pylic::Cond::from_bool(#cond))
        } else {
            robustness::cond(cond)
        };
        let flag = self.flag();
        // The original condition is also the fallback of a record the tape's filter rejects
        // before it is made (`record_if!` evaluates one of the two).
        let record = quote::quote!(::pylic::record_if!(#id, [#(#vars),*], #cond, #traced));
        // Out of line when a closure can hold the condition, so the function keeps its size.
        // When the condition or a capture reads a field (`self.capacity`), the closure is
        // spelt by the runtime's `traced!` macro, in the runtime's edition: a closure written
        // in an edition-2015 or 2018 crate captures the whole variable (`self`), not the field,
        // which conflicts with a live borrow of another field (`let p = &mut self.data[0]`,
        // E0502); one spelt in edition 2021 or later captures the field alone.
        let reads_field = reads.iter().chain(vars).any(prog_state::is_field_chain);
        let record = if !robustness::closure_safe(cond) {
            record
        } else if reads_field {
            self.macro_records += 1;
            quote::quote!(::pylic::traced!(#record))
        } else {
            quote::quote!(::pylic::instrument::traced(|| #record))
        };
        // The original condition comes first: rustc type-checks in source order, so a
        // variable whose type only the condition determines (`let p = None; .. if f(p)`) has
        // its type by the time the capture's autoref-specialised methods are resolved.
        let tokens = quote::quote! {
            if !#flag {
                #cond
            } else {
                #record
            }
        };
        match syn::parse2(tokens) {
            Ok(e) => {
                self.conditions += 1;
                Some(e)
            }
            Err(_) => {
                self.pass(|p| p.unparsable_conditions += 1);
                None
            }
        }
    }

    pub(super) fn rule_if(&mut self, mut i: ExprIf) -> Expr {
        let pos = Position::of(i.if_token.span);
        let attrs = std::mem::take(&mut i.attrs);
        let mut out = self.rule_if_inner(i, pos);
        // A `#[cfg]` on the `if` must remove the recording of its condition too (a block
        // with attributes is not spliced into the enclosing one).
        match &mut out {
            Expr::Block(b) => b.attrs = attrs,
            Expr::If(i) => i.attrs = attrs,
            _ => {}
        }
        out
    }

    fn rule_if_inner(&mut self, mut i: ExprIf, pos: Position) -> Expr {
        if robustness::has_let(&i.cond) {
            return self.rule_if_let(i, pos);
        }
        let vars = self.typed_only(prog_state::reads(&i.cond));
        let (id, vars) = self.id_for(pos, Kind::If, &vars);
        let Some(cond) = self.traced_condition(&id, &vars, &i.cond) else {
            return Expr::If(i);
        };
        let var = Ident::new(COND_VAR, proc_macro2::Span::call_site());
        *i.cond = super::local_expr(COND_VAR);
        // `{ let __pylic_c = cond; i }`, built as a tree: `i` holds the whole `if` (see
        // `block_expr`).
        let hole = Ident::new(super::HOLE, proc_macro2::Span::call_site());
        let mut local: Stmt = syn::parse_quote!(let #var = #hole;);
        super::fill_init(&mut local, cond);
        super::block_expr(vec![local, Stmt::Expr(Expr::If(i), None)])
    }

    pub(super) fn rule_while(&mut self, w: &mut ExprWhile) {
        if robustness::has_let(&w.cond) {
            self.pass(|p| p.while_lets += 1);
            return;
        }
        let pos = Position::of(w.while_token.span);
        let vars = self.typed_only(prog_state::reads(&w.cond));
        let (id, vars) = self.id_for(pos, Kind::While, &vars);
        if let Some(cond) = self.traced_condition(&id, &vars, &w.cond) {
            *w.cond = cond;
        }
    }

    fn rule_if_let(&mut self, mut i: ExprIf, pos: Position) -> Expr {
        let vars = self.typed_only(prog_state::reads_before_bindings(&i.cond));
        let (id, vars) = self.id_for(pos, Kind::IfLet, &vars);
        self.conditions += 1;
        let site = Ident::new(SITE_VAR, proc_macro2::Span::call_site());
        // `let _ =`: the outcome is not needed here, and `#![deny(unused_results)]` crates
        // (parry2d is one) reject a discarded `bool`.
        let matched: Stmt =
            syn::parse_quote!(let _ = #site.record_if(#id, ::pylic::Cond::from_bool(true)););
        let unmatched: Stmt =
            syn::parse_quote!(let _ = #site.record_if(#id, ::pylic::Cond::from_bool(false)););
        i.then_branch.stmts.insert(0, matched);
        match &mut i.else_branch {
            Some((_, e)) => match &mut **e {
                Expr::Block(b) if b.label.is_none() && b.attrs.is_empty() => {
                    b.block.stmts.insert(0, unmatched)
                }
                other => {
                    let inner = std::mem::replace(other, Expr::PLACEHOLDER);
                    *other = super::block_expr(vec![unmatched, Stmt::Expr(inner, None)]);
                }
            },
            None => {
                i.else_branch = Some((
                    Default::default(),
                    Box::new(syn::parse_quote!({ #unmatched })),
                ))
            }
        }
        let flag = self.flag();
        let local: Stmt = syn::parse_quote!(let #site = ::pylic::site![#flag; if #id; #(#vars),*];);
        super::block_expr(vec![local, Stmt::Expr(Expr::If(i), None)])
    }
}
