//! SAC's networks and its update, on burn's Flex CPU backend with autodiff (`f32`).
//!
//! The actor maps an observation through `[256, 256]` ReLU layers to the mean and the log
//! standard deviation (clamped to `[-20, 2]`) of a diagonal Gaussian over `u`; the action is
//! `a = tanh(u)` and its log-density is the Gaussian's minus `sum log(1 - tanh(u)^2 + 1e-6)`
//! (SB3's `SquashedDiagGaussianDistribution`). Each critic maps the concatenation of
//! observation and action through `[256, 256]` ReLU layers to one Q value. The pure pieces of
//! the update ([`squashed_sample`], [`td_target`], [`critic_loss`], [`alpha_loss`], [`polyak`])
//! are functions of their own so that tests check each one.

use super::{Batch, SacError, SacSettings};
use burn::module::{Module, Param};
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor, TensorData};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// The lower and upper clamp of the actor's log standard deviation (SB3's `LOG_STD_MIN/MAX`).
pub const LOG_STD_BOUNDS: (f32, f32) = (-20.0, 2.0);

/// The small number in the tanh correction of the log-density (SB3's `epsilon`).
pub const TANH_EPS: f32 = 1e-6;

/// A fully connected layer `y = x W + b`.
#[derive(Module, Debug)]
pub struct Linear {
    /// Weights, `inputs x outputs`.
    pub weight: Param<Tensor<2>>,
    /// Biases, `outputs`.
    pub bias: Param<Tensor<1>>,
}

impl Linear {
    /// A layer initialised as PyTorch's `nn.Linear`: weights and biases uniform in
    /// `±1/sqrt(inputs)`, drawn from `rng`.
    pub fn new(rng: &mut ChaCha8Rng, inputs: usize, outputs: usize, device: &Device) -> Self {
        let k = 1.0 / (inputs as f32).sqrt();
        let mut draw =
            |n: usize| -> Vec<f32> { (0..n).map(|_| rng.random_range(-k..=k)).collect() };
        let w = draw(inputs * outputs);
        let b = draw(outputs);
        Linear {
            weight: Param::from_data(TensorData::new(w, [inputs, outputs]), device),
            bias: Param::from_data(TensorData::new(b, [outputs]), device),
        }
    }

    /// `x W + b` for a batch `x` of rows.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        x.matmul(self.weight.val()) + self.bias.val().unsqueeze()
    }

    /// A copy with fresh parameter identities and no gradient (for a target network).
    fn detached_copy(&self, device: &Device) -> Self {
        Linear {
            weight: Param::from_data(self.weight.val().to_data(), device),
            bias: Param::from_data(self.bias.val().to_data(), device),
        }
        .no_grad()
    }
}

/// A multilayer perceptron with ReLU between layers and a linear output.
#[derive(Module, Debug)]
pub struct Mlp {
    /// The layers, input first.
    pub layers: Vec<Linear>,
}

impl Mlp {
    /// An MLP `inputs -> hidden... -> outputs`.
    pub fn new(
        rng: &mut ChaCha8Rng,
        inputs: usize,
        hidden: &[usize],
        outputs: usize,
        device: &Device,
    ) -> Self {
        let mut widths = vec![inputs];
        widths.extend_from_slice(hidden);
        widths.push(outputs);
        Mlp {
            layers: widths
                .windows(2)
                .map(|w| Linear::new(rng, w[0], w[1], device))
                .collect(),
        }
    }

    /// The network's output for a batch of rows.
    pub fn forward(&self, mut x: Tensor<2>) -> Tensor<2> {
        let last = self.layers.len() - 1;
        for (i, l) in self.layers.iter().enumerate() {
            x = l.forward(x);
            if i < last {
                x = relu(x);
            }
        }
        x
    }

    fn detached_copy(&self, device: &Device) -> Self {
        Mlp {
            layers: self
                .layers
                .iter()
                .map(|l| l.detached_copy(device))
                .collect(),
        }
    }
}

/// The twin critics.
#[derive(Module, Debug)]
pub struct Critics {
    /// The first Q network.
    pub q1: Mlp,
    /// The second Q network.
    pub q2: Mlp,
}

impl Critics {
    /// Both Q values of `(obs, action)` rows, `batch x 1` each.
    pub fn forward(&self, obs: Tensor<2>, action: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let x = Tensor::cat(vec![obs, action], 1);
        (self.q1.forward(x.clone()), self.q2.forward(x))
    }

    fn detached_copy(&self, device: &Device) -> Self {
        Critics {
            q1: self.q1.detached_copy(device),
            q2: self.q2.detached_copy(device),
        }
    }
}

