//! One marble-run episode: the high-level control flow that the planner reads.
//!
//! The transpiler instruments this file. The `if` labelled `box_hit` is the collision test of
//! the paper's marble-run case study: it is taken at the step where the signed distance `d`
//! between the marble and box `b` first drops below [`CONTACT_TOLERANCE`].

use crate::task::Task;
use crate::world::World;

/// A box counts as hit once its signed distance to the marble is below this, in metres.
///
/// Rapier keeps resting and sliding contacts within a few millimetres of touching, so a
/// tolerance of 1 cm catches every contact and no near miss more than 1 cm away.
pub const CONTACT_TOLERANCE: f64 = 0.01;

/// What happened in one episode.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// `hit[b]`: whether the marble collided with box `b`.
    pub hit: Vec<bool>,
    /// `(step, box)` for every first collision, in the order they happened.
    pub hit_order: Vec<(usize, usize)>,
    /// Centre of the marble after every step that was simulated.
    pub path: Vec<[f64; 2]>,
    /// The platforms in the order they were placed, in world coordinates `[x1, y1, x2, y2]`;
    /// platform `k > 0` was placed at the step of `hit_order[k - 1]`.
    pub platforms: Vec<[f64; 4]>,
    /// `closest[b]`: the smallest signed distance between the marble and box `b` over the
    /// episode (a shaped cost for baselines; negative means overlap).
    pub closest: Vec<f64>,
}

impl Outcome {
    /// Number of boxes hit.
    pub fn hits(&self) -> usize {
        self.hit_order.len()
    }

    /// Whether every box was hit (the task's goal).
    pub fn solved(&self) -> bool {
        self.hit.iter().all(|&h| h)
    }
}

/// Runs one episode of `task` with the platforms `theta` and reports what happened.
///
/// Platform 0 (`theta[0..4]`) is in place from the start; platform `k` (`theta[4k..4k + 4]`)
/// is placed at the step of the `k`-th first collision with a box. Raw numbers are mapped to
/// platforms by [`crate::platform_from_theta`], so any `theta` (NaN and infinities included)
/// is valid. The episode ends after `task.max_steps` steps or when the marble leaves the scene.
/// The same `task` and `theta` always give the same `Outcome`, bit for bit.
///
/// # Panics
///
/// If `theta.len() != task.theta_len()`.
// rustfmt would move the label comment onto the line after its `if`, but the transpiler reads
// a label from the line of the node it names, so this function is formatted by hand.
#[rustfmt::skip]
pub fn simulate(task: &Task, theta: &[f64]) -> Outcome {
    check_theta_len(task, theta);
    let platform_count = task.boxes.len() + 1;
    let mut world = World::new(task);
    world.add_platform(&theta[0..4]);
    let mut hit = vec![false; task.boxes.len()];
    let mut hit_order = Vec::new();
    let mut closest = vec![f64::INFINITY; task.boxes.len()];
    let mut path = Vec::with_capacity(task.max_steps);
    let mut placed = 1;
    for step in 0..task.max_steps {
        world.step();
        path.push(world.marble_position());
        for b in 0..task.boxes.len() {
            let d = world.marble_box_distance(b);
            closest[b] = closest[b].min(d);
            if hit[b] {
                continue;
            }
            if d < CONTACT_TOLERANCE { // ID: box_hit
                hit[b] = true;
                hit_order.push((step, b));
                if placed < platform_count {
                    world.add_platform(&theta[4 * placed..4 * placed + 4]);
                    placed += 1;
                }
            }
        }
        if world.marble_out_of_bounds() {
            break;
        }
    }
    Outcome {
        hit,
        hit_order,
        path,
        platforms: world.platforms().to_vec(),
        closest,
    }
}

/// Panics with a clear message unless `theta` has one platform per box plus one.
fn check_theta_len(task: &Task, theta: &[f64]) {
    assert_eq!(
        theta.len(),
        task.theta_len(),
        "marble_run::simulate: theta needs 4 numbers per platform, one platform per box plus one"
    );
}
