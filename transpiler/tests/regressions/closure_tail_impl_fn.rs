//! Found on itertools-style code: a closure as the tail of a function returning `impl
//! FnMut(&T, &T) -> Ordering`. Passed through `instrument::returned` for the RETURN record,
//! the closure lost the expected signature that makes it higher-ranked over the argument
//! lifetimes: "implementation of `FnMut` is not general enough".

use std::cmp::Ordering;

/// Compares by a key.
pub fn key_to_cmp<T, K: Ord, F: FnMut(&T) -> K>(mut key: F) -> impl FnMut(&T, &T) -> Ordering {
    move |a, b| key(a).cmp(&key(b))
}

/// The same through an explicit `return` and a boxed closure.
pub fn boxed_cmp<T: Ord>(reverse: bool) -> Box<dyn Fn(&T, &T) -> Ordering> {
    if reverse {
        return Box::new(|a, b| b.cmp(a));
    }
    Box::new(|a, b| a.cmp(b))
}

/// A closure inside the tail of a function returning `impl Trait`.
pub fn maybe_cmp<T: Ord>(on: bool) -> Option<impl Fn(&T, &T) -> Ordering> {
    if on {
        return Some(|a: &T, b: &T| a.cmp(b));
    }
    None
}
