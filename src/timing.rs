//! What the bench binaries in `benches/` share: interleaved timing of variants (so that machine
//! noise hits all of them alike) and deterministic inputs.

use std::time::{Duration, Instant};

/// Runs `reps` rounds; each round runs every variant `inner` times in turn. Returns the median
/// time of one run of each variant, in the order given.
pub fn compare(reps: usize, inner: usize, variants: &mut [&mut dyn FnMut()]) -> Vec<Duration> {
    let inner = inner.max(1);
    let mut times: Vec<Vec<Duration>> = vec![Vec::new(); variants.len()];
    for _ in 0..reps.max(1) {
        for (k, f) in variants.iter_mut().enumerate() {
            let t = Instant::now();
            for _ in 0..inner {
                f();
            }
            times[k].push(t.elapsed() / inner as u32);
        }
    }
    times
        .into_iter()
        .map(|mut v| {
            v.sort();
            v[v.len() / 2]
        })
        .collect()
}

/// `n` numbers in `[-1, 1)` from a fixed linear congruential sequence: the same thetas on every
/// machine and run.
pub fn uniform_theta(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compare_runs_every_variant_and_thetas_repeat_within_range() {
        let (mut a, mut b) = (0, 0);
        let t = compare(3, 2, &mut [&mut || a += 1, &mut || b += 1]);
        assert_eq!((t.len(), a, b), (2, 6, 6));
        let th = uniform_theta(1000, 7);
        assert_eq!(th, uniform_theta(1000, 7));
        assert_ne!(th, uniform_theta(1000, 8));
        assert!(th.iter().all(|x| (-1.0..1.0).contains(x)));
    }
}
