//! Counting what the transpiler copies through uninstrumented (invariant 3: such constructs are
//! kept exactly as they are, never dropped), so that a run on a real crate says how much of it
//! the records cover.

use std::ops::AddAssign;

/// Constructs copied through uninstrumented, per file ([`FileOutput`](crate::FileOutput)) and
/// per crate ([`Report`](crate::Report)). Constructs nested inside a counted one (an `if` inside
/// a macro invocation or a `const fn`) are not counted again.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct PassThrough {
    /// `const fn` bodies: the runtime cannot be called in const evaluation.
    pub const_fns: usize,
    /// Initialisers of `const` and `static` items, and `const { .. }` blocks.
    pub const_contexts: usize,
    /// Macro invocations in code, and `macro_rules!` definitions: their bodies are token streams
    /// that are not parsed, so an `if` inside `assert!(..)` or `vec![..]` is not recorded.
    pub macros: usize,
    /// `match` expressions: arms and guards record nothing (their bodies are instrumented).
    pub matches: usize,
    /// `while let` loops: the condition records nothing (the body is instrumented).
    pub while_lets: usize,
    /// `loop` expressions: no condition to record (the body is instrumented).
    pub loops: usize,
    /// Tail expressions of closures and async blocks, not recorded as returns.
    pub closure_tails: usize,
    /// Ends of functions without a return type: falling off the end records nothing
    /// (`return;` does).
    pub unit_fn_ends: usize,
    /// Functions returning `!` (their `return`s and tails are not recorded), and tails that
    /// never give a value (`loop` without `break`, `return`, `break`, `panic!`, ...).
    pub diverging: usize,
    /// Conditions whose instrumented form would not parse (syntax syn accepts and rustc
    /// rejects, found by fuzzing): copied as they are.
    pub unparsable_conditions: usize,
    /// `for` loops, outside any versioned loop, that are not versioned (they hold an item, a
    /// statement macro other than a few std ones, or a closure or async block): with no tape
    /// active they run instrumented (see the FORLOOP rule). Loops nested in one may be
    /// versioned, or counted here too.
    pub unversioned_loops: usize,
    /// Conditions that read a local whose type is inferred only from later code (`let d =
    /// vec![<_>::infinite(); n]` fixed by the return type): recorded with a fixed magnitude of
    /// the right sign, since the robustness of a comparison dispatches on the operands' type,
    /// which rustc does not know yet at the record.
    pub inferred_type_conditions: usize,
    /// Returned values holding a closure in a function returning `impl Trait` (or a closure
    /// without a declared return type): not recorded, since the recording call would take away
    /// the expected type that makes the closure's signature higher-ranked (`impl FnMut(&T, &T)`).
    pub returned_closures: usize,
    /// Tails that are invocations of macros other than the standard expression macros: a
    /// macro in statement position may expand to statements or to a block with inner
    /// attributes, which would not compile moved into an expression; not recorded.
    pub macro_tails: usize,
}

impl PassThrough {
    /// Every counter with its name, in declaration order.
    pub fn counts(&self) -> Vec<(&'static str, usize)> {
        vec![
            ("const fn bodies", self.const_fns),
            (
                "const/static initialisers and const blocks",
                self.const_contexts,
            ),
            ("macro invocations and macro_rules! bodies", self.macros),
            ("match expressions", self.matches),
            ("while let conditions", self.while_lets),
            ("loop expressions", self.loops),
            ("closure and async block tails", self.closure_tails),
            ("ends of unit functions", self.unit_fn_ends),
            ("diverging functions and tails", self.diverging),
            (
                "conditions that would not parse instrumented",
                self.unparsable_conditions,
            ),
            (
                "for loops not versioned (items, macros or closures inside)",
                self.unversioned_loops,
            ),
            (
                "conditions on values of a later-inferred type (fixed magnitude)",
                self.inferred_type_conditions,
            ),
            (
                "closures returned as impl Trait (not recorded)",
                self.returned_closures,
            ),
            ("tail invocations of non-std macros", self.macro_tails),
        ]
    }

    /// The sum of all counters.
    pub fn total(&self) -> usize {
        self.counts().iter().map(|(_, n)| n).sum()
    }
}

impl AddAssign for PassThrough {
    fn add_assign(&mut self, o: PassThrough) {
        self.const_fns += o.const_fns;
        self.const_contexts += o.const_contexts;
        self.macros += o.macros;
        self.matches += o.matches;
        self.while_lets += o.while_lets;
        self.loops += o.loops;
        self.closure_tails += o.closure_tails;
        self.unit_fn_ends += o.unit_fn_ends;
        self.diverging += o.diverging;
        self.unparsable_conditions += o.unparsable_conditions;
        self.unversioned_loops += o.unversioned_loops;
        self.inferred_type_conditions += o.inferred_type_conditions;
        self.returned_closures += o.returned_closures;
        self.macro_tails += o.macro_tails;
    }
}