/// A reparameterised sample of the squashed Gaussian: `a = tanh(mean + exp(log_std) * eps)`
/// and its log-density `log N(u; mean, std) - sum log(1 - a^2 + 1e-6)` per row (`batch x 1`).
/// `log_std` is clamped to [`LOG_STD_BOUNDS`] here.
pub fn squashed_sample(
    mean: Tensor<2>,
    log_std: Tensor<2>,
    eps: Tensor<2>,
) -> (Tensor<2>, Tensor<2>) {
    let log_std = log_std.clamp(LOG_STD_BOUNDS.0, LOG_STD_BOUNDS.1);
    let u = mean + log_std.clone().exp() * eps.clone();
    let a = u.tanh();
    let gauss = eps.powi_scalar(2) * -0.5 - log_std - 0.5 * std::f32::consts::TAU.ln();
    let corr = (a.clone().powi_scalar(2).neg() + (1.0 + TANH_EPS)).log();
    (a, (gauss - corr).sum_dim(1))
}

/// The critics' regression target `r + gamma * (1 - terminal) * (min(q1, q2) - alpha * logp)`,
/// all `batch x 1` (`alpha` a plain number: the coefficient is not learned through it).
pub fn td_target(
    reward: Tensor<2>,
    terminal: Tensor<2>,
    q1_next: Tensor<2>,
    q2_next: Tensor<2>,
    logp_next: Tensor<2>,
    alpha: f32,
    gamma: f32,
) -> Tensor<2> {
    let soft = q1_next.min_pair(q2_next) - logp_next * alpha;
    reward + (terminal.neg() + 1.0) * soft * gamma
}

/// SB3's critic loss `0.5 * (MSE(q1, y) + MSE(q2, y))`, a one-element tensor.
pub fn critic_loss(q1: Tensor<2>, q2: Tensor<2>, target: Tensor<2>) -> Tensor<1> {
    ((q1 - target.clone()).powi_scalar(2).mean() + (q2 - target).powi_scalar(2).mean()) * 0.5
}

/// SB3's entropy coefficient loss `-mean(log_alpha * (logp + target_entropy))`, `logp` taken
/// as a constant.
pub fn alpha_loss(log_alpha: Tensor<1>, logp: Tensor<2>, target_entropy: f32) -> Tensor<1> {
    let gap = (logp.detach() + target_entropy).mean();
    (log_alpha * gap).neg()
}

/// Polyak averaging `target = (1 - tau) * target + tau * online` of every parameter.
///
/// The new values are detached: without that each target parameter would be the output of
/// an autodiff operation on its previous value, a graph growing by one node per update that
/// burn's autodiff keeps alive (and the updates grew slower with it).
pub fn polyak(target: &mut Critics, online: &Critics, tau: f32) {
    for (t, o) in [(&mut target.q1, &online.q1), (&mut target.q2, &online.q2)] {
        for (tl, ol) in t.layers.iter_mut().zip(&o.layers) {
            let w = ol.weight.val().detach();
            tl.weight = tl
                .weight
                .clone()
                .map(|x| (x.detach() * (1.0 - tau) + w * tau).detach());
            let b = ol.bias.val().detach();
            tl.bias = tl
                .bias
                .clone()
                .map(|x| (x.detach() * (1.0 - tau) + b * tau).detach());
        }
    }
}

/// What one update computed (before its steps).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UpdateStats {
    /// The critic loss.
    pub critic_loss: f32,
    /// The actor loss `mean(alpha * logp - min Q)`.
    pub actor_loss: f32,
    /// The entropy coefficient used in this update.
    pub alpha: f32,
    /// The mean log-probability of the policy's actions on the batch.
    pub logp: f32,
}

/// SAC's learner: actor, critics, target critics, `log alpha` and their Adam optimisers.
pub struct Agent {
    device: Device,
    obs_dim: usize,
    act_dim: usize,
    actor: Mlp,
    critics: Critics,
    target: Critics,
    log_alpha: Param<Tensor<1>>,
    actor_opt: ModuleOptimizer,
    critic_opt: ModuleOptimizer,
    alpha_opt: ModuleOptimizer,
    lr: f64,
    gamma: f32,
    tau: f32,
    target_entropy: f32,
}

/// Adam as PyTorch's defaults (`betas = (0.9, 0.999)`, `eps = 1e-8`, no weight decay).
fn adam() -> ModuleOptimizer {
    AdamConfig::new()
        .with_beta_1(0.9)
        .with_beta_2(0.999)
        .with_epsilon(1e-8)
        .init()
}

