//! The tree planner (Algorithm 1) on a synthetic task that needs a meaningful event first: a
//! 1-D ball must touch a switch on the left, which opens a door on the right, before it can reach
//! the target behind the door. Plain CMA-ES on the goal alone pushes the ball against the closed
//! door and stays there; the planner, told "touch the switch" is a meaningful event, solves it.

use nalgebra::RealField;
use pylic::plan::{
    Dataset, DepthFirst, DifferentiableDomain, Domain, NodeId, PlanResult, PlanStop, Planner,
    Score, Status, Tree, Update, UpdateKind,
};
use pylic::predicate::{Predicate, filter, id, if_or, input, var};
use pylic::solve::{
    AsObjective, Bounds, Budget, Cmaes, CmaesOptions, Differentiable, Exhausted, Free,
    GradientAscent, GradientOptions, Restarts,
};
use pylic::{Cond, Scalar, trace};
use serde::{Deserialize, Serialize};
use std::sync::Once;

const STEPS: usize = 40;
const SWITCH_X: f64 = -4.0;
const DOOR_X: f64 = 1.0;
const TARGET_X: f64 = 2.0;
/// The switch counts only when touched by this step (a time window, as in the paper's Listing 2).
const SWITCH_BY: i64 = 20;

/// The ball: `x += 0.5 a_t` per step, `a_t` in [-1, 1]. Touching `x < SWITCH_X` opens the door;
/// while it is closed the ball cannot pass `DOOR_X`. Instrumented by hand, as the transpiler
/// would: the `switch`, `door` and `target` IfNodes carry their robustness.
fn ball<S: RealField + Copy>(theta: &[S]) -> S {
    let half: S = nalgebra::convert(0.5);
    let mut x = S::zero();
    let mut open = false;
    for (t, a) in theta.iter().enumerate() {
        let _it = ::pylic::instrument::Iteration::begin("step", ::pylic::site![t]);
        x += *a * half;
        // ID: switch
        let touched = if ::pylic::tracing() {
            ::pylic::site![x].record_if(
                "switch",
                ::pylic::lt!(x, nalgebra::convert::<f64, S>(SWITCH_X)),
            )
        } else {
            x < nalgebra::convert(SWITCH_X)
        };
        if touched {
            open = true;
        }
        // ID: door
        let blocked = if ::pylic::tracing() {
            ::pylic::site![x, open].record_if("door", {
                let closed = Cond::from_bool(!open);
                if closed.taken() {
                    closed.and(::pylic::gt!(x, nalgebra::convert::<f64, S>(DOOR_X)))
                } else {
                    closed
                }
            })
        } else {
            !open && x > nalgebra::convert(DOOR_X)
        };
        if blocked {
            x = nalgebra::convert(DOOR_X);
        }
    }
    // ID: target
    let _ = if ::pylic::tracing() {
        ::pylic::site![x].record_if(
            "target",
            ::pylic::gt!(x, nalgebra::convert::<f64, S>(TARGET_X)),
        )
    } else {
        x > nalgebra::convert(TARGET_X)
    };
    x
}

/// The meaningful events of the ball task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
enum BallEvent {
    /// Touch the switch by step `by`.
    Switch { by: i64 },
    /// Reach the target at the end.
    Goal,
}

impl BallEvent {
    fn predicate<S: Scalar>(&self) -> Predicate<S> {
        match self {
            BallEvent::Switch { by } => if_or(filter(input(), id("switch") & var("t").le(*by))),
            BallEvent::Goal => if_or(filter(input(), id("target"))),
        }
    }
}

/// The first step at which the ball touches the switch under `theta`.
fn switch_step(theta: &[f64]) -> Option<usize> {
    let (_, tr) = trace::<f64, _>(|| ball(theta));
    tr.with_id("switch")
        .position(|n| n.robustness().is_some_and(|r| *r > 0.0))
}

/// The ball task as a planning domain.
struct BallTask;

impl Domain for BallTask {
    type Event = BallEvent;

    fn robustness(&self, event: &BallEvent, theta: &[f64]) -> f64 {
        self.robustness_generic::<f64>(event, theta)
    }

    fn goal(&self) -> BallEvent {
        BallEvent::Goal
    }

    /// Paper-style GROW: the switch if it has not been touched yet, then the goal.
    fn grow(&self, _: &Tree<BallEvent>, _: NodeId, theta: &[f64]) -> Vec<BallEvent> {
        let mut next = Vec::new();
        if switch_step(theta).is_none() {
            next.push(BallEvent::Switch { by: SWITCH_BY });
        }
        next.push(BallEvent::Goal);
        next
    }

