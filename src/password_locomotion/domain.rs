//! Password locomotion as a planning domain (Section 4.2): robustness by tracing the
//! instrumented simulator, the paper's GROW, the progress metric and the action segments SOLVE
//! may change.

use super::event::{BUTTON_PRESS, NEW_PRESS, PASSWORD_ENTERED, PasswordEvent};
use password_locomotion_traced::{Episode, Outcome, SEGMENT_ACTIONS, Task, advance, task};
use pylic::Trace;
use pylic::plan::{Domain, NodeId, Tree};
use pylic::predicate::{BindError, Evaluator, Schema};
use pylic::solve::{Bounds, Free};
use pylic::trace::Tracer;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

thread_local! {
    /// One tracer and one predicate evaluator per thread, reused between runs.
    static TRACING: RefCell<(Tracer<f64>, Evaluator)> = RefCell::new((Tracer::new(), Evaluator::new()));
}

/// A walk over buttons 1, 2 and 0 of the built-in layout, in that order (presses at steps
/// 151, 283 and 415): `(segments, [u, v])` legs of translations, the segments after them
/// standing still (on button 0). [`PasswordDomain::schema`]'s probe ([`probe_theta`]).
pub const PROBE_WALK: [(usize, [f64; 2]); 3] =
    [(3, [0.0, 1.0]), (3, [-1.0, -0.05]), (5, [-0.6, -1.0])];

/// [`PROBE_WALK`] as a theta of `task` (cut to its segments, padded with standing still).
pub fn probe_theta(task: &Task) -> Vec<f64> {
    let mut theta: Vec<f64> = PROBE_WALK
        .iter()
        .flat_map(|&(n, uv)| uv.repeat(n))
        .collect();
    theta.resize(task.theta_len(), 0.0);
    theta
}

/// The tunable domain knowledge of GROW, and the named variants of what SOLVE is asked for
/// below a press (read from JSON, an unknown key is an error).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GrowOptions {
    /// Length, in steps, of the window after the parent's press in which the next button must
    /// be pressed (Listing 2's `0 <= t <= 60` is a window of 61 steps). The default, 500 steps
    /// (10 s at 50 Hz), leaves the walking robot (about 0.5 m/s) time to cross between the two
    /// buttons furthest apart (3 m, with turns). It was set on tasks 1 to 5 only, with the
    /// goal's call cap ([`super::SolveSettings::goal_calls`]), by the physics steps to solve
    /// them (seed 0, call budgets; `BENCHMARKS.md`, "A goal cap and a wider press window"):
    /// 300 steps (the earlier default, chosen for 16 s episodes) 1.73 M, 400 0.93 M, 500
    /// 0.79 M, 600 1.02 M. A press across 3 m failed in 300 steps (best robustness -0.12 on
    /// the way from button 0 to 1, -1.0 from 1 to 0).
    pub window: usize,
    /// Offer the goal after every press, as the paper's GROW does ("a predicate that encodes
    /// reaching the target position"): on by default. GROW puts the goal first among the
    /// children when the trace shows the walls open by the node's press (the
    /// `password_entered` branch taken), last otherwise. Off is the named variant
    /// **goal-only-when-open**: the goal is offered only once the trace shows the walls open,
    /// because a SOLVE of the goal against closed walls can only fail.
    pub goal_when_closed: bool,
    /// The named variant **retry-with-parent**: when a node below a press is tried again
    /// (CHOOSE's retries), SOLVE frees the parent's segments too, from the grandparent's press
    /// on, and is asked for the parent's event and the node's at once
    /// ([`PasswordEvent::All`]), from the same start theta. The first attempt of every node is
    /// the default's. The paper's SOLVE searches all of theta from the parent's; by default ours
    /// frees only the segments after the parent's press, so a parent whose press leaves the
    /// robot where the next press cannot be made dooms every retry of its children. With
    /// [`GrowOptions::free_press_segment`] on too, a node's first attempt is that variant's and
    /// its retries are this one's. Off by default, and left out of the JSON when off (absent:
    /// off).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub retry_with_parent: bool,
    /// The named variant **free-press-segment**: every SOLVE of a node below a press (first
    /// attempt and retries) also frees the action segment that holds the parent's press, and is
    /// asked for the parent's press within that segment or later (as the same press number, by
    /// the end of its window) and the node's event at once ([`PasswordEvent::All`]). By
    /// default the rest of the press's segment is fixed for every child, so a press made barely
    /// (the torso leaving the disc and entering it again a few steps later, a second press)
    /// dooms them all. Not used when the grandparent's press is in the same segment (freeing
    /// it could undo that press). Off by default, and left out of the JSON when off.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub free_press_segment: bool,
}

