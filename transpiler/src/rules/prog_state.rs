//! Which variables a record captures into its prog_state.
//!
//! By default (DESIGN.md): the variables a condition reads, and the loop variables of a `for`
//! (the enclosing loops' variables reach every record through the runtime's loop scopes, also
//! across function calls). A label can name more: `// ID: name [expr, ...]`.
//!
//! "Variables a condition reads" are the local names (lower-case or `_`-initial single-segment
//! paths, `self` included) and field chains rooted at them (`state.pos`, `self.t`), in order of
//! first appearance, without duplicates. Names bound inside the condition (closure parameters,
//! blocks, `match` arms) are not in scope before it, so the walk does not enter closures,
//! blocks, `match`, loops or macros; callees of function calls are not variables.
//!
//! Names whose type may still be unknown where the record is made are not captured by default:
//! the parameters of closures that have no type annotation (`let f = |a, b| ..` gets their types
//! from later calls), and the loop variables of a `for` over such a name. Capturing dispatches on
//! the value's type, so a capture there would make the compiler pick a type for it. A label can
//! still name them.
//!
//! The same holds for locals bound by a `let` whose type the source leaves to later code: no
//! type annotation (or one with `_` in it) and an initializer that names the inferred type `_`
//! (`vec![<_>::infinite(); n]`, `<_>::zero()`, `x as _`, `f::<_>()`) or is
//! `Default::default()`. Their type is often fixed only by the function's return, after every
//! record; they are not captured by default, and a condition that reads them records a fixed
//! magnitude (`ifthen`).

use quote::ToTokens;
use syn::{Expr, Member, Pat};

/// The variables an expression reads, as expressions to capture.
pub(crate) fn reads(e: &Expr) -> Vec<Expr> {
    let mut out = Vec::new();
    walk(e, &mut out);
    out
}

/// The variables a condition with `let` (`if let`, a let-chain) reads before its first binding:
/// later operands may use names the `let` binds, which do not exist before the `if`.
pub(crate) fn reads_before_bindings(e: &Expr) -> Vec<Expr> {
    let mut operands = Vec::new();
    flatten_and(e, &mut operands);
    let mut out = Vec::new();
    for op in operands {
        if let Expr::Let(l) = op {
            walk(&l.expr, &mut out);
            break;
        }
        walk(op, &mut out);
    }
    out
}

fn flatten_and<'e>(e: &'e Expr, out: &mut Vec<&'e Expr>) {
    match e {
        Expr::Binary(b) if matches!(b.op, syn::BinOp::And(_)) => {
            flatten_and(&b.left, out);
            flatten_and(&b.right, out);
        }
        Expr::Paren(p) => flatten_and(&p.expr, out),
        Expr::Group(g) => flatten_and(&g.expr, out),
        other => out.push(other),
    }
}

/// The local name an expression to capture is rooted at (`a` for `a.b.c`).
pub(crate) fn root(e: &Expr) -> Option<String> {
    match e {
        Expr::Path(p) => p.path.get_ident().map(|i| i.to_string()),
        Expr::Field(f) => root(&f.base),
        _ => None,
    }
}

/// The names bound by the parameters of a closure that carry no type annotation.
pub(crate) fn untyped_params(c: &syn::ExprClosure) -> Vec<String> {
    let mut out = Vec::new();
    for p in &c.inputs {
        if !matches!(p, Pat::Type(_)) {
            for e in bindings(p) {
                out.extend(root(&e));
            }
        }
    }
    out
}

/// The names a `let` binds when its type is left to code after it (see the module docs).
pub(crate) fn inferred_later(l: &syn::Local) -> Vec<String> {
    let annotated = match &l.pat {
        Pat::Type(t) => Some(&*t.ty),
        _ => None,
    };
    if annotated.is_some_and(|ty| !mentions_infer(ty.to_token_stream())) {
        return Vec::new();
    }
    let open = match &l.init {
        Some(init) => opens_type(&init.expr),
        None => false,
    };
    if !open {
        return Vec::new();
    }
    bindings(&l.pat).iter().filter_map(root).collect()
}

