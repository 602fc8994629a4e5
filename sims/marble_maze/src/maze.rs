//! The maze: a seeded perfect maze on a grid, its walls as axis-aligned boxes, the start and the
//! goal, and the physical constants of the marble.

use crate::geometry::Obstacle;
use crate::grid::{Cell, Grid};
use crate::rng::SplitMix64;

/// Every tunable number of a maze: its size and the marble's physics.
///
/// [`MazeConfig::default`] holds the constants of the benchmark; the crate documentation explains
/// why they make the task under-actuated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MazeConfig {
    /// Number of cell columns.
    pub cols: usize,
    /// Number of cell rows.
    pub rows: usize,
    /// Side of a square cell, wall centre line to wall centre line.
    pub cell_size: f64,
    /// Thickness of every wall box.
    pub wall_thickness: f64,
    /// Radius of the marble.
    pub radius: f64,
    /// Number of simulation steps `T`.
    pub horizon: usize,
    /// Time step.
    pub dt: f64,
    /// Acceleration per unit of action on each axis.
    pub max_thrust: f64,
    /// Linear drag coefficient (acceleration per unit of velocity).
    pub drag: f64,
    /// Coefficient of restitution of a bounce (normal velocity kept).
    pub restitution: f64,
    /// The goal is reached when the marble centre is closer than this to the goal point.
    pub goal_radius: f64,
    /// Wanted corridor distance, in moves between cells, from the start cell to the goal cell.
    pub goal_moves: usize,
}

impl Default for MazeConfig {
    fn default() -> Self {
        Self {
            cols: 5,
            rows: 5,
            cell_size: 1.5,
            wall_thickness: 0.3,
            radius: 0.25,
            horizon: 200,
            dt: 0.06,
            max_thrust: 0.8,
            drag: 0.05,
            restitution: 0.85,
            goal_radius: 0.5,
            goal_moves: 12,
        }
    }
}

/// A marble maze: walls, start, goal and physics constants.
#[derive(Clone, Debug, PartialEq)]
pub struct Maze {
    /// Seed the maze was generated from.
    pub seed: u64,
    /// Cells and the passages carved between them.
    pub grid: Grid,
    /// Side of a cell.
    pub cell_size: f64,
    /// Thickness of a wall.
    pub wall_thickness: f64,
    /// Wall boxes, outer walls included; merged into maximal straight runs.
    pub obstacles: Vec<Obstacle>,
    /// Cell the marble starts in.
    pub start_cell: Cell,
    /// Cell holding the goal.
    pub goal_cell: Cell,
    /// Initial marble position (centre of the start cell); the marble starts at rest.
    pub start: [f64; 2],
    /// Goal position (centre of the goal cell).
    pub goal: [f64; 2],
    /// Radius of the goal region around [`Maze::goal`].
    pub goal_radius: f64,
    /// Number of simulation steps `T`; `theta` has `2 * horizon` entries.
    pub horizon: usize,
    /// Time step.
    pub dt: f64,
    /// Acceleration per unit of action on each axis.
    pub max_thrust: f64,
    /// Linear drag coefficient.
    pub drag: f64,
    /// Coefficient of restitution of a bounce.
    pub restitution: f64,
    /// Radius of the marble.
    pub radius: f64,
}

/// Seeds of the 25 benchmark mazes (Section 4.1 of the paper uses 25 random mazes).
///
/// They are the first 25 seeds `s = 1, 2, ...` whose maze, with the default constants,
/// (a) puts a wall across the straight segment from start to goal, (b) is not solved by
/// thrusting straight at the goal, and (c) has its goal at exactly
/// [`MazeConfig::goal_moves`] moves from the start. As it happens, seeds 1 to 25 all qualify.
/// The tests in `tests/maze.rs` re-check each property.
pub const BENCHMARK_SEEDS: [u64; 25] = [
    1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25,
];

/// Seeds of the 25 held-out mazes: generated and chosen the same way as [`BENCHMARK_SEEDS`]
/// (the first 25 seeds `s = 101, 102, ...` with properties (a) to (c)), and never used to tune
/// anything; planner settings may be tuned on benchmark mazes 1 to 8 only. As it happens,
/// seeds 101 to 125 all qualify. The tests in `tests/maze.rs` re-check each property.
pub const HELDOUT_SEEDS: [u64; 25] = [
    101, 102, 103, 104, 105, 106, 107, 108, 109, 110, 111, 112, 113, 114, 115, 116, 117, 118, 119,
    120, 121, 122, 123, 124, 125,
];

