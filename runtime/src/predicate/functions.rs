//! User functions mu(trace) -> real and user filter predicates F(trace, i) -> bool, and the
//! registry that makes them available to the text form by name.

use super::ast::{Name, Real, TraceExpr};
use super::view::TraceView;
use std::collections::BTreeMap;
use std::fmt;
use std::sync::Arc;

type RealFn<S> = dyn for<'t> Fn(TraceView<'t, S>) -> S + Send + Sync;
type FilterFn<S> = dyn for<'t> Fn(TraceView<'t, S>, usize) -> bool + Send + Sync;

/// A user function mu: T -> R of Table 1, e.g. "distance to goal at the end of the trace".
///
/// Cheap to clone (the function is shared). Two `UserFn`s are equal when their names are: the
/// name is the function's identity in the text form. Register it in [`Functions`] to use it from
/// text; its name must then be an identifier that is not a built-in.
pub struct UserFn<S> {
    name: Name,
    f: Arc<RealFn<S>>,
}

impl<S> UserFn<S> {
    /// A named user function.
    pub fn new(
        name: &str,
        f: impl for<'t> Fn(TraceView<'t, S>) -> S + Send + Sync + 'static,
    ) -> Self {
        UserFn {
            name: name.into(),
            f: Arc::new(f),
        }
    }

    /// The function's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Calls the function on a trace.
    #[inline]
    pub fn call(&self, trace: TraceView<'_, S>) -> S {
        (self.f)(trace)
    }

    /// `mu(e)`: this function applied to trace expression `e`, as a real expression.
    pub fn of(&self, e: TraceExpr<S>) -> Real<S> {
        Real::User(self.clone(), e)
    }
}

impl<S> Clone for UserFn<S> {
    fn clone(&self) -> Self {
        UserFn {
            name: self.name.clone(),
            f: self.f.clone(),
        }
    }
}

impl<S> PartialEq for UserFn<S> {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl<S> fmt::Debug for UserFn<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "UserFn({:?})", &*self.name)
    }
}

/// A user filter predicate F: T x N -> B of Table 1: `F(trace, i)` says whether the `i`-th node
/// of `trace` (the trace being filtered) is kept.
///
/// Cheap to clone; equal when the names are. Register it in [`Functions`] to use it from text,
/// where it is written `name()` inside a filter.
pub struct UserFilter<S> {
    name: Name,
    f: Arc<FilterFn<S>>,
}

impl<S> UserFilter<S> {
    /// A named user filter.
    pub fn new(
        name: &str,
        f: impl for<'t> Fn(TraceView<'t, S>, usize) -> bool + Send + Sync + 'static,
    ) -> Self {
        UserFilter {
            name: name.into(),
            f: Arc::new(f),
        }
    }

    /// The filter's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Calls the filter on node `i` of `trace`.
    #[inline]
    pub fn call(&self, trace: TraceView<'_, S>, i: usize) -> bool {
        (self.f)(trace, i)
    }
}

impl<S> Clone for UserFilter<S> {
    fn clone(&self) -> Self {
        UserFilter {
            name: self.name.clone(),
            f: self.f.clone(),
        }
    }
}

impl<S> PartialEq for UserFilter<S> {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl<S> fmt::Debug for UserFilter<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "UserFilter({:?})", &*self.name)
    }
}

/// Words with a fixed meaning in the text form; user functions cannot take these names.
pub const RESERVED: &[&str] = &[
    "input", "filter", "if_or", "count", "first", "last", "min_of", "max_of", "id", "kind", "has",
    "var", "true", "false", "inf", "nan",
];

/// The built-in real functions of the text form.
pub const BUILTIN_REALS: &[&str] = &["count", "first", "last", "min_of", "max_of"];

/// Why a name cannot be registered.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum NameError {
    /// Not of the form `[A-Za-z_][A-Za-z0-9_]*`.
    NotAnIdentifier(String),
    /// A word of the text form (see [`RESERVED`]).
    Reserved(String),
    /// Already registered (as a real function or as a filter).
    Duplicate(String),
}

impl fmt::Display for NameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NameError::NotAnIdentifier(n) => write!(
                f,
                "cannot register `{n}`: a function name must match [A-Za-z_][A-Za-z0-9_]*"
            ),
            NameError::Reserved(n) => write!(
                f,
                "cannot register `{n}`: it is a word of the predicate language ({})",
                RESERVED.join(", ")
            ),
            NameError::Duplicate(n) => write!(f, "cannot register `{n}`: already registered"),
        }
    }
}

