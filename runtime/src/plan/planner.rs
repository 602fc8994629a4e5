//! The executor of Algorithm 1: owns the budget and termination, calls CHOOSE, SOLVE and GROW,
//! records `D`, and reports to an observer.

use super::choose::{Choose, DepthFirst};
use super::dataset::{Dataset, Entry};
use super::domain::Domain;
use super::observer::{Observer, Silent, Update, UpdateKind};
use super::result::{Best, PlanResult, PlanStop, ProgressSample, Round, Solution};
use super::solver::NodeSolver;
use super::tree::{Attempt, NodeId, Tree};
use crate::solve::{Budget, Exhausted, FailureCounts, Meter, StopReason, derive_seed, evaluate};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The planner's limits and seed.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PlanOptions {
    /// Calls and wall time for the whole run (SOLVE calls get what is left).
    pub budget: Budget,
    /// Seed; every SOLVE call gets a seed derived from it, the node and the attempt.
    pub seed: u64,
    /// Most SOLVE calls; default unlimited.
    pub max_attempts: Option<u64>,
    /// When CHOOSE has nothing left to choose while the budget lasts, start Algorithm 1 again
    /// from `(⊤, θ0)` with a fresh tree and a new seed ([`Planner::restart_when_exhausted`]).
    /// A new round differs from the last only through the seeds its SOLVE calls get, so
    /// restarts help a seeded SOLVE (CMA-ES); a SOLVE that ignores its seed (gradient ascent)
    /// makes the same round again. Off by default, and left out of the serialisation when off.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub restart_when_exhausted: bool,
}

/// The stream [`derive_seed`] takes the seed of a restarted round from (no node id is this
/// large, so a round's seed is never a SOLVE call's of the same run).
const RESTART_STREAM: u64 = u64::MAX;

/// The seed of round `round` (0: the run's own) of a run with `seed`.
fn round_seed(seed: u64, round: usize) -> u64 {
    if round == 0 {
        seed
    } else {
        derive_seed(seed, &[RESTART_STREAM, round as u64])
    }
}

/// Input the planner cannot start from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PlanError {
    /// The start theta is empty or holds a non-finite number.
    Start(String),
}

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlanError::Start(m) => write!(f, "invalid start theta: {m}"),
        }
    }
}

impl std::error::Error for PlanError {}

/// The tree planner of Algorithm 1 (TRACEPLANNER).
///
/// ```text
/// D ← [];  T ← (⊤, θ0)
/// while ¬ISSOLUTION(θ):                 ISSOLUTION(θ) = ρ(goal, θ) > 0
///     n ← CHOOSE(T, D)                  stop when CHOOSE returns None
///     θ ← SOLVE(n.φ, S, n.θ)            within what is left of the budget
///     if ρ(n.φ, tr(S, θ)) > 0:  record (n, θ) as successful in D; add GROW(n, T, θ) as children
///     else:                      record n as failed in D
/// ```
///
/// The root `(⊤, θ0)` is solved from the start: the goal is checked on `θ0` and GROW is called on
/// the root before the first CHOOSE. Budgets (calls, wall time, SOLVE calls) end the run with the
/// best partial result: when a SOLVE call is cut short by what is left of the planner's budget
/// (rather than by the solver's own), its node is recorded as failed with that stop reason and the
/// planner stops with [`PlanStop::Budget`]; nothing the domain or the simulator does makes it panic (panics in
/// simulator evaluations, GROW and progress are caught and counted).
///
/// With [`Planner::restart_when_exhausted`], a tree CHOOSE has exhausted is not the end while the
/// budget lasts: the run starts again from `(⊤, θ0)` with a fresh tree, an empty `D` and a seed
/// derived from the run's and the round's number, on what is left of the same budget. The
/// earlier rounds are kept in [`PlanResult::restarts`]; the best partial result is the best of
/// all rounds. Until a tree is exhausted the run is the one without it.
///
/// Calls are counted for SOLVE and for the goal checks (one per success); simulator runs that
/// the domain makes inside GROW or progress are not counted. The goal check of a node whose
/// SOLVE succeeded is made even when that SOLVE spent the budget, so that a solution found within
/// the budget is never lost: a run stopped on calls may count one call more than its budget.
pub struct Planner<'a, D: Domain, S, C = DepthFirst, O = Silent> {
    domain: &'a D,
    solver: &'a S,
    choose: C,
    observer: O,
    options: PlanOptions,
}

