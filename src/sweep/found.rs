//! What every method reports about a row, whatever the method: flattened into its record.

use crate::cem_mpc::MpcResult;
use crate::sac::SacResult;
use pylic::plan::{PlanResult, PlanStop};
use serde::{Deserialize, Serialize};

/// Whether the task was solved, why the method stopped, its time, calls and progress.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Found {
    /// Whether the task was solved within the budget.
    pub solved: bool,
    /// Why the method stopped.
    pub stop: String,
    /// Seconds the method ran (until solved, or the whole budget).
    pub elapsed_s: f64,
    /// Simulator calls spent (what a call is depends on the method; see each bench binary).
    pub calls: u64,
    /// Best progress reached, in `[0, 1]`.
    pub progress: f64,
    /// Best progress over time, `[seconds, progress]` at the start and at every improvement.
    #[serde(default)]
    pub progress_series: Vec<(f64, f64)>,
    /// Times the tree planner started again from the root on an exhausted tree (0 for the
    /// other methods, and not written then).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub restarts: usize,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

impl Found {
    /// What the tree planner found.
    pub fn of_plan<E>(r: &PlanResult<E>) -> Found {
        Found {
            solved: r.solved(),
            stop: match &r.stop {
                PlanStop::Budget(e) => format!("budget ({e:?})"),
                other => format!("{other:?}"),
            },
            elapsed_s: r.elapsed_s,
            calls: r.calls,
            progress: r.best_progress(),
            progress_series: r
                .progress
                .iter()
                .map(|s| (s.elapsed_s, s.progress))
                .collect(),
            restarts: r.restarts.len(),
        }
    }

    /// What a CEM-MPC found.
    pub fn of_mpc(r: &MpcResult) -> Found {
        Found {
            solved: r.solved,
            stop: format!("{:?}", r.stop),
            elapsed_s: r.elapsed_s,
            calls: r.calls,
            progress: r.progress,
            progress_series: r
                .progress_series
                .iter()
                .map(|s| (s.elapsed_s, s.progress))
                .collect(),
            restarts: 0,
        }
    }

    /// What SAC found (its calls are environment steps, training and evaluation).
    pub fn of_sac(r: &SacResult) -> Found {
        Found {
            solved: r.solved,
            stop: format!("{:?}", r.stop),
            elapsed_s: r.elapsed_s,
            calls: r.env_steps + r.eval_steps,
            progress: r.progress,
            progress_series: r
                .progress_series
                .iter()
                .map(|s| (s.elapsed_s, s.progress))
                .collect(),
            restarts: 0,
        }
    }

    /// The table cells "solved" and "time to solve": `yes` and the time with `decimals`
    /// decimals, or `no` and `> budget`.
    pub fn cells(&self, budget_s: f64, decimals: usize) -> (&'static str, String) {
        if self.solved {
            ("yes", format!("{:.*}", decimals, self.elapsed_s))
        } else {
            ("no", format!("> {budget_s:.0}"))
        }
    }
}
