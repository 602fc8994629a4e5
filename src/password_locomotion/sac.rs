//! The SAC baseline on password locomotion (Section 4.2): one [`crate::sac`] policy trained
//! multitask across the passwords on the plain simulator (`sims/password_locomotion`, no
//! tracing), with the CEM-MPC's environment ([`PwEnv`]: the same segments, waypoints and
//! rewards, its code reused), judged at points of training time on every password.
//!
//! - **Action**: one segment's translation `(u, v)` in `[-1, 1]²` (the parameterisation every method
//!   has, `password_locomotion::gait`); an episode is the task's 24 segments, or fewer when the
//!   target is reached.
//! - **Episodes** are stepped forward segment by segment in one rapier world ([`PwLive`]),
//!   with [`PwEnv`]'s segment code, in exactly the order of `password_locomotion::simulate`
//!   (pinned by a test). SAC never clones an episode (the CEM-MPC clones its committed
//!   state for every candidate).
//! - **Observation** (30 numbers, [`OBSERVATION_DIM`]): the eight joint angles (rad) and
//!   their velocities (over 10 rad/s), the torso's height over its start height, its
//!   orientation (a quaternion), velocity (m/s) and angular velocity (over 10 rad/s), the
//!   next waypoint (the password's next button, then the target; [`PwEnv::waypoint`]) relative
//!   to the torso in metres, and the fraction of the episode's segments left.
//! - **Reward**: [`PwReward::Shaped`], the paper's and the CEM-MPC's default (per waypoint
//!   first reached, minus the distance still to go along the waypoints at every step).
//! - **Progress** is the planner's: correct password prefix over `len + 1`, 1 at the target.

use super::mpc::{PwEnv, PwReward, Summary};
use crate::cem_mpc::CemError;
use crate::sac::{SacEnv, SacError, SacResult, SacSettings, train_multitask};
use password_locomotion::{JOINTS, SEGMENT_ACTIONS, Task, World, start_height};
use pylic::solve::Budget;

/// Number of observation components.
pub const OBSERVATION_DIM: usize = 2 * JOINTS + 1 + 4 + 3 + 3 + 2 + 1;

/// One password's environment for SAC: the CEM-MPC's [`PwEnv`], stepped forward in one world.
#[derive(Debug)]
pub struct PwSacEnv {
    env: PwEnv,
}

/// An episode in progress: its world and what it did so far.
pub struct PwLive {
    world: World,
    summary: Summary,
    segments: usize,
}

impl PwLive {
    /// What the episode did so far (presses, walls, target, waypoints reached).
    pub fn summary(&self) -> &Summary {
        &self.summary
    }
}

impl PwSacEnv {
    /// The environment of `task` with the given reward.
    pub fn new(task: Task, reward: PwReward) -> Result<Self, CemError> {
        Ok(PwSacEnv {
            env: PwEnv::new(task, reward)?,
        })
    }

    /// The CEM-MPC's environment underneath.
    pub fn env(&self) -> &PwEnv {
        &self.env
    }

    /// The next waypoint of `e`: the password's next button, then the target (the target
    /// once it is reached).
    pub fn next_waypoint(&self, e: &PwLive) -> [f64; 2] {
        let w = self.env.waypoints();
        w[self.env.waypoint(&e.summary).min(w.len() - 1)]
    }
}

impl SacEnv for PwSacEnv {
    type Episode = PwLive;

    fn start(&self) -> PwLive {
        PwLive {
            world: World::new(self.env.task()),
            summary: self.env.initial_summary(),
            segments: 0,
        }
    }

    fn action_dim(&self) -> usize {
        SEGMENT_ACTIONS
    }

    fn action_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![-1.0; SEGMENT_ACTIONS], vec![1.0; SEGMENT_ACTIONS])
    }

    /// One segment with the translation `a` (scored, stopping at the target, as the CEM-MPC's).
    fn step(&self, e: &mut PwLive, a: &[f64]) -> f64 {
        e.segments += 1;
        self.env
            .segment(&mut e.world, &mut e.summary, a, true, true)
    }

    fn success(&self, e: &PwLive) -> bool {
        e.summary.reached_at.is_some()
    }

    fn done(&self, e: &PwLive) -> bool {
        self.success(e) || e.segments >= self.env.task().segments()
    }

    fn progress(&self, e: &PwLive) -> f64 {
        e.summary.best as f64 / (self.env.task().password.len() + 1) as f64
    }

    fn observation_dim(&self) -> usize {
        OBSERVATION_DIM
    }

    fn observe(&self, e: &PwLive, out: &mut Vec<f64>) {
        let p = e.world.proprioception();
        let [x, y, z] = e.world.torso_position();
        let w = self.next_waypoint(e);
        out.extend(p.joint_angles);
        out.extend(p.joint_velocities.map(|v| v / 10.0));
        out.push(z / start_height());
        out.extend(p.torso_rotation);
        out.extend(p.torso_velocity);
        out.extend(p.torso_angular_velocity.map(|v| v / 10.0));
        out.extend([w[0] - x, w[1] - y]);
        let n = self.env.task().segments().max(1);
        out.push(n.saturating_sub(e.segments) as f64 / n as f64);
    }
}

