//! FUNCDEF: functions, methods, trait default methods, nested functions, closures and async
//! blocks.
//!
//! Figure 6 introduces a tape variable into every function. Here the tape is ambient (one per
//! thread, made active by `pylic::trace`), so signatures stay as they are and FUNCDEF only
//! sets up what the other rules need inside the body: how returns are recorded (by the declared
//! return type, see [`Returns`]), and, when the body contains `?`, a `__pylic_frame` whose drop
//! records a `?` exit. `const fn` is copied through untouched (the runtime is not `const`).
//! Closures and async blocks are function-like for `return` and `?`; their tail values are not
//! recorded (they are expressions, often iterator adaptors, and would flood the trace).

use super::{FnCtx, Returns, Rewriter, prog_state};
use crate::error::Position;
use crate::labels::Kind;
use syn::spanned::Spanned;
use syn::visit::{self, Visit};
use syn::visit_mut::VisitMut;
use syn::{Block, Expr, ReturnType, Signature, Stmt, Type};

/// Name of the frame variable introduced into bodies that contain `?`.
pub(crate) const FRAME_VAR: &str = "__pylic_frame";

impl Returns {
    fn of(output: &ReturnType) -> Returns {
        match output {
            ReturnType::Default => Returns::Unit,
            ReturnType::Type(_, ty) => match &**ty {
                Type::Never(_) => Returns::Skip,
                t if mentions_impl(t) => Returns::Untyped,
                t => Returns::Typed(Box::new(t.clone())),
            },
        }
    }
}

fn mentions_impl(ty: &Type) -> bool {
    struct Finder(bool);
    impl<'ast> Visit<'ast> for Finder {
        fn visit_type_impl_trait(&mut self, _: &'ast syn::TypeImplTrait) {
            self.0 = true;
        }
        fn visit_type_infer(&mut self, _: &'ast syn::TypeInfer) {
            self.0 = true;
        }
        fn visit_type_macro(&mut self, _: &'ast syn::TypeMacro) {
            self.0 = true;
        }
    }
    let mut f = Finder(false);
    f.visit_type(ty);
    f.0
}

/// Finds `?` in a body, not inside closures, async blocks, nested items or macros (each of those
/// has its own frame or none).
struct TryFinder(bool);

