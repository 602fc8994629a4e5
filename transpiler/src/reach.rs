//! What the records made while one iteration of a loop's body runs can be, read from the whole
//! crate: the summary ([`BodySummary`]) that lets the runtime run an iteration untraced when
//! the tape's record filter would keep nothing made inside it.
//!
//! A record filter keeps a record when one of its tests accepts it; a test is mostly a
//! conjunction of an ID and `variable <op> constant` conjuncts (Listing 2's `id ==
//! "collision_check" && i == 4 && t <= 60`). Whether a record inside an iteration passes such a
//! conjunct depends on the value its prog_state lookup finds for the variable: its own captures
//! first, then the loop iterations enclosing it, innermost first. So when nothing inside the
//! body captures the variable or binds it as a loop variable, every record inside reads the
//! same value, the iteration's (or an enclosing one's), known when the iteration begins; and
//! when nothing inside can have the test's ID, the test keeps nothing inside at all. The
//! runtime needs, per loop, every ID a record made inside may have and every name such a record
//! may bind, which is what this module computes:
//!
//! - the sites written in the body itself (their IDs and captures, exactly as the rewriter
//!   emits them);
//! - the sites of every crate function the body may call, transitively. Calls are resolved by
//!   name from the token streams, as a superset: `f(..)` and a bare `f` reach every crate
//!   function named `f`; `x.f(..)` every one named `f`; `T::f(..)` those named `f` whose owner
//!   (impl type, trait, module or enclosing function) is `T`, and every one named `f` when `T`
//!   is `Self`, `self`, `super`, `crate` or a name the crate introduces with `use .. as` or
//!   `type`; calls through other paths reach nothing in the crate (a foreign type's function);
//! - the sites of every function in a trait impl of the crate (an operator, `Drop` or `Clone`
//!   may call one without naming it) and of every closure not passed straight to an iterator
//!   or `Option` adapter (it may be called later, from anywhere), with what they may call.
//!
//! A loop gets no summary, and always runs instrumented, when the body or anything it may call
//! could run without end (`while`, `loop`: the step limit stops such a run only through its
//! records), or calls something not known by name: a local value (`f(x)` where no crate
//! function is named `f`), or the result of an expression (`(self.f)(x)`, `g()(x)`).
//!
//! What this cannot see: code outside the crate that calls back into it while the body runs
//! other than through the crate's trait impls and closures (a foreign trait implemented
//! outside the crate, whose method calls instrumented functions), and a local value that
//! shadows a crate function of the same name and is called (`f(x)` with a parameter `f` while
//! the crate also has a `fn f`: taken for the function). Simulators do not do that; the
//! differential tests compare filtered against whole traces on every case study.

use crate::error::Position;
use crate::rules::Site;
use proc_macro2::{Delimiter, Spacing, TokenStream, TokenTree};
use std::collections::{BTreeMap, BTreeSet};
use syn::visit::{self, Visit};

/// What a function, closure or loop body may call, and whether it may loop without end, read
/// from its tokens.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct Uses {
    /// Names used bare (`f(..)`, `f`): may be any crate function of that name.
    free: BTreeSet<String>,
    /// `T::f`: a function `f` of owner `T`.
    qualified: BTreeSet<(String, String)>,
    /// `.f`: a method (or field) `f`.
    methods: BTreeSet<String>,
    /// Bare lowercase names called (`f(..)`): a local value when no crate function has the name.
    called: BTreeSet<String>,
    /// A call of an expression's result (`(self.f)(x)`, `g()(x)`).
    opaque: bool,
    /// A `while` or `loop`.
    loops: bool,
}

/// Keywords that may stand before a parenthesised group without calling anything.
const KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern",
    "false", "fn", "for", "if", "impl", "in", "let", "match", "mod", "move", "mut", "pub", "ref",
    "return", "self", "Self", "static", "struct", "super", "trait", "true", "type", "unsafe",
    "use", "where", "yield",
];

