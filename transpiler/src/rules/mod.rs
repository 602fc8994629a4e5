//! The rewriter: one pass over a file's syntax tree applying Figure 6's rules, one module per
//! rule family (`funcdef`, `forloop`, `ifthen`, `ret`, `robustness`), plus `prog_state` for
//! what records capture.
//!
//! The pass runs twice per file: first in *collect* mode, to learn where every instrumented
//! construct starts (so that `// ID:` labels attach to the right one when several share a
//! line), then in *rewrite* mode with the labels resolved. Code that must stay constant
//! (`const`/`static` items, `const fn`, const blocks, array lengths, patterns, types,
//! attributes, macro bodies) is never entered, and every construct the rules do not cover is
//! copied through untouched.

mod attrs;
mod forloop;
mod funcdef;
mod ifthen;
pub(crate) mod prog_state;
mod ret;
pub(crate) mod robustness;
mod templates;

use crate::error::Position;
use crate::labels::{Attached, Kind};
use crate::pass_through::PassThrough;
use quote::ToTokens;
use std::collections::BTreeMap;
use syn::visit_mut::{self, VisitMut};
use syn::{Block, Expr, LitStr, Stmt, Type};

/// One instrumented construct, for the transpiler's report.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Site {
    /// The record ID: the label, or a position-based ID.
    pub id: String,
    /// What kind of construct.
    pub kind: Kind,
    /// Where the construct starts in its source file.
    pub position: Position,
    /// True when the ID comes from a `// ID:` label.
    pub labelled: bool,
    /// The expressions captured into prog_state at this record (besides the runtime's loop
    /// scopes and, for returns, the returned value).
    pub captures: Vec<String>,
    /// The names of the items enclosing it (inline modules, impl type or trait, functions, the
    /// function itself; closures add none), as in its position-based ID.
    pub item: Vec<String>,
}

pub(crate) enum Mode<'a> {
    Collect(Vec<(Position, Kind)>),
    Rewrite(&'a BTreeMap<Position, Attached>),
}

/// How returns of the current function are recorded.
#[derive(Clone)]
pub(crate) enum Returns {
    /// `-> T` with a nameable `T`: the value is captured by its type.
    Typed(Box<Type>),
    /// No declared type (closures) or `impl Trait`: the value is recorded by type name.
    Untyped,
    /// No return type: `return;` is recorded, the tail is not (it is usually a statement).
    Unit,
    /// `-> !` or otherwise not instrumented.
    Skip,
}

pub(crate) struct FnCtx {
    pub(crate) returns: Returns,
    /// The body contains `?`, so it has a `__pylic_frame`.
    pub(crate) frame: bool,
    /// Some construct of the body tests `__pylic_tracing`, which FUNCDEF then defines.
    pub(crate) uses_flag: std::cell::Cell<bool>,
    /// How many versioned `for` loops (see `forloop`) enclose the construct being rewritten:
    /// loops inside one are not versioned again.
    pub(crate) versioned: std::cell::Cell<usize>,
}

impl FnCtx {
    pub(crate) fn new(returns: Returns, frame: bool) -> FnCtx {
        FnCtx {
            returns,
            frame,
            uses_flag: std::cell::Cell::new(false),
            versioned: std::cell::Cell::new(0),
        }
    }
}

pub(crate) struct Rewriter<'a> {
    /// Module path of the file (for position-based IDs).
    module: String,
    /// The crate's functions and closures, when the whole crate was read first: loops then get
    /// the summary of their bodies that lets the runtime skip an iteration (see `forloop`).
    pub(crate) index: Option<&'a crate::reach::CrateIndex>,
    /// Names of the enclosing items (module, impl, function, closure).
    names: Vec<String>,
    pub(crate) mode: Mode<'a>,
    pub(crate) fns: Vec<FnCtx>,
    pub(crate) sites: Vec<Site>,
    /// What was copied through uninstrumented (counted in rewrite mode only).
    pub(crate) passed: PassThrough,
    /// Names in scope whose type may not be known yet (see `prog_state`): not captured by
    /// default.
    pub(crate) untyped: Vec<String>,
    /// Locals whose type only later code fixes (see `prog_state::inferred_later`): also in
    /// `untyped`; conditions reading them record a fixed magnitude.
    pub(crate) inferred: Vec<String>,
    /// Number of conditions instrumented so far (`if`, `while`), in either mode.
    pub(crate) conditions: usize,
    /// Number of `for` loops versioned so far (see `forloop`), in either mode.
    pub(crate) versioned_loops: usize,
    /// Number of `for` loops that may skip iterations (see `forloop`), in rewrite mode.
    pub(crate) skippable_loops: usize,
    /// Number of `for` loops instrumented so far, in either mode.
    pub(crate) loops: usize,
    /// Number of records spelt by the runtime's `traced!` macro so far (see `ifthen`).
    pub(crate) macro_records: usize,
}