impl std::error::Error for NameError {}

/// True for `[A-Za-z_][A-Za-z0-9_]*`.
pub(crate) fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The user functions and user filters that the text form may call, by name.
///
/// ```
/// use pylic::predicate::{Functions, Predicate, TraceView};
///
/// let mut fns = Functions::<f64>::new();
/// let dist = fns
///     .real("dist_to_goal", |t: TraceView<'_, f64>| {
///         t.last_var("x").and_then(|x| x.as_f64()).map_or(f64::NAN, |x| (10.0 - x).abs())
///     })
///     .unwrap();
/// let p: Predicate<f64> = Predicate::parse("dist_to_goal(input) < 0.5", &fns).unwrap();
/// assert_eq!(p, dist.of(pylic::predicate::input()).lt(0.5));
/// ```
pub struct Functions<S> {
    reals: BTreeMap<Name, UserFn<S>>,
    filters: BTreeMap<Name, UserFilter<S>>,
}

impl<S> Default for Functions<S> {
    fn default() -> Self {
        Self::new()
    }
}

impl<S> Clone for Functions<S> {
    fn clone(&self) -> Self {
        Functions {
            reals: self.reals.clone(),
            filters: self.filters.clone(),
        }
    }
}

impl<S> fmt::Debug for Functions<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Functions")
            .field("reals", &self.reals.keys().collect::<Vec<_>>())
            .field("filters", &self.filters.keys().collect::<Vec<_>>())
            .finish()
    }
}

impl<S> Functions<S> {
    /// An empty registry: only the built-ins are available.
    pub fn new() -> Self {
        Functions {
            reals: BTreeMap::new(),
            filters: BTreeMap::new(),
        }
    }

    fn check_name(&self, name: &str) -> Result<(), NameError> {
        if !is_identifier(name) {
            return Err(NameError::NotAnIdentifier(name.to_owned()));
        }
        if RESERVED.contains(&name) {
            return Err(NameError::Reserved(name.to_owned()));
        }
        if self.reals.contains_key(name) || self.filters.contains_key(name) {
            return Err(NameError::Duplicate(name.to_owned()));
        }
        Ok(())
    }

    /// Registers a user function mu(trace) -> real under `name` and returns it, for use in Rust
    /// predicates (`mu.of(input())`) as well as in text (`name(input)`).
    pub fn real(
        &mut self,
        name: &str,
        f: impl for<'t> Fn(TraceView<'t, S>) -> S + Send + Sync + 'static,
    ) -> Result<UserFn<S>, NameError> {
        self.insert_real(UserFn::new(name, f))
    }

    /// Registers an existing user function under its name.
    pub fn insert_real(&mut self, f: UserFn<S>) -> Result<UserFn<S>, NameError> {
        self.check_name(f.name())?;
        self.reals.insert(f.name.clone(), f.clone());
        Ok(f)
    }

    /// Registers a user filter F(trace, i) -> bool under `name` and returns it (`name()` in
    /// text, inside `filter(...)`).
    pub fn filter(
        &mut self,
        name: &str,
        f: impl for<'t> Fn(TraceView<'t, S>, usize) -> bool + Send + Sync + 'static,
    ) -> Result<UserFilter<S>, NameError> {
        self.insert_filter(UserFilter::new(name, f))
    }

    /// Registers an existing user filter under its name.
    pub fn insert_filter(&mut self, f: UserFilter<S>) -> Result<UserFilter<S>, NameError> {
        self.check_name(f.name())?;
        self.filters.insert(f.name.clone(), f.clone());
        Ok(f)
    }

    /// The user function registered under `name`.
    pub fn get_real(&self, name: &str) -> Option<&UserFn<S>> {
        self.reals.get(name)
    }

    /// The user filter registered under `name`.
    pub fn get_filter(&self, name: &str) -> Option<&UserFilter<S>> {
        self.filters.get(name)
    }

    /// Names of the registered user functions, sorted.
    pub fn real_names(&self) -> impl Iterator<Item = &str> {
        self.reals.keys().map(|k| &**k)
    }

    /// Names of the registered user filters, sorted.
    pub fn filter_names(&self) -> impl Iterator<Item = &str> {
        self.filters.keys().map(|k| &**k)
    }
}