/// Iterator and `Option` adapters that call the closure passed to them before they return (or
/// lazily, from the same expression's later adapters): such a closure runs inside its
/// enclosing function and is covered by that function's summary.
const ADAPTERS: &[&str] = &[
    "all",
    "and_then",
    "any",
    "filter",
    "filter_map",
    "find",
    "find_map",
    "flat_map",
    "fold",
    "for_each",
    "is_none_or",
    "is_some_and",
    "map",
    "map_or",
    "map_or_else",
    "max_by",
    "max_by_key",
    "min_by",
    "min_by_key",
    "or_else",
    "position",
    "retain",
    "scan",
    "skip_while",
    "sort_by",
    "sort_by_key",
    "sort_unstable_by",
    "sort_unstable_by_key",
    "take_while",
    "unwrap_or_else",
    "zip",
];

fn is_punct(t: Option<&TokenTree>, c: char) -> bool {
    matches!(t, Some(TokenTree::Punct(p)) if p.as_char() == c)
}

impl Uses {
    /// The uses in `tokens`.
    pub(crate) fn of(tokens: TokenStream) -> Uses {
        let mut u = Uses::default();
        u.scan(tokens);
        u
    }

    fn scan(&mut self, tokens: TokenStream) {
        let toks: Vec<TokenTree> = tokens.into_iter().collect();
        for (k, t) in toks.iter().enumerate() {
            let prev = k.checked_sub(1).and_then(|j| toks.get(j));
            let next = toks.get(k + 1);
            match t {
                TokenTree::Group(g) => {
                    let called = g.delimiter() == Delimiter::Parenthesis
                        && matches!(prev, Some(TokenTree::Group(p))
                            if matches!(p.delimiter(), Delimiter::Parenthesis | Delimiter::Bracket));
                    if called {
                        self.opaque = true;
                    }
                    self.scan(g.stream());
                }
                TokenTree::Ident(id) => {
                    let s = id.to_string();
                    if s == "while" || s == "loop" {
                        self.loops = true;
                        continue;
                    }
                    if KEYWORDS.contains(&s.as_str()) {
                        continue;
                    }
                    // `'label` is a `'` joined to an identifier: not a name.
                    if matches!(prev, Some(TokenTree::Punct(p))
                        if p.as_char() == '\'' && p.spacing() == Spacing::Joint)
                    {
                        continue;
                    }
                    let path = k >= 2
                        && is_punct(prev, ':')
                        && matches!(&toks[k - 2], TokenTree::Punct(p)
                            if p.as_char() == ':' && p.spacing() == Spacing::Joint);
                    if is_punct(prev, '.') {
                        self.methods.insert(s);
                    } else if path {
                        match k.checked_sub(3).map(|j| &toks[j]) {
                            Some(TokenTree::Ident(owner)) => {
                                self.qualified.insert((owner.to_string(), s));
                            }
                            // `::f`, `<T as Tr>::f`, `T<U>::f`: any function named `f`.
                            _ => {
                                self.free.insert(s);
                            }
                        }
                    } else {
                        let call = matches!(next, Some(TokenTree::Group(g))
                            if g.delimiter() == Delimiter::Parenthesis);
                        if call && s.starts_with(|c: char| c.is_lowercase() || c == '_') {
                            self.called.insert(s.clone());
                        }
                        self.free.insert(s);
                    }
                }
                _ => {}
            }
        }
    }
}

/// A function of a file: its item path (as the rewriter names it: modules, impl type or trait,
/// enclosing functions, its own name) and what it may call.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct FnFacts {
    item: Vec<String>,
    /// A function of a trait impl (`impl Tr for T`).
    trait_impl: bool,
    uses: Uses,
}

/// A closure (or async block) that may be called from anywhere: where it is, and what it may
/// call.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct ClosureFacts {
    start: Position,
    end: Position,
    uses: Uses,
}

/// What one file contributes to a [`CrateIndex`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FileFacts {
    module: String,
    fns: Vec<FnFacts>,
    closures: Vec<ClosureFacts>,
    /// Names introduced by `use .. as name` and `type name = ..`.
    aliases: BTreeSet<String>,
}

