//! Algorithm 1 on the marble run: the domain, [`RunSolver`] and score CHOOSE, put together.

use super::domain::MarbleRun;
use super::event::RunEvent;
use super::solver::{RunSolver, SolveSettings};
use pylic::plan::{Node, Observer, PlanError, PlanResult, Planner, Score, Tree};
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
}

/// Runs the tree planner on `domain` from its start theta, reporting to `observer`.
///
/// CHOOSE is [`Score`] over [`MarbleRun::hits_so_far`]: the paper's "collisions in the node so
/// far divided by the times it was selected". Runs on the current rayon pool (CMA-ES evaluates
/// its population there).
pub fn plan<O: Observer<RunEvent>>(
    domain: &MarbleRun,
    settings: &PlanSettings,
    observer: O,
) -> Result<PlanResult<RunEvent>, PlanError> {
    let solver = RunSolver::new(domain, settings.solve.clone());
    let score =
        Score::new(|tree: &Tree<RunEvent>, node: &Node<RunEvent>| domain.hits_so_far(tree, node));
    Planner::new(domain, &solver)
        .choose(score)
        .observe(observer)
        .budget(settings.budget)
        .seed(settings.seed)
        .run(&domain.start())
}
