//! The CEM-MPC baseline on the marble maze (Section 4.1): the paper's second baseline,
//! [`crate::cem_mpc`] over the plain simulator (`sims/marble_maze`, no tracing), given the
//! waypoints of the corridor route as domain knowledge (as the paper's baselines are).
//!
//! - **State** ([`MazeState`]): the marble, the step, and the best route fraction so far.
//! - **Step**: one step of Listing 1's loop with the plain simulator's functions, in the order
//!   of `marble_maze::simulate` (clip, free flight, every obstacle's contact in index order,
//!   the goal check), so 200 steps give exactly `simulate`'s final state (pinned by a test).
//! - **Reward**: [`MazeReward::Waypoints`], the paper's (Sartoretti et al., method `cem`):
//!   `1 / (route cells - 1)` for each route cell (waypoint) reached beyond the furthest one so
//!   far, plus [`MazeEnv::goal_bonus`] at the step the goal radius is first reached; the
//!   default. [`MazeReward::Route`] is the dense variant (method `cem-dense`), a stronger
//!   baseline than the paper's: per step, the gain in the route fraction ([`Route::fraction`],
//!   arc length along the waypoint polyline over its length), plus
//!   [`MazeEnv::waypoint_weight`] times the *new* ground covered (the gain over the best
//!   fraction reached so far), plus the goal bonus. A candidate's cost is the negative sum over
//!   its steps.
//! - **Progress**: the planner's metric, the largest route fraction of the positions so far
//!   (`MazeDomain::progress` on the committed run), 1 once the goal is reached.
//!
//! A call of the controller is one candidate's segment of at most `H` steps (see
//! [`crate::cem_mpc`]); the result's `steps` divided by the horizon (200) is the number of
//! whole simulator runs' worth, which compares with the planner's calls.

use super::route::Route;
use crate::cem_mpc::{CemError, CemSettings, Env, MpcResult};
use marble_maze::{Maze, State, clip, get_distance, goal_distance, step_coll, step_nocoll};
use pylic::solve::Budget;

/// The traced crate's copy of a plain maze (the route is built on the traced types).
pub fn traced_maze(maze: &Maze) -> marble_maze_traced::Maze {
    marble_maze_traced::Maze {
        seed: maze.seed,
        grid: marble_maze_traced::Grid {
            cols: maze.grid.cols,
            rows: maze.grid.rows,
            open_east: maze.grid.open_east.clone(),
            open_north: maze.grid.open_north.clone(),
        },
        cell_size: maze.cell_size,
        wall_thickness: maze.wall_thickness,
        obstacles: maze
            .obstacles
            .iter()
            .map(|o| marble_maze_traced::Obstacle {
                center: o.center,
                half_extents: o.half_extents,
            })
            .collect(),
        start_cell: maze.start_cell,
        goal_cell: maze.goal_cell,
        start: maze.start,
        goal: maze.goal,
        goal_radius: maze.goal_radius,
        horizon: maze.horizon,
        dt: maze.dt,
        max_thrust: maze.max_thrust,
        drag: maze.drag,
        restitution: maze.restitution,
        radius: maze.radius,
    }
}

/// The controller's state of the maze.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MazeState {
    /// The marble (its `reached` flag is the goal check's).
    pub marble: State<f64>,
    /// Steps simulated so far.
    pub t: usize,
    /// The largest route fraction of the positions so far (the start included).
    pub best: f64,
    /// The furthest route cell (waypoint index) reached so far.
    pub best_cell: usize,
}

/// The reward the CEM-MPC maximises on the maze.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MazeReward {
    /// Dense (`cem-dense`): the gain in route fraction, new ground covered (weighted) and the
    /// goal bonus.
    Route,
    /// Sparse, the paper's (Sartoretti et al.; `cem`, the default): a reward per waypoint
    /// (route cell) first reached, and the goal bonus.
    #[default]
    Waypoints,
}

impl MazeReward {
    /// The bench's method name of the CEM-MPC with this reward: `cem` or `cem-dense`.
    pub fn method(self) -> &'static str {
        match self {
            MazeReward::Waypoints => "cem",
            MazeReward::Route => "cem-dense",
        }
    }

    /// The reward of CEM-MPC method `name` ([`MazeReward::method`]), if it is one.
    pub fn of_method(name: &str) -> Option<MazeReward> {
        [MazeReward::Waypoints, MazeReward::Route]
            .into_iter()
            .find(|r| r.method() == name)
    }
}