impl Default for GrowOptions {
    fn default() -> Self {
        GrowOptions {
            window: 500,
            goal_when_closed: true,
            retry_with_parent: false,
            free_press_segment: false,
        }
    }
}

/// What one traced run of the simulator showed, read off the trace.
#[derive(Clone, Debug, PartialEq)]
pub struct Observation {
    /// The simulator's own report.
    pub outcome: Outcome,
    /// `(step, button)` of every press: the `new_press` IfNodes that were taken, with their
    /// `t` and `i`.
    pub presses: Vec<(usize, usize)>,
    /// `(step, button, presses before)` of every `button_press` IfNode that was taken (the
    /// torso's centre above a button's disc), in trace order.
    pub inside: Vec<(usize, usize, usize)>,
    /// The step of the taken `password_entered` IfNode: when the walls opened.
    pub opened_at: Option<usize>,
}

impl Observation {
    /// The first step `t` in `(after, by]` at which the torso's centre was inside `button`'s
    /// disc (seen from above) with `presses` presses before: where [`PasswordEvent::Press`] holds
    /// (`after = None`: from step 0).
    pub fn press_step(
        &self,
        button: usize,
        presses: usize,
        after: Option<usize>,
        by: usize,
    ) -> Option<usize> {
        self.inside
            .iter()
            .find(|&&(t, i, n)| {
                i == button && n == presses && after.is_none_or(|s| t > s) && t <= by
            })
            .map(|&(t, _, _)| t)
    }

    /// The buttons pressed up to and including step `s`, in order (none for `None`, which
    /// stands for "before the first step").
    pub fn presses_until(&self, s: Option<usize>) -> Vec<usize> {
        match s {
            None => Vec::new(),
            Some(s) => self
                .presses
                .iter()
                .filter(|&&(t, _)| t <= s)
                .map(|&(_, b)| b)
                .collect(),
        }
    }
}

/// `(t, i)` of every IfNode labelled `id` that was taken, in trace order.
fn taken(trace: &Trace<f64>, id: &str) -> Vec<(usize, usize)> {
    trace
        .with_id(id)
        .filter(|n| n.robustness().is_some_and(|r| *r > 0.0))
        .filter_map(|n| {
            let t = n.var("t")?.as_int()?;
            let i = n.var("i")?.as_int()?;
            Some((usize::try_from(t).ok()?, usize::try_from(i).ok()?))
        })
        .collect()
}

