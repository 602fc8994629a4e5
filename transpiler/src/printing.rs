//! Printing the instrumented tree: prettyplease, except for what prettyplease cannot print.
//!
//! syn accepts, as `Verbatim` tokens, syntax it has no node for (`pub fn` inside a trait, a
//! `static` without a value, ...), and any tokens as the rules of a `macro_rules!`; prettyplease
//! panics on the forms it does not know (found by fuzzing). Rustc rejects most of them, but the
//! transpiler must not panic on any file syn parses and its output must parse again
//! (invariant 3). So a top-level item that contains such a node is printed as its token stream
//! (one line, spaces between tokens: still Rust that syn and rustc read the same way), and every
//! other item as prettyplease prints it. Files without such nodes are printed by prettyplease
//! whole, as before. Whatever prettyplease prints is parsed again; an item whose text does not
//! parse (a prettyplease bug: `let Some(z) = || { .. }.f() else { .. }` comes out with the
//! closure body in braces, which a `let`-`else` initializer may not end with) is printed as
//! tokens too.

use proc_macro2::{Spacing, TokenStream, TokenTree};
use quote::ToTokens;
use syn::visit::{self, Visit};
use syn::visit_mut::{self, VisitMut};

/// The source text of `file`.
///
/// Takes the tree by value: the closure-chain fix-up is applied to it in place (the tree is not
/// needed afterwards), which spares a deep copy of every file.
pub(crate) fn unparse(mut file: syn::File) -> String {
    ParenthesizeClosureChains.visit_file_mut(&mut file);
    if printable(|v| v.visit_file(&file)) {
        let text = prettyplease::unparse(&file);
        if syn::parse_file(&text).is_ok() {
            return text;
        }
    }
    let items = std::mem::take(&mut file.items);
    let head = file;
    let mut out = prettyplease::unparse(&head);
    let mut one = syn::File {
        shebang: None,
        frontmatter: None,
        attrs: Vec::new(),
        items: Vec::new(),
    };
    for item in items {
        one.items.push(item);
        let pretty = printable(|v| v.visit_item(&one.items[0]))
            .then(|| prettyplease::unparse(&one))
            .filter(|text| syn::parse_file(text).is_ok());
        let item = one.items.pop().expect("the item pushed above");
        match pretty {
            Some(text) => out.push_str(&text),
            None => {
                out.push_str(&item.to_token_stream().to_string());
                out.push('\n');
            }
        }
    }
    out
}

fn printable(visit: impl FnOnce(&mut Finder)) -> bool {
    let mut f = Finder(false);
    visit(&mut f);
    !f.0
}

/// Finds nodes that prettyplease may not print.
struct Finder(bool);

impl<'ast> Visit<'ast> for Finder {
    fn visit_item(&mut self, i: &'ast syn::Item) {
        match i {
            syn::Item::Verbatim(_) => self.0 = true,
            syn::Item::Macro(m)
                if m.ident.is_some()
                    && m.mac.path.is_ident("macro_rules")
                    && !macro_rules_printable(&m.mac.tokens) =>
            {
                self.0 = true
            }
            _ => visit::visit_item(self, i),
        }
    }
    fn visit_expr(&mut self, e: &'ast syn::Expr) {
        match e {
            syn::Expr::Verbatim(_) => self.0 = true,
            _ => visit::visit_expr(self, e),
        }
    }
    fn visit_foreign_item(&mut self, i: &'ast syn::ForeignItem) {
        match i {
            syn::ForeignItem::Verbatim(_) => self.0 = true,
            _ => visit::visit_foreign_item(self, i),
        }
    }
    fn visit_trait_item(&mut self, i: &'ast syn::TraitItem) {
        match i {
            syn::TraitItem::Verbatim(_) => self.0 = true,
            _ => visit::visit_trait_item(self, i),
        }
    }
    fn visit_impl_item(&mut self, i: &'ast syn::ImplItem) {
        match i {
            syn::ImplItem::Verbatim(_) => self.0 = true,
            _ => visit::visit_impl_item(self, i),
        }
    }
    fn visit_pat(&mut self, p: &'ast syn::Pat) {
        match p {
            syn::Pat::Verbatim(_) => self.0 = true,
            _ => visit::visit_pat(self, p),
        }
    }
    fn visit_type(&mut self, t: &'ast syn::Type) {
        match t {
            syn::Type::Verbatim(_) => self.0 = true,
            _ => visit::visit_type(self, t),
        }
    }
    fn visit_type_param_bound(&mut self, b: &'ast syn::TypeParamBound) {
        match b {
            syn::TypeParamBound::Verbatim(_) => self.0 = true,
            _ => visit::visit_type_param_bound(self, b),
        }
    }
}