/// The marble maze as an [`Env`] for the CEM-MPC.
#[derive(Clone, Debug)]
pub struct MazeEnv {
    maze: Maze,
    route: Route,
    /// Weight of the reward for new ground covered along the route.
    pub waypoint_weight: f64,
    /// Reward of the step that first reaches the goal radius.
    pub goal_bonus: f64,
    /// Which reward.
    pub reward: MazeReward,
}

impl MazeEnv {
    /// The environment of `maze`, with the paper's reward ([`MazeReward::Waypoints`]) and the
    /// default weights (new ground 1, goal 1).
    pub fn new(maze: Maze) -> Result<Self, CemError> {
        if maze.horizon == 0 {
            return Err(CemError(
                "the maze's horizon must be at least 1 step".into(),
            ));
        }
        if maze.grid.cols == 0 || maze.grid.rows == 0 {
            return Err(CemError("the maze's grid is empty".into()));
        }
        let path = maze.grid.path(maze.start_cell, maze.goal_cell);
        if path.is_none() {
            return Err(CemError(
                "the maze's goal cannot be reached from its start".into(),
            ));
        }
        let route = Route::new(&traced_maze(&maze));
        Ok(MazeEnv {
            maze,
            route,
            waypoint_weight: 1.0,
            goal_bonus: 1.0,
            reward: MazeReward::default(),
        })
    }

    /// The maze.
    pub fn maze(&self) -> &Maze {
        &self.maze
    }

    /// The route fraction of the marble's position.
    fn fraction(&self, s: &State<f64>) -> f64 {
        self.route.fraction([s.pos.x, s.pos.y])
    }

    /// One step of `marble_maze::simulate`'s loop from `state` under the thrust `(x, y)`.
    pub fn sim_step(&self, state: &State<f64>, x: f64, y: f64) -> State<f64> {
        let maze = &self.maze;
        let action = clip(x, y);
        let mut next = step_nocoll(maze, state, action);
        for i in 0..maze.obstacles.len() {
            if get_distance(&next, &maze.obstacles[i]) < 0.0 {
                next = step_coll(maze, &next, i);
            }
        }
        if goal_distance(maze, &next) < maze.goal_radius {
            next.reached = true;
        }
        next
    }
}

impl Env for MazeEnv {
    type State = MazeState;

    fn initial(&self) -> MazeState {
        let marble = State::initial(&self.maze);
        MazeState {
            marble,
            t: 0,
            best: self.fraction(&marble),
            best_cell: self.route.index_at([marble.pos.x, marble.pos.y]),
        }
    }

    fn action_dim(&self) -> usize {
        2
    }

    fn action_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![-1.0, -1.0], vec![1.0, 1.0])
    }

    fn steps_left(&self, s: &MazeState) -> usize {
        self.maze.horizon.saturating_sub(s.t)
    }

    fn step(&self, s: &mut MazeState, a: &[f64]) -> f64 {
        let before = self.fraction(&s.marble);
        let was = s.marble.reached;
        s.marble = self.sim_step(&s.marble, a[0], a.get(1).copied().unwrap_or(0.0));
        s.t += 1;
        let after = self.fraction(&s.marble);
        let new_ground = (after - s.best).max(0.0);
        s.best = s.best.max(after);
        let cell = self.route.index_at([s.marble.pos.x, s.marble.pos.y]);
        let new_cells = cell.saturating_sub(s.best_cell);
        s.best_cell = s.best_cell.max(cell);
        let bonus = if s.marble.reached && !was {
            self.goal_bonus
        } else {
            0.0
        };
        match self.reward {
            MazeReward::Route => (after - before) + self.waypoint_weight * new_ground + bonus,
            MazeReward::Waypoints => {
                let per = 1.0 / (self.route.cells().len().saturating_sub(1).max(1)) as f64;
                new_cells as f64 * per + bonus
            }
        }
    }

    fn success(&self, s: &MazeState) -> bool {
        s.marble.reached
    }

    /// The planner's progress: the best route fraction so far, 1 once the goal is reached.
    fn progress(&self, s: &MazeState) -> f64 {
        if s.marble.reached { 1.0 } else { s.best }
    }
}

