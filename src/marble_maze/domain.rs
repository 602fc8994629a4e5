//! The marble maze as a planning domain (Section 4.1): events, their robustness through the
//! instrumented simulator, GROW, the coordinates SOLVE may change, and progress.

use super::event::{Hit, MazeEvent};
use super::goal::Goal;
use super::rank::Ranker;
use super::route::Route;
use super::run::Run;
use crate::sim_steps::SimSteps;
use marble_maze_traced::{Maze, simulate};
use pylic::plan::{DifferentiableDomain, Domain, NodeId, Tree};
use pylic::solve::Free;
use pylic::{RecordFilter, Scalar, Tracer};
use serde::{Deserialize, Serialize};
use std::any::{Any, TypeId};
use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Where GROW puts the goal among a node's children (depth-first CHOOSE tries them in order).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum GoalOrder {
    /// Before every hit: each solved node first tries to reach the goal from where it is.
    First,
    /// After every hit.
    Last,
    /// First when the goal cell is at most this many route cells ahead of the marble, and last
    /// otherwise (route knowledge: `pylic-guided` only).
    Near(usize),
}

/// GROW's settings.
///
/// The default is the paper's GROW (Section 4.1): one "hit obstacle `j`" child for each
/// obstacle, in index order, plus "reach the goal", no cut, no pruning, nothing known of the
/// corridor route. [`GrowOptions::guided`] adds route knowledge (the waypoints the baselines
/// get), for the named variant `pylic-guided`.
///
/// Settings may be tuned on benchmark mazes 1 to 8 only; mazes 9 to 25 and the held-out set
/// (`marble_maze::HELDOUT_SEEDS`) are for reporting.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GrowOptions {
    /// Length, in steps, of the window after the parent's event in which an obstacle must be
    /// hit (Listing 2's `0 <= t <= 60` is a window of 61 steps).
    pub window: usize,
    /// Where the goal child goes among the children.
    pub goal_order: GoalOrder,
    /// Prune hopeless nodes: no children when the route still to go is longer than `pace`
    /// times the time left (units of length per second). `None`: never prune. (A benchmark
    /// route is 18 long with 12 s to go: 1.5 on average; the simulator's own route search finds
    /// runs that average about 2.) Route knowledge.
    pub pace: Option<f64>,
    /// Offer every obstacle but the one just hit, instead of only those not hit yet (the
    /// paper's rule, the default). Walls are merged into long runs that line the route in
    /// several places, so a route may need one of them twice; but without route ranking,
    /// depth-first CHOOSE then sinks into bounces between the two walls of the start corner
    /// (obstacles 0 and 1, 15 events deep on mazes 3, 4, 5 and 7 of 1 to 8 in 20 s), so only
    /// `pylic-guided` revisits.
    pub revisit: bool,
    /// Rank the hit children along the corridor route ([`Ranker`]) instead of offering them in
    /// obstacle index order. Route knowledge.
    #[serde(default)]
    pub rank: bool,
    /// Offer only the first this many obstacles (after ranking, if any) and the goal; `None`:
    /// all of them.
    pub max_children: Option<usize>,
    /// A child keeps its parent's hit within the parent's window cut to this many steps after
    /// the parent's contact (SOLVE may move that contact a little later, not much).
    pub keep_slack: usize,
    /// Prune events that send the marble back: no children when the marble, at the node's
    /// contact, is more than this many cells behind the furthest point along the route it had
    /// reached. `None`: never prune. Route knowledge.
    pub backtrack: Option<f64>,
}

impl Default for GrowOptions {
    /// The paper's GROW (see [`GrowOptions`]).
    fn default() -> Self {
        GrowOptions {
            window: 100,
            goal_order: GoalOrder::First,
            pace: None,
            revisit: false,
            rank: false,
            max_children: None,
            keep_slack: 10,
            backtrack: None,
        }
    }
}

