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

use super::{FnCtx, Returns, Rewriter};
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
        Expr::Macro(m) => !m.mac.path.segments.last().is_some_and(|s| {
            matches!(
                s.ident.to_string().as_str(),
                "panic" | "unreachable" | "todo" | "unimplemented"
            )
        }),
        _ => true,
    }
}

fn frame_stmt() -> Stmt {
    let frame = syn::Ident::new(FRAME_VAR, proc_macro2::Span::call_site());
    syn::parse_quote!(let #frame = ::pylic::instrument::Frame::enter();)
}

impl Rewriter<'_> {
    /// FUNCDEF for a function or method body.
    pub(super) fn function(&mut self, sig: &Signature, block: &mut Block) {
        if sig.constness.is_some() {
            return;
        }
        let returns = Returns::of(&sig.output);
        let frame = block_has_try(block);
        let tail = match (&returns, block.stmts.last()) {
            (Returns::Typed(_) | Returns::Untyped, Some(Stmt::Expr(e, None)))
                if recordable_tail(e) =>
            {
                Some(Position::of(e.span()))
            }
            _ => None,
        };
        self.fns.push(FnCtx { returns, frame });
        self.visit_block_mut(block);
        if let Some(pos) = tail
            && let Some(Stmt::Expr(_, None)) = block.stmts.last()
            && let Some(Stmt::Expr(value, None)) = block.stmts.pop()
        {
            let (id, vars) = self.id_for(pos, Kind::Tail, &[]);
            let stmts = self.record_return(id, vars, value);
            block.stmts.extend(stmts);
        }
        if frame {
            block.stmts.insert(0, frame_stmt());
        }
        self.fns.pop();
    }

    /// FUNCDEF for a closure.
    pub(super) fn closure(&mut self, c: &mut syn::ExprClosure) {
        if c.constness.is_some() {
            return;
        }
        let returns = match &c.output {
            ReturnType::Type(_, ty) if !mentions_impl(ty) => Returns::Typed(ty.clone()),
            _ => Returns::Untyped,
        };
        let frame = expr_has_try(&c.body);
        self.fns.push(FnCtx { returns, frame });
        self.names.push("{closure}".to_string());
        self.visit_expr_mut(&mut c.body);
        self.names.pop();
        self.fns.pop();
        if frame {
            match &mut *c.body {
                Expr::Block(b) if b.label.is_none() => b.block.stmts.insert(0, frame_stmt()),
                body => {
                    let inner = std::mem::replace(body, syn::parse_quote!(()));
                    let stmt = frame_stmt();
                    *body = syn::parse_quote!({ #stmt #inner });
                }
            }
        }
    }

    /// FUNCDEF for an async block (function-like for `return` and `?`).
    pub(super) fn async_block(&mut self, a: &mut syn::ExprAsync) {
        let frame = block_has_try(&a.block);
        self.fns.push(FnCtx {
            returns: Returns::Untyped,
            frame,
        });
        self.visit_block_mut(&mut a.block);
        self.fns.pop();
        if frame {
            a.block.stmts.insert(0, frame_stmt());
        }
    }
}