/// SAC's settings for password locomotion: SB3's defaults, the deterministic policy judged
/// on every password every 500 segments (about 31 episodes).
pub fn default_settings(seed: u64) -> SacSettings {
    SacSettings {
        eval_every: 500,
        seed,
        ..SacSettings::default()
    }
}

/// What [`train`] returns: SAC's result and the physics steps all environments simulated.
#[derive(Clone, Debug, PartialEq)]
pub struct PwSacResult {
    /// The training run; `tasks[k]` is the `k`-th task given.
    pub sac: SacResult,
    /// Physics steps simulated, training and evaluation.
    pub physics_steps: u64,
}

/// Trains one policy on `tasks` with `reward` within `budget` (wall time; calls are training
/// segments), evaluated on every task at the start and every `settings.eval_every` segments.
pub fn train(
    tasks: &[Task],
    reward: PwReward,
    settings: &SacSettings,
    budget: &Budget,
) -> Result<PwSacResult, SacError> {
    let envs = tasks
        .iter()
        .map(|t| PwSacEnv::new(t.clone(), reward).map_err(|e| SacError(e.0)))
        .collect::<Result<Vec<_>, _>>()?;
    let sac = train_multitask(&envs, settings, budget)?;
    Ok(PwSacResult {
        sac,
        physics_steps: envs.iter().map(|e| e.env.physics_steps()).sum(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cem_mpc::Env;
    use crate::password_locomotion::PROBE_WALK;
    use password_locomotion::{simulate, task};

    #[test]
    fn stepping_one_world_gives_the_cem_environment_and_simulate() {
        let t = task(13);
        let sac = PwSacEnv::new(t.clone(), PwReward::Shaped).unwrap();
        let cem = PwEnv::new(t.clone(), PwReward::Shaped).unwrap();
        let mut theta: Vec<f64> = PROBE_WALK
            .iter()
            .flat_map(|&(n, uv)| uv.repeat(n))
            .collect();
        theta.resize(t.theta_len(), 0.0);
        let (mut e, mut s) = (sac.start(), cem.initial());
        let mut o = Vec::new();
        sac.observe(&e, &mut o);
        assert_eq!(o.len(), OBSERVATION_DIM);
        assert!(o[..2 * JOINTS].iter().all(|&v| v == 0.0), "at rest: {o:?}");
        assert_eq!(&o[17..21], &[0.0, 0.0, 0.0, 1.0], "unrotated torso");
        let w = t.buttons[t.password[0]];
        assert_eq!(&o[27..29], &[w[0] - t.start[0], w[1] - t.start[1]]);
        for a in theta.chunks(SEGMENT_ACTIONS) {
            if SacEnv::done(&sac, &e) {
                break;
            }
            let (r1, r2) = (SacEnv::step(&sac, &mut e, a), Env::step(&cem, &mut s, a));
            assert_eq!(r1, r2, "same reward");
            assert_eq!(e.summary, s.summary, "same episode");
        }
        let whole = simulate(&t, &theta);
        assert_eq!(e.summary.presses, whole.presses);
        assert_eq!(e.summary.opened_at, whole.opened_at);
        o.clear();
        sac.observe(&e, &mut o);
        assert!(o.iter().all(|v| v.is_finite()));
        assert!(o[..JOINTS].iter().any(|&v| v != 0.0), "the joints moved");
        // The CEM-MPC's committed state carries its world: it simulated each step once, too.
        assert_eq!(sac.env.physics_steps(), cem.physics_steps());
        assert!(e.segments * t.segment_steps >= cem.physics_steps() as usize);
    }

    #[test]
    fn a_short_multitask_run_judges_every_task_and_repeats_itself() {
        let tasks = [task(1), task(8)];
        let settings = SacSettings {
            hidden: vec![16],
            batch_size: 8,
            learning_starts: 10,
            eval_every: 20,
            ..default_settings(3)
        };
        let go = || train(&tasks, PwReward::Shaped, &settings, &Budget::calls(40)).unwrap();
        let (a, b) = (go(), go());
        assert_eq!(a.sac.env_steps, 40);
        assert_eq!(a.sac.updates, 30);
        assert_eq!(a.sac.tasks.len(), 2);
        // Evaluations at 0 and 20 segments on both tasks (the one due at 40 would exceed the
        // budget: evaluations stop when it runs out).
        assert_eq!(
            a.sac
                .eval_series
                .iter()
                .map(|s| (s.task, s.env_steps))
                .collect::<Vec<_>>(),
            [(0, 0), (1, 0), (0, 20), (1, 20)]
        );
        assert_eq!(a.sac.returns, b.sac.returns);
        assert_eq!(a.physics_steps, b.physics_steps);
        assert!(a.physics_steps >= 40 * 50);
        let curve = |r: &PwSacResult| -> Vec<(u64, f64)> {
            r.sac
                .eval_series
                .iter()
                .map(|s| (s.env_steps, s.progress))
                .collect()
        };
        assert_eq!(curve(&a), curve(&b), "the same learning curve");
    }
}
