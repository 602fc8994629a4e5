//! The named variants of the password planner as command-line options, flattened into both
//! binaries' `clap` parsers (`password-locomotion`, `password-locomotion-bench`).

use super::domain::GrowOptions;
use super::planner::ChooseSettings;
use clap::Args;

/// The named variants: each flag leaves the paper's planner (the default) for one of them.
#[derive(Args, Debug, Clone, Default, PartialEq)]
pub struct VariantArgs {
    /// The named GROW variant goal-only-when-open: offer the goal only once the trace shows the
    /// walls open (the paper's GROW, the default, offers it after every press).
    #[arg(long)]
    pub goal_only_when_open: bool,
    /// The named CHOOSE variant keep-retrying: once every failed node has had --max-attempts
    /// attempts, go on retrying them (fewest attempts first) while the budget lasts, instead of
    /// stopping with the tree exhausted.
    #[arg(long)]
    pub keep_retrying: bool,
    /// The named variant stop-when-exhausted: end the run when CHOOSE has nothing left (every
    /// node solved or failed --max-attempts times), as the sweeps before 2026-12-21 did; the
    /// default starts again from the root with a fresh tree and a new seed while the budget
    /// lasts.
    #[arg(long)]
    pub stop_when_exhausted: bool,
    /// The named CHOOSE variant retry-open-goals: a goal offered behind closed walls is tried
    /// once, never again; the retries go first to the goals offered with the walls open, then
    /// to failed presses (up to --max-attempts), and then the open-wall goals go on being
    /// retried while the budget lasts.
    #[arg(long)]
    pub retry_open_goals: bool,
    /// The named CHOOSE variant retry-closed-goals: a goal offered behind closed walls is
    /// retried like any failed node (up to --max-attempts), as the sweeps before 2026-12-21's
    /// evening did; the default gives such a goal one attempt, the paper's.
    #[arg(long)]
    pub retry_closed_goals: bool,
    /// The named SOLVE variant retry-with-parent: a retry of a node below a press frees the
    /// parent's segments too and asks for the parent's event and the node's at once (with
    /// --free-press-segment: that variant's first attempts, this one's retries).
    #[arg(long)]
    pub retry_with_parent: bool,
    /// The named SOLVE variant free-press-segment: every SOLVE below a press also frees the
    /// segment of the parent's press and asks for that press (from the segment's start) and the
    /// node's event at once.
    #[arg(long)]
    pub free_press_segment: bool,
}

impl VariantArgs {
    /// GROW's options with GROW's `window` and these variants.
    pub fn grow_options(&self, window: usize) -> GrowOptions {
        GrowOptions {
            window,
            goal_when_closed: !self.goal_only_when_open,
            retry_with_parent: self.retry_with_parent,
            free_press_segment: self.free_press_segment,
        }
    }

    /// CHOOSE's settings with `max_attempts` and these variants.
    pub fn choose(&self, max_attempts: usize) -> ChooseSettings {
        ChooseSettings {
            max_attempts,
            keep_retrying: self.keep_retrying,
            retry_open_goals: self.retry_open_goals,
            restart_when_exhausted: !self.stop_when_exhausted,
            retry_closed_goals: self.retry_closed_goals,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_flag_is_the_default_planner() {
        let none = VariantArgs::default();
        assert_eq!(
            none.grow_options(GrowOptions::default().window),
            GrowOptions::default()
        );
        assert_eq!(
            none.choose(ChooseSettings::default().max_attempts),
            ChooseSettings::default()
        );
        let all = VariantArgs {
            goal_only_when_open: true,
            keep_retrying: true,
            stop_when_exhausted: true,
            retry_open_goals: true,
            retry_closed_goals: true,
            retry_with_parent: true,
            free_press_segment: true,
        };
        let g = all.grow_options(120);
        assert!(!g.goal_when_closed && g.retry_with_parent && g.free_press_segment);
        assert_eq!(g.window, 120);
        let c = all.choose(2);
        assert!(c.keep_retrying && c.retry_open_goals && c.max_attempts == 2);
        assert!(!c.restart_when_exhausted && c.retry_closed_goals);
    }
}