impl FileFacts {
    /// The facts of a parsed file whose module path is `module`.
    pub(crate) fn of(file: &syn::File, module: &str) -> FileFacts {
        let mut v = FactsVisitor {
            facts: FileFacts {
                module: module.to_string(),
                ..FileFacts::default()
            },
            names: Vec::new(),
            trait_impl: false,
        };
        v.visit_file(file);
        v.facts
    }
}

struct FactsVisitor {
    facts: FileFacts,
    names: Vec<String>,
    trait_impl: bool,
}

impl FactsVisitor {
    fn function(&mut self, name: String, block: &syn::Block) {
        self.names.push(name);
        self.facts.fns.push(FnFacts {
            item: self.names.clone(),
            trait_impl: self.trait_impl,
            uses: Uses::of(quote::ToTokens::to_token_stream(block)),
        });
        // Items nested in the body belong to no trait impl.
        let outer = std::mem::replace(&mut self.trait_impl, false);
        self.visit_block(block);
        self.trait_impl = outer;
        self.names.pop();
    }

    fn escaping(&mut self, span: proc_macro2::Span, tokens: TokenStream) {
        self.facts.closures.push(ClosureFacts {
            start: Position::of(span),
            end: Position::end_of(span),
            uses: Uses::of(tokens),
        });
    }
}

impl<'ast> Visit<'ast> for FactsVisitor {
    fn visit_item_fn(&mut self, i: &'ast syn::ItemFn) {
        self.function(i.sig.ident.to_string(), &i.block);
    }
    fn visit_impl_item_fn(&mut self, i: &'ast syn::ImplItemFn) {
        self.function(i.sig.ident.to_string(), &i.block);
    }
    fn visit_trait_item_fn(&mut self, i: &'ast syn::TraitItemFn) {
        if let Some(block) = &i.default {
            self.function(i.sig.ident.to_string(), block);
        }
    }
    fn visit_item_impl(&mut self, i: &'ast syn::ItemImpl) {
        self.names.push(crate::rules::type_name(&i.self_ty));
        let outer = std::mem::replace(&mut self.trait_impl, i.trait_.is_some());
        for item in &i.items {
            self.visit_impl_item(item);
        }
        self.trait_impl = outer;
        self.names.pop();
    }
    fn visit_item_trait(&mut self, i: &'ast syn::ItemTrait) {
        self.names.push(i.ident.to_string());
        for item in &i.items {
            self.visit_trait_item(item);
        }
        self.names.pop();
    }
    fn visit_item_mod(&mut self, i: &'ast syn::ItemMod) {
        if let Some((_, items)) = &i.content {
            self.names.push(i.ident.to_string());
            for item in items {
                self.visit_item(item);
            }
            self.names.pop();
        }
    }
    fn visit_use_rename(&mut self, i: &'ast syn::UseRename) {
        self.facts.aliases.insert(i.rename.to_string());
    }
    fn visit_item_type(&mut self, i: &'ast syn::ItemType) {
        self.facts.aliases.insert(i.ident.to_string());
    }
    fn visit_expr_method_call(&mut self, m: &'ast syn::ExprMethodCall) {
        self.visit_expr(&m.receiver);
        let adapter = ADAPTERS.iter().any(|a| m.method == a);
        for arg in &m.args {
            match arg {
                // Called before the adapter chain's expression is done: part of its function.
                syn::Expr::Closure(c) if adapter => self.visit_expr(&c.body),
                other => self.visit_expr(other),
            }
        }
    }
    fn visit_expr_closure(&mut self, c: &'ast syn::ExprClosure) {
        self.escaping(
            syn::spanned::Spanned::span(c),
            quote::ToTokens::to_token_stream(&c.body),
        );
        visit::visit_expr_closure(self, c);
    }
    fn visit_expr_async(&mut self, a: &'ast syn::ExprAsync) {
        self.escaping(
            syn::spanned::Spanned::span(a),
            quote::ToTokens::to_token_stream(&a.block),
        );
        visit::visit_expr_async(self, a);
    }
}