/// True when the rules of a `macro_rules!` have the shape prettyplease's printer expects:
/// `(matcher) => {expansion}` separated (and optionally ended) by `;`.
fn macro_rules_printable(rules: &TokenStream) -> bool {
    #[derive(Clone, Copy, PartialEq)]
    enum State {
        Start,
        Matcher,
        Equal,
        Greater,
        Expander,
    }
    let mut state = State::Start;
    for tt in rules.clone() {
        state = match (state, &tt) {
            (State::Start, TokenTree::Group(_)) => State::Matcher,
            (State::Matcher, TokenTree::Punct(p))
                if p.as_char() == '=' && p.spacing() == Spacing::Joint =>
            {
                State::Equal
            }
            (State::Equal, TokenTree::Punct(p))
                if p.as_char() == '>' && p.spacing() == Spacing::Alone =>
            {
                State::Greater
            }
            (State::Greater, TokenTree::Group(_)) => State::Expander,
            (State::Expander, TokenTree::Punct(p))
                if p.as_char() == ';' && p.spacing() == Spacing::Alone =>
            {
                State::Start
            }
            _ => return false,
        };
    }
    true
}

/// A closure body such as `{ let a = 1; a }.max(2)` (a chain that starts with a block-like
/// expression): when prettyplease breaks it over lines it puts it in braces,
/// `|| { { .. }.max(2) }`, where the inner block is a statement and `.max` does not parse
/// (found by fuzzing). Parenthesizing the block-like start, `({ .. }).max(2)`, gives the same
/// program and prints in a form that parses.
struct ParenthesizeClosureChains;

impl VisitMut for ParenthesizeClosureChains {
    fn visit_expr_closure_mut(&mut self, c: &mut syn::ExprClosure) {
        visit_mut::visit_expr_closure_mut(self, c);
        if matches!(c.output, syn::ReturnType::Default)
            && !blocklike(&c.body)
            && let Some(start) = chain_start(&mut c.body)
            && blocklike(start)
        {
            let inner = std::mem::replace(start, syn::Expr::PLACEHOLDER);
            *start = syn::Expr::Paren(syn::ExprParen {
                attrs: Vec::new(),
                paren_token: Default::default(),
                expr: Box::new(inner),
            });
        }
    }
}

/// Expressions that, at the start of a statement, are parsed as a statement of their own.
pub(crate) fn blocklike(e: &syn::Expr) -> bool {
    matches!(
        e,
        syn::Expr::Block(_)
            | syn::Expr::If(_)
            | syn::Expr::Match(_)
            | syn::Expr::Loop(_)
            | syn::Expr::While(_)
            | syn::Expr::ForLoop(_)
            | syn::Expr::Unsafe(_)
            | syn::Expr::Const(_)
            | syn::Expr::TryBlock(_)
    )
}

/// The leftmost operand of a postfix or binary chain (`a` in `a.b().c? + d`), if `e` is one.
pub(crate) fn chain_start(e: &mut syn::Expr) -> Option<&mut syn::Expr> {
    let next = match e {
        syn::Expr::MethodCall(m) => &mut m.receiver,
        syn::Expr::Field(f) => &mut f.base,
        syn::Expr::Index(i) => &mut i.expr,
        syn::Expr::Try(t) => &mut t.expr,
        syn::Expr::Await(a) => &mut a.base,
        syn::Expr::Call(c) => &mut c.func,
        syn::Expr::Cast(c) => &mut c.expr,
        syn::Expr::Binary(b) => &mut b.left,
        syn::Expr::Assign(a) => &mut a.left,
        syn::Expr::Range(syn::ExprRange { start: Some(s), .. }) => s,
        _ => return None,
    };
    if chain_start(next).is_some() {
        chain_start(next)
    } else {
        Some(next)
    }
}