    /// Events achieved of the two needed.
    fn progress(&self, _: &Tree<BallEvent>, _: NodeId, theta: &[f64]) -> f64 {
        if switch_step(theta).is_some() {
            0.5
        } else {
            0.0
        }
    }

    /// After the switch, only the actions that follow its touch are free.
    fn free(&self, tree: &Tree<BallEvent>, node: NodeId) -> Free {
        match tree.get(node).map(|n| (&n.event, switch_step(&n.start))) {
            Some((Some(BallEvent::Goal), Some(k))) => Free::Range(k + 1..STEPS),
            _ => Free::All,
        }
    }
}

impl DifferentiableDomain for BallTask {
    fn robustness_generic<S: Scalar + Copy>(&self, event: &BallEvent, theta: &[S]) -> S {
        let (_, tr) = trace::<S, _>(|| ball(theta));
        event.predicate::<S>().robustness(&tr)
    }
}

fn bounds() -> Bounds {
    Bounds::uniform(STEPS, -1.0, 1.0).unwrap()
}

/// CMA-ES with its defaults, 300 calls a SOLVE, in the ball's bounds.
fn short_cmaes() -> Cmaes {
    Cmaes::new(CmaesOptions {
        budget: Budget::calls(300),
        ..Default::default()
    })
    .with_bounds(bounds())
}

fn cmaes() -> Cmaes {
    Cmaes::new(CmaesOptions {
        sigma0: 0.2,
        restarts: Restarts::Ipop {
            max_restarts: 3,
            increase: 2,
        },
        budget: Budget::calls(4_000),
        ..Default::default()
    })
    .with_bounds(bounds())
}

const BUDGET: u64 = 12_000;
const START: [f64; STEPS] = [0.0; STEPS];

#[test]
fn the_simulator_behaves() {
    // straight right: stopped at the closed door
    assert_eq!(ball(&[1.0; STEPS]), DOOR_X);
    // left to the switch, then right through the open door
    let mut theta = [1.0; STEPS];
    theta[..10].fill(-1.0);
    assert!(ball(&theta) > TARGET_X);
    assert_eq!(switch_step(&theta), Some(8));
    let goal = BallTask.robustness(&BallEvent::Goal, &theta);
    assert!(goal > 0.0);
    assert_eq!(
        BallTask.robustness(&BallEvent::Goal, &[1.0; STEPS]),
        DOOR_X - TARGET_X
    );
}

#[test]
fn planner_solves_what_plain_cmaes_on_the_goal_cannot() {
    let solver = cmaes();
    let result = Planner::new(&BallTask, &solver)
        .budget(Budget::calls(BUDGET))
        .seed(1)
        .run(&START)
        .unwrap();
    assert_eq!(result.stop, PlanStop::Solved, "{:?}", result.tree.census());
    let solution = result.solution.as_ref().unwrap();
    assert_eq!(
        solution.events,
        vec![BallEvent::Switch { by: SWITCH_BY }, BallEvent::Goal]
    );
    assert!(BallTask.robustness(&BallEvent::Goal, &solution.theta) > 0.0);
    assert!(bounds().contains(&solution.theta));
    assert!(result.calls <= BUDGET);
    assert_eq!(result.best_progress(), 1.0);
    assert_eq!(result.progress.first().map(|s| s.progress), Some(0.0));
    assert_eq!(result.progress.last().map(|s| s.progress), Some(1.0));
    assert!(
        result
            .progress
            .windows(2)
            .all(|w| w[0].progress <= w[1].progress && w[0].calls <= w[1].calls)
    );
    assert_eq!(result.dataset.successes().count(), 2);
    assert!(
        result
            .tree
            .nodes()
            .iter()
            .all(|n| n.status() != Status::Failed)
    );

    // Plain CMA-ES on the goal alone, from the same start, with the same budget (and restarts)
    let goal = BallEvent::Goal;
    let objective = |t: &[f64]| BallTask.robustness(&goal, t);
    let plain = Cmaes::new(CmaesOptions {
        budget: Budget::UNLIMITED,
        restarts: Restarts::Ipop {
            max_restarts: u32::MAX,
            increase: 2,
        },
        seed: 1,
        ..solver.options().clone()
    })
    .with_bounds(bounds());
    let report = plain
        .solve_in(&objective, &START, &Free::All, &Budget::calls(BUDGET))
        .unwrap();
    assert!(!report.solved(), "plain CMA-ES solved it: {report:?}");
    assert_eq!(
        report.stop,
        pylic::solve::StopReason::Budget(Exhausted::Calls)
    );
    // it got stuck against the closed door
    assert!(
        (report.best_rho.unwrap() - (DOOR_X - TARGET_X)).abs() < 1e-9,
        "{report:?}"
    );
}

