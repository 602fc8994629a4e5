//! The rapier2d scene of one episode: the rover and its trailer, the arena's walls and the
//! walls around the target.
//!
//! Everything here is a black box to the planner; the high-level control flow that it reads
//! lives in [`crate::simulate`].

use rapier2d::prelude::*;

use crate::task::Task;

/// Length of one physics step, in seconds (60 Hz).
pub const TIMESTEP: f64 = 1.0 / 60.0;

/// Radius and mass of the rover's disc.
const ROVER_RADIUS: f32 = 0.25;
const ROVER_MASS: f32 = 1.0;
/// Radius and mass of the trailer's disc, and the length of the tow bar (rover centre to
/// trailer centre) that the revolute joint holds.
const TRAILER_RADIUS: f32 = 0.15;
const TRAILER_MASS: f32 = 0.3;
const TOW_BAR: f32 = 0.45;
/// Linear and angular damping of both bodies (ground friction, top down): with the largest
/// force on one axis the rover alone tends to `max_force / (mass * damping)` = 6 m/s, and with
/// its trailer to 12 N / (1.3 kg * 2 /s) ≈ 4.6 m/s.
const LINEAR_DAMPING: f32 = 2.0;
const ANGULAR_DAMPING: f32 = 2.0;
/// Friction and restitution of every collider.
const FRICTION: f32 = 0.3;
const RESTITUTION: f32 = 0.2;

/// One episode's physics: a rapier world with the rover, its trailer and fixed walls.
///
/// A fresh `World` is built for every episode and stepped on one thread (with rapier's
/// `enhanced-determinism`), so the same inputs give bit-identical runs.
pub struct World {
    physics: PhysicsWorld,
    rover: RigidBodyHandle,
    trailer: RigidBodyHandle,
    enclosure: Vec<ColliderHandle>,
    max_force: f32,
}

impl World {
    /// Builds the scene of `task`: the rover at rest at its start with the trailer below it,
    /// the arena's four walls and the four walls around the target.
    pub fn new(task: &Task) -> World {
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::ZERO;
        physics.integration_parameters.dt = TIMESTEP as f32;

        let [sx, sy] = task.start;
        let (rover, _) = physics.insert(
            RigidBodyBuilder::dynamic()
                .translation(Vector::new(sx as f32, sy as f32))
                .linear_damping(LINEAR_DAMPING)
                .angular_damping(ANGULAR_DAMPING)
                .can_sleep(false)
                .ccd_enabled(true),
            ColliderBuilder::ball(ROVER_RADIUS)
                .mass(ROVER_MASS)
                .friction(FRICTION)
                .restitution(RESTITUTION),
        );
        let (trailer, _) = physics.insert(
            RigidBodyBuilder::dynamic()
                .translation(Vector::new(sx as f32, sy as f32 - TOW_BAR))
                .linear_damping(LINEAR_DAMPING)
                .angular_damping(ANGULAR_DAMPING)
                .can_sleep(false),
            ColliderBuilder::ball(TRAILER_RADIUS)
                .mass(TRAILER_MASS)
                .friction(FRICTION)
                .restitution(RESTITUTION),
        );
        let joint = RevoluteJointBuilder::new()
            .local_anchor1(Vector::new(0.0, 0.0))
            .local_anchor2(Vector::new(0.0, TOW_BAR))
            .contacts_enabled(false);
        physics.insert_impulse_joint(rover, trailer, joint);

        let [w, h] = task.arena;
        let t = task.wall_half_thickness;
        for (cx, cy, hx, hy) in [
            (0.5 * w, -t, 0.5 * w + 2.0 * t, t),
            (0.5 * w, h + t, 0.5 * w + 2.0 * t, t),
            (-t, 0.5 * h, t, 0.5 * h + 2.0 * t),
            (w + t, 0.5 * h, t, 0.5 * h + 2.0 * t),
        ] {
            physics.insert_collider(wall(cx, cy, hx, hy), None);
        }
        let [tx, ty] = task.target;
        let e = task.enclosure_half;
        let enclosure = [
            (tx, ty - e, e + t, t),
            (tx, ty + e, e + t, t),
            (tx - e, ty, t, e + t),
            (tx + e, ty, t, e + t),
        ]
        .into_iter()
        .map(|(cx, cy, hx, hy)| physics.insert_collider(wall(cx, cy, hx, hy), None))
        .collect();

        World {
            physics,
            rover,
            trailer,
            enclosure,
            max_force: task.max_force as f32,
        }
    }

    /// Sets the force on the rover for the next step from an action: each component is
    /// clipped to `[-1, 1]` (NaN counts as 0) and scaled by the task's `max_force`.
    pub fn set_action(&mut self, ax: f64, ay: f64) {
        let clip = |a: f64| {
            if a.is_nan() {
                0.0
            } else {
                a.clamp(-1.0, 1.0) as f32
            }
        };
        let force = Vector::new(clip(ax), clip(ay)) * self.max_force;
        let body = &mut self.physics.bodies[self.rover];
        body.reset_forces(true);
        body.add_force(force, true);
    }

    /// Advances the physics by one step of [`TIMESTEP`] seconds.
    pub fn step(&mut self) {
        self.physics.step();
    }

    /// Removes the walls around the target (the password was entered); a no-op once removed.
    pub fn open_walls(&mut self) {
        for h in std::mem::take(&mut self.enclosure) {
            self.physics.remove_collider(h);
        }
    }

    /// Whether the walls around the target are still there.
    pub fn walls_closed(&self) -> bool {
        !self.enclosure.is_empty()
    }

    /// Centre of the rover, in world coordinates.
    pub fn rover_position(&self) -> [f64; 2] {
        let p = self.physics.bodies[self.rover].translation();
        [f64::from(p.x), f64::from(p.y)]
    }

    /// Centre of the trailer, in world coordinates.
    pub fn trailer_position(&self) -> [f64; 2] {
        let p = self.physics.bodies[self.trailer].translation();
        [f64::from(p.x), f64::from(p.y)]
    }
}

/// A fixed, axis-aligned wall with centre `(cx, cy)` and half extents `(hx, hy)`.
fn wall(cx: f64, cy: f64, hx: f64, hy: f64) -> Collider {
    ColliderBuilder::cuboid(hx as f32, hy as f32)
        .translation(Vector::new(cx as f32, cy as f32))
        .friction(FRICTION)
        .restitution(RESTITUTION)
        .build()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::task;

    #[test]
    fn a_constant_force_tends_to_the_terminal_speed_and_tows_the_trailer() {
        let t = task(1);
        let mut world = World::new(&t);
        let mut last = world.rover_position();
        let mut speed = 0.0;
        for _ in 0..60 {
            world.set_action(1.0, 0.0);
            world.step();
            let p = world.rover_position();
            speed = (p[0] - last[0]) / TIMESTEP;
            last = p;
        }
        // Rover and trailer together tend to 12 N / (1.3 kg * 2 /s) ≈ 4.6 m/s.
        assert!(speed > 3.0 && speed < 4.7, "{speed}");
        let q = world.trailer_position();
        let bar = (last[0] - q[0]).hypot(last[1] - q[1]);
        assert!((bar - f64::from(TOW_BAR)).abs() < 0.02, "{bar}");
        assert!(q[0] < last[0], "the trailer follows");
    }
}
