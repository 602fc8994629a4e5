//! What a simulator's traces contain: node IDs and the prog_state variables available at each.
//! Checking a predicate against a [`Schema`] turns a misspelt ID or variable into an error that
//! lists what is available, instead of a robustness that silently never changes.

use super::ast::{Aggregate, Filter, Name, NodeValue, Predicate, Real, TraceExpr};
use crate::{Scalar, Trace};
use std::borrow::Cow;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;

type Str = Cow<'static, str>;

/// The node IDs of a simulator and the variables in the prog_state of nodes with each ID
/// (own variables and those of enclosing loop iterations).
///
/// Build it from a probe trace ([`Schema::from_trace`]; merge several with
/// [`Schema::add_trace`] when one run does not reach every branch) or by hand.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Schema {
    ids: BTreeMap<Str, BTreeSet<Str>>,
}

/// A predicate names an ID or a variable that the schema does not have.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BindError {
    /// `id == "..."` with an ID no node has.
    UnknownId {
        /// The ID as written.
        id: String,
        /// The IDs the schema has.
        available: Vec<String>,
    },
    /// A variable that no node the filter (or aggregate) can select binds.
    UnknownVariable {
        /// The variable as written.
        variable: String,
        /// Where it is used (the filter or real expression, in text form).
        context: String,
        /// The IDs of the nodes that can be selected there (empty: any node).
        ids: Vec<String>,
        /// The variables available at those nodes.
        available: Vec<String>,
    },
    /// Filters whose `id ==` conditions contradict each other: no node can be selected.
    NoMatchingId {
        /// The filter, in text form.
        context: String,
    },
}

impl fmt::Display for BindError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fn list(v: &[String]) -> String {
            if v.is_empty() {
                "none".into()
            } else {
                v.join(", ")
            }
        }
        match self {
            BindError::UnknownId { id, available } => {
                write!(
                    f,
                    "unknown node ID {id:?}; the simulator has: {}",
                    list(available)
                )
            }
            BindError::UnknownVariable {
                variable,
                context,
                ids,
                available,
            } => {
                write!(f, "unknown variable `{variable}` in `{context}`: ")?;
                if ids.is_empty() {
                    write!(
                        f,
                        "no node binds it; variables available: {}",
                        list(available)
                    )
                } else {
                    write!(
                        f,
                        "nodes with ID {} do not bind it; variables available there: {}",
                        ids.iter()
                            .map(|i| format!("{i:?}"))
                            .collect::<Vec<_>>()
                            .join(", "),
                        list(available)
                    )
                }
            }
            BindError::NoMatchingId { context } => write!(
                f,
                "`{context}` can select no node: its `id ==` conditions contradict each other"
            ),
        }
    }
}

impl std::error::Error for BindError {}

/// The IDs a trace expression's nodes can have; `None` is "any ID".
type Ids<'a> = Option<BTreeSet<&'a str>>;

fn intersect<'a>(a: Ids<'a>, b: Ids<'a>) -> Ids<'a> {
    match (a, b) {
        (None, x) | (x, None) => x,
        (Some(a), Some(b)) => Some(a.intersection(&b).copied().collect()),
    }
}

/// The IDs a filter restricts to (`id == "x"` conjunctions and disjunctions).
fn restricted_ids<S>(f: &Filter<S>) -> Ids<'_> {
    match f {
        Filter::Id(id) => Some(BTreeSet::from([&**id])),
        Filter::And(a, b) => intersect(restricted_ids(a), restricted_ids(b)),
        Filter::Or(a, b) => match (restricted_ids(a), restricted_ids(b)) {
            (Some(mut a), Some(b)) => {
                a.extend(b);
                Some(a)
            }
            _ => None,
        },
        _ => None,
    }
}

impl Schema {
    /// An empty schema.
    pub fn new() -> Self {
        Schema::default()
    }

    /// The IDs and variables that occur in `trace`.
    pub fn from_trace<S: Scalar>(trace: &Trace<S>) -> Self {
        let mut s = Schema::new();
        s.add_trace(trace);
        s
    }

    /// Adds the IDs and variables that occur in `trace`.
    pub fn add_trace<S: Scalar>(&mut self, trace: &Trace<S>) {
        for n in trace.nodes() {
            let vars = self.ids.entry(Cow::Borrowed(n.id())).or_default();
            for (name, _) in n.prog_state() {
                if !vars.contains(name) {
                    vars.insert(Cow::Borrowed(name));
                }
            }
        }
    }

    /// Adds an ID with the variables available at it (merged with those already known).
    pub fn insert<I, V>(&mut self, id: &str, vars: I)
    where
        I: IntoIterator<Item = V>,
        V: AsRef<str>,
    {
        let entry = self.ids.entry(Cow::Owned(id.to_owned())).or_default();
        entry.extend(vars.into_iter().map(|v| Cow::Owned(v.as_ref().to_owned())));
    }

