//! Pylic runtime.