impl Agent {
    /// Fresh networks (weights drawn from `rng`), targets equal to the critics, `alpha` the
    /// settings' initial value.
    pub fn new(
        obs_dim: usize,
        act_dim: usize,
        settings: &SacSettings,
        rng: &mut ChaCha8Rng,
    ) -> Result<Self, SacError> {
        settings.validate()?;
        let device = Device::flex().autodiff();
        let actor = Mlp::new(rng, obs_dim, &settings.hidden, 2 * act_dim, &device);
        let critics = Critics {
            q1: Mlp::new(rng, obs_dim + act_dim, &settings.hidden, 1, &device),
            q2: Mlp::new(rng, obs_dim + act_dim, &settings.hidden, 1, &device),
        };
        let target = critics.detached_copy(&device);
        let log_alpha = Param::from_data(
            TensorData::new(vec![settings.init_alpha.ln() as f32], [1]),
            &device,
        );
        Ok(Agent {
            device,
            obs_dim,
            act_dim,
            actor,
            critics,
            target,
            log_alpha,
            actor_opt: adam(),
            critic_opt: adam(),
            alpha_opt: adam(),
            lr: settings.learning_rate,
            gamma: settings.gamma as f32,
            tau: settings.tau as f32,
            target_entropy: settings.target_entropy.unwrap_or(-(act_dim as f64)) as f32,
        })
    }

    fn rows(&self, data: &[f32], cols: usize) -> Tensor<2> {
        Tensor::from_data(
            TensorData::new(data.to_vec(), [data.len() / cols.max(1), cols]),
            &self.device,
        )
    }

    /// The actor's mean and log standard deviation for a batch of observations.
    fn policy(&self, obs: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let out = self.actor.forward(obs);
        let a = self.act_dim;
        (out.clone().narrow(1, 0, a), out.narrow(1, a, a))
    }

    /// The policy's action for one observation, in `[-1, 1]`: a sample with the standard
    /// normal noise `eps` (`act_dim` numbers), or the deterministic `tanh(mean)` for `None`.
    pub fn act(&self, obs: &[f32], eps: Option<&[f32]>) -> Vec<f32> {
        let (mean, log_std) = self.policy(self.rows(obs, self.obs_dim).detach());
        let a = match eps {
            Some(e) => squashed_sample(mean, log_std, self.rows(e, self.act_dim)).0,
            None => mean.tanh(),
        };
        a.into_data().try_into_vec::<f32>().unwrap_or_default()
    }

    /// The current entropy coefficient.
    pub fn alpha(&self) -> f32 {
        self.log_alpha.val().exp().into_scalar::<f32>()
    }

    /// The Q values of the online critics for one `(obs, action)`.
    pub fn q(&self, obs: &[f32], action: &[f32]) -> (f32, f32) {
        let (q1, q2) = self.critics.forward(
            self.rows(obs, self.obs_dim).detach(),
            self.rows(action, self.act_dim).detach(),
        );
        (q1.into_scalar::<f32>(), q2.into_scalar::<f32>())
    }

