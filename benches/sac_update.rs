//! The time of one SAC update in the project's SAC (`pylic_cases::sac::net::Agent::update`,
//! burn's Flex backend, one thread): SB3's sizes (observation 8, action 2, batch 256,
//! `[256, 256]`) and the tiny task's (`[32, 32]`, batch 64), plus the policy's one action.
//!
//! ```sh
//! cargo bench --bench sac_update
//! ```
//!
//! Prints the median of interleaved rounds per variant and the 1-minute load average.

use pylic_cases::cli::load_average;
use pylic_cases::sac::net::Agent;
use pylic_cases::sac::{ReplayBuffer, SacSettings};
use pylic_cases::timing::compare;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// An agent of `hidden` layers and a buffer of 1000 random transitions.
fn setup(hidden: &[usize], batch: usize) -> (Agent, ReplayBuffer, SacSettings, ChaCha8Rng) {
    let (o, a) = (8, 2);
    let settings = SacSettings {
        hidden: hidden.to_vec(),
        batch_size: batch,
        ..SacSettings::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let agent = Agent::new(o, a, &settings, &mut rng).expect("valid settings");
    let mut buffer = ReplayBuffer::new(10_000, o, a);
    for _ in 0..1000 {
        let mut v =
            |n: usize| -> Vec<f32> { (0..n).map(|_| rng.random_range(-1.0..1.0)).collect() };
        let (s, act, next) = (v(o), v(a), v(o));
        buffer.push(&s, &act, 0.1, &next, false);
    }
    (agent, buffer, settings, rng)
}

/// One update on a batch sampled from `buf`.
fn step(agent: &mut Agent, buf: &ReplayBuffer, s: &SacSettings, rng: &mut ChaCha8Rng) {
    let batch = buf.sample(s.batch_size, rng).expect("buffer filled");
    let noise: Vec<f32> = (0..2 * s.batch_size * 2)
        .map(|_| rng.random_range(-1.0..1.0))
        .collect();
    agent.update(&batch, &noise);
}

fn main() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("one thread");
    pool.install(|| {
        let load = load_average();
        let (mut big, big_buf, big_s, mut rng1) = setup(&[256, 256], 256);
        let (mut tiny, tiny_buf, tiny_s, mut rng2) = setup(&[32, 32], 64);
        let obs = [0.1f32; 8];
        let act_agent = setup(&[256, 256], 256).0;
        let times = compare(
            5,
            10,
            &mut [
                &mut || step(&mut big, &big_buf, &big_s, &mut rng1),
                &mut || step(&mut tiny, &tiny_buf, &tiny_s, &mut rng2),
                &mut || {
                    std::hint::black_box(act_agent.act(&obs, None));
                },
            ],
        );
        println!(
            "SAC on burn Flex, one thread, load {:.2} at the start, {:.2} at the end",
            load.unwrap_or(f64::NAN),
            load_average().unwrap_or(f64::NAN)
        );
        // Does an update get slower as updates accumulate? (It did while the Polyak update
        // kept an autodiff graph of every target parameter's history.)
        let (mut agent, buf, s, mut rng) = setup(&[256, 256], 256);
        let mut spans = Vec::new();
        for _ in 0..6 {
            let t = std::time::Instant::now();
            for _ in 0..50 {
                step(&mut agent, &buf, &s, &mut rng);
            }
            spans.push(t.elapsed().as_secs_f64() * 1e3 / 50.0);
        }
        let spans: Vec<String> = spans.iter().map(|m| format!("{m:.1}")).collect();
        println!(
            "update, [256, 256], batch 256, mean ms over updates 1-50, 51-100, ..., 251-300: {}",
            spans.join(", ")
        );
        for (name, t) in [
            "update, obs 8, act 2, batch 256, [256, 256]",
            "update, obs 8, act 2, batch 64, [32, 32]",
            "act (deterministic), [256, 256]",
        ]
        .iter()
        .zip(times)
        {
            println!(
                "{name}: {:.2} ms (median of 5 rounds of 10)",
                t.as_secs_f64() * 1e3
            );
        }
    });
}
