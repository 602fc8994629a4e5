//! The order in which GROW offers obstacles: domain knowledge about which wall a marble on its
//! way along the route should bounce off next.

use super::route::{Route, Side};
use marble_maze_traced::{Maze, Obstacle};

/// Ranks obstacles by where they line the route.
#[derive(Clone, Debug)]
pub struct Ranker {
    /// For each obstacle, where it lines the route: `(route index, side)`.
    walls: Vec<Vec<(usize, Side)>>,
}

impl Ranker {
    /// The ranker of `maze` along `route`.
    pub fn new(maze: &Maze, route: &Route) -> Self {
        Ranker {
            walls: route.walls(maze),
        }
    }

    /// The walls obstacle `j` forms along the route, `(route index, side)`.
    pub fn walls(&self, j: usize) -> &[(usize, Side)] {
        &self.walls[j]
    }

    /// Ranks `candidates` for a marble at route index `k` whose path over the next window is
    /// `path` (the parent's solution; what SOLVE starts from).
    ///
    /// Gradient ascent on "hit j" pulls the point of the path closest to `j` straight at `j`,
    /// so an obstacle is ranked by what it is *where that contact would be*: the route cell on
    /// the marble's side of the wall there. First the walls a marble must bounce off to turn
    /// (or to stop at the goal), nearest first, the wall straight ahead of a corner before its
    /// outer wall; then corridor walls; then walls that line no route cell there; after all of
    /// those, walls whose contact would be behind the marble on the route, and last of all,
    /// walls whose closest approach is hidden behind another wall. Ties go to the lower index.
    pub fn rank(
        &self,
        maze: &Maze,
        route: &Route,
        candidates: Vec<usize>,
        k: usize,
        path: &[[f64; 2]],
    ) -> Vec<usize> {
        let score = |j: usize| -> f64 {
            let Some(approach) = closest_approach(maze, j, path) else {
                return 1e5;
            };
            if approach.blocked {
                return 1e4;
            }
            let m = route.index_at(approach.near);
            if m < k {
                return 1e3 + (k - m) as f64;
            }
            let role = |cells: &dyn Fn(usize) -> bool| {
                self.walls[j]
                    .iter()
                    .filter(|(c, _)| cells(*c))
                    .map(|&(_, s)| s)
                    .min()
            };
            let side = role(&|c| c == m).or_else(|| role(&|c| c.abs_diff(m) <= 1));
            m as f64
                + match side {
                    Some(Side::Ahead) => 0.0,
                    Some(Side::Corner) => 0.5,
                    Some(Side::Lateral) => 100.0,
                    Some(Side::Behind) => 200.0,
                    None => 300.0,
                }
        };
        let mut scored: Vec<(f64, usize)> = candidates.into_iter().map(|j| (score(j), j)).collect();
        scored.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        scored.into_iter().map(|(_, j)| j).collect()
    }
}

/// Where a path comes closest to an obstacle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Approach {
    /// Index into the path.
    pub index: usize,
    /// The marble's centre there.
    pub at: [f64; 2],
    /// The closest point of the obstacle's surface.
    pub surface: [f64; 2],
    /// A point just off the surface towards the marble (in the cell the marble would hit the
    /// wall from).
    pub near: [f64; 2],
    /// Whether another obstacle lies between the marble and that point.
    pub blocked: bool,
}

/// The point of `path` closest to obstacle `j`, and whether another wall is in the way.
pub fn closest_approach(maze: &Maze, j: usize, path: &[[f64; 2]]) -> Option<Approach> {
    let o = &maze.obstacles[j];
    let (index, at) = path
        .iter()
        .copied()
        .enumerate()
        .min_by(|a, b| box_distance(o, a.1).total_cmp(&box_distance(o, b.1)))?;
    let (lo, hi) = (o.min(), o.max());
    let surface = [at[0].clamp(lo[0], hi[0]), at[1].clamp(lo[1], hi[1])];
    let d = [at[0] - surface[0], at[1] - surface[1]];
    let n = (d[0] * d[0] + d[1] * d[1]).sqrt();
    let off = maze.radius.min(n);
    let near = if n > 0.0 {
        [surface[0] + d[0] / n * off, surface[1] + d[1] / n * off]
    } else {
        at
    };
    let blocked = maze
        .obstacles
        .iter()
        .enumerate()
        .any(|(i, b)| i != j && b.intersects_segment(at, near));
    Some(Approach {
        index,
        at,
        surface,
        near,
        blocked,
    })
}

/// Distance from a point to a box (0 inside).
pub fn box_distance(o: &Obstacle, p: [f64; 2]) -> f64 {
    let dx = ((p[0] - o.center[0]).abs() - o.half_extents[0]).max(0.0);
    let dy = ((p[1] - o.center[1]).abs() - o.half_extents[1]).max(0.0);
    (dx * dx + dy * dy).sqrt()
}