    /// [`Schema::insert`], by value: `Schema::new().with_id("collision_check", ["v", "i", "t"])`.
    pub fn with_id<I, V>(mut self, id: &str, vars: I) -> Self
    where
        I: IntoIterator<Item = V>,
        V: AsRef<str>,
    {
        self.insert(id, vars);
        self
    }

    /// The known IDs, sorted.
    pub fn ids(&self) -> impl Iterator<Item = &str> {
        self.ids.keys().map(|k| &**k)
    }

    /// The variables available at nodes with ID `id`, sorted; `None` for an unknown ID.
    pub fn vars(&self, id: &str) -> Option<impl Iterator<Item = &str>> {
        self.ids.get(id).map(|v| v.iter().map(|k| &**k))
    }

    /// The `&'static str` of a known ID, when the schema got it from a trace.
    fn static_id(&self, id: &str) -> Option<&'static str> {
        match self.ids.get_key_value(id)?.0 {
            Cow::Borrowed(s) => Some(s),
            Cow::Owned(_) => None,
        }
    }

    /// The `&'static str` of a known variable name, when the schema got it from a trace.
    fn static_var(&self, x: &str) -> Option<&'static str> {
        self.ids.values().find_map(|vars| match vars.get(x)? {
            Cow::Borrowed(s) => Some(*s),
            Cow::Owned(_) => None,
        })
    }

    fn intern_name(&self, x: &mut Name, id: bool) {
        let s = if id {
            self.static_id(x)
        } else {
            self.static_var(x)
        };
        if let Some(s) = s {
            *x = Name::from_static(s);
        }
    }

    fn available<'a>(&'a self, ids: &Ids<'_>) -> BTreeSet<&'a str> {
        let mut out = BTreeSet::new();
        for (id, vars) in &self.ids {
            if ids.as_ref().is_none_or(|set| set.contains(&**id)) {
                out.extend(vars.iter().map(|v| &**v));
            }
        }
        out
    }

    fn check_variable(
        &self,
        x: &str,
        ids: &Ids<'_>,
        context: &dyn fmt::Display,
    ) -> Result<(), BindError> {
        let available = self.available(ids);
        if available.contains(x) {
            return Ok(());
        }
        Err(BindError::UnknownVariable {
            variable: x.to_owned(),
            context: context.to_string(),
            ids: ids.iter().flatten().map(|s| s.to_string()).collect(),
            available: available.into_iter().map(str::to_owned).collect(),
        })
    }

    /// Checks that every ID and variable `p` names exists: IDs in the schema, variables at the
    /// IDs of the nodes where they are read. See [`Predicate::check`].
    pub fn check<S>(&self, p: &Predicate<S>) -> Result<(), BindError> {
        match p {
            Predicate::Not(a) => self.check(a),
            Predicate::And(a, b) | Predicate::Or(a, b) => {
                self.check(a)?;
                self.check(b)
            }
            Predicate::Compare(_, x, y) => {
                self.check_real(x)?;
                self.check_real(y)
            }
            Predicate::IfOr(e) => self.check_trace(e).map(drop),
        }
    }

    fn check_real<S>(&self, r: &Real<S>) -> Result<(), BindError> {
        match r {
            Real::Const(_) => Ok(()),
            Real::Neg(a) => self.check_real(a),
            Real::Arith(_, a, b) => {
                self.check_real(a)?;
                self.check_real(b)
            }
            Real::Aggregate(agg, e) => {
                let ids = self.check_trace(e)?;
                match agg.variable() {
                    Some(x) => self.check_variable(x, &ids, r),
                    None => Ok(()),
                }
            }
            Real::User(_, e) => self.check_trace(e).map(drop),
        }
    }

    /// Checks a trace expression; returns the IDs its nodes can have.
    fn check_trace<'a, S>(&self, e: &'a TraceExpr<S>) -> Result<Ids<'a>, BindError> {
        match e {
            TraceExpr::Input => Ok(None),
            TraceExpr::Filter(inner, f) => {
                let ids = intersect(self.check_trace(inner)?, restricted_ids(f));
                if ids.as_ref().is_some_and(|s| s.is_empty()) {
                    return Err(BindError::NoMatchingId {
                        context: e.to_string(),
                    });
                }
                self.check_filter(f, &ids)?;
                Ok(ids)
            }
        }
    }

    /// Checks filter `f`, whose nodes can have the IDs `ids`.
    fn check_filter<S>(&self, f: &Filter<S>, ids: &Ids<'_>) -> Result<(), BindError> {
        match f {
            Filter::Const(_) | Filter::Kind(_) | Filter::User(_) => Ok(()),
            Filter::Id(id) => {
                if self.ids.contains_key(&**id) {
                    Ok(())
                } else {
                    Err(BindError::UnknownId {
                        id: id.to_string(),
                        available: self.ids().map(str::to_owned).collect(),
                    })
                }
            }
            Filter::Has(x) => self.check_variable(x, ids, f),
            Filter::Compare(_, a, b) => {
                self.check_node_value(a, ids, f)?;
                self.check_node_value(b, ids, f)
            }
            Filter::Not(a) => self.check_filter(a, ids),
            Filter::And(..) => {
                let narrowed = intersect(ids.clone(), restricted_ids(f));
                let Filter::And(a, b) = f else { unreachable!() };
                self.check_filter(a, &narrowed)?;
                self.check_filter(b, &narrowed)
            }
            Filter::Or(a, b) => {
                self.check_filter(a, &intersect(ids.clone(), restricted_ids(a)))?;
                self.check_filter(b, &intersect(ids.clone(), restricted_ids(b)))
            }
        }
    }

    fn check_node_value<S>(
        &self,
        v: &NodeValue,
        ids: &Ids<'_>,
        f: &Filter<S>,
    ) -> Result<(), BindError> {
        match v {
            NodeValue::Const(_) => Ok(()),
            NodeValue::Var(x) => self.check_variable(x, ids, f),
            NodeValue::Neg(a) => self.check_node_value(a, ids, f),
            NodeValue::Arith(_, a, b) => {
                self.check_node_value(a, ids, f)?;
                self.check_node_value(b, ids, f)
            }
        }
    }
}