/// Seed of [`Maze::default_case`].
pub const DEFAULT_SEED: u64 = BENCHMARK_SEEDS[0];

impl Maze {
    /// The benchmark maze for `seed` with the default constants ([`MazeConfig::default`]).
    pub fn generate(seed: u64) -> Self {
        Self::generate_with(seed, &MazeConfig::default())
    }

    /// A maze for `seed` with the given constants.
    ///
    /// The grid is carved by randomised depth-first search from the bottom-left cell with a
    /// [`SplitMix64`] seeded by `seed`; the start is the bottom-left cell and the goal is chosen
    /// by [`pick_goal`] at [`MazeConfig::goal_moves`] moves along the corridors. The same seed
    /// and configuration always give the same maze.
    pub fn generate_with(seed: u64, config: &MazeConfig) -> Self {
        let mut rng = SplitMix64::new(seed);
        let start_cell = [0, 0];
        let grid = Grid::carve(config.cols, config.rows, start_cell, &mut rng);
        let goal_cell = pick_goal(&grid, start_cell, config.goal_moves);
        Self::from_grid(seed, grid, start_cell, goal_cell, config)
    }

    /// A maze on an explicit grid (for hand-made layouts and tests).
    ///
    /// # Panics
    /// If a cell lies outside the grid or the configuration has a non-positive size.
    pub fn from_grid(
        seed: u64,
        grid: Grid,
        start_cell: Cell,
        goal_cell: Cell,
        config: &MazeConfig,
    ) -> Self {
        assert!(
            config.cell_size > config.wall_thickness + 2.0 * config.radius,
            "the marble must fit between two walls"
        );
        for cell in [start_cell, goal_cell] {
            assert!(
                cell[0] < grid.cols && cell[1] < grid.rows,
                "cell {cell:?} is outside the {}x{} grid",
                grid.cols,
                grid.rows
            );
        }
        let obstacles = wall_boxes(&grid, config.cell_size, config.wall_thickness);
        let center = |c: Cell| {
            [
                (c[0] as f64 + 0.5) * config.cell_size,
                (c[1] as f64 + 0.5) * config.cell_size,
            ]
        };
        Self {
            seed,
            start: center(start_cell),
            goal: center(goal_cell),
            grid,
            cell_size: config.cell_size,
            wall_thickness: config.wall_thickness,
            obstacles,
            start_cell,
            goal_cell,
            goal_radius: config.goal_radius,
            horizon: config.horizon,
            dt: config.dt,
            max_thrust: config.max_thrust,
            drag: config.drag,
            restitution: config.restitution,
            radius: config.radius,
        }
    }

    /// The default maze, the first benchmark maze ([`DEFAULT_SEED`]).
    pub fn default_case() -> Self {
        Self::generate(DEFAULT_SEED)
    }

    /// Length of the parameter vector `theta`: two thrust components per step.
    pub fn theta_len(&self) -> usize {
        2 * self.horizon
    }

    /// Centre of a cell.
    pub fn cell_center(&self, cell: Cell) -> [f64; 2] {
        [
            (cell[0] as f64 + 0.5) * self.cell_size,
            (cell[1] as f64 + 0.5) * self.cell_size,
        ]
    }

    /// The cell containing a point, or `None` outside the grid.
    pub fn cell_of(&self, p: [f64; 2]) -> Option<Cell> {
        let c = (p[0] / self.cell_size).floor();
        let r = (p[1] / self.cell_size).floor();
        let inside = c >= 0.0 && r >= 0.0 && c < self.grid.cols as f64 && r < self.grid.rows as f64;
        inside.then_some([c as usize, r as usize])
    }

    /// Outer extent of the maze: `(min, max)` corners of the region inside the outer walls'
    /// centre lines.
    pub fn bounds(&self) -> ([f64; 2], [f64; 2]) {
        (
            [0.0, 0.0],
            [
                self.grid.cols as f64 * self.cell_size,
                self.grid.rows as f64 * self.cell_size,
            ],
        )
    }