impl GrowOptions {
    /// GROW with route knowledge (`pylic-guided`): children ranked along the route and cut to
    /// the best 4, the goal first only when it is 3 route cells ahead or fewer, nodes behind a
    /// pace of 2.2 or more than a cell behind their best route point pruned, and walls offered
    /// again after another one ([`GrowOptions::revisit`]). Tuned on benchmark mazes 1 to 8.
    pub fn guided() -> Self {
        GrowOptions {
            window: 100,
            goal_order: GoalOrder::Near(3),
            pace: Some(2.2),
            revisit: true,
            rank: true,
            max_children: Some(4),
            keep_slack: 10,
            backtrack: Some(1.0),
        }
    }

    /// Whether any setting uses the corridor route (the baselines' waypoints).
    pub fn uses_route(&self) -> bool {
        self.rank
            || self.pace.is_some()
            || self.backtrack.is_some()
            || matches!(self.goal_order, GoalOrder::Near(_))
    }
}

/// A theta and its run.
type LastRun = (Vec<f64>, Run);

/// The marble maze task: the instrumented simulator, its goal, and the domain knowledge.
#[derive(Clone, Debug)]
pub struct MazeDomain {
    maze: Maze,
    route: Route,
    ranker: Ranker,
    goal: Goal,
    options: GrowOptions,
    steps: SimSteps,
    /// The last [`MazeDomain::run`], by theta: GROW and progress read the same node's run.
    last_run: Arc<Mutex<Option<LastRun>>>,
    /// Whether robustness traces skip the iterations their filter keeps nothing of
    /// ([`pylic::Tracer::with_skipping`]; the default).
    skip_iterations: bool,
}

impl MazeDomain {
    /// The domain of `maze` with the default goal and GROW options.
    pub fn new(maze: Maze) -> Self {
        Self::with(maze, Goal::Reached, GrowOptions::default())
    }

    /// The domain of `maze` with a goal and GROW options.
    pub fn with(maze: Maze, goal: Goal, options: GrowOptions) -> Self {
        let route = Route::new(&maze);
        let ranker = Ranker::new(&maze, &route);
        MazeDomain {
            maze,
            route,
            ranker,
            goal,
            options,
            steps: SimSteps::new(),
            last_run: Arc::default(),
            skip_iterations: true,
        }
    }

    /// The same domain with robustness traces that skip iterations their record filter keeps
    /// nothing of (`true`, the default) or trace every iteration (`false`): the robustness is
    /// the same bit for bit, only the time differs (benchmarks compare the two).
    pub fn with_iteration_skipping(mut self, yes: bool) -> Self {
        self.skip_iterations = yes;
        self
    }

    /// The same domain counting its simulated steps into `steps` (every run it makes: GROW's,
    /// progress's, SOLVE's robustness and gradients, the steering guess).
    pub fn counting_into(mut self, steps: SimSteps) -> Self {
        self.steps = steps;
        self
    }

    /// The counter of every step this domain simulated.
    pub fn sim_steps(&self) -> &SimSteps {
        &self.steps
    }

    /// The maze.
    pub fn maze(&self) -> &Maze {
        &self.maze
    }

    /// The route from start to goal.
    pub fn route(&self) -> &Route {
        &self.route
    }

    /// The goal.
    pub fn goal_spec(&self) -> &Goal {
        &self.goal
    }

    /// The GROW options.
    pub fn options(&self) -> &GrowOptions {
        &self.options
    }

    /// What the simulator does under `theta`.
    /// The last theta's run is kept, so GROW and progress of one node simulate once.
    pub fn run(&self, theta: &[f64]) -> Run {
        if let Ok(last) = self.last_run.lock()
            && let Some((t, run)) = last.as_ref()
            && t.len() == theta.len()
            && t.iter().zip(theta).all(|(a, b)| a.to_bits() == b.to_bits())
        {
            return run.clone();
        }
        // [`Run::of`] simulates twice: the traced run and the recorded trajectory.
        self.steps.add_plain(2 * self.maze.horizon as u64);
        let run = Run::of(&self.maze, theta);
        if let Ok(mut last) = self.last_run.lock() {
            *last = Some((theta.to_vec(), run.clone()));
        }
        run
    }