/// The password-locomotion domain of the paper's Section 4.2, on the 3-D legged robot.
///
/// - **Events**: [`PasswordEvent::Press`] ("press button `j` after the parent's press, within
///   a window") and [`PasswordEvent::Goal`] ("reach the target").
/// - **GROW** traces the solved node's theta and reads the presses up to the node's press and
///   the opening of the walls off the trace (the `new_press`, `button_press` and
///   `password_entered` records). It returns "press `j` next" for every button not pressed
///   yet, and the goal: first, once the trace shows the walls open by the node's press;
///   otherwise last (the paper's rule, [`GrowOptions::goal_when_closed`]; the variant
///   goal-only-when-open leaves it out). Because every press event asks for the *next* press, the presses on the trace are
///   exactly the events on the node's path (no stray press in between). The planner is never
///   told the password: it sees only the simulator's trace.
/// - **Free coordinates**: the action segments that start after the parent's press and act
///   before the end of the event's window (for the goal, to the end of the episode); earlier
///   segments stay as the parent left them, so (the simulator being deterministic) every
///   press up to the parent's happens exactly as before, and later ones cannot change the
///   event's robustness. SOLVE starts from the parent's theta (the paper's warm start).
/// - **Robustness** is read off a run of the event's window alone: it starts from a snapshot
///   of the episode after the parent's press (saved once per parent theta: every theta SOLVE
///   tries shares the actions before it) and stops at the end of the window. That is exactly
///   the robustness on the whole episode (the event's filter reads no record before the
///   parent's press or after the window, the simulator is causal, and a resumed episode goes
///   on bit for bit as the original), for the window's steps alone.
/// - **Progress**: the correct password prefix entered by the node's press, over
///   `password.len() + 1`: `k / (len + 1)` for the longest `k` such that the presses so far end
///   with the password's first `k` buttons (`len / (len + 1)` once the walls are open), and 1
///   at the goal. Only this metric, which is for reporting, reads the password.
pub struct PasswordDomain {
    task: Task,
    options: GrowOptions,
    /// Simulator runs made through this domain (SOLVE's, GROW's and progress's alike).
    runs: AtomicU64,
    /// Physics steps those runs simulated (a run of an event's window is a prefix, and
    /// starts from a snapshot after the parent's press), the snapshots' own steps included.
    steps: AtomicU64,
    /// Episodes saved after the parent's press, to start an event's runs from.
    snapshots: Mutex<Snapshots>,
}

/// Episodes after their first steps under some theta, most recently used last: a SOLVE call's
/// runs all share the actions before the parent's press, so one snapshot serves them all.
#[derive(Default)]
struct Snapshots {
    /// `(steps, the bits of theta's numbers that act in them, the episode after them)`.
    saved: Vec<(usize, Vec<u64>, Episode)>,
}

impl Snapshots {
    /// Snapshots kept: the parents of a few SOLVE calls.
    const KEEP: usize = 8;
}

impl PasswordDomain {
    /// The domain of built-in task `n` (`1..=TASK_COUNT`) with the default GROW options.
    ///
    /// # Panics
    ///
    /// If there is no task `n`.
    pub fn new(n: usize) -> PasswordDomain {
        PasswordDomain::for_task(task(n))
    }

    /// The domain of `task` with the default GROW options.
    pub fn for_task(task: Task) -> PasswordDomain {
        PasswordDomain {
            task,
            options: GrowOptions::default(),
            runs: AtomicU64::new(0),
            steps: AtomicU64::new(0),
            snapshots: Mutex::new(Snapshots::default()),
        }
    }

    /// This domain with other GROW options.
    pub fn with_options(mut self, options: GrowOptions) -> PasswordDomain {
        self.options = options;
        self
    }

    /// The task.
    pub fn task(&self) -> &Task {
        &self.task
    }

    /// The GROW options.
    pub fn options(&self) -> &GrowOptions {
        &self.options
    }

    /// Simulator runs made through this domain so far (every traced run: SOLVE's
    /// robustness, GROW, progress, the schema's probe). A run for a press event's robustness
    /// stops at the end of the event's window ([`PasswordDomain::window_end`]); the others
    /// last `task.horizon` steps.
    pub fn runs(&self) -> u64 {
        self.runs.load(Ordering::Relaxed)
    }

    /// Physics steps simulated through this domain so far (every step of every run counted
    /// by [`PasswordDomain::runs`]).
    pub fn physics_steps(&self) -> u64 {
        self.steps.load(Ordering::Relaxed)
    }