/// True when a token stream names the inferred type `_`: `<_>`, `<_,`, `, _>`, `as _`.
fn mentions_infer(tokens: proc_macro2::TokenStream) -> bool {
    use proc_macro2::TokenTree;
    let trees: Vec<TokenTree> = tokens.into_iter().collect();
    trees.iter().enumerate().any(|(i, t)| match t {
        TokenTree::Group(g) => mentions_infer(g.stream()),
        TokenTree::Ident(id) if id == "_" => {
            let before = i.checked_sub(1).map(|j| &trees[j]);
            let after = trees.get(i + 1);
            let punct = |t: Option<&TokenTree>, c: char| {
                matches!(t, Some(TokenTree::Punct(p)) if p.as_char() == c)
            };
            punct(before, '<')
                || punct(after, '>')
                || matches!(before, Some(TokenTree::Ident(a)) if a == "as")
        }
        _ => false,
    })
}

/// True when an initializer leaves its type to later code.
fn opens_type(e: &Expr) -> bool {
    if let Expr::Call(c) = e
        && let Expr::Path(p) = &*c.func
        && p.qself.is_none()
        && c.args.is_empty()
    {
        let segs: Vec<String> = p
            .path
            .segments
            .iter()
            .map(|s| s.ident.to_string())
            .collect();
        if segs.ends_with(&["Default".to_string(), "default".to_string()]) {
            return true;
        }
    }
    mentions_infer(e.to_token_stream())
}

/// Appends `extra` to `vars`, skipping duplicates (by their tokens).
pub(crate) fn merge(vars: &mut Vec<Expr>, extra: &[Expr]) {
    for e in extra {
        push(vars, e.clone());
    }
}

fn push(out: &mut Vec<Expr>, e: Expr) {
    let key = e.to_token_stream().to_string();
    if !out.iter().any(|o| o.to_token_stream().to_string() == key) {
        out.push(e);
    }
}

fn is_local_name(e: &Expr) -> bool {
    let Expr::Path(p) = e else { return false };
    if p.qself.is_some() || p.path.leading_colon.is_some() || p.path.segments.len() != 1 {
        return false;
    }
    let seg = &p.path.segments[0];
    if !seg.arguments.is_none() {
        return false;
    }
    let name = seg.ident.to_string();
    let first = name.trim_start_matches("r#").chars().next().unwrap_or('A');
    first.is_lowercase() || first == '_' && name.len() > 1
}

/// A field chain `a.b.c` rooted at a local name.
pub(crate) fn is_field_chain(e: &Expr) -> bool {
    match e {
        Expr::Field(f) => {
            matches!(f.member, Member::Named(_) | Member::Unnamed(_))
                && (is_local_name(&f.base) || is_field_chain(&f.base))
        }
        _ => false,
    }
}

fn walk(e: &Expr, out: &mut Vec<Expr>) {
    if is_local_name(e) || is_field_chain(e) {
        push(out, e.clone());
        return;
    }
    match e {
        Expr::Array(a) => a.elems.iter().for_each(|x| walk(x, out)),
        Expr::Binary(b) => {
            walk(&b.left, out);
            walk(&b.right, out);
        }
        Expr::Call(c) => {
            if !matches!(*c.func, Expr::Path(_)) {
                walk(&c.func, out);
            }
            c.args.iter().for_each(|x| walk(x, out));
        }
        Expr::Cast(c) => walk(&c.expr, out),
        Expr::Field(f) => walk(&f.base, out),
        Expr::Group(g) => walk(&g.expr, out),
        Expr::Index(i) => {
            walk(&i.expr, out);
            walk(&i.index, out);
        }
        Expr::Let(l) => walk(&l.expr, out),
        Expr::MethodCall(m) => {
            walk(&m.receiver, out);
            m.args.iter().for_each(|x| walk(x, out));
        }
        Expr::Paren(p) => walk(&p.expr, out),
        Expr::Range(r) => {
            if let Some(s) = &r.start {
                walk(s, out);
            }
            if let Some(s) = &r.end {
                walk(s, out);
            }
        }
        Expr::Reference(r) => walk(&r.expr, out),
        Expr::Struct(s) => s.fields.iter().for_each(|f| walk(&f.expr, out)),
        Expr::Try(t) => walk(&t.expr, out),
        Expr::Tuple(t) => t.elems.iter().for_each(|x| walk(x, out)),
        Expr::Unary(u) => walk(&u.expr, out),
        // Closures, blocks, match, loops, macros and the like may bind names of their own.
        _ => {}
    }
}

