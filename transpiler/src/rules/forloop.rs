//! FORLOOP: `for pat in obj { body }` records `ForIterStartNode` at the top of every iteration
//! and `ForIterEndNode` when it ends, by a guard whose drop records the end, so the end is
//! recorded however the body is left (`continue`, `break`, `return`, `?`).
//!
//! ```text
//! for i in 0..n {                          for i in 0..n {
//!     body                         =>          let __pylic_iter = ::pylic::instrument::Iteration::begin("id", ::pylic::site![__pylic_tracing; i]);
//! }                                            body
//!                                          }
//! ```
//!
//! The loop variables (every name the pattern binds, plus label captures) are captured once, at
//! the start, and shared by both records and by every record inside the iteration (the
//! runtime's loop scopes), so a body that moves a loop variable still compiles.

use super::Rewriter;
use super::prog_state;
use crate::error::Position;
use crate::labels::Kind;
use syn::ExprForLoop;

impl Rewriter<'_> {
    pub(super) fn rule_for(&mut self, f: &mut ExprForLoop) {
        let pos = Position::of(f.for_token.span);
        let vars = self.typed_only(prog_state::bindings(&f.pat));
        let (id, vars) = self.id_for(pos, Kind::For, &vars);
        let flag = self.flag();
        f.body.stmts.insert(
            0,
            syn::parse_quote!(
                let __pylic_iter = ::pylic::instrument::Iteration::begin(#id, ::pylic::site![#flag; #(#vars),*]);
            ),
        );
    }
}