impl<'a, D: Domain, S: NodeSolver<D>> Planner<'a, D, S> {
    /// A planner for `domain` with `solver` as SOLVE, depth-first CHOOSE, no observer, no budget
    /// and seed 0.
    pub fn new(domain: &'a D, solver: &'a S) -> Self {
        Planner {
            domain,
            solver,
            choose: DepthFirst,
            observer: Silent,
            options: PlanOptions::default(),
        }
    }
}

impl<'a, D: Domain, S: NodeSolver<D>, C: Choose<D::Event>, O: Observer<D::Event>>
    Planner<'a, D, S, C, O>
{
    /// Uses `choose` as CHOOSE.
    pub fn choose<C2: Choose<D::Event>>(self, choose: C2) -> Planner<'a, D, S, C2, O> {
        Planner {
            domain: self.domain,
            solver: self.solver,
            choose,
            observer: self.observer,
            options: self.options,
        }
    }

    /// Reports every SOLVE outcome to `observer`.
    pub fn observe<O2: Observer<D::Event>>(self, observer: O2) -> Planner<'a, D, S, C, O2> {
        Planner {
            domain: self.domain,
            solver: self.solver,
            choose: self.choose,
            observer,
            options: self.options,
        }
    }

    /// Sets all options.
    pub fn options(mut self, options: PlanOptions) -> Self {
        self.options = options;
        self
    }

    /// Sets the budget.
    pub fn budget(mut self, budget: Budget) -> Self {
        self.options.budget = budget;
        self
    }

    /// Sets the seed.
    pub fn seed(mut self, seed: u64) -> Self {
        self.options.seed = seed;
        self
    }

    /// Limits the number of SOLVE calls.
    pub fn max_attempts(mut self, n: u64) -> Self {
        self.options.max_attempts = Some(n);
        self
    }

    /// Whether an exhausted tree starts a new round (see [`PlanOptions::restart_when_exhausted`]).
    pub fn restart_when_exhausted(mut self, on: bool) -> Self {
        self.options.restart_when_exhausted = on;
        self
    }

    /// The observer (for example to read what it collected after the run).
    pub fn observer(&self) -> &O {
        &self.observer
    }

    /// Runs Algorithm 1 from `theta0`.
    pub fn run(&mut self, theta0: &[f64]) -> Result<PlanResult<D::Event>, PlanError> {
        if theta0.is_empty() {
            return Err(PlanError::Start("theta is empty".into()));
        }
        if let Some(i) = theta0.iter().position(|x| !x.is_finite()) {
            return Err(PlanError::Start(format!("coordinate {i} is {}", theta0[i])));
        }
        let mut run = Run {
            domain: self.domain,
            meter: Meter::start(self.options.budget),
            tree: Tree::new(theta0.to_vec()),
            dataset: Dataset::default(),
            progress: Vec::new(),
            best: (NodeId::ROOT, 0.0),
            failures: FailureCounts::default(),
            domain_panics: 0,
            solution: None,
            seed: self.options.seed,
            attempts: 0,
            earlier: Vec::new(),
        };
        let goal = self.domain.goal();

        // The root (⊤, θ0): ISSOLUTION(θ0), its progress, GROW.
        let root_goal = run.check_goal(&goal, theta0);
        let p0 = match root_goal {
            Some(r) if r > 0.0 => 1.0,
            _ => run.progress_of(NodeId::ROOT, theta0),
        };
        run.best = (NodeId::ROOT, p0);
        run.sample();
        let stop = if root_goal.is_some_and(|r| r > 0.0) {
            run.solution = Some((NodeId::ROOT, theta0.to_vec(), root_goal.unwrap_or_default()));
            PlanStop::Solved
        } else {
            run.grow(NodeId::ROOT, theta0);
            loop {
                let before = run.attempts;
                let stop = self.search(&mut run, &goal);
                // A round that made no SOLVE call would be made again unchanged: no restart.
                let restart = stop == PlanStop::TreeExhausted
                    && self.options.restart_when_exhausted
                    && run.attempts > before
                    && run.meter.allows(1).is_ok();
                if !restart {
                    break stop;
                }
                // θ0 is no solution (checked above) and its progress is p0: only GROW again.
                let round = run.earlier.len() + 1;
                run.restart(theta0, round_seed(self.options.seed, round), p0);
                run.grow(NodeId::ROOT, theta0);
            }
        };
        run.sample();
        Ok(run.finish(stop, self.options.seed))
    }

    fn search(&mut self, run: &mut Run<'_, D>, goal: &D::Event) -> PlanStop {
        loop {
            if let Err(e) = run.meter.allows(1) {
                return PlanStop::Budget(e);
            }
            if self.options.max_attempts.is_some_and(|m| run.attempts >= m) {
                return PlanStop::AttemptLimit;
            }
            let Some(id) = self.choose.choose(&run.tree, &run.dataset) else {
                return PlanStop::TreeExhausted;
            };
            let (event, start, index) = match run.tree.get_mut(id) {
                Some(n) if !n.is_root() => {
                    n.selected += 1;
                    match n.event.clone() {
                        Some(e) => (e, n.start.clone(), n.attempts.len()),
                        None => return PlanStop::InvalidChoice(id),
                    }
                }
                _ => return PlanStop::InvalidChoice(id),
            };
            run.attempts += 1;
            let seed = derive_seed(run.seed, &[id.0 as u64, index as u64]);
            let free = self.domain.free(&run.tree, id);
            let asked = self.domain.solve_event(&run.tree, id);
            let remaining = run.meter.remaining();
            let mut report = match self.solver.solve_node(
                self.domain,
                asked.as_ref().unwrap_or(&event),
                &start,
                &free,
                &remaining,
                seed,
            ) {
                Ok(r) => r,
                Err(e) => {
                    return PlanStop::SolverError {
                        node: id,
                        message: e.to_string(),
                    };
                }
            };
            run.meter.spend(report.calls);
            run.failures.merge(&report.failures);
            // Algorithm 1's test, ρ(φ, tr(S, θ)) > 0, on the domain's own evaluation (one call): a
            // gradient solver's value comes from dual numbers, whose real parts can differ from
            // the f64 run in the last bits, and that decides the outcome when ρ is within rounding
            // of 0 (the event would then be recorded as happening when it does not). When the
            // budget allows no check, the solver's value stands.
            if report.solved()
                && let Some(rho) = run.check_goal(&event, &report.best_theta)
            {
                report.best_rho = Some(rho);
            }
            let interrupted = match report.stop {
                StopReason::Budget(e) => planner_bound(e, &remaining, &self.solver.own_budget()),
                _ => false,
            };
            let solved = report.solved();
            let theta = report.best_theta.clone();
            let mut attempt = Attempt::new(seed, report);
            let mut kind = UpdateKind::Failed;
            if solved {
                kind = UpdateKind::Solved;
                // ISSOLUTION of the node just solved is made even when that SOLVE spent the
                // budget (one call more): a solution found within the budget is never lost for
                // want of the call that confirms it.
                attempt.goal_rho = run.confirm_goal(goal, &theta);
                let at_goal = attempt.goal_rho.is_some_and(|r| r > 0.0);
                let progress = if at_goal {
                    1.0
                } else {
                    run.progress_of(id, &theta)
                };
                attempt.progress = Some(progress);
                if at_goal {
                    kind = UpdateKind::Solution;
                    run.solution = Some((id, theta.clone(), attempt.goal_rho.unwrap_or_default()));
                }
                if progress > run.best.1 {
                    let overall = run.best_progress();
                    run.best = (id, progress);
                    if progress > overall {
                        run.sample();
                    }
                }
            }
            if let Some(n) = run.tree.get_mut(id) {
                n.attempts.push(attempt);
            }
            run.dataset.entries.push(Entry {
                node: id,
                attempt: index,
                solved,
            });
            if kind == UpdateKind::Solved {
                let children = run.grow(id, &theta);
                if let Some(a) = run.tree.get_mut(id).and_then(|n| n.attempts.last_mut()) {
                    a.children = children;
                }
            }
            if let Some(node) = run.tree.get(id) {
                self.observer.observe(&Update {
                    kind,
                    node,
                    tree: &run.tree,
                    calls: run.meter.calls(),
                    elapsed: run.meter.elapsed(),
                    best_progress: run.best_progress(),
                    budget: &self.options.budget,
                });
            }
            if kind == UpdateKind::Solution {
                return PlanStop::Solved;
            }
            if interrupted && let StopReason::Budget(e) = run.latest_stop(id) {
                return PlanStop::Budget(e);
            }
        }
    }
}

