//! The Pylic transpiler: a source-to-source rewriter that applies Figure 6 of the paper
//! ("Pylic: leveraging source code for planning in structured environments") to a Rust crate,
//! producing an instrumented copy whose every executed `if`, `for` and `return` records a node
//! of Grammar 1 on the runtime's tape (`pylic` crate).
//!
//! Used from a build script in the manner of prost-build:
//!
//! ```no_run
//! pylic_transpiler::Transpiler::new("sims/marble_maze", "generated/marble_maze")
//!     .runtime_path("runtime")
//!     .run()
//!     .unwrap();
//! ```
//!
//! and from the `pylic-transpile` command line (same library). See [`rules`](crate) in the
//! source for one module per rule family; the robustness rule table is in the runtime's
//! `pylic::instrument::robustness` docs.
//!
//! # Labels
//! `// ID: name` on the line of an `if`, `while`, `for`, `return`, `?` or tail expression (or
//! alone on the line above it) gives its records that ID; `// ID: name [a, b.c]` also captures
//! `a` and `b.c` into prog_state. Unlabelled constructs get position-based IDs such as
//! `sim::simulate::if@14:9` (module, enclosing items, kind, line and column). A label that
//! names nothing, and a label used twice in one crate, are errors.

mod crate_copy;
mod delimiters;
mod error;
mod file;
mod labels;
mod manifest;
mod pass_through;
mod printing;
mod rules;

pub use crate_copy::{Report, Runtime, Transpiler};
pub use error::{Error, Position};
pub use file::{FileOutput, transpile_source};
pub use labels::Kind;
pub use pass_through::PassThrough;
pub use rules::Site;
