//! The replay buffer: a ring of transitions, sampled uniformly with replacement from our own
//! seeded generator (as SB3's `ReplayBuffer.sample`, which draws indices with replacement).

use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// A fixed-capacity ring of transitions `(obs, action, reward, next obs, terminal)`, stored flat
/// in `f32` (the networks' precision).
#[derive(Clone, Debug)]
pub struct ReplayBuffer {
    obs_dim: usize,
    act_dim: usize,
    capacity: usize,
    len: usize,
    next: usize,
    obs: Vec<f32>,
    actions: Vec<f32>,
    rewards: Vec<f32>,
    next_obs: Vec<f32>,
    terminal: Vec<f32>,
}

/// A sampled minibatch, flat and row-major (`batch x dim`).
#[derive(Clone, Debug, PartialEq)]
pub struct Batch {
    /// Rows sampled.
    pub size: usize,
    /// Observations, `size x obs_dim`.
    pub obs: Vec<f32>,
    /// Actions in `[-1, 1]` (the policy's squashed space), `size x act_dim`.
    pub actions: Vec<f32>,
    /// Rewards, `size`.
    pub rewards: Vec<f32>,
    /// Next observations, `size x obs_dim`.
    pub next_obs: Vec<f32>,
    /// 1 where the transition ended the episode by reaching the task's end (no bootstrap),
    /// 0 otherwise (including time-limit truncation, as SB3's `handle_timeout_termination`).
    pub terminal: Vec<f32>,
}

impl ReplayBuffer {
    /// An empty buffer of `capacity` transitions (at least 1) with the given dimensions.
    /// Storage grows as transitions arrive, up to the capacity.
    pub fn new(capacity: usize, obs_dim: usize, act_dim: usize) -> Self {
        ReplayBuffer {
            obs_dim,
            act_dim,
            capacity: capacity.max(1),
            len: 0,
            next: 0,
            obs: Vec::new(),
            actions: Vec::new(),
            rewards: Vec::new(),
            next_obs: Vec::new(),
            terminal: Vec::new(),
        }
    }

    /// Transitions stored.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Stores one transition, overwriting the oldest once full. Slices must have the buffer's
    /// dimensions (checked in debug builds; the trainer always passes them so).
    pub fn push(&mut self, obs: &[f32], action: &[f32], reward: f32, next: &[f32], terminal: bool) {
        debug_assert_eq!(obs.len(), self.obs_dim);
        debug_assert_eq!(next.len(), self.obs_dim);
        debug_assert_eq!(action.len(), self.act_dim);
        let t = if terminal { 1.0 } else { 0.0 };
        if self.len < self.capacity {
            self.obs.extend_from_slice(obs);
            self.actions.extend_from_slice(action);
            self.rewards.push(reward);
            self.next_obs.extend_from_slice(next);
            self.terminal.push(t);
            self.len += 1;
        } else {
            let i = self.next;
            let (o, a) = (self.obs_dim, self.act_dim);
            self.obs[i * o..(i + 1) * o].copy_from_slice(obs);
            self.actions[i * a..(i + 1) * a].copy_from_slice(action);
            self.rewards[i] = reward;
            self.next_obs[i * o..(i + 1) * o].copy_from_slice(next);
            self.terminal[i] = t;
        }
        self.next = (self.next + 1) % self.capacity;
    }

    /// `size` transitions drawn uniformly with replacement (`None` when empty).
    pub fn sample(&self, size: usize, rng: &mut ChaCha8Rng) -> Option<Batch> {
        if self.len == 0 {
            return None;
        }
        let (o, a) = (self.obs_dim, self.act_dim);
        let mut b = Batch {
            size,
            obs: Vec::with_capacity(size * o),
            actions: Vec::with_capacity(size * a),
            rewards: Vec::with_capacity(size),
            next_obs: Vec::with_capacity(size * o),
            terminal: Vec::with_capacity(size),
        };
        for _ in 0..size {
            let i = rng.random_range(0..self.len);
            b.obs.extend_from_slice(&self.obs[i * o..(i + 1) * o]);
            b.actions
                .extend_from_slice(&self.actions[i * a..(i + 1) * a]);
            b.rewards.push(self.rewards[i]);
            b.next_obs
                .extend_from_slice(&self.next_obs[i * o..(i + 1) * o]);
            b.terminal.push(self.terminal[i]);
        }
        Some(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn the_ring_overwrites_the_oldest_and_samples_stored_rows() {
        let mut buf = ReplayBuffer::new(3, 1, 1);
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        assert!(buf.sample(4, &mut rng).is_none());
        for k in 0..5 {
            let x = k as f32;
            buf.push(&[x], &[-x], 10.0 * x, &[x + 0.5], k == 4);
        }
        assert_eq!(buf.len(), 3);
        let b = buf.sample(64, &mut rng).unwrap();
        assert_eq!((b.size, b.obs.len(), b.terminal.len()), (64, 64, 64));
        // Only transitions 2, 3 and 4 are left, each row consistent with itself.
        for r in 0..64 {
            let x = b.obs[r];
            assert!([2.0, 3.0, 4.0].contains(&x), "{x}");
            assert_eq!(b.actions[r], -x);
            assert_eq!(b.rewards[r], 10.0 * x);
            assert_eq!(b.next_obs[r], x + 0.5);
            assert_eq!(b.terminal[r], if x == 4.0 { 1.0 } else { 0.0 });
        }
        let seen: std::collections::BTreeSet<i32> = b.obs.iter().map(|&x| x as i32).collect();
        assert_eq!(seen.len(), 3, "uniform over all stored rows");
        let again = buf.sample(64, &mut ChaCha8Rng::seed_from_u64(0)).unwrap();
        let first = buf.sample(64, &mut ChaCha8Rng::seed_from_u64(0)).unwrap();
        assert_eq!(again, first, "same seed, same batch");
    }
}
