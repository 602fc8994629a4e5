//! SOLVE for the marble maze: gradient ascent on the event's robustness (Algorithm 2), with
//! gradients through the instrumented simulator by reverse-mode AD (the solver's choice, see
//! `pylic::solve::Ad`); hits in stages of growing windows, new thrusts from a steering guess, a
//! step limit per event kind.

use super::domain::MazeDomain;
use super::event::{Hit, MazeEvent};
use super::steer::Steer;
use pylic::plan::NodeSolver;
use pylic::solve::{
    Ad, Bounds, Budget, Free, GradientAscent, GradientOptions, SolveError, SolveReport, Step,
    StopReason,
};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Forward-mode directions per simulator pass when forward mode is forced
/// ([`SolveOptions::ad`]): 25 steps of thrusts. Measured against 12 to 70 on this problem's
/// gradients (70 to 250 free thrusts, two threads), 50 was the fastest forward chunk.
pub const CHUNK: usize = 50;

/// Settings of the gradient SOLVE.
///
/// The default is the paper's SOLVE: gradient ascent from the parent's theta as it is
/// ([`Tail::Keep`]). [`SolveOptions::guided`] starts a new window's thrusts from a
/// route-following controller instead (`pylic-guided`). Settings may be tuned on benchmark
/// mazes 1 to 8 only.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolveOptions {
    /// Adam's learning rate (thrusts are in `[-1, 1]`).
    pub lr: f64,
    /// Most gradient steps for a hit, per stage (see [`SolveOptions::stages`]).
    pub hit_steps: u64,
    /// A hit is solved in stages: first with its window cut to this many steps after its
    /// start, then the next, ..., then the whole window, each stage starting from the previous
    /// one's best theta. A hit in a shorter window is a hit in the whole one, so the first
    /// stage that succeeds solves the node, and with the earliest contact the stages find:
    /// an early bounce leaves time for the rest of the route. Empty: the whole window at once.
    pub stages: Vec<usize>,
    /// What a hit's new thrusts (its window, after the parent's contact) start from.
    pub tail: Tail,
    /// Most gradient steps for the goal (its new thrusts, after the parent's contact, start from
    /// the same guess as a hit's).
    pub goal_steps: u64,
    /// Give up after this many steps without improving the best robustness.
    pub patience: u64,
    /// SOLVE of a hit goes on until the penetration exceeds this (a node counts as solved
    /// whenever it is positive, as in the paper, but a deeper one is a real bounce, not a
    /// graze: it needs a normal speed of at least `hit_margin / dt`).
    pub hit_margin: f64,
    /// How gradients are computed: `auto` (the solver's choice: reverse mode, or forward mode
    /// for at most `pylic::solve::FORWARD_MAX_FREE` free thrusts), or `forward`/`reverse` to
    /// force one for comparisons.
    #[serde(default)]
    pub ad: Ad,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            lr: 0.05,
            hit_steps: 20,
            stages: vec![15, 30, 60],
            tail: Tail::Keep,
            goal_steps: 80,
            patience: 8,
            hit_margin: 0.03,
            ad: Ad::Auto,
        }
    }
}

impl SolveOptions {
    /// SOLVE with route knowledge (`pylic-guided`): the default's settings, with each new
    /// window's thrusts started from the route-steering guess ([`Tail::Steer`]).
    pub fn guided() -> Self {
        SolveOptions {
            tail: Tail::Steer(Steer::default()),
            ..SolveOptions::default()
        }
    }
}

/// The initial guess for the thrusts of a hit's window (the parent's solution left them
/// pushing the marble at the wall it just hit).
///
/// The paper's SOLVE starts from the parent's theta as it is ([`Tail::Keep`], the default).
/// Starting the new thrusts from a guess that steers along the route ([`Tail::Steer`],
/// `pylic-guided`) is route knowledge of ours: on benchmark mazes 1 to 8 with 60 s each, `Keep`
/// solved 4 and `Steer` 7 (with the other guided settings of the time). The steering alone, over the whole horizon, reaches
/// the goal of 1 of the 25 benchmark mazes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Tail {
    /// As the parent left them.
    Keep,
    /// Zero: the marble coasts off its last bounce.
    Zero,
    /// Steered at the route ahead.
    Steer(Steer),
}

impl Tail {
    /// Sets the thrusts of steps `from..=to` of `theta`.
    pub fn apply(self, domain: &MazeDomain, theta: &mut [f64], from: usize, to: usize) {
        let horizon = domain.maze().horizon;
        let range = 2 * from.min(horizon)..2 * (to + 1).min(horizon);
        match self {
            Tail::Keep => {}
            Tail::Zero => theta[range].fill(0.0),
            Tail::Steer(s) => s.apply(domain.maze(), domain.route(), theta, from, to),
        }
    }
}