/// True when limit `e` of the planner's `remaining` budget was at least as tight as the solver's
/// own: an attempt stopped by it was interrupted by the planner's budget.
fn planner_bound(e: Exhausted, remaining: &Budget, own: &Budget) -> bool {
    match e {
        Exhausted::Calls => remaining
            .max_calls
            .is_some_and(|r| own.max_calls.is_none_or(|o| r <= o)),
        Exhausted::Time => remaining
            .max_time
            .is_some_and(|r| own.max_time.is_none_or(|o| r <= o)),
    }
}

/// The state of one planner run.
struct Run<'a, D: Domain> {
    domain: &'a D,
    meter: Meter,
    tree: Tree<D::Event>,
    dataset: Dataset,
    progress: Vec<ProgressSample>,
    best: (NodeId, f64),
    failures: FailureCounts,
    domain_panics: u64,
    solution: Option<(NodeId, Vec<f64>, f64)>,
    /// The seed of this round's SOLVE calls.
    seed: u64,
    /// SOLVE calls so far, in all rounds.
    attempts: u64,
    /// The rounds before this one (restarts).
    earlier: Vec<Round<D::Event>>,
}

impl<D: Domain> Run<'_, D> {
    /// The stop reason of the last attempt on `id`.
    fn latest_stop(&self, id: NodeId) -> StopReason {
        self.tree
            .get(id)
            .and_then(|n| n.attempts.last())
            .map_or(StopReason::IterationLimit, |a| a.report.stop)
    }

    /// ISSOLUTION (and the check of a SOLVE's success): the robustness of `goal` (any event) at
    /// `theta` (one call), `None` when the budget forbids the call or the evaluation fails.
    fn check_goal(&mut self, goal: &D::Event, theta: &[f64]) -> Option<f64> {
        self.meter.allows(1).ok()?;
        self.confirm_goal(goal, theta)
    }

    /// [`Run::check_goal`] whatever the budget: the call is made and counted even when the
    /// budget is spent (so a run's calls can exceed a call budget by one).
    fn confirm_goal(&mut self, goal: &D::Event, theta: &[f64]) -> Option<f64> {
        self.meter.spend(1);
        let objective = |t: &[f64]| self.domain.robustness(goal, t);
        match evaluate(&objective, theta) {
            Ok(r) => Some(r),
            Err(f) => {
                self.failures.add(f);
                None
            }
        }
    }

    /// The domain's progress, clamped into `[0, 1]` (0 when it panics or is NaN).
    fn progress_of(&mut self, id: NodeId, theta: &[f64]) -> f64 {
        let (domain, tree) = (self.domain, &self.tree);
        match catch_unwind(AssertUnwindSafe(|| domain.progress(tree, id, theta))) {
            Ok(p) if p.is_nan() => 0.0,
            Ok(p) => p.clamp(0.0, 1.0),
            Err(_) => {
                self.domain_panics += 1;
                0.0
            }
        }
    }

    /// GROW: adds the children of `id`, starting from `theta`.
    fn grow(&mut self, id: NodeId, theta: &[f64]) -> Vec<NodeId> {
        let (domain, tree) = (self.domain, &self.tree);
        let events = match catch_unwind(AssertUnwindSafe(|| domain.grow(tree, id, theta))) {
            Ok(e) => e,
            Err(_) => {
                self.domain_panics += 1;
                Vec::new()
            }
        };
        events
            .into_iter()
            .filter_map(|e| self.tree.add_child(id, e, theta.to_vec()))
            .collect()
    }

    /// Samples the best progress of the run (over every round) now.
    fn sample(&mut self) {
        self.progress.push(ProgressSample {
            elapsed_s: self.meter.elapsed().as_secs_f64(),
            calls: self.meter.calls(),
            progress: self.best_progress(),
        });
    }

    /// The best progress of the run so far, over every round.
    fn best_progress(&self) -> f64 {
        self.earlier
            .iter()
            .map(|r| r.best.progress)
            .fold(self.best.1, f64::max)
    }

    /// Ends this round (its tree exhausted) and starts the next from `(⊤, θ0)` with `seed`; the
    /// root's progress is `p0`.
    fn restart(&mut self, theta0: &[f64], seed: u64, p0: f64) {
        let tree = std::mem::replace(&mut self.tree, Tree::new(theta0.to_vec()));
        let best = best_of(&tree, None, self.best);
        self.earlier.push(Round {
            seed: self.seed,
            best,
            dataset: std::mem::take(&mut self.dataset),
            calls: self.meter.calls(),
            elapsed_s: self.meter.elapsed().as_secs_f64(),
            tree,
        });
        self.best = (NodeId::ROOT, p0);
        self.seed = seed;
    }

    fn finish(self, stop: PlanStop, seed: u64) -> PlanResult<D::Event> {
        let overall = self.best_progress();
        let tree = self.tree;
        let solution = self.solution.map(|(node, theta, goal_rho)| Solution {
            node,
            theta,
            goal_rho,
            events: tree.events(node),
        });
        let mut best = best_of(&tree, solution.as_ref(), self.best);
        // Unsolved, the first round to reach the run's best progress gives the best partial
        // result (the last round's only when no earlier one reached it).
        if solution.is_none()
            && let Some(r) = self.earlier.iter().find(|r| r.best.progress >= overall)
        {
            best = r.best.clone();
        }
        PlanResult {
            stop,
            best,
            solution,
            dataset: self.dataset,
            progress: self.progress,
            calls: self.meter.calls(),
            elapsed_s: self.meter.elapsed().as_secs_f64(),
            failures: self.failures,
            domain_panics: self.domain_panics,
            seed,
            threads: rayon::current_num_threads(),
            tree,
            restarts: self.earlier,
        }
    }
}

/// The best partial result of `tree` whose best solved node is `best` (node, progress).
fn best_of<E: Clone>(
    tree: &Tree<E>,
    solution: Option<&Solution<E>>,
    (node, progress): (NodeId, f64),
) -> Best<E> {
    let theta = match solution {
        Some(s) if s.node == node => s.theta.clone(),
        _ => tree
            .get(node)
            .and_then(|n| {
                n.attempts
                    .iter()
                    .filter(|a| a.progress == Some(progress))
                    .map(|a| a.report.best_theta.clone())
                    .next()
                    .or_else(|| n.solution().map(<[f64]>::to_vec))
            })
            .unwrap_or_else(|| tree.root().start.clone()),
    };
    Best {
        node,
        theta,
        progress,
        events: tree.events(node),
    }
}
