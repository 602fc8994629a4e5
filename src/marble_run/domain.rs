//! The marble run as a planning domain: robustness by tracing the instrumented simulator, the
//! paper's GROW, the progress metric and the platform SOLVE may move.

use super::event::{BOX_HIT_ID, RunEvent, all_boxes_predicate, hit_predicate};
use marble_run_traced::{Outcome, Task, simulate, task};
use pylic::Trace;
use pylic::plan::{Domain, Node, NodeId, Tree};
use pylic::predicate::{BindError, Evaluator, Predicate, Schema};
use pylic::solve::{Bounds, Free};
use pylic::trace::Tracer;
use std::borrow::Cow;
use std::cell::RefCell;

/// Where unused platforms sit in the start theta: a short segment on the floor at the far left,
/// which the marble never reaches before it leaves the scene.
const PARKED_PLATFORM: [f64; 4] = [0.0, 0.0, 0.3, 0.0];

thread_local! {
    /// One tracer and one predicate evaluator per thread, reused between runs.
    static TRACING: RefCell<(Tracer<f64>, Evaluator)> = RefCell::new((Tracer::new(), Evaluator::new()));
}

/// Bounds on `platforms` platforms inside the scene `[x_min, y_min, x_max, y_max]`.
pub(crate) fn platform_bounds(scene: [f64; 4], platforms: usize) -> Bounds {
    let [x0, y0, x1, y1] = scene;
    Bounds::new(
        [x0, y0, x0, y0].repeat(platforms),
        [x1, y1, x1, y1].repeat(platforms),
    )
    .expect("a task's bounds are an interval")
}

/// What one traced run of the simulator showed.
#[derive(Clone, Debug, PartialEq)]
pub struct Observation {
    /// The simulator's own report.
    pub outcome: Outcome,
    /// `(step, box)` for every `box_hit` IfNode that was taken, in the order the trace records
    /// them (the order of the hits, as the simulator's `Outcome::hit_order`).
    pub hits: Vec<(usize, usize)>,
}

impl Observation {
    /// Number of boxes hit.
    pub fn hit_count(&self) -> usize {
        self.hits.len()
    }

    /// Whether box `b` was hit.
    pub fn is_hit(&self, b: usize) -> bool {
        self.hits.iter().any(|&(_, hb)| hb == b)
    }
}

/// `(step, box)` of every box hit in `trace`, in order: the `box_hit` IfNodes with positive
/// robustness, and their `step` and `b` prog_state values.
pub fn hits_in_trace(trace: &Trace<f64>) -> Vec<(usize, usize)> {
    trace
        .with_id(BOX_HIT_ID)
        .filter(|n| n.robustness().is_some_and(|r| *r > 0.0))
        .filter_map(|n| {
            let step = n.var("step")?.as_int()?;
            let b = n.var("b")?.as_int()?;
            Some((usize::try_from(step).ok()?, usize::try_from(b).ok()?))
        })
        .collect()
}

/// The marble-run domain of the paper's Section 4.3.
///
/// - **Events**: [`RunEvent::HitBox`] (`if_or(filter(input, id == "box_hit" && b == j))`) and
///   [`RunEvent::Goal`] (every box hit, unless another goal is given).
/// - **GROW** traces the node's theta, finds the first row (top first) with a box the marble
///   did not hit, and returns one `HitBox` event for each such box of that row (the paper's
///   GROW, the default). With a [`slack`](MarbleRun::with_slack) (the `pylic-guided` variant,
///   [`GUIDED_SLACK`]) each event gets a deadline: the steps left after the
///   last hit, shared evenly among the boxes left and multiplied by the slack, so that a
///   slow hit does not leave too little time for the rest.
/// - **Free coordinates**: the platform the next hit will place, `k` = the number of boxes hit
///   under the node's start theta; platforms `0..k` stay as they are, so the first `k` hits
///   happen exactly as before (the simulator is deterministic and platform `k` appears only at
///   the `k`-th hit).
/// - **Progress**: boxes hit / boxes (1 once the goal holds).
pub struct MarbleRun {
    task: Task,
    goal: Predicate<f64>,
    slack: Option<f64>,
}

/// The deadline slack of the `pylic-guided` variant ([`MarbleRun::with_slack`]): the next hit
/// may take 1.5 times its even share of the steps left. The paper's GROW has no deadlines (the
/// default, `None`). Tuned by hand on the seven tasks (the only ones there are).
pub const GUIDED_SLACK: f64 = 1.5;