    /// The last step whose records `event`'s predicate can read: the end of a press's window
    /// (`by`), the horizon's last step for the goal.
    pub fn window_end(&self, event: &PasswordEvent) -> usize {
        let last = self.task.horizon - 1;
        match event {
            PasswordEvent::Press { by, .. } => (*by).min(last),
            PasswordEvent::Goal { .. } => last,
            PasswordEvent::All(events) => events
                .iter()
                .map(|e| self.window_end(e))
                .max()
                .unwrap_or(last),
        }
    }

    /// The planner's start theta: all translations 0, no torque at all (the robot stays at its
    /// start).
    pub fn start(&self) -> Vec<f64> {
        vec![0.0; self.task.theta_len()]
    }

    /// Box bounds on theta: every action in `[-1, 1]`.
    pub fn bounds(&self) -> Bounds {
        Bounds::uniform(self.task.theta_len(), -1.0, 1.0).expect("[-1, 1] is an interval")
    }

    /// The IDs and variables of the simulator's traces, from a probe run that walks over
    /// buttons 1, 2 and 0 ([`probe_theta`]; so that every labelled `if` is recorded).
    pub fn schema(&self) -> Schema {
        let theta = probe_theta(&self.task);
        self.with_trace(&theta, |_, trace, _| Schema::from_trace(trace))
    }

    /// Checks the predicates of the events GROW makes, and the goal, against
    /// [`PasswordDomain::schema`].
    pub fn validate(&self) -> Result<(), BindError> {
        let schema = self.schema();
        for button in 0..self.task.buttons.len() {
            for after in [None, Some(0)] {
                let e = PasswordEvent::Press {
                    button,
                    presses: 0,
                    after,
                    by: self.task.horizon - 1,
                };
                e.predicate().check(&schema)?;
            }
        }
        PasswordEvent::Goal {
            after: Some(0),
            open: false,
        }
        .predicate()
        .check(&schema)?;
        PasswordEvent::GOAL.predicate().check(&schema)
    }

    /// Runs the instrumented simulator on `theta` under this thread's tracer and hands the
    /// outcome, the trace and the evaluator to `f`.
    fn with_trace<R>(
        &self,
        theta: &[f64],
        f: impl FnOnce(&Outcome, &Trace<f64>, &mut Evaluator) -> R,
    ) -> R {
        self.with_window_trace(0, self.task.horizon, theta, f)
    }

    /// [`PasswordDomain::with_trace`] of steps `from..end` alone: the run starts from the
    /// episode after steps `0..from` under `theta` ([`PasswordDomain::episode_after`]) and stops
    /// after step `end - 1`. Its trace holds the records of those steps only, which are those of
    /// the whole episode bit for bit: the simulator is causal, nothing in its step loop reads the
    /// horizon, and a resumed episode goes on exactly as the original (tests pin both). The
    /// outcome covers steps `0..end`.
    fn with_window_trace<R>(
        &self,
        from: usize,
        end: usize,
        theta: &[f64],
        f: impl FnOnce(&Outcome, &Trace<f64>, &mut Evaluator) -> R,
    ) -> R {
        debug_assert_eq!(theta.len(), self.task.theta_len());
        let end = end.clamp(1, self.task.horizon);
        let from = from.min(end - 1);
        let episode = self.episode_after(theta, from);
        self.runs.fetch_add(1, Ordering::Relaxed);
        self.steps.fetch_add((end - from) as u64, Ordering::Relaxed);
        TRACING.with(|cell| {
            let mut guard = cell.borrow_mut();
            let (tracer, evaluator) = &mut *guard;
            let outcome = tracer.run(|| advance(&self.task, theta, episode, end).outcome());
            f(&outcome, tracer.trace(), evaluator)
        })
    }