impl<'a> Rewriter<'a> {
    pub(crate) fn new(module: &str, mode: Mode<'a>) -> Self {
        Rewriter {
            module: module.to_string(),
            index: None,
            names: Vec::new(),
            mode,
            fns: Vec::new(),
            sites: Vec::new(),
            passed: PassThrough::default(),
            untyped: Vec::new(),
            inferred: Vec::new(),
            conditions: 0,
            versioned_loops: 0,
            skippable_loops: 0,
            loops: 0,
            macro_records: 0,
        }
    }

    /// Drops the default captures whose root name may have no known type yet.
    pub(crate) fn typed_only(&self, mut vars: Vec<Expr>) -> Vec<Expr> {
        vars.retain(|v| prog_state::root(v).is_none_or(|r| !self.untyped.contains(&r)));
        vars
    }

    /// Counts a construct copied through uninstrumented (once: in rewrite mode).
    pub(crate) fn pass(&mut self, count: impl FnOnce(&mut PassThrough)) {
        if matches!(self.mode, Mode::Rewrite(_)) {
            count(&mut self.passed);
        }
    }

    /// The ID of the construct at `pos`, and the extra captures its label names.
    pub(crate) fn id_for(
        &mut self,
        pos: Position,
        kind: Kind,
        captures: &[Expr],
    ) -> (LitStr, Vec<Expr>) {
        let (id, extra, labelled) = match &mut self.mode {
            Mode::Collect(v) => {
                v.push((pos, kind));
                (String::new(), Vec::new(), false)
            }
            Mode::Rewrite(labels) => match labels.get(&pos) {
                Some(a) => (a.name.clone(), a.captures.clone(), true),
                None => (self.position_id(pos, kind), Vec::new(), false),
            },
        };
        let mut all = captures.to_vec();
        prog_state::merge(&mut all, &extra);
        if matches!(self.mode, Mode::Rewrite(_)) {
            self.sites.push(Site {
                id: id.clone(),
                kind,
                position: pos,
                labelled,
                captures: all
                    .iter()
                    .map(|e| e.to_token_stream().to_string().replace(' ', ""))
                    .collect(),
                item: self.names.clone(),
            });
        }
        (LitStr::new(&id, proc_macro2::Span::call_site()), all)
    }

    fn position_id(&self, pos: Position, kind: Kind) -> String {
        let mut path: Vec<&str> = Vec::new();
        if !self.module.is_empty() {
            path.push(&self.module);
        }
        path.extend(self.names.iter().map(String::as_str));
        if path.is_empty() {
            path.push("crate");
        }
        format!(
            "{}::{}@{}:{}",
            path.join("::"),
            kind.as_str(),
            pos.line,
            pos.column
        )
    }

    pub(crate) fn current(&self) -> Option<&FnCtx> {
        self.fns.last()
    }

    /// The expression that tells whether a tape is active: the enclosing function's
    /// `__pylic_tracing` (read once at its entry, see `funcdef`), or a thread-local read outside
    /// any function.
    pub(crate) fn flag(&self) -> Expr {
        match self.current() {
            Some(ctx) => {
                ctx.uses_flag.set(true);
                local_expr(funcdef::FLAG_VAR)
            }
            None => syn::parse_quote!(::pylic::tracing()),
        }
    }

    fn named<R>(&mut self, name: String, f: impl FnOnce(&mut Self) -> R) -> R {
        self.names.push(name);
        let r = f(self);
        self.names.pop();
        r
    }
}

/// `{ stmts }` as an expression, built as a tree. Parsing it from tokens would print and read
/// back every statement again, and an `if`'s statements hold all of its branches (nested `if`s
/// would be read back once per enclosing `if`); the tree is the one parsing gives.
pub(crate) fn block_expr(stmts: Vec<Stmt>) -> Expr {
    Expr::Block(syn::ExprBlock {
        attrs: Vec::new(),
        label: None,
        block: Block {
            brace_token: Default::default(),
            stmts,
        },
    })
}

/// The expression naming the local `name`, as `parse_quote!(#name)` gives it.
pub(crate) fn local_expr(name: &str) -> Expr {
    Expr::Path(syn::ExprPath {
        attrs: Vec::new(),
        qself: None,
        path: proc_macro2::Ident::new(name, proc_macro2::Span::call_site()).into(),
    })
}

