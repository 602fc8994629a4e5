//! SOLVE for password locomotion: CMA-ES on the translations of the free action segments, a press
//! in stages of growing windows, a run ended when it stagnates.

use super::domain::PasswordDomain;
use super::event::PasswordEvent;
use pylic::plan::NodeSolver;
use pylic::solve::{
    Budget, Cmaes, CmaesOptions, Free, Restarts, SolveError, SolveReport, StopReason,
};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Settings of SOLVE (CMA-ES on the translations of the free action segments; a JSON object with
/// these keys, missing ones at their defaults, an unknown key an error).
///
/// The step size and the call cap were set from SOLVE runs of the root's three press events
/// (the first press, from standing still, on the layout every task shares; `BENCHMARKS.md`,
/// "Password locomotion on the legged robot"), not from a planner benchmark: calls to success,
/// two seeds per button, were 183 to 755 (median about 500) at `sigma0` 0.5 and 92 to 157 at
/// 0.15. The stages and the patience were set on tasks 1 to 5 (passwords 0, 1, 2, 0-1, 0-2)
/// only (`BENCHMARKS.md`, "Earlier presses and cheaper failures").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolveSettings {
    /// CMA-ES's initial step size, as a fraction of an action's range `[-1, 1]`.
    pub sigma0: f64,
    /// CMA-ES population (`None`: the crate's `4 + 3 ln d` for `d` free coordinates).
    pub population: Option<usize>,
    /// IPOP restarts after the first run (of the goal, and of a press's last stage).
    pub restarts: u32,
    /// Simulator calls one SOLVE call of a press may spend (all its stages together), and
    /// of the goal when [`SolveSettings::goal_calls`] is `None`.
    pub calls: u64,
    /// Simulator calls one SOLVE call of the goal may spend (`None`: [`SolveSettings::calls`]).
    /// A goal behind closed walls cannot succeed, and each of its calls simulates the rest
    /// of the episode, so its cap is most of what a wrong press costs. The default, 100, was
    /// set on tasks 1 to 5 only: their goals with the walls open succeeded in 53 to 85
    /// calls, those behind closed walls ran to the old cap of 300 (286 to 290 calls, two
    /// thirds of task 4's time); steps to solve tasks 1 to 5, seed 0: 1.73 M at 100 against
    /// 2.86 M uncapped and 2.00 M at 150, all with GROW's window of 300 steps
    /// (`BENCHMARKS.md`, "A goal cap and a wider press window"). (Left out of the JSON
    /// when `None`, so that the hash of such settings is what it was before this key.)
    #[serde(skip_serializing_if = "Option::is_none")]
    pub goal_calls: Option<u64>,
    /// Simulator calls one SOLVE call of a goal that GROW offered with the walls open may
    /// spend (`PasswordEvent::Goal { open: true, .. }`; `None`: the same cap as every goal,
    /// [`SolveSettings::goal_calls`]). The goal cap is there for goals behind closed walls;
    /// a goal with the walls open can succeed, and when they opened late in the episode it
    /// may need more calls than the goals of tasks 1 to 5 did on seed 0 (at most 85). The
    /// default, 300, is a press's cap ([`SolveSettings::calls`]), not a tuned value; the
    /// setting was found from a trace outside the tuning split (task 14, 2-0-1, seed 0: its
    /// one open-wall goal failed at 100 calls, best robustness -1.72 with the walls open at
    /// step 840 of 1200, and succeeded in 188 at 300). The 300 s sweep on seeds 0 to 2 with
    /// it: 40 of 45 rows against 32 of 45 with `None`, in 75% of the CPU (`BENCHMARKS.md`,
    /// "The open-wall goal cap, on three seeds"). (Left out of the JSON when `None`.)
    #[serde(skip_serializing_if = "Option::is_none")]
    pub open_goal_calls: Option<u64>,
    /// CMA-ES's `tol_fun`: a run ends when the robustness values of recent generations lie
    /// within this (metres); it ends hopeless runs (a robot walking against a closed wall)
    /// early.
    pub tol_fun: f64,
    /// A press is solved in stages: first with its window cut to this many steps after the
    /// parent's press, then the next, ..., then the event's whole window (GROW's
    /// [`super::GrowOptions::window`]), each stage from the previous one's best theta, each
    /// but the last a single CMA-ES run. A press within a shorter window is a press within
    /// the whole one (the same records, the same "no other press before" test), so the first
    /// stage that succeeds solves the node, with an earlier press than the whole window's
    /// first success (CMA-ES stops at the first positive robustness, which comes near the end
    /// of whatever window it is given), and leaves the later events more of the episode.
    /// Empty: the whole window at once.
    pub stages: Vec<usize>,
    /// End a CMA-ES run after this many generations without a rise of its best robustness by
    /// more than [`SolveSettings::tol_improve`] (`None`: only CMA-ES's own criteria, the
    /// cap and success end it). A stage that cannot succeed (the button too far for its
    /// window, the target behind closed walls) then costs a few generations, not the cap.
    pub patience: Option<u64>,
    /// The rise of the best robustness, in metres, that resets [`SolveSettings::patience`].
    pub tol_improve: f64,
    /// Earlier presses: once a press is solved at step `t`, SOLVE asks for the same press by
    /// step `t - earlier.by` (the same event in a shorter window, from the solution's theta),
    /// up to `earlier.rounds` times, each round a single CMA-ES run of at most
    /// `earlier.calls` calls; the first round that fails ends it and the last success stands.
    /// `None`: the first success stands.
    pub earlier: Option<Earlier>,
}