impl MarbleRun {
    /// The domain of built-in task `n` (`1..=marble_run::TASK_COUNT`) with the default goal.
    ///
    /// # Panics
    ///
    /// If there is no task `n`.
    pub fn new(n: usize) -> MarbleRun {
        MarbleRun::for_task(task(n))
    }

    /// The domain of `task` with the default goal (every box hit) and the paper's GROW (no
    /// deadlines).
    ///
    /// # Panics
    ///
    /// If the task has no box.
    pub fn for_task(task: Task) -> MarbleRun {
        MarbleRun {
            goal: all_boxes_predicate(task.boxes.len()),
            task,
            slack: None,
        }
    }

    /// This domain with GROW's deadlines scaled by `slack` (`None`: no deadlines, the paper's
    /// plain "hit box `j`").
    ///
    /// # Panics
    ///
    /// If `slack` is not a positive number.
    pub fn with_slack(mut self, slack: Option<f64>) -> MarbleRun {
        assert!(
            slack.is_none_or(|s| s.is_finite() && s > 0.0),
            "the slack must be positive"
        );
        self.slack = slack;
        self
    }

    /// GROW's deadline slack.
    pub fn slack(&self) -> Option<f64> {
        self.slack
    }

    /// This domain with another goal predicate, checked against [`MarbleRun::schema`].
    pub fn with_goal(mut self, goal: Predicate<f64>) -> Result<MarbleRun, BindError> {
        let schema = self.schema();
        self.goal = goal.bind(&schema)?;
        Ok(self)
    }

    /// The task.
    pub fn task(&self) -> &Task {
        &self.task
    }

    /// The goal predicate.
    pub fn goal_predicate(&self) -> &Predicate<f64> {
        &self.goal
    }

