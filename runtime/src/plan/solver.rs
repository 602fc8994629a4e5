//! SOLVE as the planner calls it: one node's event, from the node's start theta.

use super::domain::{DifferentiableDomain, Domain, EventObjective};
use crate::solve::{Budget, Cmaes, Free, GradientAscent, SolveError, SolveReport};

/// The SOLVE routine of Algorithm 1.
///
/// Shipped: [`Cmaes`] for any [`Domain`], [`GradientAscent`] for a [`DifferentiableDomain`].
/// `limit` is what is left of the planner's budget (the solver also applies its own per-call
/// budget); `seed` is derived from the planner's seed, the node and the attempt, so that
/// re-solving a node explores differently while runs still repeat.
pub trait NodeSolver<D: Domain + ?Sized>: Sync {
    /// Maximises the robustness of `event` from `start` over the `free` coordinates.
    fn solve_node(
        &self,
        domain: &D,
        event: &D::Event,
        start: &[f64],
        free: &Free,
        limit: &Budget,
        seed: u64,
    ) -> Result<SolveReport, SolveError>;

    /// The solver's own budget per call (default unlimited). The planner uses it to tell an
    /// attempt stopped by its own budget (a failed node; the search goes on) from one stopped by
    /// what was left of the planner's budget (the planner then stops too): a budget stop counts
    /// as the planner's when the planner's remaining limit was at least as tight as this one. A
    /// solver with a budget of its own must return it here, or its budget stops end the run.
    fn own_budget(&self) -> Budget {
        Budget::UNLIMITED
    }
}

impl<D: Domain + ?Sized> NodeSolver<D> for Cmaes {
    fn solve_node(
        &self,
        domain: &D,
        event: &D::Event,
        start: &[f64],
        free: &Free,
        limit: &Budget,
        seed: u64,
    ) -> Result<SolveReport, SolveError> {
        let objective = EventObjective { domain, event };
        self.with_seed(seed)
            .solve_in(&objective, start, free, limit)
    }

    fn own_budget(&self) -> Budget {
        self.options().budget
    }
}

impl<D: DifferentiableDomain + ?Sized, const N: usize> NodeSolver<D> for GradientAscent<N> {
    fn solve_node(
        &self,
        domain: &D,
        event: &D::Event,
        start: &[f64],
        free: &Free,
        limit: &Budget,
        _seed: u64,
    ) -> Result<SolveReport, SolveError> {
        let objective = EventObjective { domain, event };
        self.solve_in(&objective, start, free, limit)
    }

    fn own_budget(&self) -> Budget {
        self.options().budget
    }
}