/// How [`SolveSettings::earlier`] asks for earlier presses.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Earlier {
    /// Steps to gain per round.
    pub by: usize,
    /// Most rounds.
    pub rounds: usize,
    /// Most simulator calls per round.
    pub calls: u64,
}

impl Default for SolveSettings {
    fn default() -> Self {
        SolveSettings {
            sigma0: 0.3,
            population: None,
            restarts: 1,
            calls: 300,
            goal_calls: Some(100),
            open_goal_calls: Some(300),
            tol_fun: 1e-3,
            stages: vec![150],
            patience: Some(8),
            tol_improve: 1e-3,
            earlier: None,
        }
    }
}

impl SolveSettings {
    /// Settings from a JSON object: its keys over the defaults (an unknown key is an error).
    pub fn from_json(text: &str) -> Result<SolveSettings, String> {
        serde_json::from_str(text).map_err(|e| format!("SOLVE settings: {e}"))
    }
}

/// SOLVE of password locomotion: CMA-ES (`pylic::solve::Cmaes`) bounded to `[-1, 1]` per
/// action, from the parent's theta, on the free coordinates the planner gives; a press in
/// stages of growing windows ([`SolveSettings::stages`]), the goal in one go.
#[derive(Clone, Debug)]
pub struct PasswordSolver {
    /// A press's last stage and the goal: with the settings' restarts.
    full: Cmaes,
    /// A press's earlier stages: one run each.
    stage: Cmaes,
    settings: SolveSettings,
}

impl PasswordSolver {
    /// The solver of `domain` with `settings`.
    pub fn new(domain: &PasswordDomain, settings: &SolveSettings) -> PasswordSolver {
        let make = |restarts| {
            Cmaes::new(CmaesOptions {
                sigma0: settings.sigma0,
                population: settings.population,
                restarts,
                budget: Budget::calls(settings.calls),
                tol_fun: Some(settings.tol_fun),
                patience: settings.patience,
                tol_improve: settings.tol_improve,
                ..Default::default()
            })
            .with_bounds(domain.bounds())
        };
        PasswordSolver {
            full: make(Restarts::Ipop {
                max_restarts: settings.restarts,
                increase: 2,
            }),
            stage: make(Restarts::None),
            settings: settings.clone(),
        }
    }

    /// The settings.
    pub fn settings(&self) -> &SolveSettings {
        &self.settings
    }

    /// The most simulator calls one SOLVE call of `event` may spend (`None`: no cap of its
    /// own): a press's [`SolveSettings::calls`]; a goal's [`SolveSettings::goal_calls`], or
    /// [`SolveSettings::open_goal_calls`] when GROW offered it with the walls open; for
    /// [`PasswordEvent::All`], its last event's (solved in stages when its last event is a
    /// press and the domain's variant free-press-segment is on, else in one go).
    pub fn cap(&self, event: &PasswordEvent) -> Option<u64> {
        match event {
            PasswordEvent::Press { .. } => Some(self.settings.calls),
            PasswordEvent::Goal { open: true, .. } => {
                self.settings.open_goal_calls.or(self.settings.goal_calls)
            }
            PasswordEvent::Goal { open: false, .. } => self.settings.goal_calls,
            PasswordEvent::All(events) => events.last().and_then(|e| self.cap(e)),
        }
    }