impl<S> Predicate<S> {
    /// Checks this predicate against the simulator's [`Schema`]: every `id == "..."` must name
    /// a known ID, and every variable must be bound at some node the filter can select (the
    /// `id ==` conditions of a conjunction narrow which IDs those are).
    pub fn check(&self, schema: &Schema) -> Result<(), BindError> {
        schema.check(self)
    }

    /// [`Predicate::check`], then returns the predicate with its IDs and variable names pointing
    /// at the trace's own strings where the schema came from a trace, which makes name
    /// comparisons a pointer comparison in the common case. The result is equal (`==`) to `self`.
    pub fn bind(mut self, schema: &Schema) -> Result<Self, BindError> {
        schema.check(&self)?;
        intern_pred(&mut self, schema);
        Ok(self)
    }
}

fn intern_pred<S>(p: &mut Predicate<S>, schema: &Schema) {
    match p {
        Predicate::Not(a) => intern_pred(a, schema),
        Predicate::And(a, b) | Predicate::Or(a, b) => {
            intern_pred(a, schema);
            intern_pred(b, schema);
        }
        Predicate::Compare(_, x, y) => {
            intern_real(x, schema);
            intern_real(y, schema);
        }
        Predicate::IfOr(e) => intern_trace(e, schema),
    }
}

fn intern_real<S>(r: &mut Real<S>, schema: &Schema) {
    match r {
        Real::Const(_) => {}
        Real::Neg(a) => intern_real(a, schema),
        Real::Arith(_, a, b) => {
            intern_real(a, schema);
            intern_real(b, schema);
        }
        Real::Aggregate(agg, e) => {
            match agg {
                Aggregate::Count => {}
                Aggregate::First(x)
                | Aggregate::Last(x)
                | Aggregate::Min(x)
                | Aggregate::Max(x) => schema.intern_name(x, false),
            }
            intern_trace(e, schema);
        }
        Real::User(_, e) => intern_trace(e, schema),
    }
}

fn intern_trace<S>(e: &mut TraceExpr<S>, schema: &Schema) {
    if let TraceExpr::Filter(inner, f) = e {
        intern_trace(inner, schema);
        intern_filter(f, schema);
    }
}

fn intern_filter<S>(f: &mut Filter<S>, schema: &Schema) {
    match f {
        Filter::Id(id) => schema.intern_name(id, true),
        Filter::Has(x) => schema.intern_name(x, false),
        Filter::Compare(_, a, b) => {
            intern_value(a, schema);
            intern_value(b, schema);
        }
        Filter::Not(a) => intern_filter(a, schema),
        Filter::And(a, b) | Filter::Or(a, b) => {
            intern_filter(a, schema);
            intern_filter(b, schema);
        }
        Filter::Const(_) | Filter::Kind(_) | Filter::User(_) => {}
    }
}

fn intern_value(v: &mut NodeValue, schema: &Schema) {
    match v {
        NodeValue::Const(_) => {}
        NodeValue::Var(x) => schema.intern_name(x, false),
        NodeValue::Neg(a) => intern_value(a, schema),
        NodeValue::Arith(_, a, b) => {
            intern_value(a, schema);
            intern_value(b, schema);
        }
    }
}