    /// One gradient step of entropy coefficient, critics and actor, then the Polyak update of
    /// the targets, in SB3's order. `noise` holds `2 * batch * act_dim` standard normal numbers:
    /// the first half for the policy's actions on the batch, the second for the next actions.
    pub fn update(&mut self, batch: &Batch, noise: &[f32]) -> UpdateStats {
        let (o, a, n) = (self.obs_dim, self.act_dim, batch.size);
        let obs = self.rows(&batch.obs, o);
        let next_obs = self.rows(&batch.next_obs, o);
        let actions = self.rows(&batch.actions, a);
        let rewards = self.rows(&batch.rewards, 1);
        let terminal = self.rows(&batch.terminal, 1);
        let (eps_pi, eps_next) = noise.split_at(n * a);
        let eps_pi = self.rows(eps_pi, a);
        let eps_next = self.rows(eps_next, a);

        // The policy on the batch, then the entropy coefficient with its value before the step.
        let (mean, log_std) = self.policy(obs.clone());
        let (pi_actions, logp) = squashed_sample(mean, log_std, eps_pi);
        let alpha = self.alpha();
        let la = alpha_loss(self.log_alpha.val(), logp.clone(), self.target_entropy);
        let grads = GradientsParams::from_grads(la.backward(), &self.log_alpha);
        self.log_alpha = self.alpha_opt.step(self.lr, self.log_alpha.clone(), grads);

        // The target, without gradients.
        let (next_mean, next_log_std) = self.policy(next_obs.clone().detach());
        let (next_actions, next_logp) = squashed_sample(next_mean, next_log_std, eps_next);
        let (t1, t2) = self.target.forward(next_obs, next_actions.detach());
        let y = td_target(
            rewards,
            terminal,
            t1,
            t2,
            next_logp.detach(),
            alpha,
            self.gamma,
        )
        .detach();

        // The critics.
        let (q1, q2) = self.critics.forward(obs.clone(), actions);
        let lc = critic_loss(q1, q2, y);
        let critic_loss_value = lc.clone().into_scalar::<f32>();
        let grads = GradientsParams::from_grads(lc.backward(), &self.critics);
        self.critics = self.critic_opt.step(self.lr, self.critics.clone(), grads);

        // The actor, against the updated critics.
        let (q1, q2) = self.critics.forward(obs, pi_actions);
        let logp_mean = logp.clone().mean().into_scalar::<f32>();
        let lp = (logp * alpha - q1.min_pair(q2)).mean();
        let actor_loss = lp.clone().into_scalar::<f32>();
        let grads = GradientsParams::from_grads(lp.backward(), &self.actor);
        self.actor = self.actor_opt.step(self.lr, self.actor.clone(), grads);

        polyak(&mut self.target, &self.critics, self.tau);
        UpdateStats {
            critic_loss: critic_loss_value,
            actor_loss,
            alpha,
            logp: logp_mean,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn dev() -> Device {
        Device::flex().autodiff()
    }

    fn t2(v: &[f32], rows: usize) -> Tensor<2> {
        Tensor::from_data(TensorData::new(v.to_vec(), [rows, v.len() / rows]), &dev())
    }

    fn vec2(t: Tensor<2>) -> Vec<f32> {
        t.into_data().try_into_vec::<f32>().unwrap()
    }

    /// `log p(a)` of the squashed Gaussian at the action `a` (1-D), from [`squashed_sample`].
    fn logp_at(mean: f32, log_std: f32, a: f64) -> (f64, f64) {
        let eps = ((a.atanh() - f64::from(mean)) / f64::from(log_std).exp()) as f32;
        let (act, lp) = squashed_sample(t2(&[mean], 1), t2(&[log_std], 1), t2(&[eps], 1));
        (f64::from(vec2(act)[0]), f64::from(vec2(lp)[0]))
    }

    #[test]
    fn squashed_log_prob_matches_a_numeric_density() {
        for (mean, log_std) in [(0.0f32, 0.0f32), (0.7, -0.5), (-1.2, 0.3)] {
            // Pointwise: the density of a = tanh(u), u ~ N(mean, std), is N(atanh a) times
            // d atanh / da, here by central differences of atanh.
            let sd = f64::from(log_std).exp();
            for a in [-0.9, -0.3, 0.0, 0.45, 0.8] {
                let (act, lp) = logp_at(mean, log_std, a);
                assert!((act - a).abs() < 1e-5, "{act} vs {a}");
                let h = 1e-5;
                let jac = ((a + h).atanh() - (a - h).atanh()) / (2.0 * h);
                let z = (a.atanh() - f64::from(mean)) / sd;
                let gauss = (-0.5 * z * z).exp() / (sd * std::f64::consts::TAU.sqrt());
                let numeric = (gauss * jac).ln();
                assert!((lp - numeric).abs() < 2e-3, "a {a}: {lp} vs {numeric}");
            }
            // Globally: the density integrates to 1 over (-1, 1) (midpoint rule).
            let n = 4000;
            let mass: f64 = (0..n)
                .map(|i| {
                    let a = -1.0 + (i as f64 + 0.5) * 2.0 / n as f64;
                    logp_at(mean, log_std, a).1.exp() * 2.0 / n as f64
                })
                .sum();
            assert!(
                (mass - 1.0).abs() < 0.01,
                "mass {mass} for {mean}, {log_std}"
            );
        }
        // Two components: the log-densities add.
        let (_, lp) = squashed_sample(t2(&[0.2, -0.4], 1), t2(&[0.1, -0.3], 1), t2(&[0.5, 1.5], 1));
        let one = |m: f32, s: f32, e: f32| {
            let (_, l) = squashed_sample(t2(&[m], 1), t2(&[s], 1), t2(&[e], 1));
            vec2(l)[0]
        };
        let sum = one(0.2, 0.1, 0.5) + one(-0.4, -0.3, 1.5);
        assert!((vec2(lp)[0] - sum).abs() < 1e-5);
        // The log standard deviation is clamped to [-20, 2]: 5 acts as 2.
        let (a5, _) = squashed_sample(t2(&[0.0], 1), t2(&[5.0], 1), t2(&[0.1], 1));
        let (a2, _) = squashed_sample(t2(&[0.0], 1), t2(&[2.0], 1), t2(&[0.1], 1));
        assert_eq!(vec2(a5), vec2(a2));
    }

    #[test]
    fn the_twin_target_takes_the_smaller_critic_and_stops_at_terminals() {
        let y = td_target(
            t2(&[1.0, 2.0, -1.0], 3),
            t2(&[0.0, 1.0, 0.0], 3),
            t2(&[3.0, 5.0, -2.0], 3),
            t2(&[4.0, 1.0, -3.0], 3),
            t2(&[0.5, 0.2, -1.0], 3),
            0.1,
            0.9,
        );
        let y = vec2(y);
        let want = [
            1.0 + 0.9 * (3.0 - 0.1 * 0.5),
            2.0,
            -1.0 + 0.9 * (-3.0 + 0.1 * 1.0),
        ];
        for (g, w) in y.iter().zip(want) {
            assert!((g - w).abs() < 1e-6, "{y:?} vs {want:?}");
        }
        let l = critic_loss(t2(&[1.0, 2.0], 2), t2(&[0.0, 4.0], 2), t2(&[1.0, 1.0], 2));
        // 0.5 * (mean(0, 1) + mean(1, 9)) = 0.5 * (0.5 + 5).
        assert!((l.into_scalar::<f32>() - 2.75).abs() < 1e-6);
    }

    fn values(c: &Critics) -> Vec<f32> {
        let mut v = Vec::new();
        for m in [&c.q1, &c.q2] {
            for l in &m.layers {
                v.extend(l.weight.val().into_data().try_into_vec::<f32>().unwrap());
                v.extend(l.bias.val().into_data().try_into_vec::<f32>().unwrap());
            }
        }
        v
    }

    #[test]
    fn polyak_moves_the_target_by_tau() {
        let d = dev();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let make = |rng: &mut ChaCha8Rng| Critics {
            q1: Mlp::new(rng, 3, &[4], 1, &d),
            q2: Mlp::new(rng, 3, &[4], 1, &d),
        };
        let online = make(&mut rng);
        let mut target = make(&mut rng);
        let (before, on) = (values(&target), values(&online));
        assert_ne!(before, on);
        polyak(&mut target, &online, 0.25);
        let after = values(&target);
        for ((a, b), o) in after.iter().zip(&before).zip(&on) {
            assert!((a - (0.75 * b + 0.25 * o)).abs() < 1e-6);
        }
        polyak(&mut target, &online, 1.0);
        assert_eq!(values(&target), on, "tau 1 copies");
        polyak(&mut target, &make(&mut rng), 0.0);
        assert_eq!(values(&target), on, "tau 0 keeps");
    }

    #[test]
    fn the_entropy_coefficient_rises_when_the_policy_is_too_certain() {
        let d = dev();
        for (logp, rises) in [(3.0f32, true), (-5.0, false)] {
            let log_alpha =
                Tensor::<1>::from_data(TensorData::new(vec![0.0f32], [1]), &d).require_grad();
            // One action dimension: target entropy -1; entropy estimate -logp.
            let loss = alpha_loss(log_alpha.clone(), t2(&[logp, logp], 2), -1.0);
            let grads = loss.backward();
            let g = log_alpha
                .grad(&grads)
                .unwrap()
                .into_data()
                .try_into_vec::<f32>()
                .unwrap()[0];
            assert!((g + (logp - 1.0)).abs() < 1e-6, "gradient {g}");
            // Gradient descent moves log alpha against the gradient.
            assert_eq!(-g > 0.0, rises, "logp {logp}: gradient {g}");
        }
        // And the agent's own step does so: a fresh policy on a 1-D task has logp well below
        // 1 (entropy above the target -1)... so alpha falls from 1 in its first update.
        let settings = SacSettings {
            hidden: vec![8],
            batch_size: 4,
            ..SacSettings::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut agent = Agent::new(2, 1, &settings, &mut rng).unwrap();
        let mut buf = crate::sac::ReplayBuffer::new(8, 2, 1);
        for k in 0..4 {
            let x = k as f32 * 0.1;
            buf.push(&[x, -x], &[0.5], 1.0, &[x + 0.1, -x], false);
        }
        let batch = buf.sample(4, &mut rng).unwrap();
        let stats = agent.update(&batch, &[0.3, -0.2, 0.1, 0.9, -1.0, 0.4, 0.0, 0.2]);
        assert_eq!(stats.alpha, 1.0, "the update uses alpha before its step");
        assert!(stats.logp < 1.0, "{stats:?}");
        assert!(agent.alpha() < 1.0, "alpha {}", agent.alpha());
        assert!(stats.critic_loss.is_finite() && stats.actor_loss.is_finite());
    }
}
