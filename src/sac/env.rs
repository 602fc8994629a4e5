//! What SAC learns on: an environment stepped forward episode by episode, with observations.
//!
//! [`Observe`] adds observations to the CEM-MPC's [`Env`]; every such environment is a
//! [`SacEnv`] (a blanket implementation), so a case study's environment is written once. A
//! simulator whose state cannot be cloned (a rapier world; the CEM-MPC needs clones, SAC never
//! does) implements [`SacEnv`] directly and steps one live episode forward.

use crate::cem_mpc::Env;

/// An environment SAC can learn on: the CEM-MPC's [`Env`] plus an observation of a state.
/// The per-step reward is [`Env::step`]'s return value.
pub trait Observe: Env {
    /// Number of observation components (at least 1).
    fn observation_dim(&self) -> usize;

    /// The observation of `state`, `observation_dim` numbers appended to `out` (which the
    /// caller clears).
    fn observe(&self, state: &Self::State, out: &mut Vec<f64>);
}

/// What SAC's training loop needs of an environment: episodes started and stepped forward
/// (never cloned), rewards, success, progress and observations.
pub trait SacEnv: Sync {
    /// One episode in progress.
    type Episode;

    /// A new episode at the start.
    fn start(&self) -> Self::Episode;

    /// Number of components of one action (at least 1).
    fn action_dim(&self) -> usize;

    /// Lower and upper bounds of the action components, `action_dim` each.
    fn action_bounds(&self) -> (Vec<f64>, Vec<f64>);

    /// Applies one action (within the bounds) and returns the reward of that step.
    fn step(&self, episode: &mut Self::Episode, action: &[f64]) -> f64;

    /// Whether the task is solved in `episode`.
    fn success(&self, episode: &Self::Episode) -> bool;

    /// Whether `episode` is over (solved, or out of steps).
    fn done(&self, episode: &Self::Episode) -> bool;

    /// The paper's progress of `episode` so far, in `[0, 1]`.
    fn progress(&self, episode: &Self::Episode) -> f64;

    /// Number of observation components (at least 1).
    fn observation_dim(&self) -> usize;

    /// The observation of `episode`, `observation_dim` numbers appended to `out`.
    fn observe(&self, episode: &Self::Episode, out: &mut Vec<f64>);
}

impl<E: Observe> SacEnv for E {
    type Episode = E::State;

    fn start(&self) -> E::State {
        self.initial()
    }
    fn action_dim(&self) -> usize {
        Env::action_dim(self)
    }
    fn action_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        Env::action_bounds(self)
    }
    fn step(&self, s: &mut E::State, a: &[f64]) -> f64 {
        Env::step(self, s, a)
    }
    fn success(&self, s: &E::State) -> bool {
        Env::success(self, s)
    }
    fn done(&self, s: &E::State) -> bool {
        Env::done(self, s)
    }
    fn progress(&self, s: &E::State) -> f64 {
        Env::progress(self, s)
    }
    fn observation_dim(&self) -> usize {
        Observe::observation_dim(self)
    }
    fn observe(&self, s: &E::State, out: &mut Vec<f64>) {
        Observe::observe(self, s, out)
    }
}