#[test]
fn the_gradient_planner_solves_it_too_and_plain_gradient_ascent_does_not() {
    // Not from all zeros: there every step ties for the switch's `if_or` maximum, the
    // (sub)gradient flows into the first action only, and that one stops at its bound.
    let start: Vec<f64> = (0..STEPS).map(|t| 0.05 * (0.9 * t as f64).sin()).collect();
    let solver = GradientAscent::new(GradientOptions {
        budget: Budget::calls(2_000),
        ..Default::default()
    })
    .with_bounds(bounds());
    let result = Planner::new(&BallTask, &solver)
        .budget(Budget::calls(BUDGET))
        .run(&start)
        .unwrap();
    assert!(result.solved(), "{:?}", result.stop);
    assert_eq!(result.solution.unwrap().events.len(), 2);

    struct Goal;
    impl Differentiable for Goal {
        fn eval<S: Scalar + Copy>(&self, theta: &[S]) -> S {
            BallTask.robustness_generic(&BallEvent::Goal, theta)
        }
    }
    let report = solver
        .solve_in(&Goal, &start, &Free::All, &Budget::calls(BUDGET))
        .unwrap();
    assert!(!report.solved(), "{report:?}");
    assert_eq!(report.best_rho, Some(DOOR_X - TARGET_X));
    // and CMA-ES sees the same thing through `AsObjective`
    assert!(!cmaes().solve(&AsObjective(&Goal), &START).unwrap().solved());
}

fn run_twice_equal(threads: usize) -> PlanResult<BallEvent> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let solver = cmaes();
    let run = || {
        pool.install(|| {
            Planner::new(&BallTask, &solver)
                .choose(Score::by_path())
                .budget(Budget::calls(BUDGET))
                .seed(42)
                .run(&START)
                .unwrap()
        })
    };
    let (a, b) = (run(), run());
    assert_eq!(a.threads, threads);
    let a = a.without_timings();
    assert_eq!(a, b.without_timings());
    a
}

#[test]
fn same_seed_same_threads_same_result() {
    let two = run_twice_equal(2);
    assert!(two.solved());
    // the result does not even depend on the thread count
    let mut one = run_twice_equal(1);
    one.threads = 2;
    assert_eq!(one, two);
}

#[test]
fn results_round_trip_through_json() {
    let solver = cmaes();
    let result = Planner::new(&BallTask, &solver)
        .budget(Budget::calls(BUDGET))
        .seed(3)
        .run(&START)
        .unwrap();
    let json = result.to_json().unwrap();
    let back = PlanResult::<BallEvent>::from_json(&json).unwrap();
    assert_eq!(back, result);
    assert!(json.contains("\"Switch\""));
}

#[test]
fn the_observer_sees_every_solve() {
    let solver = cmaes();
    let mut seen: Vec<(UpdateKind, usize, u64, f64)> = Vec::new();
    let result = Planner::new(&BallTask, &solver)
        .budget(Budget::calls(BUDGET))
        .observe(|u: &Update<'_, BallEvent>| {
            seen.push((u.kind, u.node.id.0, u.calls, u.best_progress));
        })
        .run(&START)
        .unwrap();
    assert_eq!(seen.len(), result.dataset.len());
    assert_eq!(seen.last().map(|s| s.0), Some(UpdateKind::Solution));
    assert!(seen.windows(2).all(|w| w[0].2 <= w[1].2));
    assert_eq!(seen[0].3, 0.5); // the switch: half of the task
}