/// The name of the placeholder in templates whose hole is filled with a tree afterwards (see
/// `ret::record_return`): the template is parsed alone, the value is moved in, not printed and
/// read back.
pub(crate) const HOLE: &str = "__pylic_hole";

/// Puts `value` in place of the initializer of `let .. = __pylic_hole;` (a parsed template).
pub(crate) fn fill_init(local: &mut Stmt, value: Expr) {
    if let Stmt::Local(syn::Local {
        init: Some(init), ..
    }) = local
    {
        *init.expr = value;
    }
}

/// The generated `if` of IFTHEN is `{ let __pylic_c = ...; if __pylic_c { .. } }`; in statement
/// position its two statements are spliced into the enclosing block.
fn splice(stmt: &Stmt) -> Option<&Block> {
    let Stmt::Expr(Expr::Block(b), _) = stmt else {
        return None;
    };
    if !b.attrs.is_empty() || b.label.is_some() || b.block.stmts.len() != 2 {
        return None;
    }
    let Stmt::Local(l) = &b.block.stmts[0] else {
        return None;
    };
    match &l.pat {
        syn::Pat::Ident(p) if p.ident == ifthen::COND_VAR || p.ident == ifthen::SITE_VAR => {
            Some(&b.block)
        }
        _ => None,
    }
}

/// The name an impl's self type gives its items' paths (the last segment of a path type).
pub(crate) fn type_name(ty: &Type) -> String {
    match ty {
        Type::Path(p) => p
            .path
            .segments
            .last()
            .map(|s| s.ident.to_string())
            .unwrap_or_default(),
        other => other.to_token_stream().to_string().replace(' ', ""),
    }
}

