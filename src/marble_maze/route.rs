//! The corridor route from start to goal, as domain knowledge: how far along it a position is
//! (the progress metric), and which walls line it where (the order in which GROW offers them).

use marble_maze_traced::{Cell, Maze};

/// The four sides of a cell, as unit steps `(dx, dy)` in grid coordinates.
const SIDES: [(i64, i64); 4] = [(1, 0), (-1, 0), (0, 1), (0, -1)];

/// The route through the maze's corridors, from the start cell to the goal cell.
///
/// Positions are measured by their *arc length*: the distance along the polyline through the
/// cell centres of the route ([`Maze::waypoints`]) of their projection onto it. A position in a
/// cell off the route (a dead-end branch) counts as the route cell the branch leaves from.
#[derive(Clone, Debug)]
pub struct Route {
    cells: Vec<Cell>,
    points: Vec<[f64; 2]>,
    /// Route index of each grid cell (by `grid.index`), for off-route cells the index of the
    /// route cell their branch leaves from.
    index_of: Vec<usize>,
    cell_size: f64,
    cols: usize,
    rows: usize,
}

impl Route {
    /// The route of `maze`.
    pub fn new(maze: &Maze) -> Self {
        let cells = maze.cell_path();
        let points = maze.waypoints();
        let grid = &maze.grid;
        let mut index_of = vec![usize::MAX; grid.len()];
        let mut frontier = Vec::new();
        for (k, &c) in cells.iter().enumerate() {
            index_of[grid.index(c)] = k;
            frontier.push(c);
        }
        // Breadth-first from the route outwards: a branch cell inherits its parent's index.
        while !frontier.is_empty() {
            let mut next = Vec::new();
            for c in frontier {
                let k = index_of[grid.index(c)];
                for n in grid.open_neighbours(c) {
                    let slot = &mut index_of[grid.index(n)];
                    if *slot == usize::MAX {
                        *slot = k;
                        next.push(n);
                    }
                }
            }
            frontier = next;
        }
        Route {
            cells,
            points,
            index_of,
            cell_size: maze.cell_size,
            cols: grid.cols,
            rows: grid.rows,
        }
    }

    /// The route's cells, start first.
    pub fn cells(&self) -> &[Cell] {
        &self.cells
    }

    /// Length of the route through the cell centres.
    pub fn length(&self) -> f64 {
        (self.cells.len().saturating_sub(1)) as f64 * self.cell_size
    }

    /// The cell containing `p`, clamped into the grid.
    fn cell_of(&self, p: [f64; 2]) -> Cell {
        let clamp = |x: f64, n: usize| ((x / self.cell_size).floor().max(0.0) as usize).min(n - 1);
        [clamp(p[0], self.cols), clamp(p[1], self.rows)]
    }

    /// Route index of the cell containing `p` (see [`Route`] for off-route cells).
    pub fn index_at(&self, p: [f64; 2]) -> usize {
        let c = self.cell_of(p);
        self.index_of[c[1] * self.cols + c[0]].min(self.cells.len() - 1)
    }

    /// Arc length of `p` along the route, in `[0, length]`.
    pub fn arc_length(&self, p: [f64; 2]) -> f64 {
        let c = self.cell_of(p);
        let k = self.index_at(p);
        let base = k as f64 * self.cell_size;
        if self.cells.get(k) != Some(&c) {
            return base; // off the route: where the branch leaves it
        }
        let half = 0.5 * self.cell_size;
        // Offset along the outgoing segment (ahead) or the incoming one (behind), whichever the
        // position projects onto; each covers half a cell.
        let along = |from: [f64; 2], to: [f64; 2]| {
            let d = [to[0] - from[0], to[1] - from[1]];
            let n = (d[0] * d[0] + d[1] * d[1]).sqrt();
            ((p[0] - from[0]) * d[0] + (p[1] - from[1]) * d[1]) / n
        };
        let ahead = (k + 1 < self.points.len())
            .then(|| along(self.points[k], self.points[k + 1]).clamp(0.0, half));
        let behind = (k > 0).then(|| along(self.points[k], self.points[k - 1]).clamp(0.0, half));
        match (ahead, behind) {
            (Some(a), Some(b)) if b > a => base - b,
            (Some(a), _) => base + a,
            (None, Some(b)) => base - b,
            (None, None) => base,
        }
    }

    /// Fraction of the route covered at `p`: `arc_length / length`, in `[0, 1]`.
    pub fn fraction(&self, p: [f64; 2]) -> f64 {
        let l = self.length();
        if l > 0.0 {
            (self.arc_length(p) / l).clamp(0.0, 1.0)
        } else {
            1.0
        }
    }

    /// For every obstacle, the walls it forms along the route: `(route index, side)` for each
    /// closed side of a route cell that the obstacle covers, in route order.
    pub fn walls(&self, maze: &Maze) -> Vec<Vec<(usize, Side)>> {
        let mut out = vec![Vec::new(); maze.obstacles.len()];
        for (k, &c) in self.cells.iter().enumerate() {
            let centre = maze.cell_center(c);
            for (dx, dy) in SIDES {
                let mid = [
                    centre[0] + dx as f64 * 0.5 * self.cell_size,
                    centre[1] + dy as f64 * 0.5 * self.cell_size,
                ];
                let Some(j) = maze.obstacles.iter().position(|o| o.contains(mid)) else {
                    continue; // an open passage
                };
                out[j].push((k, self.side(k, (dx, dy))));
            }
        }
        out
    }

    /// What the side `dir` of route cell `k` is to a marble travelling along the route.
    fn side(&self, k: usize, dir: (i64, i64)) -> Side {
        let step = |a: Cell, b: Cell| (b[0] as i64 - a[0] as i64, b[1] as i64 - a[1] as i64);
        let incoming = (k > 0).then(|| step(self.cells[k - 1], self.cells[k]));
        let outgoing = (k + 1 < self.cells.len()).then(|| step(self.cells[k], self.cells[k + 1]));
        match (incoming, outgoing) {
            // The start: the side the route leaves away from is behind.
            (None, Some(o)) if o == (-dir.0, -dir.1) => Side::Behind,
            (None, _) => Side::Lateral,
            (Some(i), _) if i == dir => Side::Ahead,
            (Some(i), _) if i == (-dir.0, -dir.1) => Side::Behind,
            // A turn (or the goal, where the route ends): the closed side beside the direction
            // of travel is the corner's outer wall.
            (Some(i), o) if o != Some(i) => Side::Corner,
            _ => Side::Lateral,
        }
    }
}

/// The role a wall plays for a marble travelling along the route through a cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Side {
    /// Straight ahead of the direction the route enters the cell in (only closed where the
    /// route turns or ends): the wall a marble flying down the corridor hits.
    Ahead,
    /// Beside the direction of travel in a cell where the route turns or ends: the corner's
    /// outer wall, opposite the exit.
    Corner,
    /// Beside the direction of travel where the route goes straight: a corridor wall.
    Lateral,
    /// Behind the direction of travel.
    Behind,
}
