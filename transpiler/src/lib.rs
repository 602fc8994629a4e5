//! Pylic transpiler.
