//! Marble run simulator.