#[test]
fn budget_exhaustion_returns_the_best_partial_result() {
    let solver = cmaes();
    // the planner needs about 250 calls with this seed
    for budget in [Budget::calls(0), Budget::calls(1), Budget::calls(100)] {
        let result = Planner::new(&BallTask, &solver)
            .budget(budget)
            .run(&START)
            .unwrap();
        assert_eq!(
            result.stop,
            PlanStop::Budget(Exhausted::Calls),
            "{budget:?}"
        );
        assert!(result.calls <= budget.max_calls.unwrap());
        assert!(!result.solved());
        assert_eq!(result.theta().len(), STEPS);
    }
    // enough for the switch, not for the goal: the best partial result is the switch node
    let result = Planner::new(&BallTask, &solver)
        .choose(|tree: &Tree<BallEvent>, _: &Dataset| {
            // only ever the switch events
            tree.nodes()
                .iter()
                .find(|n| {
                    n.status() == Status::Unexplored
                        && matches!(n.event, Some(BallEvent::Switch { .. }))
                })
                .map(|n| n.id)
        })
        .run(&START)
        .unwrap();
    assert_eq!(result.stop, PlanStop::TreeExhausted);
    assert_eq!(result.best.progress, 0.5);
    assert_eq!(
        result.best.events,
        vec![BallEvent::Switch { by: SWITCH_BY }]
    );
    assert!(switch_step(&result.best.theta).is_some());
    let t = Planner::new(&BallTask, &solver)
        .budget(Budget::time(std::time::Duration::ZERO))
        .run(&START)
        .unwrap();
    assert_eq!(t.stop, PlanStop::Budget(Exhausted::Time));
    let limited = Planner::new(&BallTask, &solver)
        .max_attempts(1)
        .run(&START)
        .unwrap();
    assert_eq!(
        (limited.stop, limited.dataset.len()),
        (PlanStop::AttemptLimit, 1)
    );
}

/// A hand-instrumented simulator stage that never ends (its `while` condition is recorded on
/// every test): only the tracer's step limit stops it.
fn spin(x: f64) -> f64 {
    let mut k = 0.0;
    while {
        if ::pylic::tracing() {
            ::pylic::site![x].record_if("spin", ::pylic::gt!(x, -1.0))
        } else {
            x > -1.0
        }
    } {
        k += 1.0;
    }
    k
}

/// The ball task with a simulator that panics when the ball goes far right early, returns NaN
/// when it is pushed hard at step 30, and loops forever when pushed hard at step 35 (stopped by
/// the step limit): the planner still finds the switch-then-goal plan. With `grow_panics`, GROW
/// panics too.
struct Fragile {
    grow_panics: bool,
}

const SYNTHETIC: &str = "synthetic simulator failure";

fn quiet_synthetic_panics() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let p = info.payload();
            let msg = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            if !msg.contains(SYNTHETIC) {
                default(info);
            }
        }));
    });
}

impl Domain for Fragile {
    type Event = BallEvent;
    fn robustness(&self, event: &BallEvent, theta: &[f64]) -> f64 {
        if theta[..5].iter().sum::<f64>() > 2.0 {
            panic!("{SYNTHETIC}: the ball left the table");
        }
        if theta[30] > 0.9 {
            return f64::NAN;
        }
        if theta[35] > 0.9 {
            let mut tracer = pylic::Tracer::<f64>::new().with_limit(1_000);
            return tracer.run(|| spin(theta[35]));
        }
        BallTask.robustness(event, theta)
    }
    fn goal(&self) -> BallEvent {
        BallEvent::Goal
    }
    fn grow(&self, tree: &Tree<BallEvent>, node: NodeId, theta: &[f64]) -> Vec<BallEvent> {
        if self.grow_panics && !node.eq(&NodeId::ROOT) {
            panic!("{SYNTHETIC}: GROW is buggy");
        }
        BallTask.grow(tree, node, theta)
    }
    fn progress(&self, tree: &Tree<BallEvent>, node: NodeId, theta: &[f64]) -> f64 {
        BallTask.progress(tree, node, theta)
    }
    fn free(&self, tree: &Tree<BallEvent>, node: NodeId) -> Free {
        BallTask.free(tree, node)
    }
}

#[test]
fn failing_evaluations_are_counted_and_the_planner_still_returns() {
    quiet_synthetic_panics();
    let solver = Cmaes::new(CmaesOptions {
        sigma0: 0.5,
        budget: Budget::calls(3_000),
        ..Default::default()
    })
    .with_bounds(bounds());
    let result = Planner::new(&Fragile { grow_panics: false }, &solver)
        .budget(Budget::calls(BUDGET))
        .run(&START)
        .unwrap();
    assert!(result.failures.panics > 0, "{:?}", result.failures);
    assert!(result.failures.nan > 0, "{:?}", result.failures);
    assert!(result.failures.step_limit > 0, "{:?}", result.failures);
    assert!(result.solved(), "{:?}", result.stop);
    let json = result.to_json().unwrap();
    assert_eq!(PlanResult::<BallEvent>::from_json(&json).unwrap(), result);

    // a domain whose GROW panics below the root: counted, no children, and the run ends
    // normally (the goal from the start fails, the switch has no children)
    let r = Planner::new(&Fragile { grow_panics: true }, &solver)
        .choose(DepthFirst)
        .budget(Budget::calls(BUDGET))
        .run(&START)
        .unwrap();
    assert_eq!(r.stop, PlanStop::TreeExhausted);
    assert_eq!(r.domain_panics, 1);
    assert_eq!(r.tree.len(), 3);
    assert_eq!(r.best.progress, 0.5);
}