    /// The window ends of a press's stages: `from + w - 1` for every stage length `w` that
    /// ends before `by`, then `by` itself.
    pub fn stage_ends(&self, from: usize, by: usize) -> Vec<usize> {
        let mut ends: Vec<usize> = self
            .settings
            .stages
            .iter()
            .map(|&w| from + w.max(1) - 1)
            .filter(|&e| e < by)
            .collect();
        ends.sort_unstable();
        ends.push(by);
        ends.dedup();
        ends
    }

    /// SOLVE of a press in stages (see [`SolveSettings::stages`]); the stages share the call
    /// cap. For [`PasswordEvent::All`] whose last event is a press, the stages cut that press's
    /// window and keep the events before it.
    fn solve_press(
        &self,
        domain: &PasswordDomain,
        event: &PasswordEvent,
        start: &[f64],
        limit: &Budget,
        seed: u64,
    ) -> Result<SolveReport, SolveError> {
        let (kept, press) = split_press(event);
        let Some(&PasswordEvent::Press {
            button,
            presses,
            after,
            by,
        }) = press
        else {
            unreachable!("solve_press is called for presses");
        };
        let with_kept = |e: PasswordEvent| with_kept(kept, e);
        let started = Instant::now();
        let limit = limit.min(&Budget::calls(self.settings.calls));
        let ends = self.stage_ends(after.map_or(0, |s| s + 1), by);
        let mut theta = start.to_vec();
        let mut total: Option<SolveReport> = None;
        for (k, &end) in ends.iter().enumerate() {
            let last = k + 1 == ends.len();
            let stage = with_kept(PasswordEvent::Press {
                button,
                presses,
                after,
                by: end,
            });
            let free = domain.free_of(&stage);
            let spent = total.as_ref().map_or(0, |t| t.calls);
            let left = limit.remaining(spent, started.elapsed());
            let solver = if last { &self.full } else { &self.stage };
            let report = solver.solve_node(domain, &stage, &theta, &free, &left, seed)?;
            theta.clone_from(&report.best_theta);
            let (stop, solved) = (report.stop, report.solved());
            total = Some(match total {
                None => report,
                Some(t) => t.followed_by(report),
            });
            if solved || last || matches!(stop, StopReason::Budget(_)) {
                break;
            }
        }
        let mut total = total.expect("at least one stage");
        if let Some(earlier) = self.settings.earlier
            && total.solved()
        {
            total = self.press_earlier(domain, event, total, earlier, &limit, started, seed)?;
        }
        total.elapsed_s = started.elapsed().as_secs_f64();
        Ok(total)
    }

    /// [`SolveSettings::earlier`]: from `solved`, a solution of the press `event`, the same
    /// press in windows that end `earlier.by` steps before the solution's press, while a
    /// round succeeds (for [`PasswordEvent::All`], its last press so, the events before it
    /// kept). Finding the press step is one traced run of the window (counted).
    #[allow(clippy::too_many_arguments)]
    fn press_earlier(
        &self,
        domain: &PasswordDomain,
        event: &PasswordEvent,
        mut solved: SolveReport,
        earlier: Earlier,
        limit: &Budget,
        started: Instant,
        seed: u64,
    ) -> Result<SolveReport, SolveError> {
        let (kept, press) = split_press(event);
        let Some(
            press @ &PasswordEvent::Press {
                button,
                presses,
                after,
                ..
            },
        ) = press
        else {
            return Ok(solved);
        };
        let from = after.map_or(0, |s| s + 1);
        for round in 0..earlier.rounds {
            let left = limit.remaining(solved.calls, started.elapsed());
            if left.max_calls.is_some_and(|m| m < 2) || left.max_time.is_some_and(|t| t.is_zero()) {
                break;
            }
            solved.calls += 1;
            solved.evaluations += 1;
            let Some(t) = domain.press_step_at(press, &solved.best_theta) else {
                break;
            };
            let Some(end) = t.checked_sub(earlier.by.max(1)).filter(|&e| e >= from) else {
                break;
            };
            let stage = with_kept(
                kept,
                PasswordEvent::Press {
                    button,
                    presses,
                    after,
                    by: end,
                },
            );
            let left = limit
                .remaining(solved.calls, started.elapsed())
                .min(&Budget::calls(earlier.calls));
            let free = domain.free_of(&stage);
            let seed = pylic::solve::derive_seed(seed, &[round as u64 + 1]);
            let report =
                self.stage
                    .solve_node(domain, &stage, &solved.best_theta, &free, &left, seed)?;
            let better = report.solved();
            solved.calls += report.calls;
            solved.evaluations += report.evaluations;
            solved.iterations += report.iterations;
            solved.runs += report.runs;
            solved.failures.merge(&report.failures);
            if !better {
                break;
            }
            solved.best_rho = report.best_rho;
            solved.best_theta = report.best_theta;
        }
        Ok(solved)
    }
}

