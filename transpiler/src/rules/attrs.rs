//! Attributes on instrumented expressions (`#[cfg(..)] if c { .. }`, `#[allow(..)] { tail }`).
//!
//! A rule that replaces an expression by several statements, or wraps it, moves the
//! expression's attributes to the outermost construct it generates, so that a `#[cfg]` still
//! removes everything that came from the expression (the recording of a condition that reads a
//! field only the other configuration has must go with it) and a lint attribute still covers it.

use syn::{Attribute, Expr};

/// Removes and returns the attributes of `e`.
pub(crate) fn take(e: &mut Expr) -> Vec<Attribute> {
    match attrs_mut(e) {
        Some(a) => std::mem::take(a),
        None => Vec::new(),
    }
}

/// True when `e` carries a `#[cfg(..)]` (or `#[cfg_attr(..)]`) attribute.
pub(crate) fn has_cfg(e: &Expr) -> bool {
    of(e)
        .iter()
        .any(|a| a.path().is_ident("cfg") || a.path().is_ident("cfg_attr"))
}

macro_rules! with_attrs {
    ($e:expr, $a:ident => $body:expr) => {
        match $e {
            Expr::Array(syn::ExprArray { attrs: $a, .. })
            | Expr::Assign(syn::ExprAssign { attrs: $a, .. })
            | Expr::Async(syn::ExprAsync { attrs: $a, .. })
            | Expr::Await(syn::ExprAwait { attrs: $a, .. })
            | Expr::Binary(syn::ExprBinary { attrs: $a, .. })
            | Expr::Block(syn::ExprBlock { attrs: $a, .. })
            | Expr::Break(syn::ExprBreak { attrs: $a, .. })
            | Expr::Call(syn::ExprCall { attrs: $a, .. })
            | Expr::Cast(syn::ExprCast { attrs: $a, .. })
            | Expr::Closure(syn::ExprClosure { attrs: $a, .. })
            | Expr::Const(syn::ExprConst { attrs: $a, .. })
            | Expr::Continue(syn::ExprContinue { attrs: $a, .. })
            | Expr::Field(syn::ExprField { attrs: $a, .. })
            | Expr::ForLoop(syn::ExprForLoop { attrs: $a, .. })
            | Expr::Group(syn::ExprGroup { attrs: $a, .. })
            | Expr::If(syn::ExprIf { attrs: $a, .. })
            | Expr::Index(syn::ExprIndex { attrs: $a, .. })
            | Expr::Infer(syn::ExprInfer { attrs: $a, .. })
            | Expr::Let(syn::ExprLet { attrs: $a, .. })
            | Expr::Lit(syn::ExprLit { attrs: $a, .. })
            | Expr::Loop(syn::ExprLoop { attrs: $a, .. })
            | Expr::Macro(syn::ExprMacro { attrs: $a, .. })
            | Expr::Match(syn::ExprMatch { attrs: $a, .. })
            | Expr::MethodCall(syn::ExprMethodCall { attrs: $a, .. })
            | Expr::Paren(syn::ExprParen { attrs: $a, .. })
            | Expr::Path(syn::ExprPath { attrs: $a, .. })
            | Expr::Range(syn::ExprRange { attrs: $a, .. })
            | Expr::RawAddr(syn::ExprRawAddr { attrs: $a, .. })
            | Expr::Reference(syn::ExprReference { attrs: $a, .. })
            | Expr::Repeat(syn::ExprRepeat { attrs: $a, .. })
            | Expr::Return(syn::ExprReturn { attrs: $a, .. })
            | Expr::Struct(syn::ExprStruct { attrs: $a, .. })
            | Expr::Try(syn::ExprTry { attrs: $a, .. })
            | Expr::TryBlock(syn::ExprTryBlock { attrs: $a, .. })
            | Expr::Tuple(syn::ExprTuple { attrs: $a, .. })
            | Expr::Unary(syn::ExprUnary { attrs: $a, .. })
            | Expr::Unsafe(syn::ExprUnsafe { attrs: $a, .. })
            | Expr::While(syn::ExprWhile { attrs: $a, .. })
            | Expr::Yield(syn::ExprYield { attrs: $a, .. }) => Some($body),
            _ => None,
        }
    };
}

fn attrs_mut(e: &mut Expr) -> Option<&mut Vec<Attribute>> {
    with_attrs!(e, a => a)
}

/// The attributes of `e` (none for verbatim tokens).
pub(crate) fn of(e: &Expr) -> &[Attribute] {
    with_attrs!(e, a => a.as_slice()).unwrap_or(&[])
}