/// What a loop body's records may be (see the module docs): every ID and every bound name.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct BodySummary {
    pub(crate) ids: BTreeSet<String>,
    pub(crate) names: BTreeSet<String>,
}

impl BodySummary {
    fn add(&mut self, site: &Site) {
        self.ids.insert(site.id.clone());
        self.names.extend(site.captures.iter().cloned());
    }
}

/// The most IDs, and the most names, a loop's summary may hold: a body that reaches more (much
/// of a large crate) is always traced, which bounds the generated code and the transpiler's
/// time (every loop's summary is a walk over what it reaches).
pub(crate) const MAX_SUMMARY: usize = 64;

/// A crate function (or a closure), with what its own sites record.
#[derive(Clone, Debug)]
struct Entry {
    owner: String,
    name: String,
    uses: Uses,
    records: BodySummary,
}

/// Every function and closure of a crate with what it may call and what its sites record: what
/// [`CrateIndex::summary`] resolves a loop body's calls against.
#[derive(Clone, Debug, Default)]
pub struct CrateIndex {
    fns: Vec<Entry>,
    by_name: BTreeMap<String, Vec<usize>>,
    /// Trait-impl functions and free closures: reached from every body.
    always: Vec<Entry>,
    /// Owners that may stand for any owner (`Self`, aliases).
    wildcards: BTreeSet<String>,
    /// What every body reaches ([`CrateIndex::reached_by_all`]), computed once.
    base: Option<(Vec<bool>, BodySummary)>,
}

