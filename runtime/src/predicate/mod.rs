//! Trace predicates: Table 1 of the paper with the quantitative semantics of Appendix B.
