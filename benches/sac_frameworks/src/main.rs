//! One SB3-sized SAC update (obs 8, act 2, batch 256, [256, 256] ReLU actor and twin critics,
//! Adam on actor, critics and log alpha, Polyak target update), timed on burn (Flex) and on
//! candle (CPU), interleaved rounds, one thread (a 1-thread rayon pool; RAYON_NUM_THREADS=1).
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

const OBS: usize = 8;
const ACT: usize = 2;
const H: usize = 256;
const B: usize = 256;

fn randn(rng: &mut ChaCha8Rng, n: usize) -> Vec<f32> {
    (0..n)
        .map(|_| {
            let u1: f64 = rng.random::<f64>().max(1e-300);
            let u2: f64 = rng.random();
            ((-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()) as f32
        })
        .collect()
}
fn uni(rng: &mut ChaCha8Rng, n: usize, k: f32) -> Vec<f32> {
    (0..n).map(|_| rng.random_range(-k..k)).collect()
}

mod bu {
    use super::*;
    use burn::module::{Module, Param};
    use burn::optim::{AdamConfig, GradientsParams};
    use burn::tensor::activation::relu;
    use burn::tensor::{Device, Tensor, TensorData};

    #[derive(Module, Debug)]
    pub struct Lin {
        w: Param<Tensor<2>>,
        b: Param<Tensor<1>>,
    }
    impl Lin {
        fn new(rng: &mut ChaCha8Rng, i: usize, o: usize, d: &Device) -> Self {
            let k = 1.0 / (i as f32).sqrt();
            Lin {
                w: Param::from_data(TensorData::new(uni(rng, i * o, k), [i, o]), d),
                b: Param::from_data(TensorData::new(uni(rng, o, k), [o]), d),
            }
        }
        fn f(&self, x: Tensor<2>) -> Tensor<2> {
            x.matmul(self.w.val()) + self.b.val().unsqueeze()
        }
    }
    #[derive(Module, Debug)]
    pub struct Mlp {
        l: Vec<Lin>,
    }
    impl Mlp {
        fn new(rng: &mut ChaCha8Rng, i: usize, o: usize, d: &Device) -> Self {
            Mlp { l: vec![Lin::new(rng, i, H, d), Lin::new(rng, H, H, d), Lin::new(rng, H, o, d)] }
        }
        fn f(&self, x: Tensor<2>) -> Tensor<2> {
            let x = relu(self.l[0].f(x));
            let x = relu(self.l[1].f(x));
            self.l[2].f(x)
        }
    }
    #[derive(Module, Debug)]
    pub struct Twin {
        q1: Mlp,
        q2: Mlp,
    }
    pub struct Sac {
        d: Device,
        actor: Mlp,
        critic: Twin,
        target: Twin,
        log_alpha: Param<Tensor<1>>,
        oa: burn::optim::ModuleOptimizer,
        oc: burn::optim::ModuleOptimizer,
        ol: burn::optim::ModuleOptimizer,
    }
    fn sample(actor: &Mlp, s: Tensor<2>, eps: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let out = actor.f(s);
        let mu = out.clone().narrow(1, 0, ACT);
        let ls = out.narrow(1, ACT, ACT).clamp(-20.0, 2.0);
        let u = mu + ls.clone().exp() * eps.clone();
        let a = u.tanh();
        let logp = (eps.powi_scalar(2) * -0.5 - ls - 0.5 * (std::f32::consts::TAU).ln()
            - (a.clone().powi_scalar(2).neg() + 1.0 + 1e-6).log())
        .sum_dim(1);
        (a, logp)
    }
    impl Sac {
        pub fn new(seed: u64) -> Self {
            let d = Device::flex().autodiff();
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let actor = Mlp::new(&mut rng, OBS, 2 * ACT, &d);
            let critic = Twin { q1: Mlp::new(&mut rng, OBS + ACT, 1, &d), q2: Mlp::new(&mut rng, OBS + ACT, 1, &d) };
            let target = critic.clone().no_grad();
            let log_alpha = Param::from_data(TensorData::new(vec![0.0f32], [1]), &d);
            Sac { d, actor, critic, target, log_alpha,
                oa: AdamConfig::new().with_epsilon(1e-8).init(),
                oc: AdamConfig::new().with_epsilon(1e-8).init(),
                ol: AdamConfig::new().with_epsilon(1e-8).init() }
        }
        pub fn update(&mut self, rng: &mut ChaCha8Rng) -> f32 {
            let d = &self.d;
            let t = |v: Vec<f32>, r: usize, c: usize| Tensor::<2>::from_data(TensorData::new(v, [r, c]), d);
            let s = t(randn(rng, B * OBS), B, OBS);
            let a = t(uni(rng, B * ACT, 1.0), B, ACT);
            let r = t(randn(rng, B), B, 1);
            let s2 = t(randn(rng, B * OBS), B, OBS);
            let e1 = t(randn(rng, B * ACT), B, ACT);
            let e2 = t(randn(rng, B * ACT), B, ACT);
            let alpha = self.log_alpha.val().exp().detach();
            // critic target
            let (a2, lp2) = sample(&self.actor, s2.clone(), e2);
            let x2 = Tensor::cat(vec![s2, a2], 1);
            let qt = self.target.q1.f(x2.clone()).min_pair(self.target.q2.f(x2));
            let y = (r + (qt - lp2 * alpha.clone().unsqueeze()) * 0.99).detach();
            let x = Tensor::cat(vec![s.clone(), a], 1);
            let lc = ((self.critic.q1.f(x.clone()) - y.clone()).powi_scalar(2).mean()
                + (self.critic.q2.f(x) - y).powi_scalar(2).mean()) * 0.5;
            let g = lc.backward();
            let g = GradientsParams::from_grads(g, &self.critic);
            self.critic = self.oc.step(3e-4, self.critic.clone(), g);
            // actor
            let (pa, lp) = sample(&self.actor, s.clone(), e1);
            let xa = Tensor::cat(vec![s, pa], 1);
            let q = self.critic.q1.f(xa.clone()).min_pair(self.critic.q2.f(xa));
            let la = (lp.clone() * alpha.unsqueeze() - q).mean();
            let g = la.backward();
            let g = GradientsParams::from_grads(g, &self.actor);
            self.actor = self.oa.step(3e-4, self.actor.clone(), g);
            // alpha
            let ll = (self.log_alpha.val() * (lp.detach() + 2.0).mean().neg()).mean();
            let g = ll.backward();
            let g = GradientsParams::from_grads(g, &self.log_alpha);
            self.log_alpha = self.ol.step(3e-4, self.log_alpha.clone(), g);
            // polyak
            let tau = 0.005f32;
            for (tm, cm) in [(&mut self.target.q1, &self.critic.q1), (&mut self.target.q2, &self.critic.q2)] {
                for (tl, cl) in tm.l.iter_mut().zip(&cm.l) {
                    let cw = cl.w.val().detach();
                    tl.w = tl.w.clone().map(|t| t * (1.0 - tau) + cw * tau);
                    let cb = cl.b.val().detach();
                    tl.b = tl.b.clone().map(|t| t * (1.0 - tau) + cb * tau);
                }
            }
            lc.into_scalar()
        }
    }
}

mod ca {
    use super::*;
    use candle_core::{DType, Device, Tensor, Var, D};
    use candle_nn::{AdamW, Optimizer, ParamsAdamW};

    struct Lin { w: Var, b: Var }
    impl Lin {
        fn new(rng: &mut ChaCha8Rng, i: usize, o: usize) -> Self {
            let k = 1.0 / (i as f32).sqrt();
            let d = &Device::Cpu;
            Lin { w: Var::from_tensor(&Tensor::from_vec(uni(rng, i * o, k), (i, o), d).unwrap()).unwrap(),
                  b: Var::from_tensor(&Tensor::from_vec(uni(rng, o, k), o, d).unwrap()).unwrap() }
        }
        fn f(&self, x: &Tensor) -> Tensor { x.matmul(self.w.as_tensor()).unwrap().broadcast_add(self.b.as_tensor()).unwrap() }
    }
    struct Mlp { l: Vec<Lin> }
    impl Mlp {
        fn new(rng: &mut ChaCha8Rng, i: usize, o: usize) -> Self { Mlp { l: vec![Lin::new(rng, i, H), Lin::new(rng, H, H), Lin::new(rng, H, o)] } }
        fn f(&self, x: &Tensor) -> Tensor {
            let x = self.l[0].f(x).relu().unwrap();
            let x = self.l[1].f(&x).relu().unwrap();
            self.l[2].f(&x)
        }
        fn vars(&self) -> Vec<Var> { self.l.iter().flat_map(|l| [l.w.clone(), l.b.clone()]).collect() }
    }
    pub struct Sac { actor: Mlp, q1: Mlp, q2: Mlp, t1: Mlp, t2: Mlp, log_alpha: Var, oa: AdamW, oc: AdamW, ol: AdamW }
    fn sample(actor: &Mlp, s: &Tensor, eps: &Tensor) -> (Tensor, Tensor) {
        let out = actor.f(s);
        let mu = out.narrow(1, 0, ACT).unwrap();
        let ls = out.narrow(1, ACT, ACT).unwrap().clamp(-20f32, 2f32).unwrap();
        let u = (mu + (ls.exp().unwrap() * eps).unwrap()).unwrap();
        let a = u.tanh().unwrap();
        let corr = a.sqr().unwrap().affine(-1.0, 1.0 + 1e-6).unwrap().log().unwrap();
        let lp = (((eps.sqr().unwrap() * -0.5).unwrap() - ls).unwrap() - 0.5 * std::f64::consts::TAU.ln()).unwrap();
        let lp = (lp - corr).unwrap().sum_keepdim(D::Minus1).unwrap();
        (a, lp)
    }
    impl Sac {
        pub fn new(seed: u64) -> Self {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let actor = Mlp::new(&mut rng, OBS, 2 * ACT);
            let q1 = Mlp::new(&mut rng, OBS + ACT, 1);
            let q2 = Mlp::new(&mut rng, OBS + ACT, 1);
            let cp = |m: &Mlp| Mlp { l: m.l.iter().map(|l| Lin { w: Var::from_tensor(&l.w.as_tensor().copy().unwrap()).unwrap(), b: Var::from_tensor(&l.b.as_tensor().copy().unwrap()).unwrap() }).collect() };
            let (t1, t2) = (cp(&q1), cp(&q2));
            let log_alpha = Var::from_tensor(&Tensor::zeros(1, DType::F32, &Device::Cpu).unwrap()).unwrap();
            let p = ParamsAdamW { lr: 3e-4, beta1: 0.9, beta2: 0.999, eps: 1e-8, weight_decay: 0.0 };
            let oa = AdamW::new(actor.vars(), p.clone()).unwrap();
            let oc = AdamW::new([q1.vars(), q2.vars()].concat(), p.clone()).unwrap();
            let ol = AdamW::new(vec![log_alpha.clone()], p).unwrap();
            Sac { actor, q1, q2, t1, t2, log_alpha, oa, oc, ol }
        }
        pub fn update(&mut self, rng: &mut ChaCha8Rng) -> f32 {
            let d = &Device::Cpu;
            let t = |v: Vec<f32>, r: usize, c: usize| Tensor::from_vec(v, (r, c), d).unwrap();
            let s = t(randn(rng, B * OBS), B, OBS);
            let a = t(uni(rng, B * ACT, 1.0), B, ACT);
            let r = t(randn(rng, B), B, 1);
            let s2 = t(randn(rng, B * OBS), B, OBS);
            let e1 = t(randn(rng, B * ACT), B, ACT);
            let e2 = t(randn(rng, B * ACT), B, ACT);
            let alpha = self.log_alpha.as_tensor().exp().unwrap().detach();
            let (a2, lp2) = sample(&self.actor, &s2, &e2);
            let x2 = Tensor::cat(&[&s2, &a2], 1).unwrap();
            let qt = self.t1.f(&x2).minimum(&self.t2.f(&x2)).unwrap();
            let y = (r + ((qt - lp2.broadcast_mul(&alpha).unwrap()).unwrap() * 0.99).unwrap()).unwrap().detach();
            let x = Tensor::cat(&[&s, &a], 1).unwrap();
            let l1 = (self.q1.f(&x) - &y).unwrap().sqr().unwrap().mean_all().unwrap();
            let l2 = (self.q2.f(&x) - &y).unwrap().sqr().unwrap().mean_all().unwrap();
            let lc = ((l1 + l2).unwrap() * 0.5).unwrap();
            self.oc.backward_step(&lc).unwrap();
            let (pa, lp) = sample(&self.actor, &s, &e1);
            let xa = Tensor::cat(&[&s, &pa], 1).unwrap();
            let q = self.q1.f(&xa).minimum(&self.q2.f(&xa)).unwrap();
            let la = (lp.broadcast_mul(&alpha).unwrap() - q).unwrap().mean_all().unwrap();
            self.oa.backward_step(&la).unwrap();
            let m = (lp.detach() + 2.0).unwrap().mean_all().unwrap();
            let ll = (self.log_alpha.as_tensor().broadcast_mul(&m).unwrap().neg().unwrap()).mean_all().unwrap();
            self.ol.backward_step(&ll).unwrap();
            let tau = 0.005;
            for (tm, cm) in [(&self.t1, &self.q1), (&self.t2, &self.q2)] {
                for (tl, cl) in tm.l.iter().zip(&cm.l) {
                    for (tv, cv) in [(&tl.w, &cl.w), (&tl.b, &cl.b)] {
                        let n = ((tv.as_tensor() * (1.0 - tau)).unwrap() + (cv.as_tensor() * tau).unwrap()).unwrap();
                        tv.set(&n).unwrap();
                    }
                }
            }
            lc.to_scalar::<f32>().unwrap()
        }
    }
}

fn main() {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    pool.install(|| {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut b = bu::Sac::new(0);
        let mut c = ca::Sac::new(0);
        for _ in 0..5 { b.update(&mut rng); c.update(&mut rng); }
        let (mut tb, mut tc) = (Vec::new(), Vec::new());
        for _round in 0..5 {
            let t = Instant::now();
            for _ in 0..20 { b.update(&mut rng); }
            tb.push(t.elapsed().as_secs_f64() * 1e3 / 20.0);
            let t = Instant::now();
            for _ in 0..20 { c.update(&mut rng); }
            tc.push(t.elapsed().as_secs_f64() * 1e3 / 20.0);
        }
        tb.sort_by(f64::total_cmp); tc.sort_by(f64::total_cmp);
        println!("burn 0.22 Flex: per-round ms/update {tb:.2?}, median {:.2}", tb[2]);
        println!("candle 0.11 CPU: per-round ms/update {tc:.2?}, median {:.2}", tc[2]);
        println!("ratio candle/burn (medians) {:.2}", tc[2] / tb[2]);
    });
}
