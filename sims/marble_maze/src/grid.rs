//! The maze's topology: a rectangular grid of cells with open or closed passages between
//! neighbours, carved into a perfect maze (a spanning tree of the cells) by randomised
//! depth-first search.

use std::collections::VecDeque;

use crate::rng::SplitMix64;

/// A cell of the grid as `[column, row]`; `[0, 0]` is the bottom-left cell.
pub type Cell = [usize; 2];

/// A grid of `cols x rows` cells and the passages carved between neighbouring cells.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Grid {
    /// Number of columns (cells along x).
    pub cols: usize,
    /// Number of rows (cells along y).
    pub rows: usize,
    /// `open_east[row * (cols - 1) + col]`: the passage between `[col, row]` and `[col + 1, row]`.
    pub open_east: Vec<bool>,
    /// `open_north[row * cols + col]`: the passage between `[col, row]` and `[col, row + 1]`.
    pub open_north: Vec<bool>,
}

impl Grid {
    /// A grid with every passage closed (every cell walled in).
    pub fn closed(cols: usize, rows: usize) -> Self {
        assert!(cols > 0 && rows > 0, "a grid needs at least one cell");
        Self {
            cols,
            rows,
            open_east: vec![false; rows * (cols - 1)],
            open_north: vec![false; (rows - 1) * cols],
        }
    }

    /// Carves a perfect maze by randomised depth-first search (the "recursive backtracker")
    /// starting at `root`; the same `rng` state always gives the same maze.
    pub fn carve(cols: usize, rows: usize, root: Cell, rng: &mut SplitMix64) -> Self {
        let mut grid = Self::closed(cols, rows);
        let mut visited = vec![false; cols * rows];
        let mut stack = vec![root];
        visited[grid.index(root)] = true;
        while let Some(&cell) = stack.last() {
            let unvisited: Vec<Cell> = grid
                .neighbours(cell)
                .into_iter()
                .filter(|&n| !visited[grid.index(n)])
                .collect();
            if unvisited.is_empty() {
                stack.pop();
            } else {
                let next = unvisited[rng.below(unvisited.len())];
                grid.set_open(cell, next, true);
                visited[grid.index(next)] = true;
                stack.push(next);
            }
        }
        grid
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.cols * self.rows
    }

    /// True when the grid has no cells (never, for a grid built by this module).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Row-major index of a cell.
    pub fn index(&self, cell: Cell) -> usize {
        cell[1] * self.cols + cell[0]
    }

    /// The (up to four) grid neighbours of a cell, open or not, in the order west, east, south, north.
    pub fn neighbours(&self, cell: Cell) -> Vec<Cell> {
        let [c, r] = cell;
        let mut out = Vec::with_capacity(4);
        if c > 0 {
            out.push([c - 1, r]);
        }
        if c + 1 < self.cols {
            out.push([c + 1, r]);
        }
        if r > 0 {
            out.push([c, r - 1]);
        }
        if r + 1 < self.rows {
            out.push([c, r + 1]);
        }
        out
    }

    /// Whether the passage between two neighbouring cells is open (false for non-neighbours).
    pub fn is_open(&self, a: Cell, b: Cell) -> bool {
        match self.passage_slot(a, b) {
            Some((true, k)) => self.open_east[k],
            Some((false, k)) => self.open_north[k],
            None => false,
        }
    }

    /// Opens or closes the passage between two neighbouring cells.
    ///
    /// # Panics
    /// If the cells are not grid neighbours.
    pub fn set_open(&mut self, a: Cell, b: Cell, open: bool) {
        match self.passage_slot(a, b) {
            Some((true, k)) => self.open_east[k] = open,
            Some((false, k)) => self.open_north[k] = open,
            None => panic!("cells {a:?} and {b:?} are not neighbours"),
        }
    }

    /// The cells reachable from `cell` through one open passage.
    pub fn open_neighbours(&self, cell: Cell) -> Vec<Cell> {
        self.neighbours(cell)
            .into_iter()
            .filter(|&n| self.is_open(cell, n))
            .collect()
    }

