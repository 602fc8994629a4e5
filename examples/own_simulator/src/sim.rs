//! A point robot on a plane, driven by a velocity per segment of time. Two switches open a
//! door to the goal: the goal counts only once both switches have been touched. Plain Rust: it
//! knows nothing of tracing.

/// Segments of the plan; each holds one velocity for [`STEPS_PER_SEGMENT`] steps.
pub const SEGMENTS: usize = 10;
/// Steps per segment.
pub const STEPS_PER_SEGMENT: usize = 10;
/// Time step, in seconds.
pub const DT: f64 = 0.1;
/// Radius of the switches and of the goal.
pub const RADIUS: f64 = 0.3;

/// Where things are.
#[derive(Clone, Debug)]
pub struct World {
    /// The robot's start.
    pub start: (f64, f64),
    /// The two switches.
    pub switches: [(f64, f64); 2],
    /// The goal, which counts once both switches were touched.
    pub goal: (f64, f64),
}

impl Default for World {
    fn default() -> Self {
        World {
            start: (0.0, 0.0),
            switches: [(2.0, 1.0), (2.0, -1.0)],
            goal: (3.5, 0.0),
        }
    }
}

/// What a run did.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// The robot's positions, from the start.
    pub path: Vec<(f64, f64)>,
    /// Which switches were touched.
    pub pressed: [bool; 2],
    /// Whether the robot reached the open goal.
    pub reached: bool,
}

fn distance(a: (f64, f64), b: (f64, f64)) -> f64 {
    ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt()
}

/// Runs the robot: `theta` holds a velocity `(vx, vy)` per segment, each clipped to `[-1, 1]`.
/// Stops when the goal is reached.
pub fn simulate(world: &World, theta: &[f64]) -> Outcome {
    let mut pos = world.start;
    let mut pressed = [false, false];
    let mut path = vec![pos];
    for t in 0..SEGMENTS * STEPS_PER_SEGMENT {
        let k = t / STEPS_PER_SEGMENT;
        let vx = theta[2 * k].clamp(-1.0, 1.0);
        let vy = theta[2 * k + 1].clamp(-1.0, 1.0);
        pos = (pos.0 + DT * vx, pos.1 + DT * vy);
        path.push(pos);
        for (i, &switch) in world.switches.iter().enumerate() {
            let d = distance(pos, switch);
            // ID: switch_press
            if d < RADIUS {
                pressed[i] = true;
            }
        }
        let open = pressed[0] && pressed[1];
        let g = distance(pos, world.goal);
        // ID: goal_reached
        if open && g < RADIUS {
            return Outcome {
                path,
                pressed,
                reached: true,
            };
        }
    }
    Outcome {
        path,
        pressed,
        reached: false,
    }
}
