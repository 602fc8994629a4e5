//! The seven hand-crafted marble-run tasks and the types that describe a task.

/// Number of built-in tasks; [`task`] accepts `1..=TASK_COUNT`.
pub const TASK_COUNT: usize = 7;

/// Marble radius shared by the built-in tasks, in metres.
const MARBLE_RADIUS: f64 = 0.15;
/// Half extents of every built-in box, in metres.
const BOX_HALF_EXTENTS: [f64; 2] = [0.4, 0.2];
/// Where the marble is dropped in the built-in tasks: above and left of the top-left box.
const MARBLE_START: [f64; 2] = [0.6, 9.6];
/// Longest platform the built-in tasks allow, in metres.
const MAX_PLATFORM_LENGTH: f64 = 3.0;

/// An axis-aligned rectangle in world coordinates (metres, y up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Left edge.
    pub x_min: f64,
    /// Right edge.
    pub x_max: f64,
    /// Bottom edge.
    pub y_min: f64,
    /// Top edge.
    pub y_max: f64,
}

impl Bounds {
    /// Centre of the rectangle.
    pub fn center(&self) -> [f64; 2] {
        [
            0.5 * (self.x_min + self.x_max),
            0.5 * (self.y_min + self.y_max),
        ]
    }
}

/// A fixed, solid, axis-aligned box the marble must collide with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxSpec {
    /// Centre of the box in world coordinates.
    pub center: [f64; 2],
    /// Half width and half height of the box.
    pub half_extents: [f64; 2],
}

/// A marble-run task: the scene, the marble and the time budget.
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    /// Short name, e.g. `"two-rows"`.
    pub name: String,
    /// One-line description for tables and the README.
    pub description: String,
    /// The boxes, indexed by box number `b`.
    pub boxes: Vec<BoxSpec>,
    /// Box indices per row, top row first, each row left to right.
    pub rows: Vec<Vec<usize>>,
    /// Position the marble is dropped from (at rest).
    pub marble_start: [f64; 2],
    /// Radius of the marble.
    pub marble_radius: f64,
    /// Number of physics steps of [`crate::TIMESTEP`] seconds in an episode.
    pub max_steps: usize,
    /// Scene bounds: platforms are kept inside them, and an episode ends once the marble
    /// leaves them to the left, to the right or at the bottom.
    pub bounds: Bounds,
    /// Longest platform allowed (see [`crate::platform_from_theta`]).
    pub max_platform_length: f64,
}

impl Task {
    /// Builds a task from rows of box centres (top row first); every box gets the
    /// default size, and the marble, bounds and platform length are the built-in ones.
    pub fn from_rows(
        name: &str,
        description: &str,
        rows: &[&[[f64; 2]]],
        max_steps: usize,
    ) -> Task {
        let mut boxes = Vec::new();
        let mut row_indices = Vec::new();
        for row in rows {
            let mut indices = Vec::new();
            for center in row.iter() {
                indices.push(boxes.len());
                boxes.push(BoxSpec {
                    center: *center,
                    half_extents: BOX_HALF_EXTENTS,
                });
            }
            row_indices.push(indices);
        }
        Task {
            name: name.to_string(),
            description: description.to_string(),
            boxes,
            rows: row_indices,
            marble_start: MARBLE_START,
            marble_radius: MARBLE_RADIUS,
            max_steps,
            bounds: Bounds {
                x_min: 0.0,
                x_max: 12.0,
                y_min: 0.0,
                y_max: 10.0,
            },
            max_platform_length: MAX_PLATFORM_LENGTH,
        }
    }

    /// Length of `theta`: four numbers per platform, `boxes + 1` platforms.
    pub fn theta_len(&self) -> usize {
        4 * (self.boxes.len() + 1)
    }
}

/// The built-in task `n`, for `n` in `1..=TASK_COUNT`, in order of rising difficulty.
///
/// # Panics
///
/// If `n` is not in `1..=TASK_COUNT`.
pub fn task(n: usize) -> Task {
    match n {
        1 => Task::from_rows(
            "one-box",
            "a single box below and right of the drop point",
            &[&[[2.2, 7.8]]],
            240,
        ),
        2 => Task::from_rows(
            "one-row",
            "two boxes in one row, stepping down to the right",
            &[&[[2.2, 7.8], [5.0, 7.2]]],
            300,
        ),
        3 => Task::from_rows(
            "two-rows",
            "two rows of one box each, the lower one further right",
            &[&[[2.2, 7.8]], &[[6.5, 4.8]]],
            360,
        ),
        4 => Task::from_rows(
            "long-row",
            "three boxes in one row, stepping down to the right",
            &[&[[2.2, 7.8], [5.0, 7.2], [7.8, 6.6]]],
            420,
        ),
        5 => Task::from_rows(
            "two-by-two",
            "two rows of two boxes; the lower row lies further right and steps down to the left",
            &[&[[2.2, 7.8], [5.0, 7.2]], &[[8.4, 5.6], [5.8, 4.6]]],
            480,
        ),
        6 => Task::from_rows(
            "three-rows",
            "three rows (two, one, two boxes) in a zigzag: right along the top, a box at the far right, back left along the bottom",
            &[
                &[[2.2, 7.8], [5.0, 7.2]],
                &[[8.6, 5.4]],
                &[[5.6, 3.0], [3.0, 2.2]],
            ],
            540,
        ),
        7 => Task::from_rows(
            "zigzag",
            "three rows of two boxes in a zigzag: right along the top, back left in the middle, right again at the bottom",
            &[
                &[[2.2, 7.8], [5.0, 7.2]],
                &[[8.4, 5.6], [5.8, 4.6]],
                &[[3.0, 3.0], [5.8, 2.2]],
            ],
            600,
        ),
        _ => panic!("marble_run::task: no task {n}, expected 1..={TASK_COUNT}"),
    }
}
