//! Algorithm 1 on password locomotion: the domain, CMA-ES SOLVE and depth-first CHOOSE, put
//! together.

use super::domain::PasswordDomain;
use super::event::PasswordEvent;
use pylic::plan::{
    Choose, Dataset, DepthFirst, NodeId, Observer, PlanError, PlanResult, Planner, Status, Tree,
};
use pylic::solve::{Budget, Cmaes, CmaesOptions, Restarts};
use serde::Serialize;

/// Settings of SOLVE (CMA-ES on the strides of the free action segments). The step size and
/// the call cap were set from SOLVE runs of the root's three press events (the first press, from
/// zero strides, on the layout every task shares; `BENCHMARKS.md`, "Password locomotion on the
/// legged robot"), not from a planner benchmark: calls to success, two seeds per button, were
/// 183 to 755 (median about 500) at `sigma0` 0.5 and 92 to 157 at 0.15.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolveSettings {
    /// CMA-ES's initial step size, as a fraction of an action's range `[-1, 1]`.
    pub sigma0: f64,
    /// CMA-ES population (`None`: the crate's `4 + 3 ln d` for `d` free coordinates).
    pub population: Option<usize>,
    /// IPOP restarts after the first run.
    pub restarts: u32,
    /// Simulator calls one SOLVE call may spend.
    pub calls: u64,
    /// CMA-ES's `tol_fun`: a run ends when the robustness values of recent generations lie
    /// within this (metres); it ends hopeless runs (a robot walking against a closed wall)
    /// early.
    pub tol_fun: f64,
}

impl Default for SolveSettings {
    fn default() -> Self {
        SolveSettings {
            sigma0: 0.2,
            population: None,
            restarts: 1,
            calls: 300,
            tol_fun: 1e-3,
        }
    }
}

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

/// The SOLVE of `domain`: CMA-ES (`pylic::solve::Cmaes`) bounded to `[-1, 1]` per action,
/// with IPOP restarts and a per-call budget.
pub fn solver(domain: &PasswordDomain, settings: &SolveSettings) -> Cmaes {
    Cmaes::new(CmaesOptions {
        sigma0: settings.sigma0,
        population: settings.population,
        restarts: Restarts::Ipop {
            max_restarts: settings.restarts,
            increase: 2,
        },
        budget: Budget::calls(settings.calls),
        tol_fun: Some(settings.tol_fun),
        ..Default::default()
    })
    .with_bounds(domain.bounds())
}

/// Runs the tree planner on `domain` from its start theta (no torque), reporting to
/// `observer`: CHOOSE is depth-first first-unsolved ([`DepthFirstRetry`]: [`DepthFirst`], then
/// failed nodes again), SOLVE is [`solver`].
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
