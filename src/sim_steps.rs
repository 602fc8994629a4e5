//! Counting the compute a method spends as simulated steps: every step any simulator ran for
//! it, so that methods compare whatever a "call" means to each (a gradient pass, a 40-step MPC
//! segment, a whole run).
//!
//! A run on an automatic-differentiation scalar counts its steps once in
//! [`StepTotals::steps`], and also in [`StepTotals::ad_steps`] and, multiplied by the
//! derivative lanes it carried ([`pylic::solve::lanes`]: 1 for reverse mode, `N` for a forward
//! chunk of `N`), in [`StepTotals::lane_steps`].

use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// A shared counter of simulated steps; clones count into the same totals, from any thread.
#[derive(Clone, Debug, Default)]
pub struct SimSteps(Arc<Counts>);

#[derive(Debug, Default)]
struct Counts {
    steps: AtomicU64,
    ad_steps: AtomicU64,
    lane_steps: AtomicU64,
    unknown_lanes: AtomicBool,
}

/// What a [`SimSteps`] counted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct StepTotals {
    /// Every simulated step, plain or differentiated (an AD run counts once).
    pub steps: u64,
    /// The steps of runs on AD scalars (part of `steps`).
    pub ad_steps: u64,
    /// `ad_steps` weighted by each run's derivative lanes; `None` when a run's scalar type had
    /// no known lane count.
    pub lane_steps: Option<u64>,
}

impl SimSteps {
    /// A counter at zero.
    pub fn new() -> Self {
        Self::default()
    }

    /// Counts `steps` steps of a run on the scalar type `S` (`f64` for a plain run).
    pub fn add<S: 'static>(&self, steps: u64) {
        let c = &self.0;
        c.steps.fetch_add(steps, Ordering::Relaxed);
        match pylic::solve::lanes::<S>() {
            Some(0) => {}
            Some(n) => {
                c.ad_steps.fetch_add(steps, Ordering::Relaxed);
                c.lane_steps.fetch_add(steps * n as u64, Ordering::Relaxed);
            }
            None => {
                c.ad_steps.fetch_add(steps, Ordering::Relaxed);
                c.unknown_lanes.store(true, Ordering::Relaxed);
            }
        }
    }

    /// Counts `steps` steps of a plain (`f64`) run.
    pub fn add_plain(&self, steps: u64) {
        self.add::<f64>(steps);
    }

    /// The totals so far.
    pub fn totals(&self) -> StepTotals {
        let c = &self.0;
        StepTotals {
            steps: c.steps.load(Ordering::Relaxed),
            ad_steps: c.ad_steps.load(Ordering::Relaxed),
            lane_steps: (!c.unknown_lanes.load(Ordering::Relaxed))
                .then(|| c.lane_steps.load(Ordering::Relaxed)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pylic::reverse::Rev;

    #[test]
    fn ad_runs_count_their_steps_once_and_their_lanes_apart() {
        let counter = SimSteps::new();
        let clone = counter.clone();
        counter.add_plain(200);
        clone.add::<Rev>(100);
        counter.add::<num_dual::DualSVec64<4>>(10);
        assert_eq!(
            counter.totals(),
            StepTotals {
                steps: 310,
                ad_steps: 110,
                lane_steps: Some(140)
            }
        );
        counter.add::<f32>(1);
        assert_eq!(counter.totals().lane_steps, None);
        assert_eq!(counter.totals().steps, 311);
    }
}
