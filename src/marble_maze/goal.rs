//! The task's goal predicate: the `goal_reached` check by default, or any trace predicate given
//! as text (the CLI's `--goal`), checked against the simulator's IDs and variables before the
//! search starts.

use super::event::goal_reached;
use marble_maze_traced::{Maze, simulate};
use pylic::predicate::{Functions, Predicate, Schema};
use pylic::{Scalar, trace};
use std::fmt;

/// The goal of a marble-maze task.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Goal {
    /// `if_or(filter(input, id == "goal_reached"))`: within the goal radius at some step.
    Reached,
    /// A predicate in the text form of `pylic::predicate`, validated by [`Goal::parse`].
    Text(String),
}

/// A `--goal` text that cannot be used: malformed, or naming IDs or variables the simulator
/// does not have.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GoalError {
    /// The text as given.
    pub text: String,
    /// What is wrong (the parser's or the schema's message).
    pub message: String,
    /// The simulator's node IDs with their variables, one `id: var, var` line each.
    pub available: Vec<String>,
}

impl fmt::Display for GoalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "invalid goal predicate {:?}:", self.text)?;
        writeln!(f, "{}", self.message)?;
        write!(f, "the simulator's node IDs and their variables:")?;
        for line in &self.available {
            write!(f, "\n  {line}")?;
        }
        Ok(())
    }
}

impl std::error::Error for GoalError {}

/// The IDs and prog_state variables of `simulate` on `maze`, from a probe trace (every
/// labelled check records an IfNode whether or not its branch is taken, so one run of zero
/// thrusts sees them all).
pub fn schema(maze: &Maze) -> Schema {
    let theta = vec![0.0; maze.theta_len()];
    let (_, probe) = trace::<f64, _>(|| simulate(maze, &theta));
    Schema::from_trace(&probe)
}

/// The schema as readable lines, `id: var, var, ...`.
pub fn describe(schema: &Schema) -> Vec<String> {
    schema
        .ids()
        .map(|id| {
            let vars: Vec<&str> = schema.vars(id).into_iter().flatten().collect();
            format!("{id:?}: {}", vars.join(", "))
        })
        .collect()
}

impl Goal {
    /// Reads a goal predicate from text and checks it against the simulator's schema
    /// ([`schema`]). Errors say what is wrong and list the IDs and variables available.
    pub fn parse(text: &str, maze: &Maze) -> Result<Goal, GoalError> {
        let schema = schema(maze);
        match Predicate::<f64>::parse_bound(text, &Functions::new(), &schema) {
            Ok(_) => Ok(Goal::Text(text.to_owned())),
            Err(e) => Err(GoalError {
                text: text.to_owned(),
                message: e.to_string(),
                available: describe(&schema),
            }),
        }
    }

    /// The goal's predicate in scalar `S`.
    ///
    /// # Panics
    /// For a [`Goal::Text`] that was not made by [`Goal::parse`] and does not parse.
    pub fn predicate<S: Scalar>(&self) -> Predicate<S> {
        match self {
            Goal::Reached => goal_reached(),
            Goal::Text(text) => Predicate::parse(text, &Functions::new())
                .unwrap_or_else(|e| panic!("goal predicate {text:?} does not parse: {e}")),
        }
    }

    /// The goal in text form.
    pub fn text(&self) -> String {
        match self {
            Goal::Reached => goal_reached::<f64>().to_string(),
            Goal::Text(t) => t.clone(),
        }
    }
}
