//! What a case study tells the planner: its meaningful events, their robustness, GROW, and the
//! progress of a node.

use super::tree::{NodeId, Tree};
use crate::Scalar;
use crate::solve::{Differentiable, Free, Objective};
use std::fmt::Debug;

/// A planning domain: the simulator, the goal, and the domain knowledge (Section 3.1).
///
/// Events are the domain's own type (for example
/// `enum MazeEvent { Hit { obstacle: usize, before_t: usize }, Goal }`); the domain knows how to
/// evaluate each one's trace predicate on a theta. Results serialise when the event type does
/// (`Serialize + DeserializeOwned`).
///
/// Evaluations run on several threads at once (hence `Sync`); a `robustness` that panics or is
/// not finite counts as a failed evaluation and the search goes on.
pub trait Domain: Sync {
    /// A meaningful event: a trace predicate the planner can ask SOLVE to satisfy.
    type Event: Clone + Debug + Send + Sync;

    /// `ρ(φ_event, tr(S, theta))`: positive exactly when the event happens under `theta`.
    fn robustness(&self, event: &Self::Event, theta: &[f64]) -> f64;

    /// The goal `ψ`: a theta solves the task when the goal's robustness is positive
    /// (ISSOLUTION). It need not be one of the events GROW returns, though it usually is.
    fn goal(&self) -> Self::Event;

    /// GROW: the events to try next from a node that was just solved with `theta` (for the root,
    /// `theta` is the start). Each becomes a child starting from `theta`, in the order returned,
    /// which is the order depth-first CHOOSE tries them.
    fn grow(&self, tree: &Tree<Self::Event>, node: NodeId, theta: &[f64]) -> Vec<Self::Event>;

    /// The paper's progress metric for a solved node: the fraction of the task done at `theta`,
    /// in `[0, 1]` (for example events achieved / events needed). The planner uses 1 once the goal
    /// holds, and clamps other values into `[0, 1]`.
    fn progress(&self, tree: &Tree<Self::Event>, node: NodeId, theta: &[f64]) -> f64;

    /// The coordinates SOLVE may change for `node` (the others stay at the node's start theta).
    /// Default: all of them.
    fn free(&self, tree: &Tree<Self::Event>, node: NodeId) -> Free {
        let _ = (tree, node);
        Free::All
    }

    /// The event SOLVE is asked to satisfy for `node` this time (`None`, the default: the
    /// node's own event). A domain whose [`Domain::free`] frees coordinates that earlier
    /// events on the path depend on can ask for a stronger event that implies the node's own,
    /// for example its conjunction with the parent's event, so that what the path achieved
    /// stays achieved. Either way the planner records the node as solved only when the node's
    /// own event holds on the theta SOLVE returns (one evaluation).
    fn solve_event(&self, tree: &Tree<Self::Event>, node: NodeId) -> Option<Self::Event> {
        let _ = (tree, node);
        None
    }
}

/// A domain whose robustness can be evaluated on any scalar, for gradient-based SOLVE.
///
/// Implement [`Domain::robustness`] as `self.robustness_generic::<f64>(event, theta)`.
pub trait DifferentiableDomain: Domain {
    /// `ρ(φ_event, tr(S, theta))` in the scalar type of `theta` (`f64` or dual numbers).
    fn robustness_generic<S: Scalar + Copy>(&self, event: &Self::Event, theta: &[S]) -> S;
}

/// One event of a domain as an optimisation objective.
pub struct EventObjective<'a, D: Domain + ?Sized> {
    /// The domain.
    pub domain: &'a D,
    /// The event whose robustness is maximised.
    pub event: &'a D::Event,
}

impl<D: Domain + ?Sized> Objective for EventObjective<'_, D> {
    fn rho(&self, theta: &[f64]) -> f64 {
        self.domain.robustness(self.event, theta)
    }
}

impl<D: DifferentiableDomain + ?Sized> Differentiable for EventObjective<'_, D> {
    fn eval<S: Scalar + Copy>(&self, theta: &[S]) -> S {
        self.domain.robustness_generic(self.event, theta)
    }
}
