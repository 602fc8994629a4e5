//! Marble maze simulator.