#[test]
fn invalid_choices_and_inputs_do_not_panic() {
    let solver = cmaes();
    let r = Planner::new(&BallTask, &solver)
        .choose(|_: &Tree<BallEvent>, _: &Dataset| Some(NodeId(999)))
        .run(&START)
        .unwrap();
    assert_eq!(r.stop, PlanStop::InvalidChoice(NodeId(999)));
    let r = Planner::new(&BallTask, &solver)
        .choose(|_: &Tree<BallEvent>, _: &Dataset| Some(NodeId::ROOT))
        .run(&START)
        .unwrap();
    assert_eq!(r.stop, PlanStop::InvalidChoice(NodeId::ROOT));
    assert!(Planner::new(&BallTask, &solver).run(&[]).is_err());
    assert!(
        Planner::new(&BallTask, &solver)
            .run(&[f64::NAN; STEPS])
            .is_err()
    );
    // the solver's bounds do not fit theta: a solver error, with the tree kept
    let r = Planner::new(&BallTask, &solver).run(&[0.0; 3]).unwrap();
    assert!(
        matches!(
            r.stop,
            PlanStop::SolverError {
                node: NodeId(1),
                ..
            }
        ),
        "{:?}",
        r.stop
    );
    assert_eq!(r.tree.len(), 3);
}

/// The ball task's goal, GROW and progress, for the domains below that change the rest.
macro_rules! ball_task_goal_grow_progress {
    () => {
        fn goal(&self) -> BallEvent {
            BallEvent::Goal
        }
        fn grow(&self, tree: &Tree<BallEvent>, node: NodeId, theta: &[f64]) -> Vec<BallEvent> {
            BallTask.grow(tree, node, theta)
        }
        fn progress(&self, tree: &Tree<BallEvent>, node: NodeId, theta: &[f64]) -> f64 {
            BallTask.progress(tree, node, theta)
        }
    };
}

/// The ball task with a goal that never holds, so the planner keeps searching.
struct Unreachable;

impl Domain for Unreachable {
    type Event = BallEvent;
    fn robustness(&self, event: &BallEvent, theta: &[f64]) -> f64 {
        match event {
            BallEvent::Goal => BallTask.robustness(event, theta) - 100.0,
            _ => BallTask.robustness(event, theta),
        }
    }
    ball_task_goal_grow_progress!();
}

#[test]
fn score_choose_solves_nodes_again_and_grows_from_each_solution() {
    let solver = short_cmaes();
    let result = Planner::new(&Unreachable, &solver)
        .choose(Score::by_path())
        .max_attempts(12)
        .run(&START)
        .unwrap();
    assert_eq!(result.stop, PlanStop::AttemptLimit);
    let switch = result.tree.get(NodeId(1)).unwrap();
    assert_eq!(switch.event, Some(BallEvent::Switch { by: SWITCH_BY }));
    assert!(switch.selected >= 2, "{:?}", switch.selected);
    let solved: Vec<_> = switch.attempts.iter().filter(|a| a.solved()).collect();
    assert!(solved.len() >= 2);
    // every success grew its own goal child, starting from that success's theta
    for a in &solved {
        assert_eq!(a.children.len(), 1);
        let child = result.tree.get(a.children[0]).unwrap();
        assert_eq!(child.start, a.report.best_theta);
    }
    assert_ne!(solved[0].report.best_theta, solved[1].report.best_theta);
    assert_eq!(result.best.progress, 0.5);
}

#[test]
fn a_solution_found_with_the_last_calls_of_the_budget_is_kept() {
    let solver = cmaes();
    let run = |budget| {
        Planner::new(&BallTask, &solver)
            .budget(budget)
            .seed(1)
            .run(&START)
            .unwrap()
    };
    let full = run(Budget::calls(BUDGET));
    assert_eq!(full.stop, PlanStop::Solved);
    // The last call of the full run was the goal check of the node that solved it: a budget one
    // call short leaves that check no call, and it is made all the same (counted).
    let short = run(Budget::calls(full.calls - 1));
    assert_eq!(short.stop, PlanStop::Solved, "{:?}", short.tree.census());
    assert_eq!(short.calls, full.calls);
    assert_eq!(
        short.solution.as_ref().map(|s| &s.theta),
        full.solution.as_ref().map(|s| &s.theta)
    );
}

