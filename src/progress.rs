//! A progress bar for planner runs (indicatif), as an [`Observer`] of the planner.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use pylic::plan::{Observer, Update, UpdateKind};

/// Shows elapsed time against the budget, nodes solved and failed, and the best progress.
pub struct PlanProgress {
    bar: ProgressBar,
    solved: usize,
    failed: usize,
}

impl PlanProgress {
    /// A bar over `budget_s` seconds; hidden when `quiet` or when stderr is not a terminal.
    pub fn new(budget_s: f64, quiet: bool) -> Self {
        let millis = (budget_s * 1000.0).max(1.0) as u64;
        let bar = if quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::with_draw_target(Some(millis), ProgressDrawTarget::stderr())
        };
        bar.set_style(
            ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        PlanProgress {
            bar,
            solved: 0,
            failed: 0,
        }
    }

    /// Clears the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl<E> Observer<E> for PlanProgress {
    fn observe(&mut self, u: &Update<'_, E>) {
        match u.kind {
            UpdateKind::Solved | UpdateKind::Solution => self.solved += 1,
            UpdateKind::Failed => self.failed += 1,
        }
        self.bar.set_position(u.elapsed.as_millis() as u64);
        self.bar.set_message(format!(
            "{} solved, {} failed, {} nodes, {} sim calls, progress {:.0}%",
            self.solved,
            self.failed,
            u.tree.len(),
            u.calls,
            100.0 * u.best_progress
        ));
    }
}
