//! The SAC baseline on the marble maze (Section 4.1): [`crate::sac`] trained from scratch per
//! maze on the plain simulator, through the CEM-MPC's environment ([`MazeEnv`]: the same steps,
//! the same rewards), with an observation that includes the relative position of the next
//! waypoint, as the paper's.
//!
//! - **Observation** (7 numbers, [`MazeObs`]): the marble's position over the maze's size,
//!   its velocity (m/s), the next waypoint (the centre of the route cell after the furthest one
//!   reached, the goal's at the end) relative to the marble, in cells, and the fraction of the
//!   episode's steps left.
//! - **Reward**: [`MazeReward::Waypoints`] by default, the paper's sparse reward after
//!   Sartoretti et al. (`1 / (route cells - 1)` per waypoint first reached, plus 1 at the goal);
//!   [`MazeReward::Route`] is the dense variant (route progress at every step).
//! - **Episodes** are the simulator's 200 steps; reaching the goal ends training (solved).

use super::mpc::{MazeEnv, MazeReward, MazeState};
use crate::cem_mpc::{CemError, Env};
use crate::sac::{Observe, SacError, SacResult, SacSettings, train};
use marble_maze::Maze;
use pylic::solve::Budget;
use serde::{Deserialize, Serialize};

/// The maze's [`MazeEnv`] with the waypoints SAC observes.
#[derive(Clone, Debug)]
pub struct MazeObs {
    env: MazeEnv,
    waypoints: Vec<[f64; 2]>,
    extent: [f64; 2],
}

impl MazeObs {
    /// The environment of `maze` with the given reward.
    pub fn new(maze: Maze, reward: MazeReward) -> Result<Self, CemError> {
        let waypoints = maze.waypoints();
        let extent = [
            maze.grid.cols as f64 * maze.cell_size,
            maze.grid.rows as f64 * maze.cell_size,
        ];
        let mut env = MazeEnv::new(maze)?;
        env.reward = reward;
        Ok(MazeObs {
            env,
            waypoints,
            extent,
        })
    }

    /// The next waypoint of `s`: the route cell after the furthest reached (the last one at
    /// the end).
    pub fn next_waypoint(&self, s: &MazeState) -> [f64; 2] {
        let k = (s.best_cell + 1).min(self.waypoints.len() - 1);
        self.waypoints[k]
    }
}

impl Env for MazeObs {
    type State = MazeState;
    fn initial(&self) -> MazeState {
        self.env.initial()
    }
    fn action_dim(&self) -> usize {
        self.env.action_dim()
    }
    fn action_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        self.env.action_bounds()
    }
    fn steps_left(&self, s: &MazeState) -> usize {
        self.env.steps_left(s)
    }
    fn step(&self, s: &mut MazeState, a: &[f64]) -> f64 {
        self.env.step(s, a)
    }
    fn success(&self, s: &MazeState) -> bool {
        self.env.success(s)
    }
    fn progress(&self, s: &MazeState) -> f64 {
        self.env.progress(s)
    }
}

impl Observe for MazeObs {
    fn observation_dim(&self) -> usize {
        7
    }

    fn observe(&self, s: &MazeState, out: &mut Vec<f64>) {
        let maze = self.env.maze();
        let p = s.marble.pos;
        let w = self.next_waypoint(s);
        out.extend([
            p.x / self.extent[0],
            p.y / self.extent[1],
            s.marble.vel.x,
            s.marble.vel.y,
            (w[0] - p.x) / maze.cell_size,
            (w[1] - p.y) / maze.cell_size,
            self.env.steps_left(s) as f64 / maze.horizon.max(1) as f64,
        ]);
    }
}

/// Trains SAC from scratch on `maze` within `budget` (wall time; calls are environment
/// steps). The result's `actions` are the thrusts of the best episode.
pub fn solve(
    maze: &Maze,
    reward: MazeReward,
    settings: &SacSettings,
    budget: &Budget,
) -> Result<SacResult, SacError> {
    let env = MazeObs::new(maze.clone(), reward).map_err(|e| SacError(e.0))?;
    train(&env, settings, budget)
}

/// The name of a reward in SAC's rows: `waypoints` (the paper's sparse reward) or `route`
/// (dense).
pub fn reward_name(reward: MazeReward) -> &'static str {
    match reward {
        MazeReward::Waypoints => "waypoints",
        MazeReward::Route => "route",
    }
}

/// The SAC-specific figures of a bench row (flattened into the bench's JSON line).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SacRow {
    /// The reward trained on: `waypoints` (the paper's) or `route` (dense).
    pub sac_reward: String,
    /// Training environment steps.
    pub env_steps: u64,
    /// Environment steps of the evaluation episodes.
    pub eval_steps: u64,
    /// Gradient updates.
    pub updates: u64,
    /// Training episodes started.
    pub episodes: u64,
    /// The deterministic policy's evaluation episodes, `[seconds, env steps, updates,
    /// progress, success]`.
    pub eval_series: Vec<(f64, u64, u64, f64, bool)>,
}

impl SacRow {
    /// The row's figures of a training result.
    pub fn of(r: &SacResult, reward: MazeReward) -> Self {
        SacRow {
            sac_reward: reward_name(reward).into(),
            env_steps: r.env_steps,
            eval_steps: r.eval_steps,
            updates: r.updates,
            episodes: r.episodes,
            eval_series: r
                .eval_series
                .iter()
                .map(|s| (s.elapsed_s, s.env_steps, s.updates, s.progress, s.success))
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn observes_the_next_waypoint_relative_to_the_marble() {
        let maze = Maze::generate(1);
        let env = MazeObs::new(maze.clone(), MazeReward::Waypoints).unwrap();
        let s = env.initial();
        let mut o = Vec::new();
        env.observe(&s, &mut o);
        assert_eq!(o.len(), env.observation_dim());
        let wp = maze.waypoints();
        assert!(wp.len() > 2);
        let (dx, dy) = (o[4] * maze.cell_size, o[5] * maze.cell_size);
        assert!((s.marble.pos.x + dx - wp[1][0]).abs() < 1e-9);
        assert!((s.marble.pos.y + dy - wp[1][1]).abs() < 1e-9);
        assert_eq!(
            (o[2], o[3], o[6]),
            (0.0, 0.0, 1.0),
            "at rest, all steps left"
        );
        assert!((0.0..=1.0).contains(&o[0]) && (0.0..=1.0).contains(&o[1]));
    }
}
