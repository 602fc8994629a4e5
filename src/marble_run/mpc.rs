//! The CEM-MPC baseline on the marble run (Section 4.3): the paper's second baseline,
//! [`crate::cem_mpc`] over the plain simulator (`sims/marble_run`, no tracing), with the same
//! cost as the CMA-ES baseline (the negative of [`surrogate`]: boxes hit plus a closeness term).
//!
//! The decisions are the platform placements: platform 0 at the start and platform `k` at the
//! `k`-th box hit. Whether hit `k + 1` happens depends only on platforms `0..=k` (platform
//! `k + 1` is placed at that hit), so once platforms `0..=k` are committed the first `k + 1`
//! hits are settled. A decision optimises the parameters of the remaining platforms (up to the
//! horizon) with CEM, commits the first one, and simulates to the next decision point: the
//! next hit, or the end of the episode when the committed platforms miss it.
//!
//! The plain simulator has no "simulate from a mid-run state" (a rapier world is not cloned),
//! so every evaluation re-simulates the committed prefix from the start: a candidate's cost is
//! `-surrogate(committed ++ candidate)`, one whole `simulate` call, and so is the simulation of
//! a committed decision. Here one controller call is exactly one simulator run, as for the
//! planner and the CMA-ES baseline. A candidate shorter than the platforms still missing (a
//! horizon below the box count) is padded by repeating its last platform.
//!
//! The last platform of `theta` is placed after the last hit and never matters, so the
//! decisions are the first `boxes` platforms.

use super::baseline::surrogate;
use crate::cem_mpc::{CemError, CemSettings, Env, MpcResult};
use marble_run::{Task, simulate};
use pylic::solve::Budget;

/// The controller's state of a marble run: the committed platforms and the hits they settle.
#[derive(Clone, Debug, PartialEq)]
pub struct RunState {
    /// The committed platforms, flat (`4` numbers each).
    pub committed: Vec<f64>,
    /// Hits settled by the committed platforms (`min(hits, committed platforms)`).
    pub hits: usize,
}

impl RunState {
    /// Platforms committed.
    pub fn platforms(&self) -> usize {
        self.committed.len() / 4
    }
}

/// The marble run as an [`Env`] for the CEM-MPC.
#[derive(Clone, Debug)]
pub struct RunEnv {
    task: Task,
}

impl RunEnv {
    /// The environment of `task`.
    pub fn new(task: Task) -> Result<Self, CemError> {
        if task.boxes.is_empty() {
            return Err(CemError(format!("task {:?} has no boxes", task.name)));
        }
        let b = task.bounds;
        if !(b.x_min < b.x_max && b.y_min < b.y_max) {
            return Err(CemError(format!("task {:?} has empty bounds", task.name)));
        }
        Ok(RunEnv { task })
    }

    /// The task.
    pub fn task(&self) -> &Task {
        &self.task
    }

    /// The whole theta of `committed` followed by `rest` (padded by repeating the last
    /// platform, cut to the task's length).
    pub fn theta(&self, committed: &[f64], rest: &[f64]) -> Vec<f64> {
        let len = self.task.theta_len();
        let mut theta: Vec<f64> = committed.iter().chain(rest).copied().take(len).collect();
        let last: Vec<f64> = match theta.len() {
            n if n >= 4 => theta[n - 4..].to_vec(),
            _ => {
                let c = self.task.bounds.center();
                vec![c[0], c[1], c[0], c[1]]
            }
        };
        while theta.len() < len {
            theta.extend_from_slice(&last);
        }
        theta.truncate(len);
        theta
    }
}

impl Env for RunEnv {
    type State = RunState;

    fn initial(&self) -> RunState {
        RunState {
            committed: Vec::new(),
            hits: 0,
        }
    }

    fn action_dim(&self) -> usize {
        4
    }

    fn action_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let b = self.task.bounds;
        (
            vec![b.x_min, b.y_min, b.x_min, b.y_min],
            vec![b.x_max, b.y_max, b.x_max, b.y_max],
        )
    }

    /// Platforms still to decide: 0 once the committed ones missed their hit.
    fn steps_left(&self, s: &RunState) -> usize {
        if s.hits < s.platforms() {
            0
        } else {
            self.task.boxes.len().saturating_sub(s.platforms())
        }
    }

    /// Commits the platform `a` and simulates to the next decision point (one simulator run);
    /// the reward is the surrogate of the run.
    fn step(&self, s: &mut RunState, a: &[f64]) -> f64 {
        s.committed.extend_from_slice(&a[..4]);
        let theta = self.theta(&s.committed, &[]);
        s.hits = simulate(&self.task, &theta).hits().min(s.platforms());
        surrogate(&self.task, &theta)
    }

    /// The surrogate of the committed platforms followed by the candidate (one simulator run).
    fn segment_reward(&self, s: &RunState, actions: &[f64]) -> f64 {
        surrogate(&self.task, &self.theta(&s.committed, actions))
    }

    fn success(&self, s: &RunState) -> bool {
        s.hits >= self.task.boxes.len()
    }

    /// The planner's progress: the fraction of the boxes hit (here, settled).
    fn progress(&self, s: &RunState) -> f64 {
        s.hits as f64 / self.task.boxes.len() as f64
    }
}

/// The CEM-MPC settings used for the marble run: the horizon covers every remaining platform,
/// 64 candidates, 8 elites, 6 iterations, one platform committed per decision.
pub fn default_settings(task: &Task, seed: u64) -> CemSettings {
    CemSettings {
        horizon: task.boxes.len().max(1),
        population: 64,
        elites: 8,
        iterations: 6,
        init_std: 0.5,
        min_std: 0.02,
        execute: 1,
        seed,
        ..CemSettings::default()
    }
}

/// Runs the CEM-MPC on `task` within `budget` (on the current rayon pool). The result's
/// `actions` are the committed platforms of the best episode; [`RunEnv::theta`] pads them to a
/// whole theta.
pub fn solve(task: &Task, settings: &CemSettings, budget: &Budget) -> Result<MpcResult, CemError> {
    let env = RunEnv::new(task.clone())?;
    crate::cem_mpc::run(&env, settings, budget)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_the_one_box_task_and_the_theta_replays() {
        let task = marble_run::task(1);
        let settings = default_settings(&task, 0);
        let r = solve(&task, &settings, &Budget::calls(5_000)).unwrap();
        assert!(r.solved, "{r:?}");
        assert_eq!(r.progress, 1.0);
        let env = RunEnv::new(task.clone()).unwrap();
        let theta = env.theta(&r.actions, &[]);
        assert!(simulate(&task, &theta).solved());
    }

    #[test]
    fn a_missed_hit_ends_the_episode_and_calls_are_bounded() {
        let task = marble_run::task(2);
        let env = RunEnv::new(task.clone()).unwrap();
        let mut s = env.initial();
        assert_eq!(env.steps_left(&s), 2);
        // A platform in the bottom-right corner: the marble falls past every box.
        let b = task.bounds;
        env.step(&mut s, &[b.x_max - 0.5, b.y_min, b.x_max, b.y_min]);
        assert_eq!((s.hits, env.steps_left(&s)), (0, 0));
        assert_eq!(
            env.theta(&[1.0, 2.0, 3.0, 4.0], &[]).len(),
            task.theta_len()
        );
        let r = solve(&task, &default_settings(&task, 3), &Budget::calls(100)).unwrap();
        assert!(r.calls <= 100, "{}", r.calls);
    }
}
