//! The rapier3d scene of one episode: the four-legged robot, the ground and the walls around
//! the target.
//!
//! Everything here is a black box to the planner; the high-level control flow that it reads
//! lives in [`crate::simulate`].
//!
//! # The robot
//! z is up; the ground is the plane `z = 0`. The torso is a ball; four legs leave it along the
//! diagonals `d_l = (cos a_l, sin a_l, 0)` with `a_l = 45° + 90° l` (leg 0 front right, then
//! counter-clockwise). Each leg has two links, as MuJoCo's ant: a thigh (a horizontal capsule
//! along `d_l`) on a **hip** joint about the vertical axis, and a shin (a capsule pointing
//! outwards and down to the foot) on a **knee** joint about the horizontal axis `z × d_l`
//! (positive pushes the foot down and in, negative lifts it). Eight revolute joints, each
//! with limits, in rapier's reduced-coordinate multibodies (impulse joints drifted apart and
//! blew up at this step size with light links), each driven by a torque alone:
//! [`World::set_torques`] applies `+tau` about the joint's axis to the child link and `-tau`
//! to the parent, so no force or torque acts on the robot from outside but gravity
//! and the ground's contacts (friction included). A viscous damping torque
//! `-JOINT_DAMPING * (relative angular velocity)` acts in every joint, in the same pairs.
//! Links of the robot do not collide with each other, only with the ground and the walls.

use rapier3d::prelude::*;

use crate::task::Task;

/// Length of one physics step, in seconds (50 Hz).
pub const TIMESTEP: f64 = 1.0 / 50.0;

/// Solver iterations (substeps) per step, rapier's default. With 2, about one random theta
/// in ten blew the robot up (the torso thrown metres high at over 5 m/s, 4 of 40 uniform thetas
/// in `[-1, 1]`), and CMA-ES found and used such throws to "press" a button from the air; with
/// 4, none of 100 did, at about 1.6 times the cost of a step.
const SOLVER_ITERATIONS: usize = 4;

/// Number of legs.
pub const LEGS: usize = 4;

/// Number of actuated joints: a hip and a knee per leg. Joint `2 l` is leg `l`'s hip, joint
/// `2 l + 1` its knee.
pub const JOINTS: usize = 2 * LEGS;

/// Radius and mass of the torso's ball.
const TORSO_RADIUS: f32 = 0.25;
const TORSO_MASS: f32 = 1.0;
/// Length (hip to knee, horizontal), radius and mass of a thigh.
const THIGH_LENGTH: f32 = 0.3;
const LIMB_RADIUS: f32 = 0.05;
const THIGH_MASS: f32 = 0.1;
/// The shin, from the knee to the foot: `SHIN_OUT` outwards and `SHIN_DOWN` down.
const SHIN_OUT: f32 = 0.25;
const SHIN_DOWN: f32 = 0.4;
const SHIN_MASS: f32 = 0.15;
/// Joint limits, in radians from the initial pose: hips swing `±HIP_RANGE`, knees bend from
/// `KNEE_RANGE[0]` (foot lifted) to `KNEE_RANGE[1]` (foot pushed down).
const HIP_RANGE: f32 = 0.6;
const KNEE_RANGE: [f32; 2] = [-0.7, 0.35];
/// Viscous damping in every joint, in N m s / rad.
const JOINT_DAMPING: f32 = 0.05;
/// Friction coefficient of every collider.
const FRICTION: f32 = 1.0;
/// Height of the walls around the target. The paper's walls make the target unreachable
/// until they vanish; at 0.5 m (the torso's height) CMA-ES found walks that climbed over one
/// (the torso up to 0.88 m on the wall's top, then down inside: a 300 s planner run "solved"
/// password 1-0 after pressing 1 and 2, 2026-12-17; test
/// `the_walls_keep_a_climbing_robot_out`). At 2 m the robot, whose feet reach 0.45 m below
/// its torso, cannot get a foot on the top.
const WALL_HEIGHT: f32 = 2.0;
/// Half size of the ground's box (it spans `[-G, G]²`, its top face at `z = 0`).
const GROUND_HALF: f32 = 50.0;