impl CrateIndex {
    /// The index of a crate from each file's facts and sites (phase one of a crate's
    /// transpilation: the files instrumented without it).
    pub(crate) fn new<'a>(files: impl IntoIterator<Item = (&'a FileFacts, &'a [Site])>) -> Self {
        let mut index = CrateIndex {
            wildcards: ["Self", "self", "super", "crate"]
                .iter()
                .map(|s| s.to_string())
                .collect(),
            ..CrateIndex::default()
        };
        for (facts, sites) in files {
            index.wildcards.extend(facts.aliases.iter().cloned());
            let module_owner = facts
                .module
                .rsplit("::")
                .next()
                .filter(|m| !m.is_empty())
                .unwrap_or("crate")
                .to_string();
            // A closure's sites belong to the function that holds it (its ID path goes on with
            // `{closure}`): it runs when that function runs, or escapes and is reached anyway.
            let mut by_item: BTreeMap<Vec<&str>, BodySummary> = BTreeMap::new();
            for site in sites {
                let named = site
                    .item
                    .iter()
                    .map(String::as_str)
                    .filter(|n| !n.starts_with('{'))
                    .collect();
                by_item.entry(named).or_default().add(site);
            }
            for f in &facts.fns {
                let owner = match f.item.len() {
                    0 | 1 => module_owner.clone(),
                    n => f.item[n - 2].clone(),
                };
                let entry = Entry {
                    owner,
                    name: f.item.last().cloned().unwrap_or_default(),
                    uses: f.uses.clone(),
                    records: by_item
                        .get(&f.item.iter().map(String::as_str).collect::<Vec<_>>())
                        .cloned()
                        .unwrap_or_default(),
                };
                if f.trait_impl {
                    index.always.push(entry.clone());
                }
                index
                    .by_name
                    .entry(entry.name.clone())
                    .or_default()
                    .push(index.fns.len());
                index.fns.push(entry);
            }
            for c in &facts.closures {
                let mut records = BodySummary::default();
                for s in sites {
                    if c.start <= s.position && s.position <= c.end {
                        records.add(s);
                    }
                }
                index.always.push(Entry {
                    owner: String::new(),
                    name: String::new(),
                    uses: c.uses.clone(),
                    records,
                });
            }
        }
        index.base = index.reached_by_all();
        index
    }

    /// False when no loop body of the crate can get a summary: what every body reaches (its
    /// trait-impl functions and free closures) may loop without end, calls a value, or records
    /// too much. A file's loops then never skip, and a second pass over it changes nothing.
    pub(crate) fn may_skip(&self) -> bool {
        self.base.is_some()
    }

    /// The summary of a loop body that uses `uses` and holds the sites `direct`, or `None`
    /// when the body may not be run untraced (see the module docs) or its summary would hold
    /// more than [`MAX_SUMMARY`] IDs or names.
    pub(crate) fn summary(&self, uses: &Uses, direct: &[Site]) -> Option<BodySummary> {
        let (reached, mut out) = self.base.clone()?;
        for s in direct {
            out.add(s);
        }
        self.close(reached, out, vec![uses]).map(|(_, out)| out)
    }

    /// What every body reaches: the trait-impl functions and free closures, with everything
    /// they may call (`None` when one of them may loop without end or calls a value).
    fn reached_by_all(&self) -> Option<(Vec<bool>, BodySummary)> {
        let mut out = BodySummary::default();
        for e in &self.always {
            out.ids.extend(e.records.ids.iter().cloned());
            out.names.extend(e.records.names.iter().cloned());
        }
        let pending = self.always.iter().map(|e| &e.uses).collect();
        self.close(vec![false; self.fns.len()], out, pending)
    }

    /// Adds to `out` the records of every function `pending` may call, transitively, that
    /// `reached` does not hold yet.
    fn close<'s>(
        &'s self,
        mut reached: Vec<bool>,
        mut out: BodySummary,
        mut pending: Vec<&'s Uses>,
    ) -> Option<(Vec<bool>, BodySummary)> {
        while let Some(u) = pending.pop() {
            if u.loops || u.opaque || u.called.iter().any(|c| !self.by_name.contains_key(c)) {
                return None;
            }
            if out.ids.len() > MAX_SUMMARY || out.names.len() > MAX_SUMMARY {
                return None;
            }
            let named = u.free.iter().chain(&u.methods).map(|n| (None, n));
            let owned = u.qualified.iter().map(|(o, n)| (Some(o), n));
            for (owner, name) in named.chain(owned) {
                let Some(candidates) = self.by_name.get(name) else {
                    continue;
                };
                for &k in candidates {
                    let e = &self.fns[k];
                    let matches = owner.is_none_or(|o| self.wildcards.contains(o) || *o == e.owner);
                    if matches && !reached[k] {
                        reached[k] = true;
                        out.ids.extend(e.records.ids.iter().cloned());
                        out.names.extend(e.records.names.iter().cloned());
                        pending.push(&e.uses);
                    }
                }
            }
        }
        (out.ids.len() <= MAX_SUMMARY && out.names.len() <= MAX_SUMMARY).then_some((reached, out))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uses(src: &str) -> Uses {
        Uses::of(src.parse().unwrap())
    }

    #[test]
    fn calls_are_read_from_tokens() {
        let u = uses("let a = f(x); b.g(1); T::h(); Self::k(); crate::m::n(); v[0]; z.0;");
        assert!(u.free.contains("f") && u.free.contains("x") && u.called.contains("f"));
        assert!(u.methods.contains("g"));
        assert!(u.qualified.contains(&("T".into(), "h".into())));
        assert!(u.qualified.contains(&("Self".into(), "k".into())));
        assert!(u.qualified.contains(&("m".into(), "n".into())));
        assert!(!u.opaque && !u.loops);
        assert!(!u.called.contains("x"));
    }

    #[test]
    fn calls_of_values_and_endless_loops_are_seen() {
        assert!(uses("(self.f)(x)").opaque);
        assert!(uses("g()(x)").opaque);
        assert!(uses("fs[0](x)").opaque);
        assert!(!uses("if (a) { b }").opaque);
        assert!(uses("while x < 1.0 { x += 1.0 }").loops);
        assert!(uses("loop { break }").loops);
        assert!(!uses("'outer: for i in 0..3 { continue 'outer; }").loops);
        // Keywords before a group call nothing.
        assert!(uses("if (a) {} match (x) {} return (y)").called.is_empty());
    }
}
