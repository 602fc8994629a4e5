//! Execution traces (Grammar 1) and the thread's active tape.

pub(crate) mod filter;
mod node;
pub(crate) mod tape;
mod value;

pub use filter::RecordFilter;
pub use node::{NodeKind, NodeRef, Record, Trace};
pub use tape::{LimitExceeded, Tracer, trace, tracing};
pub(crate) use value::Slot;
pub use value::{Value, ValueRef};