/// One joint: the parent and child links, the axis in the parent's frame.
#[derive(Clone, Copy)]
struct Joint {
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
    axis: Vector,
}

/// The robot's joint and torso state at one moment ([`World::proprioception`]), in world
/// coordinates (z up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Proprioception {
    /// Each joint's angle from the initial pose, in radians (joint `2 l` is leg `l`'s hip,
    /// `2 l + 1` its knee).
    pub joint_angles: [f64; JOINTS],
    /// Each joint's angular velocity (child relative to parent, about the joint's axis), rad/s.
    pub joint_velocities: [f64; JOINTS],
    /// The torso's orientation, a unit quaternion `[x, y, z, w]` (`[0, 0, 0, 1]` at the start).
    pub torso_rotation: [f64; 4],
    /// The torso's velocity, m/s.
    pub torso_velocity: [f64; 3],
    /// The torso's angular velocity, rad/s.
    pub torso_angular_velocity: [f64; 3],
}

/// A capsule of the robot, for drawing: its end points in world coordinates.
pub type Link = [[f64; 3]; 2];

/// One episode's physics: a rapier world with the robot, the ground and the walls.
///
/// A fresh `World` is built for every episode and stepped on one thread (with rapier's
/// `enhanced-determinism`), so the same inputs give bit-identical runs.
pub struct World {
    physics: PhysicsWorld,
    torso: RigidBodyHandle,
    /// Thigh and shin of every leg, with the local end points of their capsules.
    links: Vec<(RigidBodyHandle, Vector, Vector)>,
    joints: Vec<Joint>,
    enclosure: Vec<ColliderHandle>,
    max_torque: [f32; 2],
}

impl Clone for World {
    /// A copy of the scene in its current state: stepping the copy gives, bit for bit, what
    /// stepping the original gives. rapier's state (bodies, colliders, joints, islands, the
    /// broad and narrow phases with their contact caches) is cloned; its pipelines and CCD
    /// solver hold workspace only, rebuilt empty.
    fn clone(&self) -> World {
        let p = &self.physics;
        World {
            physics: PhysicsWorld {
                gravity: p.gravity,
                integration_parameters: p.integration_parameters,
                physics_pipeline: PhysicsPipeline::new(),
                collision_pipeline: CollisionPipeline::new(),
                islands: p.islands.clone(),
                broad_phase: p.broad_phase.clone(),
                narrow_phase: p.narrow_phase.clone(),
                bodies: p.bodies.clone(),
                colliders: p.colliders.clone(),
                impulse_joints: p.impulse_joints.clone(),
                multibody_joints: p.multibody_joints.clone(),
                soft_bodies: p.soft_bodies.clone(),
                ccd_solver: CCDSolver::new(),
            },
            torso: self.torso,
            links: self.links.clone(),
            joints: self.joints.clone(),
            enclosure: self.enclosure.clone(),
            max_torque: self.max_torque,
        }
    }
}

/// The groups of the robot's colliders: they touch the scenery, not each other.
fn robot_groups() -> InteractionGroups {
    InteractionGroups::new(Group::GROUP_1, Group::GROUP_2, InteractionTestMode::And)
}

/// The groups of the ground and the walls: they touch the robot.
fn scenery_groups() -> InteractionGroups {
    InteractionGroups::new(Group::GROUP_2, Group::GROUP_1, InteractionTestMode::And)
}

/// Torso height at the start: the feet just touch the ground.
pub fn start_height() -> f64 {
    f64::from(SHIN_DOWN + LIMB_RADIUS)
}

