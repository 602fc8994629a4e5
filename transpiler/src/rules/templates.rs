//! Statements the rules insert over and over (every instrumented function gets a prelude, every
//! recorded tail a `let` and a `returned!`), parsed once per thread and cloned: parsing them from
//! tokens each time was a tenth of the rewriting time on crates of many small functions. The
//! parts that vary (a type, a value, a macro's tokens) are put into the clone, which gives the
//! tree that parsing the whole statement gives.

use proc_macro2::TokenStream;
use syn::{Attribute, Expr, Stmt, Type};

struct Templates {
    flag_local: Stmt,
    frame_local: Stmt,
    typed_local: Stmt,
    returned: Stmt,
    allow: Attribute,
    allow_copied: Attribute,
}

thread_local! {
    // syn trees are not `Send`, so each thread has its own (their spans are all `call_site`).
    static TEMPLATES: Templates = {
        // the names the rules refer to elsewhere (`funcdef::FLAG_VAR`, `funcdef::FRAME_VAR`)
        let flag = proc_macro2::Ident::new(super::funcdef::FLAG_VAR, proc_macro2::Span::call_site());
        let frame = proc_macro2::Ident::new(super::funcdef::FRAME_VAR, proc_macro2::Span::call_site());
        Templates {
        flag_local: syn::parse_quote!(let #flag = ::pylic::tracing();),
        frame_local: syn::parse_quote!(
            let #frame = ::pylic::instrument::Frame::new(#flag);
        ),
        typed_local: syn::parse_quote!(let __pylic_v: () = __pylic_hole;),
        returned: syn::parse_quote!(::pylic::returned!();),
        allow: syn::parse_quote!(#[allow(unconditional_panic, arithmetic_overflow)]),
        allow_copied: syn::parse_quote!(
            #[allow(clippy::collapsible_if, clippy::collapsible_else_if)]
        ),
        }
    };
}

/// `let __pylic_tracing = ::pylic::tracing();`
pub(crate) fn flag_local() -> Stmt {
    TEMPLATES.with(|t| t.flag_local.clone())
}

/// `let __pylic_frame = ::pylic::instrument::Frame::new(__pylic_tracing);`
pub(crate) fn frame_local() -> Stmt {
    TEMPLATES.with(|t| t.frame_local.clone())
}

/// `let __pylic_v: ty = value;`
pub(crate) fn typed_local(ty: Type, value: Expr) -> Stmt {
    let mut s = TEMPLATES.with(|t| t.typed_local.clone());
    if let Stmt::Local(syn::Local {
        pat: syn::Pat::Type(p),
        init: Some(init),
        ..
    }) = &mut s
    {
        *p.ty = ty;
        *init.expr = value;
    }
    s
}

/// `::pylic::returned!(tokens);`
pub(crate) fn returned(tokens: TokenStream) -> Stmt {
    let mut s = TEMPLATES.with(|t| t.returned.clone());
    if let Stmt::Macro(m) = &mut s {
        m.mac.tokens = tokens;
    }
    s
}

/// `#[allow(unconditional_panic, arithmetic_overflow)]`
pub(crate) fn allow_constant_branch_lints() -> Attribute {
    TEMPLATES.with(|t| t.allow.clone())
}

/// `#[allow(clippy::collapsible_if, clippy::collapsible_else_if)]`
pub(crate) fn allow_copied_loop_lints() -> Attribute {
    TEMPLATES.with(|t| t.allow_copied.clone())
}

#[cfg(test)]
mod tests {
    use super::*;
    use quote::ToTokens;

    #[test]
    fn filled_templates_are_the_parsed_statements() {
        let ty: Type = syn::parse_quote!(Option<Vec<f64>>);
        let value: Expr = syn::parse_quote!(if a < b { Some(v) } else { None });
        let parsed: Stmt = syn::parse_quote!(let __pylic_v: #ty = #value;);
        assert_eq!(typed_local(ty, value), parsed);
        let tokens = quote::quote!(__pylic_tracing, "id", __pylic_v, frame __pylic_frame);
        let parsed: Stmt = syn::parse_quote!(::pylic::returned!(#tokens););
        let filled = returned(tokens);
        assert_eq!(
            filled.to_token_stream().to_string(),
            parsed.to_token_stream().to_string()
        );
    }
}