    /// The trace predicate of `event`.
    pub fn predicate(&self, event: &RunEvent) -> Cow<'_, Predicate<f64>> {
        match event {
            RunEvent::HitBox { b, by } => Cow::Owned(hit_predicate(*b, *by)),
            RunEvent::Goal => Cow::Borrowed(&self.goal),
        }
    }

    /// The IDs and variables of the simulator's traces, from a probe run of the start theta:
    /// `box_hit` binds `d` (its own) and `b`, `step` (its loops').
    pub fn schema(&self) -> Schema {
        self.with_trace(&self.start(), |_, trace, _| Schema::from_trace(trace))
    }

    /// Checks the event predicates GROW makes (for every box, with and without a deadline)
    /// and the goal against [`MarbleRun::schema`].
    pub fn validate(&self) -> Result<(), BindError> {
        let schema = self.schema();
        for b in 0..self.task.boxes.len() {
            for by in [None, Some(self.task.max_steps)] {
                hit_predicate(b, by).check(&schema)?;
            }
        }
        self.goal.check(&schema)
    }

    /// The planner's start theta: every platform parked on the floor at the far left, where
    /// it has no effect.
    pub fn start(&self) -> Vec<f64> {
        PARKED_PLATFORM.repeat(self.task.boxes.len() + 1)
    }

    /// Whether a placed platform (world coordinates) is the parked placeholder of
    /// [`MarbleRun::start`].
    pub fn is_parked(&self, platform: &[f64; 4]) -> bool {
        *platform == PARKED_PLATFORM
    }

    /// Box bounds on theta: every platform coordinate inside the scene.
    pub fn bounds(&self) -> Bounds {
        let b = self.task.bounds;
        platform_bounds(
            [b.x_min, b.y_min, b.x_max, b.y_max],
            self.task.boxes.len() + 1,
        )
    }

    /// Runs the instrumented simulator on `theta` under this thread's tracer and hands the
    /// outcome, the trace and the evaluator to `f`.
    fn with_trace<R>(
        &self,
        theta: &[f64],
        f: impl FnOnce(&Outcome, &Trace<f64>, &mut Evaluator) -> R,
    ) -> R {
        TRACING.with(|cell| {
            let mut guard = cell.borrow_mut();
            let (tracer, evaluator) = &mut *guard;
            let outcome = tracer.run(|| simulate(&self.task, theta));
            f(&outcome, tracer.trace(), evaluator)
        })
    }

    /// One traced run of `theta`: the outcome and the hits read off the trace.
    pub fn observe(&self, theta: &[f64]) -> Observation {
        self.with_trace(theta, |outcome, trace, _| Observation {
            outcome: outcome.clone(),
            hits: hits_in_trace(trace),
        })
    }

    /// Number of boxes hit under `theta`, read off the trace.
    pub fn hit_count(&self, theta: &[f64]) -> usize {
        self.with_trace(theta, |_, trace, _| hits_in_trace(trace).len())
    }

    /// Where the marble is when platform `k` is placed under `theta` (its start for `k = 0`),
    /// or `None` when fewer than `k` boxes are hit.
    pub fn placement(&self, theta: &[f64], k: usize) -> Option<[f64; 2]> {
        if k == 0 {
            return Some(self.task.marble_start);
        }
        let o = self.observe(theta);
        let &(step, _) = o.hits.get(k - 1)?;
        o.outcome.path.get(step).copied()
    }

    /// The platform (by index) that SOLVE may move from `theta`: the one the next hit places.
    pub fn free_platform(&self, theta: &[f64]) -> usize {
        self.hit_count(theta).min(self.task.boxes.len())
    }

    /// GROW's choice from `theta`: the boxes not hit yet in the first row that has one, each
    /// with the deadline of [`MarbleRun::deadline`].
    pub fn next_events(&self, theta: &[f64]) -> Vec<RunEvent> {
        let o = self.observe(theta);
        let by = self.deadline(&o);
        self.task
            .rows
            .iter()
            .map(|row| row.iter().copied().filter(|&b| !o.is_hit(b)).collect())
            .find(|missing: &Vec<usize>| !missing.is_empty())
            .unwrap_or_default()
            .into_iter()
            .map(|b| RunEvent::HitBox { b, by })
            .collect()
    }

    /// The step by which the next hit should happen after the run `o`: the last hit's step
    /// plus `slack` times the steps left divided by the boxes left; `None` without a slack or
    /// when that is the end of the episode anyway.
    pub fn deadline(&self, o: &Observation) -> Option<usize> {
        let slack = self.slack?;
        let steps = self.task.max_steps;
        let last = o.hits.last().map_or(0, |&(step, _)| step);
        let left = self.task.boxes.len().checked_sub(o.hits.len())?.max(1);
        let by = last as f64 + slack * steps.saturating_sub(last) as f64 / left as f64;
        let by = by.ceil() as usize;
        (by + 1 < steps).then_some(by)
    }

    /// Boxes hit so far in a node, for [`Score`](pylic::plan::Score) CHOOSE: under the node's
    /// best solution when it has one, else under its start (its parent's solution). Read off
    /// the recorded progress (boxes hit / boxes), so no simulator runs are needed.
    pub fn hits_so_far(&self, tree: &Tree<RunEvent>, node: &Node<RunEvent>) -> f64 {
        let boxes = self.task.boxes.len() as f64;
        if let Some(p) = node.progress() {
            return (p * boxes).round();
        }
        let from_parent = node
            .parent
            .and_then(|p| tree.get(p))
            .and_then(|p| p.attempts.iter().find(|a| a.children.contains(&node.id)))
            .and_then(|a| a.progress);
        from_parent.map_or(0.0, |p| (p * boxes).round())
    }
}

impl Domain for MarbleRun {
    type Event = RunEvent;

    fn robustness(&self, event: &RunEvent, theta: &[f64]) -> f64 {
        let p = self.predicate(event);
        self.with_trace(theta, |_, trace, evaluator| evaluator.robustness(&p, trace))
    }

    fn goal(&self) -> RunEvent {
        RunEvent::Goal
    }

    fn grow(&self, _: &Tree<RunEvent>, _: NodeId, theta: &[f64]) -> Vec<RunEvent> {
        self.next_events(theta)
    }

    fn progress(&self, _: &Tree<RunEvent>, _: NodeId, theta: &[f64]) -> f64 {
        self.hit_count(theta) as f64 / self.task.boxes.len() as f64
    }

    fn free(&self, tree: &Tree<RunEvent>, node: NodeId) -> Free {
        let Some(n) = tree.get(node) else {
            return Free::All;
        };
        // At most `boxes`: there is always a platform `k` (the last one is placed after the
        // last hit).
        let k = self.free_platform(&n.start);
        Free::Range(4 * k..4 * k + 4)
    }
}