    /// The episode after its first `steps` steps under `theta`: a saved one when a run with
    /// the same actions in those steps saved it, else simulated (untraced, counted in
    /// [`PasswordDomain::physics_steps`]) and saved.
    fn episode_after(&self, theta: &[f64], steps: usize) -> Episode {
        if steps == 0 {
            return Episode::new(&self.task);
        }
        let acting = SEGMENT_ACTIONS * (self.task.segment_of(steps - 1) + 1);
        let key: Vec<u64> = theta[..acting.min(theta.len())]
            .iter()
            .map(|x| x.to_bits())
            .collect();
        let mut snapshots = self.snapshots.lock().unwrap_or_else(|e| e.into_inner());
        let saved = &mut snapshots.saved;
        if let Some(k) = saved.iter().position(|(s, b, _)| *s == steps && *b == key) {
            let hit = saved.remove(k);
            let episode = hit.2.clone();
            saved.push(hit);
            return episode;
        }
        let episode = advance(&self.task, theta, Episode::new(&self.task), steps);
        self.steps.fetch_add(steps as u64, Ordering::Relaxed);
        if saved.len() >= Snapshots::KEEP {
            saved.remove(0);
        }
        saved.push((steps, key, episode.clone()));
        episode
    }

    /// The robustness of `event` on the whole episode of `theta`, however long its window:
    /// what [`Domain::robustness`] gives from a run of the window alone.
    pub fn robustness_full(&self, event: &PasswordEvent, theta: &[f64]) -> f64 {
        let p = event.predicate();
        self.with_trace(theta, |_, trace, evaluator| evaluator.robustness(&p, trace))
    }

    /// One traced run of `theta`: the outcome and what the trace shows.
    pub fn observe(&self, theta: &[f64]) -> Observation {
        self.with_trace(theta, |outcome, trace, _| Observation {
            outcome: outcome.clone(),
            presses: taken(trace, NEW_PRESS),
            inside: trace
                .with_id(BUTTON_PRESS)
                .filter(|n| n.robustness().is_some_and(|r| *r > 0.0))
                .filter_map(|node| {
                    let t = usize::try_from(node.var("t")?.as_int()?).ok()?;
                    let i = usize::try_from(node.var("i")?.as_int()?).ok()?;
                    let n = usize::try_from(node.var("n")?.as_int()?).ok()?;
                    Some((t, i, n))
                })
                .collect(),
            opened_at: trace
                .with_id(PASSWORD_ENTERED)
                .filter(|n| n.robustness().is_some_and(|r| *r > 0.0))
                .find_map(|n| usize::try_from(n.var("t")?.as_int()?).ok()),
        })
    }

    /// The step at which `event`'s press happens under `theta` (`None` when it does not, and
    /// for goals), from one traced run that stops at the end of the event's window (counted
    /// in [`PasswordDomain::runs`]).
    pub fn press_step_at(&self, event: &PasswordEvent, theta: &[f64]) -> Option<usize> {
        let PasswordEvent::Press {
            button,
            presses,
            after,
            by,
        } = *event
        else {
            return None;
        };
        let from = after.map_or(0, |s| s + 1);
        self.with_window_trace(from, self.window_end(event) + 1, theta, |_, trace, _| {
            trace
                .with_id(BUTTON_PRESS)
                .filter(|n| n.robustness().is_some_and(|r| *r > 0.0))
                .find_map(|node| {
                    let t = usize::try_from(node.var("t")?.as_int()?).ok()?;
                    let i = usize::try_from(node.var("i")?.as_int()?).ok()?;
                    let n = usize::try_from(node.var("n")?.as_int()?).ok()?;
                    let hit = i == button && n == presses && after.is_none_or(|s| t > s) && t <= by;
                    hit.then_some(t)
                })
        })
    }

    /// The step at which a node's press happens in `o` (`None` for the root and for goals).
    pub fn event_step(&self, event: Option<&PasswordEvent>, o: &Observation) -> Option<usize> {
        match event? {
            PasswordEvent::Press {
                button,
                presses,
                after,
                by,
            } => o.press_step(*button, *presses, *after, *by),
            PasswordEvent::Goal { .. } | PasswordEvent::All(_) => None,
        }
    }