/// Gradient-ascent SOLVE with one step limit for hits and another for the goal; thrusts are
/// kept in `[-1, 1]`.
#[derive(Clone, Debug)]
pub struct MazeSolver {
    hit: GradientAscent<CHUNK>,
    goal: GradientAscent<CHUNK>,
    options: SolveOptions,
}

impl MazeSolver {
    /// A solver for thetas of length `theta_len`.
    pub fn new(theta_len: usize, options: SolveOptions) -> Self {
        let make = |max_steps, margin| {
            let bounds = Bounds::uniform(theta_len, -1.0, 1.0).expect("-1 < 1");
            GradientAscent::<CHUNK>::with_chunk(GradientOptions {
                step: Step::adam(options.lr),
                max_steps,
                margin,
                patience: options.patience,
                ad: options.ad,
                ..GradientOptions::default()
            })
            .with_bounds(bounds)
        };
        MazeSolver {
            hit: make(options.hit_steps, options.hit_margin),
            goal: make(options.goal_steps, 0.0),
            options,
        }
    }

    /// The settings.
    pub fn options(&self) -> &SolveOptions {
        &self.options
    }
}

impl MazeSolver {
    /// SOLVE of a hit in stages of growing windows (see [`SolveOptions::stages`]).
    #[allow(clippy::too_many_arguments)]
    fn solve_hit(
        &self,
        domain: &MazeDomain,
        hit: Hit,
        keep: Option<Hit>,
        start: &[f64],
        free: &Free,
        limit: &Budget,
        seed: u64,
    ) -> Result<SolveReport, SolveError> {
        let started = Instant::now();
        let mut ends: Vec<usize> = self
            .options
            .stages
            .iter()
            .map(|w| hit.from + w.max(&1) - 1)
            .filter(|&e| e < hit.to)
            .collect();
        ends.push(hit.to);
        ends.dedup();
        let mut theta = start.to_vec();
        if keep.is_some() {
            self.options
                .tail
                .apply(domain, &mut theta, hit.from, hit.to);
        }
        let mut total: Option<SolveReport> = None;
        for (k, &end) in ends.iter().enumerate() {
            let last = k + 1 == ends.len();
            let event = MazeEvent::Hit {
                hit: hit.until(end),
                keep,
            };
            // The stage's free thrusts: the node's, cut at the stage's window end.
            let stage_free = match free {
                Free::Range(r) => Free::Range(r.start.min(2 * (end + 1))..r.end.min(2 * (end + 1))),
                other => other.clone(),
            };
            let spent = total.as_ref().map_or(0, |t| t.calls);
            let left = limit.remaining(spent, started.elapsed());
            let report = self
                .hit
                .solve_node(domain, &event, &theta, &stage_free, &left, seed)?;
            theta.clone_from(&report.best_theta);
            let stop = report.stop;
            let solved = report.solved();
            total = Some(match total {
                None => report,
                Some(mut t) => {
                    t.stop = report.stop;
                    t.best_rho = report.best_rho;
                    t.best_theta = report.best_theta;
                    t.calls += report.calls;
                    t.evaluations += report.evaluations;
                    t.iterations += report.iterations;
                    t.runs += report.runs;
                    t.failures.merge(&report.failures);
                    t
                }
            });
            if solved || last || matches!(stop, StopReason::Budget(_)) {
                break;
            }
        }
        let mut total = total.expect("at least one stage");
        total.elapsed_s = started.elapsed().as_secs_f64();
        Ok(total)
    }
}

impl NodeSolver<MazeDomain> for MazeSolver {
    fn solve_node(
        &self,
        domain: &MazeDomain,
        event: &MazeEvent,
        start: &[f64],
        free: &Free,
        limit: &Budget,
        seed: u64,
    ) -> Result<SolveReport, SolveError> {
        match *event {
            MazeEvent::Hit { hit, keep } => {
                self.solve_hit(domain, hit, keep, start, free, limit, seed)
            }
            MazeEvent::Goal { keep } => {
                let mut theta = start.to_vec();
                // The thrusts after the parent's contact start from the tail's guess.
                if let Some(k) = keep
                    && let Some(t) = domain.run(start).first_hit(k.obstacle, k.from, k.to)
                {
                    let horizon = domain.maze().horizon;
                    self.options
                        .tail
                        .apply(domain, &mut theta, t + 1, horizon - 1);
                }
                self.goal
                    .solve_node(domain, event, &theta, free, limit, seed)
            }
        }
    }
}