/// A SOLVE that claims a robustness the domain does not confirm: as a gradient solver can, when
/// its dual-number run differs from the f64 run in the last bits and ρ is within rounding of 0.
struct Overclaiming;

impl pylic::plan::NodeSolver<BallTask> for Overclaiming {
    fn solve_node(
        &self,
        _: &BallTask,
        _: &BallEvent,
        start: &[f64],
        _: &Free,
        _: &Budget,
        _: u64,
    ) -> Result<pylic::solve::SolveReport, pylic::solve::SolveError> {
        Ok(pylic::solve::SolveReport::one_call(
            pylic::solve::StopReason::Success,
            Some(1e-16),
            start.to_vec(),
        ))
    }
}

#[test]
fn a_success_is_what_the_domain_evaluates_not_what_the_solver_claims() {
    // From all zeros the switch is not touched: the domain's robustness is negative.
    let result = Planner::new(&BallTask, &Overclaiming)
        .max_attempts(1)
        .run(&START)
        .unwrap();
    let switch = result.tree.get(NodeId(1)).unwrap();
    assert_eq!(switch.event, Some(BallEvent::Switch { by: SWITCH_BY }));
    assert_eq!(switch.status(), Status::Failed);
    let checked = switch.attempts[0].report.best_rho.unwrap();
    assert_eq!(
        checked,
        BallTask.robustness(&switch.event.clone().unwrap(), &START)
    );
    assert!(checked <= 0.0);
    assert_eq!(result.dataset.successes().count(), 0);
}

/// The ball task whose SOLVE is asked, for the switch, to touch it by step `by` instead of
/// [`SWITCH_BY`] ([`Domain::solve_event`]).
struct Asking {
    by: i64,
}

impl Domain for Asking {
    type Event = BallEvent;
    fn robustness(&self, event: &BallEvent, theta: &[f64]) -> f64 {
        BallTask.robustness(event, theta)
    }
    ball_task_goal_grow_progress!();
    fn free(&self, tree: &Tree<BallEvent>, node: NodeId) -> Free {
        BallTask.free(tree, node)
    }
    fn solve_event(&self, tree: &Tree<BallEvent>, node: NodeId) -> Option<BallEvent> {
        match tree.get(node)?.event {
            Some(BallEvent::Switch { .. }) => Some(BallEvent::Switch { by: self.by }),
            _ => None,
        }
    }
}

/// CMA-ES that writes down every event it is asked to solve.
struct Recording {
    solver: Cmaes,
    asked: std::sync::Mutex<Vec<BallEvent>>,
}

impl pylic::plan::NodeSolver<Asking> for Recording {
    fn solve_node(
        &self,
        domain: &Asking,
        event: &BallEvent,
        start: &[f64],
        free: &Free,
        limit: &Budget,
        seed: u64,
    ) -> Result<pylic::solve::SolveReport, pylic::solve::SolveError> {
        self.asked.lock().unwrap().push(event.clone());
        self.solver
            .solve_node(domain, event, start, free, limit, seed)
    }
}

#[test]
fn solve_is_asked_for_the_domains_solve_event_and_the_node_is_judged_by_its_own() {
    let run = |by| {
        let solver = Recording {
            solver: cmaes(),
            asked: Default::default(),
        };
        let result = Planner::new(&Asking { by }, &solver)
            .choose(DepthFirst)
            .budget(Budget::calls(BUDGET))
            .seed(1)
            .run(&START)
            .unwrap();
        (result, solver.asked.into_inner().unwrap())
    };
    // By step 5 the ball (0.5 a step) cannot pass x = -4: SOLVE of the stronger event fails,
    // and so does the node, although its own event (by step 20) could be solved.
    let (result, asked) = run(5);
    let switch = result.tree.get(NodeId(1)).unwrap();
    assert_eq!(switch.event, Some(BallEvent::Switch { by: SWITCH_BY }));
    assert_eq!(switch.status(), Status::Failed);
    assert!(asked.contains(&BallEvent::Switch { by: 5 }), "{asked:?}");
    assert!(!asked.contains(&BallEvent::Switch { by: SWITCH_BY }));
    // By step 12 it can: the node is solved on its own event's evaluation, and the run goes on
    // to the goal.
    let (result, asked) = run(12);
    let switch = result.tree.get(NodeId(1)).unwrap();
    assert_eq!(switch.status(), Status::Solved);
    assert!(asked.contains(&BallEvent::Switch { by: 12 }));
    let theta = switch.solution().unwrap();
    assert!(switch_step(theta).is_some_and(|t| t as i64 <= 12));
    assert_eq!(result.stop, PlanStop::Solved);
}