    /// The first action segment that starts after step `s` (0 for `None`).
    pub fn first_free_segment(&self, s: Option<usize>) -> usize {
        s.map_or(0, |s| self.task.segment_of(s) + 1)
    }

    /// The coordinates SOLVE frees for `event`: the translations of the segments from the first one
    /// after the parent's press to the one that holds the end of the event's window.
    pub fn free_of(&self, event: &PasswordEvent) -> Free {
        let segments = self.task.segments();
        let first = self.first_free_segment(event.after()).min(segments);
        let last = (self.task.segment_of(self.window_end(event)) + 1).min(segments);
        Free::Range(SEGMENT_ACTIONS * first..SEGMENT_ACTIONS * last.max(first))
    }

    /// The paper's progress metric for the presses up to step `s` of `o` (see the type's
    /// documentation); the goal's 1 is the planner's.
    pub fn prefix_progress(&self, o: &Observation, s: Option<usize>) -> f64 {
        let password = &self.task.password;
        let len = password.len();
        let opened = o.opened_at.is_some_and(|t| s.is_some_and(|s| t <= s));
        let k = if opened {
            len
        } else {
            let h = o.presses_until(s);
            (0..=len)
                .rev()
                .find(|&k| h.ends_with(&password[..k]))
                .unwrap_or(0)
        };
        k as f64 / (len + 1) as f64
    }
}

impl Domain for PasswordDomain {
    type Event = PasswordEvent;

    /// The event's robustness on the trace of a run from the step after the parent's press
    /// (resumed from a snapshot) to the end of the event's window
    /// ([`PasswordDomain::window_end`]): the records outside it cannot pass the event's filter
    /// (`t > after`, `t <= by`), and the steps in it do not depend on how long the episode goes
    /// on or on whether it was resumed, so this equals the robustness on the whole episode
    /// ([`PasswordDomain::robustness_full`]) bit for bit, at the cost of the window's steps only.
    fn robustness(&self, event: &PasswordEvent, theta: &[f64]) -> f64 {
        let p = event.predicate();
        let from = event.after().map_or(0, |s| s + 1);
        self.with_window_trace(
            from,
            self.window_end(event) + 1,
            theta,
            |_, trace, evaluator| evaluator.robustness(&p, trace),
        )
    }

    fn goal(&self) -> PasswordEvent {
        PasswordEvent::GOAL
    }

    /// The paper's GROW (see [`PasswordDomain`]): from the node's press at step `s`, "press
    /// `j` in steps `s + 1 ..= s + window`" for every button no event on the path pressed,
    /// and "reach the target after `s`": first when the walls are open by step `s`, else last
    /// with [`GrowOptions::goal_when_closed`] and not at all without.
    fn grow(&self, tree: &Tree<PasswordEvent>, node: NodeId, theta: &[f64]) -> Vec<PasswordEvent> {
        let o = self.observe(theta);
        let event = tree.get(node).and_then(|n| n.event.as_ref());
        if matches!(event, Some(PasswordEvent::Goal { .. })) {
            return Vec::new();
        }
        let s = self.event_step(event, &o);
        if event.is_some() && s.is_none() {
            return Vec::new(); // the node's press does not happen at its theta
        }
        if self.first_free_segment(s) >= self.task.segments() {
            return Vec::new(); // no action left to change
        }
        let from = s.map_or(0, |s| s + 1);
        let by = (from + self.options.window.max(1) - 1).min(self.task.horizon - 1);
        let pressed = o.presses_until(s);
        let presses = (0..self.task.buttons.len())
            .filter(|b| !pressed.contains(b))
            .map(|button| PasswordEvent::Press {
                button,
                presses: pressed.len(),
                after: s,
                by,
            });
        let open = o.opened_at.is_some_and(|t| s.is_some_and(|s| t <= s));
        let goal = PasswordEvent::Goal { after: s, open };
        if open {
            std::iter::once(goal).chain(presses).collect()
        } else if self.options.goal_when_closed {
            presses.chain(std::iter::once(goal)).collect()
        } else {
            presses.collect()
        }
    }