    /// The step at which `event`'s own hit (or the goal) happens in `run` (`None` for the
    /// root's `⊤`, or when it does not happen).
    pub fn event_step(&self, event: Option<&MazeEvent>, run: &Run) -> Option<usize> {
        match event? {
            MazeEvent::Hit { hit, .. } => run.first_hit(hit.obstacle, hit.from, hit.to),
            MazeEvent::Goal { .. } => run.goal_at,
        }
    }
}

impl Domain for MazeDomain {
    type Event = MazeEvent;

    fn robustness(&self, event: &MazeEvent, theta: &[f64]) -> f64 {
        self.robustness_generic::<f64>(event, theta)
    }

    fn goal(&self) -> MazeEvent {
        MazeEvent::GOAL
    }

    /// The paper's GROW: trace the node's theta, see which obstacles were hit up to its event,
    /// and offer "hit obstacle j in the window after this event" (keeping this node's hit) for
    /// every obstacle not hit yet (with [`GrowOptions::revisit`], every obstacle but the one
    /// just hit), plus "reach the goal" where [`GrowOptions::goal_order`] puts it. No children
    /// when the event leaves no step. With route knowledge ([`GrowOptions::guided`]): ranked
    /// along the route ([`Ranker`]), cut to [`GrowOptions::max_children`], and no children when
    /// the node is behind schedule ([`GrowOptions::pace`]) or sent the marble back
    /// ([`GrowOptions::backtrack`]).
    fn grow(&self, tree: &Tree<MazeEvent>, node: NodeId, theta: &[f64]) -> Vec<MazeEvent> {
        let run = self.run(theta);
        let event = tree.get(node).and_then(|n| n.event.as_ref());
        let step = self.event_step(event, &run);
        if event.is_some() && step.is_none() {
            return Vec::new(); // the node's event does not happen at its theta
        }
        let from = step.map_or(0, |t| t + 1);
        let horizon = self.maze.horizon;
        if from >= horizon {
            return Vec::new();
        }
        let p = run.position_after(step);
        let time_left = (horizon - from) as f64 * self.maze.dt;
        let to_go = self.route.length() - self.route.arc_length(p);
        if self.options.pace.is_some_and(|v| to_go > v * time_left) {
            return Vec::new();
        }
        if let Some(cells) = self.options.backtrack {
            let best = run.positions[..=from]
                .iter()
                .map(|&q| self.route.arc_length(q))
                .fold(0.0, f64::max);
            if best - self.route.arc_length(p) > cells * self.maze.cell_size {
                return Vec::new();
            }
        }
        // The hit this node made, kept by its children.
        let keep = match (event.and_then(MazeEvent::hit), step) {
            (Some(h), Some(t)) => Some(h.until(t + self.options.keep_slack)),
            _ => None,
        };
        let before: Vec<&(usize, usize)> = run.hits.iter().filter(|(t, _)| *t < from).collect();
        let last = before.last().map(|&&(_, i)| i);
        let candidates: Vec<usize> = (0..self.maze.obstacles.len())
            .filter(|&j| {
                if self.options.revisit {
                    Some(j) != last
                } else {
                    !before.iter().any(|&&(_, i)| i == j)
                }
            })
            .collect();
        let to = (from + self.options.window.max(1) - 1).min(horizon - 1);
        let k = self.route.index_at(p);
        let mut ranked = if self.options.rank {
            let path = &run.positions[(from + 1).min(horizon)..=(to + 1).min(horizon)];
            self.ranker
                .rank(&self.maze, &self.route, candidates, k, path)
        } else {
            candidates
        };
        if let Some(m) = self.options.max_children {
            ranked.truncate(m);
        }
        let hits = ranked.into_iter().map(|obstacle| MazeEvent::Hit {
            hit: Hit { obstacle, from, to },
            keep,
        });
        let goal = MazeEvent::Goal { keep };
        let cells = self.route.cells().len();
        let first = match self.options.goal_order {
            GoalOrder::First => true,
            GoalOrder::Last => false,
            GoalOrder::Near(n) => cells - 1 - k.min(cells - 1) <= n,
        };
        if first {
            std::iter::once(goal).chain(hits).collect()
        } else {
            hits.chain(std::iter::once(goal)).collect()
        }
    }