impl World {
    /// Builds the scene of `task`: the robot at rest at its start, the feet on the ground, the
    /// ground, and the four walls around the target.
    pub fn new(task: &Task) -> World {
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::new(0.0, 0.0, -9.81);
        physics.integration_parameters.dt = TIMESTEP as f32;
        physics.integration_parameters.num_solver_iterations = SOLVER_ITERATIONS;

        let [sx, sy] = task.start;
        let centre = Vector::new(sx as f32, sy as f32, start_height() as f32);
        let (torso, _) = physics.insert(
            RigidBodyBuilder::dynamic()
                .translation(centre)
                .can_sleep(false),
            ColliderBuilder::ball(TORSO_RADIUS)
                .mass(TORSO_MASS)
                .friction(FRICTION)
                .collision_groups(robot_groups()),
        );
        let mut links = Vec::with_capacity(JOINTS);
        let mut joints = Vec::with_capacity(JOINTS);
        for l in 0..LEGS {
            let a = std::f32::consts::FRAC_PI_4 + std::f32::consts::FRAC_PI_2 * l as f32;
            let d = Vector::new(a.cos(), a.sin(), 0.0);
            let hip = centre + d * TORSO_RADIUS;
            let knee = hip + d * THIGH_LENGTH;
            let thigh_end = d * THIGH_LENGTH;
            let (thigh, _) = physics.insert(
                RigidBodyBuilder::dynamic()
                    .translation(hip)
                    .can_sleep(false),
                ColliderBuilder::capsule_from_endpoints(Vector::ZERO, thigh_end, LIMB_RADIUS)
                    .mass(THIGH_MASS)
                    .friction(FRICTION)
                    .collision_groups(robot_groups()),
            );
            let foot = d * SHIN_OUT - Vector::Z * SHIN_DOWN;
            let (shin, _) = physics.insert(
                RigidBodyBuilder::dynamic()
                    .translation(knee)
                    .can_sleep(false),
                ColliderBuilder::capsule_from_endpoints(Vector::ZERO, foot, LIMB_RADIUS)
                    .mass(SHIN_MASS)
                    .friction(FRICTION)
                    .collision_groups(robot_groups()),
            );
            let hip_joint = RevoluteJointBuilder::new(Vector::Z)
                .local_anchor1(d * TORSO_RADIUS)
                .local_anchor2(Vector::ZERO)
                .limits([-HIP_RANGE, HIP_RANGE])
                .contacts_enabled(false);
            physics
                .insert_multibody_joint(torso, thigh, hip_joint)
                .expect("a leg is a chain");
            let knee_axis = Vector::Z.cross(d);
            let knee_joint = RevoluteJointBuilder::new(knee_axis)
                .local_anchor1(thigh_end)
                .local_anchor2(Vector::ZERO)
                .limits(KNEE_RANGE)
                .contacts_enabled(false);
            physics
                .insert_multibody_joint(thigh, shin, knee_joint)
                .expect("a leg is a chain");
            links.push((thigh, Vector::ZERO, thigh_end));
            links.push((shin, Vector::ZERO, foot));
            joints.push(Joint {
                parent: torso,
                child: thigh,
                axis: Vector::Z,
            });
            joints.push(Joint {
                parent: thigh,
                child: shin,
                axis: knee_axis,
            });
        }

        physics.insert_collider(
            ColliderBuilder::cuboid(GROUND_HALF, GROUND_HALF, 0.5)
                .translation(Vector::new(0.0, 0.0, -0.5))
                .friction(FRICTION)
                .collision_groups(scenery_groups())
                .build(),
            None,
        );
        let [tx, ty] = task.target;
        let e = task.enclosure_half;
        let t = task.wall_half_thickness;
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
            torso,
            links,
            joints,
            enclosure,
            max_torque: [task.hip_torque as f32, task.knee_torque as f32],
        }
    }

    /// Sets the joint torques for the next step from actions in `[-1, 1]` (one per joint, in
    /// the order of [`JOINTS`]; clipped, NaN as 0), scaled by the task's `hip_torque` or
    /// `knee_torque`; the joints' damping is added. Each joint's torque acts on its two links
    /// in opposite senses.
    pub fn set_torques(&mut self, actions: &[f64; JOINTS]) {
        let clip = |a: f64| {
            if a.is_nan() {
                0.0
            } else {
                a.clamp(-1.0, 1.0) as f32
            }
        };
        for (_, body) in self.physics.bodies.iter_mut() {
            body.reset_torques(true);
        }
        for (j, joint) in self.joints.iter().enumerate() {
            let bodies = &self.physics.bodies;
            let (parent, child) = (&bodies[joint.parent], &bodies[joint.child]);
            let axis = *parent.rotation() * joint.axis;
            let relative = (child.angvel() - parent.angvel()).dot(axis);
            let tau = clip(actions[j]) * self.max_torque[j % 2] - JOINT_DAMPING * relative;
            self.physics.bodies[joint.child].add_torque(axis * tau, true);
            self.physics.bodies[joint.parent].add_torque(-axis * tau, true);
        }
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

    /// Centre of the torso, in world coordinates.
    pub fn torso_position(&self) -> [f64; 3] {
        let p = self.physics.bodies[self.torso].translation();
        [f64::from(p.x), f64::from(p.y), f64::from(p.z)]
    }

    /// The torso's heading: its rotation about the vertical axis since the start, in radians
    /// in `(-pi, pi]` (counter-clockwise seen from above is positive).
    pub fn yaw(&self) -> f64 {
        let q = self.physics.bodies[self.torso].rotation();
        let (x, y, z, w) = (
            f64::from(q.x),
            f64::from(q.y),
            f64::from(q.z),
            f64::from(q.w),
        );
        (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
    }

    /// The robot's own state, as a learner observes it (the planner reads only the button and
    /// wall code; see [`Proprioception`]).
    pub fn proprioception(&self) -> Proprioception {
        let bodies = &self.physics.bodies;
        let mut joint_angles = [0.0; JOINTS];
        let mut joint_velocities = [0.0; JOINTS];
        for (j, joint) in self.joints.iter().enumerate() {
            let (parent, child) = (&bodies[joint.parent], &bodies[joint.child]);
            // The child's rotation relative to the parent turns about the joint's axis (in the
            // parent's frame) by the joint's angle; every body starts unrotated.
            let mut q = parent.rotation().inverse() * *child.rotation();
            if q.w < 0.0 {
                q = -q;
            }
            let along = Vector::new(q.x, q.y, q.z).dot(joint.axis);
            joint_angles[j] = f64::from(2.0 * along.atan2(q.w));
            let axis = *parent.rotation() * joint.axis;
            joint_velocities[j] = f64::from((child.angvel() - parent.angvel()).dot(axis));
        }
        let torso = &bodies[self.torso];
        let r = torso.rotation();
        let (v, w) = (torso.linvel(), torso.angvel());
        Proprioception {
            joint_angles,
            joint_velocities,
            torso_rotation: [r.x, r.y, r.z, r.w].map(f64::from),
            torso_velocity: [v.x, v.y, v.z].map(f64::from),
            torso_angular_velocity: [w.x, w.y, w.z].map(f64::from),
        }
    }

    /// The robot's eight capsules (thigh, then shin, of every leg), end points in world
    /// coordinates.
    pub fn links(&self) -> Vec<Link> {
        self.links
            .iter()
            .map(|&(h, a, b)| {
                let pose = self.physics.bodies[h].position();
                let (a, b) = (*pose * a, *pose * b);
                [
                    [f64::from(a.x), f64::from(a.y), f64::from(a.z)],
                    [f64::from(b.x), f64::from(b.y), f64::from(b.z)],
                ]
            })
            .collect()
    }
}

/// A fixed wall around the target, standing on the ground: centre `(cx, cy)` and horizontal
/// half extents `(hx, hy)`.
fn wall(cx: f64, cy: f64, hx: f64, hy: f64) -> Collider {
    let h = 0.5 * WALL_HEIGHT;
    ColliderBuilder::cuboid(hx as f32, hy as f32, h)
        .translation(Vector::new(cx as f32, cy as f32, h))
        .friction(FRICTION)
        .collision_groups(scenery_groups())
        .build()
}