    /// The corridor path from start to goal as cells (both ends included).
    pub fn cell_path(&self) -> Vec<Cell> {
        self.grid
            .path(self.start_cell, self.goal_cell)
            .expect("a generated maze is connected")
    }

    /// Centres of the cells along the corridor path from start to goal: waypoints for
    /// baselines that are given the route (as the paper's SAC baseline is).
    pub fn waypoints(&self) -> Vec<[f64; 2]> {
        self.cell_path()
            .into_iter()
            .map(|c| self.cell_center(c))
            .collect()
    }

    /// Length of the corridor path through cell centres.
    pub fn path_length(&self) -> f64 {
        (self.cell_path().len() - 1) as f64 * self.cell_size
    }

    /// Whether a wall box intersects the straight segment from start to goal.
    pub fn straight_line_blocked(&self) -> bool {
        self.obstacles
            .iter()
            .any(|o| o.intersects_segment(self.start, self.goal))
    }
}

/// The goal cell: among the cells whose corridor distance from `start` is the largest not
/// exceeding `moves`, the one farthest from `start` in a straight line (ties: lowest row-major
/// index). Every maze thus asks for the same path length, so one horizon suits all of them.
pub fn pick_goal(grid: &Grid, start: Cell, moves: usize) -> Cell {
    let dist = grid.distances(start);
    let target = dist
        .iter()
        .flatten()
        .copied()
        .filter(|&d| d <= moves)
        .max()
        .unwrap_or(0);
    let euclid2 = |c: Cell| {
        let dx = c[0].abs_diff(start[0]);
        let dy = c[1].abs_diff(start[1]);
        dx * dx + dy * dy
    };
    let mut best = start;
    for (k, d) in dist.iter().enumerate() {
        let cell = grid.cell(k);
        if *d == Some(target) && (best == start || euclid2(cell) > euclid2(best)) {
            best = cell;
        }
    }
    best
}

/// Converts the closed passages and the outer boundary into boxes, one per maximal straight
/// run of wall along a grid line. Horizontal runs come first (bottom to top), then vertical
/// runs (left to right), so the order, and hence every obstacle index, is deterministic.
pub fn wall_boxes(grid: &Grid, cell: f64, thickness: f64) -> Vec<Obstacle> {
    let h = 0.5 * thickness;
    let at = |k: usize| k as f64 * cell;
    let mut boxes = Vec::new();
    for j in 0..=grid.rows {
        let closed = |c: usize| j == 0 || j == grid.rows || !grid.is_open([c, j - 1], [c, j]);
        for (a, b) in runs(grid.cols, closed) {
            boxes.push(Obstacle::from_corners(
                [at(a) - h, at(j) - h],
                [at(b + 1) + h, at(j) + h],
            ));
        }
    }
    for i in 0..=grid.cols {
        let closed = |r: usize| i == 0 || i == grid.cols || !grid.is_open([i - 1, r], [i, r]);
        for (a, b) in runs(grid.rows, closed) {
            boxes.push(Obstacle::from_corners(
                [at(i) - h, at(a) - h],
                [at(i) + h, at(b + 1) + h],
            ));
        }
    }
    boxes
}

/// Maximal runs `(first, last)` of consecutive indices in `0..n` for which `present` holds.
fn runs(n: usize, present: impl Fn(usize) -> bool) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut first = None;
    for k in 0..n {
        match (present(k), first) {
            (true, None) => first = Some(k),
            (false, Some(a)) => {
                out.push((a, k - 1));
                first = None;
            }
            _ => {}
        }
    }
    if let Some(a) = first {
        out.push((a, n - 1));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_are_maximal() {
        let bits = [true, true, false, true, false, false, true];
        assert_eq!(runs(bits.len(), |k| bits[k]), vec![(0, 1), (3, 3), (6, 6)]);
        assert_eq!(runs(3, |_| false), vec![]);
        assert_eq!(runs(3, |_| true), vec![(0, 2)]);
    }

    #[test]
    fn closed_grid_gives_one_box_per_grid_line() {
        let grid = Grid::closed(3, 2);
        let boxes = wall_boxes(&grid, 1.0, 0.2);
        assert_eq!(boxes.len(), (2 + 1) + (3 + 1));
        assert_eq!(boxes[0], Obstacle::from_corners([-0.1, -0.1], [3.1, 0.1]));
    }
}
