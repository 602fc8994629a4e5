//! Budgets in simulator calls and wall time, and the meter that spends them.

use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

/// A limit on simulator calls and wall time; `None` means unlimited.
///
/// A *simulator call* is one run of the simulator, whatever its scalar type: a CMA-ES candidate
/// is one call, a chunked forward-mode gradient of `d` free inputs with chunk `N` is
/// `ceil(d / N)` calls.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Budget {
    /// Most simulator calls allowed.
    pub max_calls: Option<u64>,
    /// Most wall time allowed.
    pub max_time: Option<Duration>,
}

impl Budget {
    /// No limit at all.
    pub const UNLIMITED: Budget = Budget {
        max_calls: None,
        max_time: None,
    };

    /// At most `n` simulator calls.
    pub fn calls(n: u64) -> Budget {
        Budget {
            max_calls: Some(n),
            max_time: None,
        }
    }

    /// At most `d` of wall time.
    pub fn time(d: Duration) -> Budget {
        Budget {
            max_calls: None,
            max_time: Some(d),
        }
    }

    /// This budget with a call limit added (the tighter one wins).
    pub fn with_calls(self, n: u64) -> Budget {
        self.min(&Budget::calls(n))
    }

    /// This budget with a time limit added (the tighter one wins).
    pub fn with_time(self, d: Duration) -> Budget {
        self.min(&Budget::time(d))
    }

    /// The tighter of two budgets, limit by limit.
    pub fn min(&self, other: &Budget) -> Budget {
        fn tighter<T: Ord>(a: Option<T>, b: Option<T>) -> Option<T> {
            match (a, b) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, None) => a,
                (None, b) => b,
            }
        }
        Budget {
            max_calls: tighter(self.max_calls, other.max_calls),
            max_time: tighter(self.max_time, other.max_time),
        }
    }

    /// What is left of this budget after `calls` calls and `elapsed` time.
    pub fn remaining(&self, calls: u64, elapsed: Duration) -> Budget {
        Budget {
            max_calls: self.max_calls.map(|m| m.saturating_sub(calls)),
            max_time: self.max_time.map(|m| m.saturating_sub(elapsed)),
        }
    }
}

/// Which limit of a [`Budget`] ran out.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Exhausted {
    /// The call limit.
    Calls,
    /// The wall-time limit.
    Time,
}

/// Spends a [`Budget`]: counts calls and measures time from its creation.
#[derive(Clone, Debug)]
pub struct Meter {
    budget: Budget,
    started: Instant,
    calls: u64,
}

impl Meter {
    /// Starts measuring against `budget` now.
    pub fn start(budget: Budget) -> Meter {
        Meter {
            budget,
            started: Instant::now(),
            calls: 0,
        }
    }

    /// The budget being spent.
    pub fn budget(&self) -> &Budget {
        &self.budget
    }

    /// Calls spent so far.
    pub fn calls(&self) -> u64 {
        self.calls
    }

    /// Wall time since the start.
    pub fn elapsed(&self) -> Duration {
        self.started.elapsed()
    }

    /// Records `n` more calls.
    pub fn spend(&mut self, n: u64) {
        self.calls = self.calls.saturating_add(n);
    }

    /// Whether `n` more calls may be made now: `Err` names the limit that forbids it.
    pub fn allows(&self, n: u64) -> Result<(), Exhausted> {
        if let Some(max) = self.budget.max_calls
            && self.calls.saturating_add(n) > max
        {
            return Err(Exhausted::Calls);
        }
        if let Some(max) = self.budget.max_time
            && self.elapsed() >= max
        {
            return Err(Exhausted::Time);
        }
        Ok(())
    }

    /// What is left of the budget.
    pub fn remaining(&self) -> Budget {
        self.budget.remaining(self.calls, self.elapsed())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_takes_the_tighter_limit() {
        let a = Budget::calls(10).with_time(Duration::from_secs(5));
        let b = Budget::calls(20).with_time(Duration::from_secs(1));
        let m = a.min(&b);
        assert_eq!(m.max_calls, Some(10));
        assert_eq!(m.max_time, Some(Duration::from_secs(1)));
        assert_eq!(Budget::UNLIMITED.min(&a), a);
    }

    #[test]
    fn meter_refuses_calls_past_the_limit() {
        let mut m = Meter::start(Budget::calls(5));
        assert!(m.allows(5).is_ok());
        m.spend(4);
        assert_eq!(m.allows(2), Err(Exhausted::Calls));
        assert!(m.allows(1).is_ok());
        assert_eq!(m.remaining().max_calls, Some(1));
        let z = Meter::start(Budget::time(Duration::ZERO));
        assert_eq!(z.allows(0), Err(Exhausted::Time));
    }
}