impl VisitMut for Rewriter<'_> {
    fn visit_item_fn_mut(&mut self, i: &mut syn::ItemFn) {
        let name = i.sig.ident.to_string();
        let lints = self.named(name, |s| s.function(&i.sig, &mut i.block));
        i.attrs.extend(lints);
    }

    fn visit_impl_item_fn_mut(&mut self, i: &mut syn::ImplItemFn) {
        let name = i.sig.ident.to_string();
        let lints = self.named(name, |s| s.function(&i.sig, &mut i.block));
        i.attrs.extend(lints);
    }

    fn visit_trait_item_fn_mut(&mut self, i: &mut syn::TraitItemFn) {
        let name = i.sig.ident.to_string();
        if let Some(block) = &mut i.default {
            let lints = self.named(name, |s| s.function(&i.sig, block));
            i.attrs.extend(lints);
        }
    }

    fn visit_item_impl_mut(&mut self, i: &mut syn::ItemImpl) {
        let name = type_name(&i.self_ty);
        self.named(name, |s| {
            for item in &mut i.items {
                s.visit_impl_item_mut(item);
            }
        });
    }

    fn visit_item_trait_mut(&mut self, i: &mut syn::ItemTrait) {
        let name = i.ident.to_string();
        self.named(name, |s| {
            for item in &mut i.items {
                s.visit_trait_item_mut(item);
            }
        });
    }

    fn visit_item_mod_mut(&mut self, i: &mut syn::ItemMod) {
        let name = i.ident.to_string();
        if let Some((_, items)) = &mut i.content {
            self.named(name, |s| {
                for item in items {
                    s.visit_item_mut(item);
                }
            });
        }
    }

    fn visit_block_mut(&mut self, b: &mut Block) {
        let scope = (self.untyped.len(), self.inferred.len());
        visit_mut::visit_block_mut(self, b);
        self.untyped.truncate(scope.0);
        self.inferred.truncate(scope.1);
        if b.stmts.iter().any(|s| splice(s).is_some()) {
            let mut out = Vec::with_capacity(b.stmts.len() + 2);
            for stmt in b.stmts.drain(..) {
                if splice(&stmt).is_none() {
                    out.push(stmt);
                    continue;
                }
                let Stmt::Expr(Expr::Block(inner), semi) = stmt else {
                    unreachable!()
                };
                let mut stmts = inner.block.stmts;
                if let Some(Stmt::Expr(_, s)) = stmts.last_mut() {
                    *s = semi;
                }
                out.extend(stmts);
            }
            b.stmts = out;
        }
    }

    fn visit_expr_mut(&mut self, e: &mut Expr) {
        match e {
            Expr::If(i) => {
                visit_mut::visit_expr_if_mut(self, i);
                // (The placeholder is overwritten right away.)
                let taken = std::mem::replace(
                    i,
                    syn::ExprIf {
                        attrs: Vec::new(),
                        if_token: Default::default(),
                        cond: Box::new(Expr::PLACEHOLDER),
                        then_branch: Block {
                            brace_token: Default::default(),
                            stmts: Vec::new(),
                        },
                        else_branch: None,
                    },
                );
                *e = self.rule_if(taken);
            }
            Expr::While(w) => {
                visit_mut::visit_expr_while_mut(self, w);
                self.rule_while(w);
            }
            Expr::ForLoop(f) => {
                // Loop variables of a `for` over a name of unknown type have unknown types too.
                let scope = (self.untyped.len(), self.inferred.len());
                let roots: Vec<String> = prog_state::reads(&f.expr)
                    .iter()
                    .filter_map(prog_state::root)
                    .collect();
                let bound: Vec<String> = prog_state::bindings(&f.pat)
                    .iter()
                    .filter_map(prog_state::root)
                    .collect();
                if roots.iter().any(|r| self.untyped.contains(r)) {
                    self.untyped.extend(bound.iter().cloned());
                }
                if roots.iter().any(|r| self.inferred.contains(r)) {
                    self.inferred.extend(bound);
                }
                // The original copy of a versioned loop is taken before anything in it is
                // rewritten, and so is the original body of a loop that may skip iterations.
                let original = self.begin_versioned(f);
                let skippable = self.begin_skippable(f);
                let first_site = self.sites.len();
                visit_mut::visit_expr_for_loop_mut(self, f);
                let skip = skippable.and_then(|s| self.end_skippable(s, first_site));
                if let Some(plan) = self.rule_for(f, skip) {
                    forloop::wrap_in_loop(e, plan);
                }
                self.untyped.truncate(scope.0);
                self.inferred.truncate(scope.1);
                if let Some(original) = original {
                    self.end_versioned(original, e);
                }
            }
            Expr::Return(r) => {
                visit_mut::visit_expr_return_mut(self, r);
                self.rule_return(r);
            }
            Expr::Try(t) => {
                visit_mut::visit_expr_try_mut(self, t);
                if let Some(new) = self.rule_try(t) {
                    *e = new;
                }
            }
            Expr::Closure(c) => self.closure(c),
            Expr::Async(a) => self.async_block(a),
            Expr::Repeat(r) => self.visit_expr_mut(&mut r.expr),
            Expr::Const(_) => self.pass(|p| p.const_contexts += 1),
            Expr::Match(_) => {
                self.pass(|p| p.matches += 1);
                visit_mut::visit_expr_mut(self, e);
            }
            Expr::Loop(_) => {
                self.pass(|p| p.loops += 1);
                visit_mut::visit_expr_mut(self, e);
            }
            _ => visit_mut::visit_expr_mut(self, e),
        }
    }

    fn visit_local_mut(&mut self, l: &mut syn::Local) {
        visit_mut::visit_local_mut(self, l);
        let names = prog_state::inferred_later(l);
        self.untyped.extend(names.iter().cloned());
        self.inferred.extend(names);
    }

    fn visit_macro_mut(&mut self, _: &mut syn::Macro) {
        self.pass(|p| p.macros += 1);
    }

    // Constant contexts and non-code: never instrumented.
    fn visit_item_const_mut(&mut self, _: &mut syn::ItemConst) {
        self.pass(|p| p.const_contexts += 1);
    }
    fn visit_item_static_mut(&mut self, _: &mut syn::ItemStatic) {
        self.pass(|p| p.const_contexts += 1);
    }
    fn visit_impl_item_const_mut(&mut self, _: &mut syn::ImplItemConst) {
        self.pass(|p| p.const_contexts += 1);
    }
    fn visit_trait_item_const_mut(&mut self, i: &mut syn::TraitItemConst) {
        if i.default.is_some() {
            self.pass(|p| p.const_contexts += 1);
        }
    }
    fn visit_type_mut(&mut self, _: &mut Type) {}
    fn visit_pat_mut(&mut self, _: &mut syn::Pat) {}
    fn visit_attribute_mut(&mut self, _: &mut syn::Attribute) {}
    fn visit_variant_mut(&mut self, _: &mut syn::Variant) {}
    fn visit_generics_mut(&mut self, _: &mut syn::Generics) {}
    fn visit_generic_argument_mut(&mut self, _: &mut syn::GenericArgument) {}
    fn visit_signature_mut(&mut self, _: &mut syn::Signature) {}
}