    /// The correct password prefix entered by the node's press, over `len + 1`.
    fn progress(&self, tree: &Tree<PasswordEvent>, node: NodeId, theta: &[f64]) -> f64 {
        let o = self.observe(theta);
        let event = tree.get(node).and_then(|n| n.event.as_ref());
        if matches!(event, Some(PasswordEvent::Goal { .. })) && o.outcome.solved() {
            return 1.0;
        }
        let s = self.event_step(event, &o);
        self.prefix_progress(&o, s)
    }

    /// The action segments that start after the parent's press and act before the end of the
    /// event's window (all of them for the root): a segment that starts after the window
    /// cannot change the event's robustness, so SOLVE leaves it at the parent's theta.
    /// When [`Domain::solve_event`] (below) asks for [`PasswordEvent::All`], that event's:
    /// from the first segment after the grandparent's press (a retry under
    /// [`GrowOptions::retry_with_parent`]) or from the segment of the parent's press
    /// ([`GrowOptions::free_press_segment`]).
    fn free(&self, tree: &Tree<PasswordEvent>, node: NodeId) -> Free {
        if let Some(both) = self.solve_event(tree, node) {
            return self.free_of(&both);
        }
        let Some(event) = tree.get(node).and_then(|n| n.event.as_ref()) else {
            return Free::All;
        };
        self.free_of(event)
    }

    /// [`GrowOptions::retry_with_parent`]: a retry (the node has been tried before) of a node
    /// whose parent is a press is asked for the parent's event and its own at once; `None`
    /// (the node's own event) otherwise. The node's start theta is the parent's solution, so
    /// the parent's event holds where SOLVE starts; and since its window still ends where it
    /// did and its press number is the same, the presses before it are untouched and the
    /// node's own event (a later press, or the goal, after the parent's old press step)
    /// still reads the same records.
    ///
    /// [`GrowOptions::free_press_segment`]: every attempt of such a node is asked for the
    /// parent's press from the start of its segment on, and its own event; when both variants
    /// are on, the first attempt is free-press-segment's and the retries retry-with-parent's
    /// (whose window holds the press's segment and more).
    fn solve_event(&self, tree: &Tree<PasswordEvent>, node: NodeId) -> Option<PasswordEvent> {
        let n = tree.get(node)?;
        let own = n.event.clone()?;
        let parent = tree.get(n.parent?)?.event.clone()?;
        let PasswordEvent::Press {
            button,
            presses,
            after: grandparent,
            by,
        } = parent
        else {
            return None;
        };
        // A retry under retry-with-parent frees the parent's whole window (which holds the
        // segment of its press), so it comes first when both variants are on.
        if self.options.retry_with_parent && !n.attempts.is_empty() {
            return Some(PasswordEvent::All(vec![parent, own]));
        }
        if self.options.free_press_segment
            && let Some(s) = own.after()
        {
            let k = self.task.segment_of(s);
            if grandparent.is_none_or(|g| self.task.segment_of(g) < k) {
                let again = PasswordEvent::Press {
                    button,
                    presses,
                    after: (k * self.task.segment_steps).checked_sub(1),
                    by,
                };
                return Some(PasswordEvent::All(vec![again, own]));
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grow_options_from_json_reject_unknown_keys() {
        let ok: GrowOptions =
            serde_json::from_str(r#"{"window": 120, "goal_when_closed": false}"#).unwrap();
        assert_eq!(ok.window, 120);
        assert!(!ok.goal_when_closed);
        let err = serde_json::from_str::<GrowOptions>(
            r#"{"window": 120, "goal_when_closed": false, "windw": 3}"#,
        )
        .unwrap_err();
        assert!(err.to_string().contains("unknown field"), "{err}");
    }
}
