//! Algorithm 1 on password locomotion: the domain, CMA-ES SOLVE and depth-first CHOOSE, put
//! together.

use super::domain::PasswordDomain;
use super::event::PasswordEvent;
use super::solver::{PasswordSolver, SolveSettings};
use pylic::plan::{
    Choose, Dataset, DepthFirst, NodeId, Observer, PlanError, PlanResult, Planner, Status, Tree,
};
use pylic::solve::Budget;
use serde::Serialize;

/// What a planner run is given besides the domain.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PlanSettings {
    /// The planner's seed (every SOLVE call gets one derived from it).
    pub seed: u64,
    /// Wall time and simulator calls for the whole run.
    pub budget: Budget,
    /// SOLVE's settings.
    pub solve: SolveSettings,
    /// CHOOSE's settings.
    pub choose: ChooseSettings,
}

/// Settings of CHOOSE ([`DepthFirstRetry`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChooseSettings {
    /// Most SOLVE calls per node (1: the paper's depth-first CHOOSE, which never retries).
    pub max_attempts: usize,
}

impl Default for ChooseSettings {
    fn default() -> Self {
        ChooseSettings {
            max_attempts: DepthFirstRetry::default().max_attempts,
        }
    }
}

/// The SOLVE of `domain`: [`PasswordSolver`] (CMA-ES bounded to `[-1, 1]` per action, a
/// press in stages of growing windows, a per-call budget).
pub fn solver(domain: &PasswordDomain, settings: &SolveSettings) -> PasswordSolver {
    PasswordSolver::new(domain, settings)
}

/// Runs the tree planner on `domain` from its start theta (no torque), reporting to
/// `observer`: CHOOSE is depth-first first-unsolved ([`DepthFirstRetry`]: [`DepthFirst`], then
/// failed nodes again), SOLVE is [`solver`] ([`PasswordSolver`]).
/// Runs on the current rayon pool (CMA-ES evaluates its population there).
pub fn plan<O: Observer<PasswordEvent>>(
    domain: &PasswordDomain,
    settings: &PlanSettings,
    observer: O,
) -> Result<PlanResult<PasswordEvent>, PlanError> {
    let solver = solver(domain, &settings.solve);
    Planner::new(domain, &solver)
        .choose(DepthFirstRetry {
            max_attempts: settings.choose.max_attempts.max(1),
        })
        .observe(observer)
        .budget(settings.budget)
        .seed(settings.seed)
        .run(&domain.start())
}

/// CHOOSE: depth-first first-unsolved. The first unexplored node in depth-first order
/// ([`DepthFirst`], the paper's CHOOSE); when none is left, instead of stopping, the first
/// failed node in depth-first order that has been tried fewer than `max_attempts` times is
/// tried again (SOLVE gets a new seed for every attempt).
#[derive(Clone, Copy, Debug)]
pub struct DepthFirstRetry {
    /// Most SOLVE calls per node (1: never retry, exactly [`DepthFirst`]).
    pub max_attempts: usize,
}

impl Default for DepthFirstRetry {
    fn default() -> Self {
        DepthFirstRetry { max_attempts: 3 }
    }
}

impl<E> Choose<E> for DepthFirstRetry {
    fn choose(&mut self, tree: &Tree<E>, dataset: &Dataset) -> Option<NodeId> {
        if let Some(id) = DepthFirst.choose(tree, dataset) {
            return Some(id);
        }
        tree.depth_first().into_iter().find(|&id| {
            tree.get(id).is_some_and(|n| {
                !n.is_root() && n.status() == Status::Failed && n.attempts.len() < self.max_attempts
            })
        })
    }
}