impl<'ast> Visit<'ast> for TryFinder {
    fn visit_expr_try(&mut self, _: &'ast syn::ExprTry) {
        self.0 = true;
    }
    fn visit_expr_closure(&mut self, _: &'ast syn::ExprClosure) {}
    fn visit_expr_async(&mut self, _: &'ast syn::ExprAsync) {}
    fn visit_expr_const(&mut self, _: &'ast syn::ExprConst) {}
    fn visit_item(&mut self, _: &'ast syn::Item) {}
    fn visit_expr(&mut self, e: &'ast Expr) {
        if !self.0 {
            visit::visit_expr(self, e);
        }
    }
}

fn block_has_try(b: &Block) -> bool {
    let mut f = TryFinder(false);
    f.visit_block(b);
    f.0
}

fn expr_has_try(e: &Expr) -> bool {
    let mut f = TryFinder(false);
    f.visit_expr(e);
    f.0
}

/// Tail expressions that are not values worth recording: they diverge or are already recorded.
fn recordable_tail(e: &Expr) -> bool {
    match e {
        Expr::Return(_) | Expr::Break(_) | Expr::Continue(_) => false,
        Expr::Loop(l) => loop_breaks(l),
        Expr::Macro(m) => expression_macro(m),
        _ => true,
    }
}

/// True for the standard macros known to expand to one expression (`vec!`, `format!`,
/// `matches!`, ...). Others are not moved out of the tail: a macro in statement position may
/// expand to statements or to a block with inner attributes (`{ #![allow(..)] .. }`, as
/// memchr's `unsafe_ifunc!`), which is rejected as an expression ("attributes on expressions
/// are experimental"); `panic!` and its kin never give a value.
fn expression_macro(m: &syn::ExprMacro) -> bool {
    m.mac.path.segments.last().is_some_and(|s| {
        matches!(
            s.ident.to_string().as_str(),
            "vec"
                | "format"
                | "format_args"
                | "matches"
                | "concat"
                | "stringify"
                | "env"
                | "option_env"
                | "include_str"
                | "include_bytes"
                | "line"
                | "column"
                | "file"
                | "module_path"
                | "cfg"
                | "write"
                | "writeln"
                | "dbg"
        )
    })
}

/// True for a tail macro that [`recordable_tail`] leaves alone although it may give a value.
fn unknown_macro(e: &Expr) -> bool {
    match e {
        Expr::Macro(m) => {
            !expression_macro(m)
                && !m.mac.path.segments.last().is_some_and(|s| {
                    matches!(
                        s.ident.to_string().as_str(),
                        "panic" | "unreachable" | "todo" | "unimplemented"
                    )
                })
        }
        _ => false,
    }
}

/// The expressions that may be a body's value: its last statement when it is an expression
/// without `;`, and, when that one has a `#[cfg]`, the `cfg`'d expression statements without `;`
/// right before it (`#[cfg(a)] { x } #[cfg(b)] { y }`: whichever configuration is built, one of
/// them is the tail). Given as (index from the end, position), before the body is rewritten:
/// the rules keep `cfg`'d statements one statement each, so the indices from the end hold.
fn tail_candidates(stmts: &[Stmt]) -> Vec<(usize, Position)> {
    let mut out = Vec::new();
    for (from_end, stmt) in stmts.iter().rev().enumerate() {
        let Stmt::Expr(e, None) = stmt else { break };
        if from_end > 0 && !super::attrs::has_cfg(e) {
            break;
        }
        if recordable_tail(e) {
            out.push((from_end, Position::of(e.span())));
        }
        if !super::attrs::has_cfg(e) {
            break;
        }
    }
    out
}

/// True when a `loop` can complete: its body has a `break` that leaves it (an unlabelled one
/// outside nested loops, closures and items, or one naming its label). A `loop` without one
/// never gives a value, so recording "its value" would be unreachable code.
fn loop_breaks(l: &syn::ExprLoop) -> bool {
    struct Breaks<'l> {
        label: Option<&'l syn::Lifetime>,
        depth: usize,
        found: bool,
    }
    impl<'ast> Visit<'ast> for Breaks<'_> {
        fn visit_expr_break(&mut self, b: &'ast syn::ExprBreak) {
            match &b.label {
                None if self.depth == 0 => self.found = true,
                Some(l) if Some(l) == self.label => self.found = true,
                _ => {}
            }
            visit::visit_expr_break(self, b);
        }
        fn visit_expr_loop(&mut self, e: &'ast syn::ExprLoop) {
            self.depth += 1;
            visit::visit_expr_loop(self, e);
            self.depth -= 1;
        }
        fn visit_expr_while(&mut self, e: &'ast syn::ExprWhile) {
            self.depth += 1;
            visit::visit_expr_while(self, e);
            self.depth -= 1;
        }
        fn visit_expr_for_loop(&mut self, e: &'ast syn::ExprForLoop) {
            self.depth += 1;
            visit::visit_expr_for_loop(self, e);
            self.depth -= 1;
        }
        fn visit_expr_closure(&mut self, _: &'ast syn::ExprClosure) {}
        fn visit_expr_async(&mut self, _: &'ast syn::ExprAsync) {}
        fn visit_item(&mut self, _: &'ast syn::Item) {}
        fn visit_macro(&mut self, m: &'ast syn::Macro) {
            // A macro may expand to `break`: assume it can.
            self.found |= m.tokens.to_string().contains("break");
        }
    }
    let mut b = Breaks {
        label: l.label.as_ref().map(|l| &l.name),
        depth: 0,
        found: false,
    };
    b.visit_block(&l.body);
    b.found
}

/// `#[allow(unconditional_panic, arithmetic_overflow)]`, for functions with instrumented
/// conditions. A condition that is a compile-time constant (`if DIM == 3 { v[2] }` with
/// `v: [f64; DIM]` and `DIM = 2`) becomes a run-time value once it is recorded, so the branch it
/// rules out looks reachable to rustc's const-propagation lints, which are deny by default and
/// would reject code that never runs. The branch is still taken on the original boolean, so the
/// attribute hides nothing that could happen: the original compiled, so these lints found
/// nothing in it.
pub(crate) fn allow_constant_branch_lints() -> syn::Attribute {
    super::templates::allow_constant_branch_lints()
}

/// `#[allow(clippy::collapsible_if, clippy::collapsible_else_if)]`, for functions with a
/// versioned loop (see `forloop`). The loop's original copy is the source without its
/// comments, and clippy does not suggest collapsing `if`s that a comment separates (a `// ID:`
/// label often does): without the comment the copy would get a lint the source does not.
pub(crate) fn allow_copied_loop_lints() -> syn::Attribute {
    super::templates::allow_copied_loop_lints()
}

/// `#[allow(clippy::suspicious_else_formatting)]`, for functions with a record spelt by the
/// runtime's `traced!` macro (see `ifthen`): the printer lays out macro arguments as tokens,
/// which may break a line between `}` and `else`, and clippy lints the layout.
pub(crate) fn allow_macro_record_lints() -> syn::Attribute {
    syn::parse_quote!(#[allow(clippy::suspicious_else_formatting)])
}

/// Name of the local that holds whether a tape is active, read once at function entry.
pub(crate) const FLAG_VAR: &str = "__pylic_tracing";

/// The statements FUNCDEF puts at the top of a body: `__pylic_tracing` when a construct tests
/// it, and the `?` frame.
fn prelude(ctx: &FnCtx) -> Vec<Stmt> {
    let mut out = Vec::new();
    if ctx.uses_flag.get() || ctx.frame {
        out.push(super::templates::flag_local());
    }
    if ctx.frame {
        out.push(super::templates::frame_local());
    }
    out
}

/// Puts the prelude at the top of a closure's or async block's body.
fn with_prelude(body: &mut Expr, prelude: Vec<Stmt>) {
    if prelude.is_empty() {
        return;
    }
    match body {
        Expr::Block(b) if b.label.is_none() && b.attrs.is_empty() => {
            b.block.stmts.splice(0..0, prelude);
        }
        body => {
            let mut inner = std::mem::replace(body, Expr::PLACEHOLDER);
            // As the tail of a block, `{ .. } > x` or `match e { .. }.f()` would start with a
            // statement of its own (found by fuzzing): parenthesize the block-like start.
            if !crate::printing::blocklike(&inner)
                && let Some(start) = crate::printing::chain_start(&mut inner)
                && crate::printing::blocklike(start)
            {
                let first = std::mem::replace(start, Expr::PLACEHOLDER);
                *start = Expr::Paren(syn::ExprParen {
                    attrs: Vec::new(),
                    paren_token: Default::default(),
                    expr: Box::new(first),
                });
            }
            let mut stmts = prelude;
            stmts.push(Stmt::Expr(inner, None));
            *body = Expr::Block(syn::ExprBlock {
                attrs: Vec::new(),
                label: None,
                block: syn::Block {
                    brace_token: Default::default(),
                    stmts,
                },
            });
        }
    }
}

impl Rewriter<'_> {
    /// FUNCDEF for a function or method body. Returns the lint attributes the function gets:
    /// [`allow_constant_branch_lints`] when a condition in the body (not in a nested item) was
    /// instrumented, [`allow_copied_loop_lints`] when a loop in it was versioned.
    pub(super) fn function(&mut self, sig: &Signature, block: &mut Block) -> Vec<syn::Attribute> {
        if sig.constness.is_some() {
            self.pass(|p| p.const_fns += 1);
            return Vec::new();
        }
        let conditions = self.conditions;
        let versioned_loops = self.versioned_loops;
        let macro_records = self.macro_records;
        let returns = Returns::of(&sig.output);
        match returns {
            Returns::Unit => self.pass(|p| p.unit_fn_ends += 1),
            Returns::Skip => self.pass(|p| p.diverging += 1),
            _ => {}
        }
        let frame = block_has_try(block);
        let tails = match returns {
            Returns::Typed(_) | Returns::Untyped => tail_candidates(&block.stmts),
            _ => Vec::new(),
        };
        if matches!(returns, Returns::Typed(_) | Returns::Untyped)
            && let Some(Stmt::Expr(e, None)) = block.stmts.last()
            && !recordable_tail(e)
        {
            if unknown_macro(e) {
                self.pass(|p| p.macro_tails += 1);
            } else {
                self.pass(|p| p.diverging += 1);
            }
        }
        self.fns.push(FnCtx::new(returns, frame));
        self.visit_block_mut(block);
        for (from_end, pos) in tails {
            let Some(index) = block.stmts.len().checked_sub(from_end + 1) else {
                continue;
            };
            let Stmt::Expr(value, None) = &mut block.stmts[index] else {
                continue;
            };
            let mut value = std::mem::replace(value, Expr::PLACEHOLDER);
            let attrs = super::attrs::take(&mut value);
            let (id, vars) = self.id_for(pos, Kind::Tail, &[]);
            let stmts = self.record_return(id, vars, value);
            if attrs.is_empty() && from_end == 0 {
                block.stmts.splice(index.., stmts);
            } else {
                // `#[cfg(..)] { tail }`: the attributes go on a block holding the recording,
                // which stays where the tail was (a tail that cfg removes leaves an earlier
                // cfg'd candidate as the tail, recorded the same way).
                let wrapped = Expr::Block(syn::ExprBlock {
                    attrs,
                    label: None,
                    block: Block {
                        brace_token: Default::default(),
                        stmts,
                    },
                });
                block.stmts[index] = Stmt::Expr(wrapped, None);
            }
        }
        if let Some(ctx) = self.fns.pop() {
            block.stmts.splice(0..0, prelude(&ctx));
        }
        // Conditions and loops of nested items count for those items only.
        let mut lints = Vec::new();
        if self.conditions > conditions {
            lints.push(allow_constant_branch_lints());
        }
        if self.versioned_loops > versioned_loops {
            lints.push(allow_copied_loop_lints());
        }
        if self.macro_records > macro_records {
            lints.push(allow_macro_record_lints());
        }
        self.conditions = conditions;
        self.versioned_loops = versioned_loops;
        self.macro_records = macro_records;
        lints
    }

    /// FUNCDEF for a closure.
    pub(super) fn closure(&mut self, c: &mut syn::ExprClosure) {
        if c.constness.is_some() {
            self.pass(|p| p.const_fns += 1);
            return;
        }
        self.pass(|p| p.closure_tails += 1);
        let returns = match &c.output {
            ReturnType::Type(_, ty) if !mentions_impl(ty) => Returns::Typed(ty.clone()),
            _ => Returns::Untyped,
        };
        let frame = expr_has_try(&c.body);
        self.fns.push(FnCtx::new(returns, frame));
        self.names.push("{closure}".to_string());
        let scope = self.untyped.len();
        self.untyped.extend(prog_state::untyped_params(c));
        self.visit_expr_mut(&mut c.body);
        self.untyped.truncate(scope);
        self.names.pop();
        if let Some(ctx) = self.fns.pop() {
            with_prelude(&mut c.body, prelude(&ctx));
        }
    }

    /// FUNCDEF for an async block (function-like for `return` and `?`).
    pub(super) fn async_block(&mut self, a: &mut syn::ExprAsync) {
        let frame = block_has_try(&a.block);
        self.pass(|p| p.closure_tails += 1);
        self.fns.push(FnCtx::new(Returns::Untyped, frame));
        self.visit_block_mut(&mut a.block);
        if let Some(ctx) = self.fns.pop() {
            a.block.stmts.splice(0..0, prelude(&ctx));
        }
    }
}