/// The names a `for` pattern binds, as expressions to capture (`for (i, x) in ...` gives `i`,
/// `x`; `_` gives nothing).
pub(crate) fn bindings(p: &Pat) -> Vec<Expr> {
    let mut out = Vec::new();
    bind(p, &mut out);
    out
}

fn bind(p: &Pat, out: &mut Vec<Expr>) {
    match p {
        Pat::Ident(i) => {
            let ident = &i.ident;
            push(out, syn::parse_quote!(#ident));
            if let Some((_, sub)) = &i.subpat {
                bind(sub, out);
            }
        }
        Pat::Or(o) => {
            if let Some(first) = o.cases.first() {
                bind(first, out);
            }
        }
        Pat::Paren(x) => bind(&x.pat, out),
        Pat::Reference(r) => bind(&r.pat, out),
        Pat::Slice(s) => s.elems.iter().for_each(|x| bind(x, out)),
        Pat::Struct(s) => s.fields.iter().for_each(|f| bind(&f.pat, out)),
        Pat::Tuple(t) => t.elems.iter().for_each(|x| bind(x, out)),
        Pat::TupleStruct(t) => t.elems.iter().for_each(|x| bind(x, out)),
        Pat::Type(t) => bind(&t.pat, out),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use syn::parse_quote;

    fn names(v: Vec<Expr>) -> Vec<String> {
        v.iter()
            .map(|e| e.to_token_stream().to_string().replace(' ', ""))
            .collect()
    }

    #[test]
    fn condition_reads_locals_and_field_chains() {
        let e: Expr = parse_quote!(
            i < v.len() && v[i] > self.limit && f(x, CONST) && state.pos.x > T::zero()
        );
        assert_eq!(
            names(reads(&e)),
            ["i", "v", "self.limit", "x", "state.pos.x"]
        );
    }

    #[test]
    fn condition_skips_closures_and_macros() {
        let e: Expr = parse_quote!(v.iter().any(|y| *y > z) && m!(w) && None == opt);
        assert_eq!(names(reads(&e)), ["v", "opt"]);
    }

    #[test]
    fn let_chains_read_up_to_the_first_binding() {
        let e: Expr = parse_quote!(a > 0 && let Some(y) = o && y > b);
        assert_eq!(names(reads_before_bindings(&e)), ["a", "o"]);
    }

    #[test]
    fn lets_whose_type_later_code_fixes() {
        let names = |l: syn::Stmt| match l {
            syn::Stmt::Local(l) => inferred_later(&l),
            _ => unreachable!(),
        };
        assert_eq!(
            names(parse_quote!(let mut d = vec![<_>::infinite(); n];)),
            ["d"]
        );
        assert_eq!(
            names(parse_quote!(let (a, b) = (<_>::zero(), 1);)),
            ["a", "b"]
        );
        assert_eq!(names(parse_quote!(let x = y as _;)), ["x"]);
        assert_eq!(
            names(parse_quote!(let v: Vec<_> = vec![<_>::zero()];)),
            ["v"]
        );
        assert!(names(parse_quote!(let v: Vec<_> = it.collect();)).is_empty());
        assert_eq!(
            names(parse_quote!(let best = Default::default();)),
            ["best"]
        );
        assert!(names(parse_quote!(let n;)).is_empty());
        assert!(names(parse_quote!(let d: Vec<f64> = vec![<_>::infinite(); n];)).is_empty());
        assert!(names(parse_quote!(let d = vec![0.0; n];)).is_empty());
        assert!(names(parse_quote!(let _ = f(a, _b);)).is_empty());
        assert!(names(parse_quote!(let m = |_| 1;)).is_empty());
    }

    #[test]
    fn loop_bindings() {
        let p: Pat = parse_quote!((i, Point { x, y: ref yy }, _));
        assert_eq!(names(bindings(&p)), ["i", "x", "yy"]);
    }
}