/// A press event as `(kept, press)`: for [`PasswordEvent::All`], the events before its last
/// and the last (the press SOLVE works on, in stages and earlier rounds); for any other event,
/// nothing kept and the event itself.
fn split_press(event: &PasswordEvent) -> (&[PasswordEvent], Option<&PasswordEvent>) {
    match event {
        PasswordEvent::All(events) => {
            let (kept, last) = events.split_at(events.len().saturating_sub(1));
            (kept, last.first())
        }
        _ => (&[], Some(event)),
    }
}

/// `e` asked for together with the `kept` events (`e` alone when none is kept).
fn with_kept(kept: &[PasswordEvent], e: PasswordEvent) -> PasswordEvent {
    match kept {
        [] => e,
        _ => PasswordEvent::All(kept.iter().cloned().chain([e]).collect()),
    }
}

impl NodeSolver<PasswordDomain> for PasswordSolver {
    fn solve_node(
        &self,
        domain: &PasswordDomain,
        event: &PasswordEvent,
        start: &[f64],
        free: &Free,
        limit: &Budget,
        seed: u64,
    ) -> Result<SolveReport, SolveError> {
        match event {
            PasswordEvent::Press { .. } => self.solve_press(domain, event, start, limit, seed),
            // free-press-segment asks for `All` on every attempt, so its presses keep their
            // stages (retries too, when retry-with-parent asks for them); retry-with-parent's
            // retries alone are solved in one go (as they were measured)
            PasswordEvent::All(events)
                if domain.options().free_press_segment
                    && matches!(events.last(), Some(PasswordEvent::Press { .. })) =>
            {
                self.solve_press(domain, event, start, limit, seed)
            }
            PasswordEvent::Goal { .. } | PasswordEvent::All(_) => {
                let limit = match self.cap(event) {
                    Some(cap) => limit.min(&Budget::calls(cap)),
                    None => *limit,
                };
                self.full
                    .solve_node(domain, event, start, free, &limit, seed)
            }
        }
    }

    fn own_budget(&self) -> Budget {
        Budget::calls(self.settings.calls)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_conjunction_splits_into_its_kept_events_and_its_last_press() {
        let press = |button, after, by| PasswordEvent::Press {
            button,
            presses: 0,
            after,
            by,
        };
        let (first, last) = (press(1, Some(149), 499), press(2, Some(151), 650));
        let all = PasswordEvent::All(vec![first.clone(), last.clone()]);
        let (kept, p) = split_press(&all);
        assert_eq!((kept, p), (std::slice::from_ref(&first), Some(&last)));
        assert_eq!(with_kept(kept, last.clone()), all);
        let (kept, p) = split_press(&last);
        assert!(kept.is_empty());
        assert_eq!(p, Some(&last));
        assert_eq!(with_kept(kept, last.clone()), last);
        assert_eq!(
            split_press(&PasswordEvent::All(Vec::new())),
            (&[][..], None)
        );
    }

    #[test]
    fn stages_grow_to_the_whole_window() {
        let domain = PasswordDomain::new(1);
        let settings = SolveSettings {
            stages: vec![200, 100, 400],
            ..SolveSettings::default()
        };
        let solver = PasswordSolver::new(&domain, &settings);
        // from the start: windows of 100 and 200 steps, then the event's own (300)
        assert_eq!(solver.stage_ends(0, 299), vec![99, 199, 299]);
        // after a press at step 450, the window is cut by the horizon
        assert_eq!(solver.stage_ends(451, 799), vec![550, 650, 799]);
        assert_eq!(solver.stage_ends(1051, 1199), vec![1150, 1199]);
        let whole = PasswordSolver::new(
            &domain,
            &SolveSettings {
                stages: Vec::new(),
                ..SolveSettings::default()
            },
        );
        assert_eq!(whole.stage_ends(0, 299), vec![299]);
    }

    #[test]
    fn settings_from_json_keep_the_defaults_and_reject_unknown_keys() {
        let s = SolveSettings::from_json(r#"{"stages": [], "patience": null}"#).unwrap();
        assert!(s.stages.is_empty() && s.patience.is_none());
        assert_eq!(s.calls, SolveSettings::default().calls);
        assert!(SolveSettings::from_json(r#"{"stagez": []}"#).is_err());
    }
}