/// The unreachable ball task on depth-first CHOOSE: the switch is solved, the goals fail, and
/// the tree is exhausted after a few SOLVE calls; with restarts, rounds follow while `budget`
/// lasts.
fn exhausting(restart: bool, budget: Budget) -> PlanResult<BallEvent> {
    let solver = short_cmaes();
    Planner::new(&Unreachable, &solver)
        .budget(budget)
        .seed(7)
        .restart_when_exhausted(restart)
        .run(&START)
        .unwrap()
}

#[test]
fn an_exhausted_tree_starts_a_new_round_with_a_new_seed_while_the_budget_lasts() {
    let once = exhausting(false, Budget::calls(3_000)).without_timings();
    assert_eq!(once.stop, PlanStop::TreeExhausted);
    assert!(once.restarts.is_empty());
    let again = exhausting(true, Budget::calls(3_000)).without_timings();
    assert_eq!(again.stop, PlanStop::Budget(Exhausted::Calls));
    assert!(again.restarts.len() >= 2, "{}", again.restarts.len());
    assert!(again.calls <= 3_001);
    // The first round is the run without restarts, tree, record and seed alike.
    let first = &again.restarts[0];
    assert_eq!((&first.tree, &first.dataset), (&once.tree, &once.dataset));
    assert_eq!(first.seed, 7);
    assert_eq!(first.calls, once.calls);
    // Every round has its own seed, and so its own searches.
    let mut seeds: Vec<u64> = again.restarts.iter().map(|r| r.seed).collect();
    seeds.sort_unstable();
    seeds.dedup();
    assert_eq!(seeds.len(), again.restarts.len());
    let switch = |t: &Tree<BallEvent>| {
        t.get(NodeId(1)).unwrap().attempts[0]
            .report
            .best_theta
            .clone()
    };
    assert_ne!(switch(&first.tree), switch(&again.restarts[1].tree));
    // Rounds end in order, and the rounds' nodes are all counted.
    assert!(again.restarts.windows(2).all(|w| w[0].calls < w[1].calls));
    assert_eq!(
        again.nodes(),
        again.restarts.iter().map(|r| r.tree.len()).sum::<usize>() + again.tree.len()
    );
    let failed = |t: &Tree<BallEvent>| t.census().2;
    assert_eq!(
        again.census().2,
        again
            .restarts
            .iter()
            .map(|r| failed(&r.tree))
            .sum::<usize>()
            + failed(&again.tree)
    );
    assert!(again.restarts.iter().all(|r| failed(&r.tree) > 0));
    // The best partial result is the first round's switch; progress never goes back.
    assert_eq!(again.best, first.best);
    assert_eq!(again.best.progress, 0.5);
    assert!(
        again
            .progress
            .windows(2)
            .all(|w| w[0].progress <= w[1].progress)
    );
    // The last sample is the run's best too, whatever the last round reached.
    let last = again.progress.last().unwrap();
    assert_eq!((last.progress, last.calls), (0.5, again.calls));
    let back = PlanResult::<BallEvent>::from_json(&again.to_json().unwrap()).unwrap();
    assert_eq!(back, again);
    // A budget that ends early in the second round: the best and the last sample are still
    // the first round's.
    let cut = exhausting(true, Budget::calls(once.calls + 40)).without_timings();
    assert_eq!(cut.restarts.len(), 1);
    assert!(
        cut.tree.census().1 < 2,
        "the second round solved nothing past its root"
    );
    assert_eq!(cut.best, once.best);
    assert_eq!(cut.progress.last().unwrap().progress, 0.5);
}

#[test]
fn restarts_change_nothing_in_a_run_that_never_exhausts_its_tree() {
    let solver = cmaes();
    let run = |restart: bool| {
        Planner::new(&BallTask, &solver)
            .budget(Budget::calls(BUDGET))
            .seed(1)
            .restart_when_exhausted(restart)
            .run(&START)
            .unwrap()
            .without_timings()
    };
    let (plain, restarting) = (run(false), run(true));
    assert!(plain.solved());
    assert_eq!(plain, restarting);
    // Nor is the field written when no round was restarted (results of before still parse).
    assert!(!restarting.to_json().unwrap().contains("restarts"));
}

