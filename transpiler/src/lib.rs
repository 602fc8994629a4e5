//! The Pylic transpiler: a source-to-source rewriter that applies Figure 6 of the paper
//! ("Pylic: leveraging source code for planning in structured environments") to a Rust crate,
//! producing an instrumented copy whose every executed `if`, `for` and `return` records a node
//! of Grammar 1 on the runtime's tape (`pylic` crate).
//!
//! Used from a build script in the manner of prost-build: a module of one's own crate into
//! `OUT_DIR` (or a checked-in folder, [`Builder::out_dir`]), failing the build with
//! file:line:column on an error,
//!
//! ```no_run
//! // In build.rs's `fn main`; the crate then says include!(concat!(env!("OUT_DIR"), "/sim.rs")).
//! pylic_transpiler::compile("src/sim.rs");
//! ```
//!
//! or a whole simulator crate into a checked-in copy that keeps itself fresh (its own build
//! script re-instruments the source before cargo compiles it; see [`refresh`]):
//!
//! ```no_run
//! use pylic_transpiler::{Dependency, Transpiler};
//! Transpiler::new("sims/marble_maze", "generated/marble_maze")
//!     .runtime_path("runtime")
//!     .refresh_on_build(Dependency::Path("transpiler".into()))
//!     .run()
//!     .unwrap();
//! ```
//!
//! and from the `pylic-transpile` command line (same library). The source has one module per
//! rule family under `rules/`.
//!
//! # The rules, for real Rust
//!
//! | rule | construct | what the copy does |
//! |------|-----------|--------------------|
//! | FUNCDEF | `fn`, methods, trait default methods, nested `fn`, closures, async blocks | reads `::pylic::tracing()` once into `__pylic_tracing` (the "local handle to the tape"; the tape itself is per thread, so signatures stay as they are); a body with `?` gets a `__pylic_frame`; `const fn` is copied untouched |
//! | FORLOOP | `for pat in e { body }` | a guard at the top of every iteration records `ForIterStartNode` with the pattern's bindings and `ForIterEndNode` when the iteration ends, also by `continue`, `break`, `return` or `?`; the outermost loop of a function is versioned, `if !__pylic_tracing { the source's loop } else { instrumented }` (not when it holds items, statement macros or closures) |
//! | IFTHEN | `if`, `else if`, `while` | `let __pylic_c = if !__pylic_tracing { c } else { record(RBST(c)) }; if __pylic_c {..}`: one `IfNode` per evaluation, the branch taken on the original boolean |
//! | IFTHEN | `if let`, let-chains | the condition is kept; the `IfNode` is recorded inside the branches with robustness `+1` (matched) or `-1` |
//! | RETURN | `return e`, tail expression of a `fn` with a return type, `?` | `ReturnNode` with the returned value (captured by the declared type; by type name for `impl Trait` and untyped closures); a `?` that exits records through the frame |
//! | — | `match`, match guards, `loop`, `while let`, macro bodies, closure tails, constant contexts | copied through untouched (counted in [`PassThrough`]) |
//!
//! Boolean rules (RBST), evaluated once per operand, in order, short-circuit kept:
//!
//! | condition | robustness | at a tie (`a == b`) |
//! |-----------|------------|---------------------|
//! | `a < b` (RBSTLT) | `b - a` | `-TIE_MARGIN` |
//! | `a <= b` | `b - a` | `+TIE_MARGIN` |
//! | `a > b` | `a - b` | `-TIE_MARGIN` |
//! | `a >= b` | `a - b` | `+TIE_MARGIN` |
//! | `a == b` | `-abs(a - b)` | `+TIE_MARGIN` |
//! | `a != b` | `abs(a - b)` | `-TIE_MARGIN` |
//! | `p && q` (RBSTAND) | `min(p, q)`; `p` when `q` is skipped | |
//! | `p \|\| q` (RBSTOR) | `max(p, q)`; `p` when `q` is skipped | |
//! | `!p` (RBSTNOT) | `-p` | |
//! | any other `bool` | `+1` or `-1` | |
//!
//! Real operands (`nalgebra::RealField`: f32, f64, dual numbers) keep their type, so the
//! robustness carries derivatives; integers compare as `f64`; other types give `±1`. The margin
//! (`pylic::instrument::TIE_MARGIN`) keeps every atom's robustness non-zero and of the sign of its
//! outcome, and `min`/`max`/negation keep that for the whole condition (invariant 2).
//!
//! # prog_state
//! An `IfNode` captures the variables its condition reads (local names and field chains such as
//! `state.pos`), a `for` node its loop variables; every record also sees, through the runtime's
//! loop scopes, the variables of the iterations enclosing it at run time, across calls.
//!
//! # Labels
//! `// ID: name` on the line of an `if`, `while`, `for`, `return`, `?` or tail expression (or
//! alone on the line above it) gives its records that ID; `// ID: name [a, b.c]` also captures
//! `a` and `b.c` into prog_state. Unlabelled constructs get position-based IDs such as
//! `sim::simulate::if@14:9` (module, enclosing items, kind, line and column). A label that
//! names nothing, and a label used twice in one crate, are errors.

mod builder;
mod crate_copy;
mod delimiters;
mod error;
mod file;
mod labels;
mod manifest;
mod pass_through;
mod printing;
mod reach;
pub mod refresh;
mod rules;

pub use builder::{Builder, compile};
pub use crate_copy::{Dependency, Refresh, Report, Runtime, Transpiler};
pub use error::{Error, Position};
pub use file::{FileOutput, transpile_source, transpile_sources};
pub use labels::Kind;
pub use pass_through::PassThrough;
pub use rules::Site;
