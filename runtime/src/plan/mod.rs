//! The tree planner of Algorithm 1.
