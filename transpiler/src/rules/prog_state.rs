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
fn is_field_chain(e: &Expr) -> bool {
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
    fn loop_bindings() {
        let p: Pat = parse_quote!((i, Point { x, y: ref yy }, _));
        assert_eq!(names(bindings(&p)), ["i", "x", "yy"]);
    }
}