    /// Shortest sequence of cells from `from` to `to` through open passages (both ends
    /// included), or `None` when `to` is unreachable.
    pub fn path(&self, from: Cell, to: Cell) -> Option<Vec<Cell>> {
        let mut parent: Vec<Option<Cell>> = vec![None; self.len()];
        let mut seen = vec![false; self.len()];
        let mut queue = VecDeque::from([from]);
        seen[self.index(from)] = true;
        while let Some(cell) = queue.pop_front() {
            if cell == to {
                let mut path = vec![to];
                let mut cur = to;
                while let Some(p) = parent[self.index(cur)] {
                    path.push(p);
                    cur = p;
                }
                path.reverse();
                return Some(path);
            }
            for n in self.open_neighbours(cell) {
                if !seen[self.index(n)] {
                    seen[self.index(n)] = true;
                    parent[self.index(n)] = Some(cell);
                    queue.push_back(n);
                }
            }
        }
        None
    }

    /// Corridor distance (number of moves through open passages) from `from` to every cell, in
    /// row-major order; `None` for unreachable cells.
    pub fn distances(&self, from: Cell) -> Vec<Option<usize>> {
        let mut dist = vec![None; self.len()];
        let mut queue = VecDeque::from([from]);
        dist[self.index(from)] = Some(0);
        while let Some(cell) = queue.pop_front() {
            let d = dist[self.index(cell)].unwrap_or(0);
            for n in self.open_neighbours(cell) {
                if dist[self.index(n)].is_none() {
                    dist[self.index(n)] = Some(d + 1);
                    queue.push_back(n);
                }
            }
        }
        dist
    }

    /// The cell with row-major index `k`.
    pub fn cell(&self, k: usize) -> Cell {
        [k % self.cols, k / self.cols]
    }

    /// Number of cells reachable from `from` (including itself).
    pub fn reachable_count(&self, from: Cell) -> usize {
        let mut seen = vec![false; self.len()];
        let mut stack = vec![from];
        seen[self.index(from)] = true;
        let mut count = 0;
        while let Some(cell) = stack.pop() {
            count += 1;
            for n in self.open_neighbours(cell) {
                if !seen[self.index(n)] {
                    seen[self.index(n)] = true;
                    stack.push(n);
                }
            }
        }
        count
    }

    /// Number of open passages.
    pub fn open_count(&self) -> usize {
        self.open_east
            .iter()
            .chain(&self.open_north)
            .filter(|&&o| o)
            .count()
    }

    /// `(is_east_west, slot index)` of the passage between two neighbours.
    fn passage_slot(&self, a: Cell, b: Cell) -> Option<(bool, usize)> {
        let (lo, hi) = if (a[1], a[0]) <= (b[1], b[0]) {
            (a, b)
        } else {
            (b, a)
        };
        if lo[1] == hi[1] && lo[0] + 1 == hi[0] && hi[0] < self.cols && lo[1] < self.rows {
            Some((true, lo[1] * (self.cols - 1) + lo[0]))
        } else if lo[0] == hi[0] && lo[1] + 1 == hi[1] && hi[1] < self.rows && lo[0] < self.cols {
            Some((false, lo[1] * self.cols + lo[0]))
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn carved_maze_is_a_spanning_tree() {
        for seed in 0..50 {
            let mut rng = SplitMix64::new(seed);
            let grid = Grid::carve(5, 4, [0, 0], &mut rng);
            assert_eq!(grid.reachable_count([0, 0]), grid.len());
            assert_eq!(grid.open_count(), grid.len() - 1);
        }
    }

    #[test]
    fn path_follows_open_passages() {
        let mut rng = SplitMix64::new(3);
        let grid = Grid::carve(6, 6, [0, 0], &mut rng);
        let path = grid
            .path([0, 0], [5, 5])
            .expect("perfect maze is connected");
        assert_eq!(path.first(), Some(&[0, 0]));
        assert_eq!(path.last(), Some(&[5, 5]));
        for w in path.windows(2) {
            assert!(grid.is_open(w[0], w[1]));
        }
    }

    #[test]
    fn closed_grid_has_no_paths() {
        let grid = Grid::closed(3, 3);
        assert_eq!(grid.reachable_count([1, 1]), 1);
        assert!(grid.path([0, 0], [2, 2]).is_none());
        assert!(!grid.is_open([0, 0], [2, 2]));
    }
}