#[test]
fn a_round_that_makes_no_solve_call_is_not_restarted() {
    let solver = cmaes();
    let r = Planner::new(&BallTask, &solver)
        .choose(|_: &Tree<BallEvent>, _: &Dataset| None)
        .budget(Budget::time(std::time::Duration::from_secs(60)))
        .restart_when_exhausted(true)
        .run(&START)
        .unwrap();
    assert_eq!(r.stop, PlanStop::TreeExhausted);
    assert!(r.restarts.is_empty());
}

#[test]
fn the_limit_on_solve_calls_counts_every_round() {
    let solver = short_cmaes();
    let per_round = exhausting(false, Budget::default()).dataset.len();
    let limit = 2 * per_round as u64 + 1;
    let r = Planner::new(&Unreachable, &solver)
        .seed(7)
        .restart_when_exhausted(true)
        .max_attempts(limit)
        .run(&START)
        .unwrap();
    assert_eq!(r.stop, PlanStop::AttemptLimit);
    let made: usize = r.restarts.iter().map(|r| r.dataset.len()).sum::<usize>() + r.dataset.len();
    assert_eq!(made as u64, limit);
    assert!(!r.restarts.is_empty());
}

#[test]
fn restarted_runs_are_the_same_for_a_seed_on_one_and_two_threads() {
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| exhausting(true, Budget::calls(3_000)))
            .without_timings()
    };
    let (mut one, two) = (on(1), on(2));
    assert!(!two.restarts.is_empty());
    assert_eq!(one, on(1));
    one.threads = two.threads;
    assert_eq!(one, two);
}

/// [`Unreachable`] with a progress that depends on where the switch was touched: a solved
/// switch is worth between 0.25 and 0.5, read off its theta's bits, so rounds that solve it
/// from different seeds reach different progress.
struct Graded;

fn graded_progress(theta: &[f64]) -> f64 {
    if switch_step(theta).is_none() {
        return 0.0;
    }
    let h = theta
        .iter()
        .fold(0u64, |h, x| h.rotate_left(7) ^ x.to_bits());
    0.25 + 0.25 * ((h % 997) as f64 / 997.0)
}

impl Domain for Graded {
    type Event = BallEvent;
    fn robustness(&self, event: &BallEvent, theta: &[f64]) -> f64 {
        Unreachable.robustness(event, theta)
    }
    fn goal(&self) -> BallEvent {
        BallEvent::Goal
    }
    fn grow(&self, tree: &Tree<BallEvent>, node: NodeId, theta: &[f64]) -> Vec<BallEvent> {
        BallTask.grow(tree, node, theta)
    }
    fn progress(&self, _: &Tree<BallEvent>, _: NodeId, theta: &[f64]) -> f64 {
        graded_progress(theta)
    }
}

#[test]
fn the_best_partial_result_is_the_first_round_to_reach_the_best_of_every_round() {
    let solver = short_cmaes();
    let result = Planner::new(&Graded, &solver)
        .budget(Budget::calls(6_000))
        .seed(3)
        .restart_when_exhausted(true)
        .run(&START)
        .unwrap()
        .without_timings();
    assert!(!result.solved());
    assert!(result.restarts.len() >= 3, "{}", result.restarts.len());
    // Every round's best, the last round's read off its tree.
    let last = result
        .tree
        .depth_first()
        .into_iter()
        .filter_map(|id| result.tree.get(id))
        .flat_map(|n| n.attempts.iter().filter_map(|a| a.progress))
        .fold(0.0, f64::max);
    let mut rounds: Vec<f64> = result.restarts.iter().map(|r| r.best.progress).collect();
    rounds.push(last);
    let overall = rounds.iter().copied().fold(0.0, f64::max);
    // The case this pins: the best is reached by a round that is neither the first nor the last
    // (here the fourth of ten; before 1554dfa the rounds were compared with the last round's
    // best, and the second round, the first to reach that, was taken).
    let first_best = rounds.iter().position(|&p| p == overall).unwrap();
    assert!(
        first_best > 0 && first_best < rounds.len() - 1,
        "rounds' progress {rounds:?}"
    );
    assert!(rounds[rounds.len() - 1] < overall && rounds[0] < overall);
    assert_eq!(result.best, result.restarts[first_best].best);
    assert_eq!(result.best.progress, overall);
    assert_eq!(graded_progress(&result.best.theta), overall);
    // The progress series never goes back and ends at the run's best.
    assert!(
        result
            .progress
            .windows(2)
            .all(|w| w[0].progress <= w[1].progress)
    );
    assert_eq!(result.progress.last().unwrap().progress, overall);
}