    /// The fraction of the route covered by the part of the run the node commits to (up to and
    /// including its event): the largest [`Route::fraction`] of the positions so far.
    fn progress(&self, tree: &Tree<MazeEvent>, node: NodeId, theta: &[f64]) -> f64 {
        let run = self.run(theta);
        let event = tree.get(node).and_then(|n| n.event.as_ref());
        let end = self.event_step(event, &run).map_or(0, |t| t + 1);
        run.positions[..=end.min(run.positions.len() - 1)]
            .iter()
            .map(|&p| self.route.fraction(p))
            .fold(0.0, f64::max)
    }

    /// The thrusts from the start of the kept parent hit's window (the step after the
    /// grandparent's event; 0 for children of the root) to the end of the new hit's window
    /// (later thrusts cannot change it), or to the horizon for the goal. Earlier thrusts stay as
    /// the parent left them, so every earlier event still happens; the kept hit is part of the
    /// predicate.
    fn free(&self, tree: &Tree<MazeEvent>, node: NodeId) -> Free {
        let Some(event) = tree.get(node).and_then(|n| n.event.as_ref()) else {
            return Free::All;
        };
        let horizon = self.maze.horizon;
        let (own_from, end) = match event {
            MazeEvent::Hit { hit, .. } => (hit.from, (hit.to + 1).min(horizon)),
            MazeEvent::Goal { .. } => (0, horizon),
        };
        let from = event.keep().map_or(own_from, |k| k.from).min(end);
        Free::Range(2 * from..2 * end)
    }
}

impl DifferentiableDomain for MazeDomain {
    /// Traces the instrumented `simulate` with a tape of `S` and evaluates the event's
    /// predicate on the trace: with an AD scalar, the robustness carries its gradient with
    /// respect to the thrusts. The tape records only what the predicate can read (its
    /// [`RecordFilter`]): the collision checks of the event's obstacles in its windows and
    /// the iterations enclosing them, a few hundred records instead of about 17,000, with the
    /// same robustness.
    fn robustness_generic<S: Scalar + Copy>(&self, event: &MazeEvent, theta: &[S]) -> S {
        let predicate = event.predicate::<S>(&self.goal);
        let filter = RecordFilter::of([&predicate]);
        self.steps.add::<S>(self.maze.horizon as u64);
        with_tracer::<S, _>(|tracer| {
            tracer.set_filter(filter);
            tracer.set_skipping(self.skip_iterations);
            tracer.run(|| simulate(&self.maze, theta));
            predicate.robustness(tracer.trace())
        })
    }
}

thread_local! {
    /// One reusable tracer per scalar type and thread: a trace of the maze holds about 17,000
    /// records, and growing a fresh one for every evaluation (page faults, copies) costs more
    /// than the simulation itself.
    static TRACERS: RefCell<HashMap<TypeId, Box<dyn Any>>> = RefCell::new(HashMap::new());
}

/// Runs `f` with this thread's tracer for scalar `S`.
fn with_tracer<S: Scalar, R>(f: impl FnOnce(&mut Tracer<S>) -> R) -> R {
    // Taken out of the map while `f` runs, so that a nested call gets a tracer of its own.
    let mut tracer = TRACERS
        .with(|m| m.borrow_mut().remove(&TypeId::of::<S>()))
        .and_then(|b| b.downcast::<Tracer<S>>().ok())
        .map_or_else(Tracer::<S>::new, |b| *b);
    let r = f(&mut tracer);
    TRACERS.with(|m| m.borrow_mut().insert(TypeId::of::<S>(), Box::new(tracer)));
    r
}