/// The CEM-MPC settings used for the maze: a horizon of 40 steps (2.4 s, longer than a
/// corridor takes to cross), 64 candidates, 8 elites, 4 iterations, 2 steps executed per
/// decision.
pub fn default_settings(seed: u64) -> CemSettings {
    CemSettings {
        horizon: 40,
        population: 64,
        elites: 8,
        iterations: 4,
        execute: 2,
        seed,
        ..CemSettings::default()
    }
}

/// Runs the CEM-MPC with the paper's reward on `maze` within `budget` (on the current rayon
/// pool); the result's `actions` are the thrusts of the best episode (`2 * steps` numbers).
pub fn solve(maze: &Maze, settings: &CemSettings, budget: &Budget) -> Result<MpcResult, CemError> {
    solve_with(maze, MazeReward::default(), settings, budget)
}

/// [`solve`] with a choice of reward.
pub fn solve_with(
    maze: &Maze,
    reward: MazeReward,
    settings: &CemSettings,
    budget: &Budget,
) -> Result<MpcResult, CemError> {
    let mut env = MazeEnv::new(maze.clone())?;
    env.reward = reward;
    crate::cem_mpc::run(&env, settings, budget)
}

#[cfg(test)]
mod tests {
    use super::*;
    use marble_maze::{Grid, MazeConfig, SplitMix64, simulate};

    #[test]
    fn two_hundred_steps_equal_simulate() {
        for seed in [1, 7] {
            let maze = Maze::generate(seed);
            let env = MazeEnv::new(maze.clone()).unwrap();
            let mut rng = SplitMix64::new(seed);
            // Strong random thrusts (beyond the clip) so the marble bounces off walls.
            let theta: Vec<f64> = (0..maze.theta_len())
                .map(|_| rng.uniform(-1.5, 1.5))
                .collect();
            let mut s = env.initial();
            let mut total = 0.0;
            for a in theta.chunks(2) {
                total += env.step(&mut s, a);
            }
            assert_eq!(s.marble, simulate(&maze, &theta));
            assert_eq!(s.t, maze.horizon);
            assert!(total.is_finite());
            assert!(!marble_maze::trajectory(&maze, &theta).collisions.is_empty());
        }
    }

    #[test]
    fn solves_an_open_corridor() {
        // Three cells in a row, all passages open: the goal two cells to the right.
        let mut grid = Grid::closed(3, 1);
        grid.set_open([0, 0], [1, 0], true);
        grid.set_open([1, 0], [2, 0], true);
        // 200 steps (12 s) for 3 m: the sparse reward is not urgent (arriving at the end of
        // the planning horizon pays as much as arriving now), so it needs slack.
        let config = MazeConfig::default();
        let maze = Maze::from_grid(0, grid, [0, 0], [2, 0], &config);
        // The horizon must reach the next cell from rest, or the sparse reward sees nothing.
        let settings = CemSettings {
            horizon: 40,
            population: 32,
            elites: 4,
            iterations: 3,
            execute: 2,
            ..CemSettings::default()
        };
        for reward in [MazeReward::Route, MazeReward::Waypoints] {
            let r = solve_with(&maze, reward, &settings, &Budget::calls(50_000)).unwrap();
            assert!(r.solved, "{reward:?}: {r:?}");
            assert_eq!(r.progress, 1.0);
            let mut theta = r.actions.clone();
            theta.resize(maze.theta_len(), 0.0);
            assert!(simulate(&maze, &theta).reached, "{reward:?}");
        }
    }

    #[test]
    fn the_papers_sparse_reward_is_the_default_and_methods_name_the_rewards() {
        let env = MazeEnv::new(Maze::generate(1)).unwrap();
        assert_eq!(env.reward, MazeReward::Waypoints);
        assert_eq!(MazeReward::default().method(), "cem");
        for r in [MazeReward::Waypoints, MazeReward::Route] {
            assert_eq!(MazeReward::of_method(r.method()), Some(r));
        }
        assert_eq!(MazeReward::of_method("cem-route"), None);
    }

    #[test]
    fn an_unreachable_goal_is_an_error() {
        let grid = Grid::closed(2, 1);
        let maze = Maze::from_grid(0, grid, [0, 0], [1, 0], &MazeConfig::default());
        assert!(MazeEnv::new(maze).is_err());
    }
}
