//! The rapier2d scene of one episode: the marble, the boxes and the platforms placed so far.
//!
//! Everything here is a black box to the planner; the high-level control flow that it reads
//! lives in [`crate::simulate`].

use rapier2d::parry::query;
use rapier2d::prelude::*;

use crate::platform::platform_from_theta;
use crate::task::Task;

/// Length of one physics step, in seconds (60 Hz).
pub const TIMESTEP: f64 = 1.0 / 60.0;

/// Gravity along `y`, in m/s².
const GRAVITY: f32 = -9.81;
/// Radius of the capsule around a platform segment, in metres.
const PLATFORM_RADIUS: f32 = 0.05;
/// Friction and restitution of the marble.
const MARBLE_FRICTION: f32 = 0.6;
const MARBLE_RESTITUTION: f32 = 0.3;
/// Friction and restitution of platforms.
const PLATFORM_FRICTION: f32 = 0.6;
const PLATFORM_RESTITUTION: f32 = 0.1;
/// Friction and restitution of boxes.
const BOX_FRICTION: f32 = 0.4;
const BOX_RESTITUTION: f32 = 0.4;
/// Largest distance the signed-distance query reports (parry's `prediction`); far beyond any
/// distance inside a scene, so the query is exact wherever the marble can be.
const DISTANCE_QUERY_RANGE: f32 = 1.0e6;

/// One episode's physics: a rapier world with the marble, fixed boxes and fixed platforms.
///
/// A fresh `World` is built for every episode and stepped on one thread, so the same inputs
/// give bit-identical runs.
pub struct World<'a> {
    task: &'a Task,
    physics: PhysicsWorld,
    marble: RigidBodyHandle,
    marble_collider: ColliderHandle,
    boxes: Vec<ColliderHandle>,
    platforms: Vec<[f64; 4]>,
}

impl<'a> World<'a> {
    /// Builds the scene of `task`: the marble at rest at its start and every box, no platform.
    pub fn new(task: &'a Task) -> World<'a> {
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::new(0.0, GRAVITY);
        physics.integration_parameters.dt = TIMESTEP as f32;

        let [sx, sy] = task.marble_start;
        let (marble, marble_collider) = physics.insert(
            RigidBodyBuilder::dynamic()
                .translation(Vector::new(sx as f32, sy as f32))
                .ccd_enabled(true),
            ColliderBuilder::ball(task.marble_radius as f32)
                .friction(MARBLE_FRICTION)
                .restitution(MARBLE_RESTITUTION),
        );

        let mut boxes = Vec::with_capacity(task.boxes.len());
        for spec in &task.boxes {
            let [cx, cy] = spec.center;
            let [hx, hy] = spec.half_extents;
            let collider = ColliderBuilder::cuboid(hx as f32, hy as f32)
                .translation(Vector::new(cx as f32, cy as f32))
                .friction(BOX_FRICTION)
                .restitution(BOX_RESTITUTION);
            boxes.push(physics.insert_collider(collider, None));
        }

        World {
            task,
            physics,
            marble,
            marble_collider,
            boxes,
            platforms: Vec::new(),
        }
    }

    /// Places a fixed platform given by four raw numbers (see [`platform_from_theta`]) and
    /// returns the segment as placed, in world coordinates.
    pub fn add_platform(&mut self, raw: &[f64]) -> [f64; 4] {
        let segment = platform_from_theta(self.task, raw);
        let [x1, y1, x2, y2] = segment;
        let collider = ColliderBuilder::capsule_from_endpoints(
            Vector::new(x1 as f32, y1 as f32),
            Vector::new(x2 as f32, y2 as f32),
            PLATFORM_RADIUS,
        )
        .friction(PLATFORM_FRICTION)
        .restitution(PLATFORM_RESTITUTION);
        self.physics.insert_collider(collider, None);
        self.platforms.push(segment);
        segment
    }

    /// Advances the physics by one step of [`TIMESTEP`] seconds.
    pub fn step(&mut self) {
        self.physics.step();
    }

    /// Signed distance between the marble and box `b`: positive when apart, zero when
    /// touching, negative when they overlap.
    ///
    /// # Panics
    ///
    /// If `b` is not a box index of the task.
    pub fn marble_box_distance(&self, b: usize) -> f64 {
        let marble = &self.physics.colliders[self.marble_collider];
        let target = &self.physics.colliders[self.boxes[b]];
        let contact = query::contact(
            marble.position(),
            marble.shape(),
            target.position(),
            target.shape(),
            DISTANCE_QUERY_RANGE,
        );
        contact
            .ok()
            .flatten()
            .map_or(f64::from(DISTANCE_QUERY_RANGE), |c| f64::from(c.dist))
    }

    /// Centre of the marble, in world coordinates.
    pub fn marble_position(&self) -> [f64; 2] {
        let p = self.physics.bodies[self.marble].translation();
        [f64::from(p.x), f64::from(p.y)]
    }

    /// Whether the marble has left the scene to the left, to the right or at the bottom
    /// (it can still come back from above, so the top is open), or its state is not finite.
    pub fn marble_out_of_bounds(&self) -> bool {
        let [x, y] = self.marble_position();
        let r = self.task.marble_radius;
        let bounds = self.task.bounds;
        !(x > bounds.x_min - r && x < bounds.x_max + r && y > bounds.y_min - r)
    }

    /// The platforms placed so far, as segments `[x1, y1, x2, y2]` in world coordinates.
    pub fn platforms(&self) -> &[[f64; 4]] {
        &self.platforms
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::task;

    /// Signed distance from a point to an axis-aligned box, minus a radius.
    fn analytic_distance(p: [f64; 2], center: [f64; 2], half: [f64; 2], radius: f64) -> f64 {
        let qx = (p[0] - center[0]).abs() - half[0];
        let qy = (p[1] - center[1]).abs() - half[1];
        let outside = qx.max(0.0).hypot(qy.max(0.0));
        let inside = qx.max(qy).min(0.0);
        outside + inside - radius
    }

    #[test]
    fn distance_follows_the_marble_after_each_step() {
        let t = task(7);
        let mut world = World::new(&t);
        world.add_platform(&[0.0, 9.0, 2.0, 8.0]);
        let mut touched = false;
        for _ in 0..120 {
            world.step();
            let p = world.marble_position();
            for (b, spec) in t.boxes.iter().enumerate() {
                let expected =
                    analytic_distance(p, spec.center, spec.half_extents, t.marble_radius);
                let d = world.marble_box_distance(b);
                assert!((d - expected).abs() < 1e-4, "box {b}: {d} vs {expected}");
                touched |= d < 0.01;
            }
        }
        assert!(touched, "the ramp leads onto box 0");
    }
}
