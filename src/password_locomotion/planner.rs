//! Algorithm 1 on password locomotion: the domain, CMA-ES SOLVE and depth-first CHOOSE, put
//! together.

use super::domain::PasswordDomain;
use super::event::PasswordEvent;
use super::solver::{PasswordSolver, SolveSettings};
use pylic::plan::{
    Choose, Dataset, DepthFirst, NodeId, Observer, PlanError, PlanResult, Planner, Status, Tree,
};
use pylic::solve::Budget;
use serde::Serialize;

/// What a planner run is given besides the domain.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PlanSettings {
    /// The planner's seed (every SOLVE call gets one derived from it).
    pub seed: u64,
    /// Wall time and simulator calls for the whole run.
    pub budget: Budget,
    /// SOLVE's settings.
    pub solve: SolveSettings,
    /// CHOOSE's settings.
    pub choose: ChooseSettings,
}

/// Settings of CHOOSE ([`DepthFirstRetry`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChooseSettings {
    /// Most SOLVE calls per node (1: the paper's depth-first CHOOSE, which never retries).
    pub max_attempts: usize,
    /// The named variant `keep-retrying`: once every failed node has had `max_attempts`
    /// attempts, go on retrying them while the budget lasts instead of stopping with the tree
    /// exhausted ([`DepthFirstRetry::keep_retrying`]). Off by default, and left out of the
    /// settings' serialisation when off, so the default's config hash is the one of before.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub keep_retrying: bool,
    /// The named variant `retry-open-goals` ([`DepthFirstRetry::retry_open_goals`]). Off by
    /// default, and left out of the settings' serialisation when off.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub retry_open_goals: bool,
    /// When CHOOSE has nothing left while the budget lasts (every node solved or failed
    /// `max_attempts` times), start Algorithm 1 again from the root with a fresh tree and a new
    /// seed ([`PlanOptions::restart_when_exhausted`](pylic::plan::PlanOptions)). On by default:
    /// the paper's loop runs until a solution or the timeout, never stopping with budget
    /// left, and the paper restarts its CMA-ES baseline the same way when it converges without
    /// solving. It acts only once the tree is exhausted, so every run that never exhausts its
    /// tree is the run without it. Off is the named variant `stop-when-exhausted`, the planner
    /// of the sweeps before 2026-12-21; left out of the serialisation when off, so that
    /// variant's config hash is the one those sweeps recorded.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub restart_when_exhausted: bool,
    /// Whether a goal GROW offered behind closed walls is retried like any failed node
    /// ([`DepthFirstRetry::retry_closed_goals`]). Off by default since 2026-12-21: such a goal
    /// keeps its one attempt, the paper's. On is the named variant `retry-closed-goals`, the
    /// planner of the sweeps before it; left out of the serialisation when on, so that
    /// variant's config hash is the one those sweeps recorded, and written (`false`) for the
    /// default.
    #[serde(skip_serializing_if = "is_true")]
    pub retry_closed_goals: bool,
}

/// For `skip_serializing_if`: a flag that is on.
fn is_true(flag: &bool) -> bool {
    *flag
}

impl Default for ChooseSettings {
    fn default() -> Self {
        let choose = DepthFirstRetry::default();
        ChooseSettings {
            max_attempts: choose.max_attempts,
            keep_retrying: choose.keep_retrying,
            retry_open_goals: choose.retry_open_goals,
            restart_when_exhausted: true,
            retry_closed_goals: choose.retry_closed_goals,
        }
    }
}

/// The SOLVE of `domain`: [`PasswordSolver`] (CMA-ES bounded to `[-1, 1]` per action, a
/// press in stages of growing windows, a per-call budget).
pub fn solver(domain: &PasswordDomain, settings: &SolveSettings) -> PasswordSolver {
    PasswordSolver::new(domain, settings)
}

/// Runs the tree planner on `domain` from its start theta (no torque), reporting to
/// `observer`: CHOOSE is depth-first first-unsolved ([`DepthFirstRetry`]: [`DepthFirst`], then
/// failed nodes again), SOLVE is [`solver`] ([`PasswordSolver`]); an exhausted tree starts a
/// new round while the budget lasts ([`ChooseSettings::restart_when_exhausted`]).
/// Runs on the current rayon pool (CMA-ES evaluates its population there).
pub fn plan<O: Observer<PasswordEvent>>(
    domain: &PasswordDomain,
    settings: &PlanSettings,
    observer: O,
) -> Result<PlanResult<PasswordEvent>, PlanError> {
    let solver = solver(domain, &settings.solve);
    Planner::new(domain, &solver)
        .choose(DepthFirstRetry::from(&settings.choose))
        .restart_when_exhausted(settings.choose.restart_when_exhausted)
        .observe(observer)
        .budget(settings.budget)
        .seed(settings.seed)
        .run(&domain.start())
}

/// CHOOSE: depth-first first-unsolved. The first unexplored node in depth-first order
/// ([`DepthFirst`], the paper's CHOOSE); when none is left, instead of stopping, the first
/// failed node in depth-first order that has been tried fewer than `max_attempts` times is
/// tried again (SOLVE gets a new seed for every attempt), a goal offered behind closed walls
/// excepted unless [`DepthFirstRetry::retry_closed_goals`].
#[derive(Clone, Copy, Debug)]
pub struct DepthFirstRetry {
    /// Most SOLVE calls per node (1: never retry, exactly [`DepthFirst`]).
    pub max_attempts: usize,
    /// When no node is unexplored and every failed one has had `max_attempts` attempts: the
    /// failed node with the fewest attempts (the first in depth-first order among those) is
    /// tried again, while the budget lasts, instead of ending the run with the tree exhausted.
    /// Until then every choice is the one without it, so a run that never exhausts its tree
    /// is the same run either way.
    pub keep_retrying: bool,
    /// The named variant **retry-open-goals**: which failed nodes are tried again. A goal GROW
    /// offered behind closed walls (`PasswordEvent::Goal { open: false, .. }`: the parent's
    /// trace shows the `password_entered` branch not taken by its press) keeps its one attempt,
    /// the paper's, and is never retried: its SOLVE has to enter the rest of the password on
    /// the way as well, which no such retry has done (every one of the 45 closed-wall goal
    /// attempts of task 15's exhausted tree on seed 1 failed: 173 s, 66% of that run's time).
    /// The retries go to the nodes that can end the run or open a new path: first the goals
    /// offered with the walls open, then the failed presses, each up to `max_attempts`; when
    /// none is left below the cap, the open-wall goals go on being retried (fewest attempts
    /// first, depth-first among equals) while the budget lasts. The first pass over the tree
    /// (every node's first attempt, [`DepthFirst`]) is the default's.
    pub retry_open_goals: bool,
    /// Whether a goal GROW offered behind closed walls (`PasswordEvent::Goal { open: false,
    /// .. }`) is tried again like any other failed node. Off, the default: such a goal keeps
    /// its one attempt, the paper's (whose CHOOSE retries nothing), and the retries go to the
    /// failed presses and the goals offered with the walls open, in depth-first order, each up
    /// to `max_attempts`. A closed-wall goal can only succeed if its SOLVE enters the rest of
    /// the password on the way; no retry of one has been seen to (task 15's exhausted tree on
    /// seed 1: 45 closed-wall goal attempts, none within 0.85 m of the target), and their
    /// retries were up to a third of the calls of an exhausted tree (up to 15 such goals, two
    /// retries of up to 100 calls each), so a dead tree is given up, and the next round
    /// started, that much sooner. On (the named variant `retry-closed-goals`): retried as the
    /// others, the planner of before 2026-12-21's evening. The first pass over the tree is the
    /// same either way, so a run solved before its first retry is the same run.
    /// [`DepthFirstRetry::retry_open_goals`] never retries them, whatever this says.
    pub retry_closed_goals: bool,
}

impl Default for DepthFirstRetry {
    fn default() -> Self {
        DepthFirstRetry {
            max_attempts: 3,
            keep_retrying: false,
            retry_open_goals: false,
            retry_closed_goals: false,
        }
    }
}

impl From<&ChooseSettings> for DepthFirstRetry {
    /// CHOOSE with `settings` (a `max_attempts` of 0 is read as 1).
    fn from(settings: &ChooseSettings) -> Self {
        DepthFirstRetry {
            max_attempts: settings.max_attempts.max(1),
            keep_retrying: settings.keep_retrying,
            retry_open_goals: settings.retry_open_goals,
            retry_closed_goals: settings.retry_closed_goals,
        }
    }
}

/// What [`DepthFirstRetry`] makes of a failed node: whether it is retried at all (a closed-wall
/// goal is not, by default) and, under [`DepthFirstRetry::retry_open_goals`], in which order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum RetryClass {
    /// A goal GROW offered with the walls open: retried first, and on past the cap.
    OpenGoal,
    /// Any other event that is not a closed-wall goal (a press): retried up to the cap.
    Other,
    /// A goal behind closed walls: never retried (unless `retry_closed_goals`, outside
    /// `retry_open_goals`).
    ClosedGoal,
}

impl RetryClass {
    fn of(event: Option<&PasswordEvent>) -> RetryClass {
        match event {
            Some(PasswordEvent::Goal { open: true, .. }) => RetryClass::OpenGoal,
            Some(PasswordEvent::Goal { open: false, .. }) => RetryClass::ClosedGoal,
            _ => RetryClass::Other,
        }
    }
}

impl Choose<PasswordEvent> for DepthFirstRetry {
    fn choose(&mut self, tree: &Tree<PasswordEvent>, dataset: &Dataset) -> Option<NodeId> {
        if let Some(id) = DepthFirst.choose(tree, dataset) {
            return Some(id);
        }
        // Failed nodes in depth-first order: (id, attempts, class).
        let mut failed: Vec<(NodeId, usize, RetryClass)> = tree
            .depth_first()
            .into_iter()
            .filter_map(|id| {
                let n = tree.get(id)?;
                (!n.is_root() && n.status() == Status::Failed).then(|| {
                    let class = RetryClass::of(n.event.as_ref());
                    (id, n.attempts.len(), class)
                })
            })
            .collect();
        if self.retry_open_goals || !self.retry_closed_goals {
            failed.retain(|&(_, _, c)| c != RetryClass::ClosedGoal);
        }
        if self.retry_open_goals {
            // `min_by_key` keeps the first of equal keys: depth-first order within a class.
            let below_cap = failed
                .iter()
                .filter(|&&(_, a, _)| a < self.max_attempts)
                .min_by_key(|&&(_, _, c)| c);
            if let Some(&(id, _, _)) = below_cap {
                return Some(id);
            }
            let open = failed
                .iter()
                .filter(|&&(_, _, c)| c == RetryClass::OpenGoal)
                .min_by_key(|&&(_, a, _)| a);
            if let Some(&(id, _, _)) = open {
                return Some(id);
            }
        } else if let Some(&(id, _, _)) = failed.iter().find(|&&(_, a, _)| a < self.max_attempts) {
            return Some(id);
        }
        if !self.keep_retrying {
            return None;
        }
        // `min_by_key` keeps the first of equal keys: depth-first order among the fewest.
        failed
            .iter()
            .min_by_key(|&&(_, a, _)| a)
            .map(|&(id, _, _)| id)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pylic::plan::Attempt;
    use pylic::solve::{SolveReport, StopReason};

    fn failed_attempt() -> Attempt {
        let report = SolveReport::one_call(StopReason::IterationLimit, Some(-1.0), vec![0.0]);
        Attempt::new(0, report)
    }

    /// A press of button `i` as the root's child (the window does not matter to CHOOSE).
    fn press(i: usize) -> PasswordEvent {
        PasswordEvent::Press {
            button: i,
            presses: 0,
            after: None,
            by: 499,
        }
    }

    /// A goal, offered with the walls `open` or not.
    fn goal(open: bool) -> PasswordEvent {
        PasswordEvent::Goal {
            after: Some(100),
            open,
        }
    }

    /// The root with one child per entry, child `i` failed `attempts` times (0: unexplored).
    fn tree_of(children: &[(PasswordEvent, usize)]) -> Tree<PasswordEvent> {
        let mut tree = Tree::new(vec![0.0]);
        for (event, _) in children {
            tree.add_child(NodeId::ROOT, event.clone(), vec![0.0])
                .unwrap();
        }
        let mut value = serde_json::to_value(&tree).unwrap();
        for (i, &(_, a)) in children.iter().enumerate() {
            value["nodes"][i + 1]["attempts"] =
                serde_json::to_value(vec![failed_attempt(); a]).unwrap();
        }
        serde_json::from_value(value).unwrap()
    }

    /// The root with one press child per entry, child `i` failed `attempts[i]` times.
    fn tree(attempts: &[usize]) -> Tree<PasswordEvent> {
        let children: Vec<_> = attempts
            .iter()
            .enumerate()
            .map(|(i, &a)| (press(i), a))
            .collect();
        tree_of(&children)
    }

    fn choose(choose: DepthFirstRetry, attempts: &[usize]) -> Option<NodeId> {
        let mut choose = choose;
        choose.choose(&tree(attempts), &Dataset::default())
    }

    fn choose_of(choose: DepthFirstRetry, children: &[(PasswordEvent, usize)]) -> Option<NodeId> {
        let mut choose = choose;
        choose.choose(&tree_of(children), &Dataset::default())
    }

    /// The named variant retry-closed-goals: every failed node retried alike.
    const RETRY: DepthFirstRetry = DepthFirstRetry {
        max_attempts: 3,
        keep_retrying: false,
        retry_open_goals: false,
        retry_closed_goals: true,
    };
    const KEEP: DepthFirstRetry = DepthFirstRetry {
        max_attempts: 3,
        keep_retrying: true,
        retry_open_goals: false,
        retry_closed_goals: true,
    };
    const OPEN: DepthFirstRetry = DepthFirstRetry {
        max_attempts: 3,
        keep_retrying: false,
        retry_open_goals: true,
        retry_closed_goals: true,
    };

    #[test]
    fn an_unexplored_node_comes_before_any_retry() {
        assert_eq!(choose(RETRY, &[1, 0]), Some(NodeId(2)));
        assert_eq!(choose(KEEP, &[1, 0]), Some(NodeId(2)));
    }

    #[test]
    fn failed_nodes_are_retried_in_depth_first_order_up_to_the_cap() {
        assert_eq!(choose(RETRY, &[2, 1]), Some(NodeId(1)));
        assert_eq!(choose(RETRY, &[3, 1]), Some(NodeId(2)));
        assert_eq!(choose(RETRY, &[3, 3]), None, "the tree is exhausted");
    }

    #[test]
    fn keep_retrying_chooses_as_before_until_the_tree_would_be_exhausted() {
        for attempts in [[2, 1], [3, 1], [1, 3], [0, 3]] {
            assert_eq!(choose(KEEP, &attempts), choose(RETRY, &attempts));
        }
    }

    #[test]
    fn keep_retrying_then_takes_the_fewest_attempts_first_in_depth_first_order() {
        assert_eq!(choose(KEEP, &[3, 3]), Some(NodeId(1)));
        assert_eq!(choose(KEEP, &[4, 3]), Some(NodeId(2)));
        assert_eq!(choose(KEEP, &[4, 4, 5]), Some(NodeId(1)));
        assert_eq!(choose(KEEP, &[5, 4, 4]), Some(NodeId(2)));
    }

    #[test]
    fn retry_open_goals_never_retries_a_closed_goal_and_takes_open_goals_first() {
        let (closed, open) = (goal(false), goal(true));
        // An unexplored node first, as ever.
        assert_eq!(
            choose_of(OPEN, &[(closed.clone(), 1), (press(0), 0)]),
            Some(NodeId(2))
        );
        // The default retries the closed goal first (depth-first); the variant never does.
        let children = [(closed.clone(), 1), (press(0), 1), (open.clone(), 1)];
        assert_eq!(choose_of(RETRY, &children), Some(NodeId(1)));
        assert_eq!(choose_of(OPEN, &children), Some(NodeId(3)));
        // Below the cap: open goals, then presses.
        let children = [(closed.clone(), 1), (press(0), 1), (open.clone(), 3)];
        assert_eq!(choose_of(OPEN, &children), Some(NodeId(2)));
        // Past the cap: the open goals go on, fewest attempts first, depth-first among equals.
        let children = [
            (open.clone(), 5),
            (closed.clone(), 1),
            (press(0), 3),
            (open.clone(), 4),
            (open.clone(), 4),
        ];
        assert_eq!(choose_of(OPEN, &children), Some(NodeId(4)));
        // With no open goal, the tree is exhausted once the presses reach the cap, closed goals
        // or not (and keep-retrying goes on with the presses, never a closed goal).
        let children = [(closed.clone(), 1), (press(0), 3), (press(1), 4)];
        assert_eq!(choose_of(OPEN, &children), None);
        let both = DepthFirstRetry {
            keep_retrying: true,
            ..OPEN
        };
        assert_eq!(choose_of(both, &children), Some(NodeId(2)));
        assert_eq!(choose_of(RETRY, &children), Some(NodeId(1)));
    }

    #[test]
    fn the_default_never_retries_a_closed_goal() {
        let default = DepthFirstRetry::default();
        assert!(!default.retry_closed_goals);
        let (closed, open) = (goal(false), goal(true));
        // An unexplored node first, as ever.
        assert_eq!(
            choose_of(default, &[(closed.clone(), 1), (press(0), 0)]),
            Some(NodeId(2))
        );
        // The variant retries the closed goal first (depth-first); the default skips it and
        // keeps depth-first order among the rest, presses and open goals alike.
        let children = [(closed.clone(), 1), (press(0), 1), (open.clone(), 1)];
        assert_eq!(choose_of(RETRY, &children), Some(NodeId(1)));
        assert_eq!(choose_of(default, &children), Some(NodeId(2)));
        let children = [(closed.clone(), 1), (open.clone(), 2), (press(0), 1)];
        assert_eq!(choose_of(default, &children), Some(NodeId(2)));
        // Up to the cap only: with nothing but closed goals left below it, the tree is
        // exhausted (and the planner starts a new round), where the variant goes on with them.
        let children = [(closed.clone(), 1), (press(0), 3), (open.clone(), 3)];
        assert_eq!(choose_of(default, &children), None);
        assert_eq!(choose_of(RETRY, &children), Some(NodeId(1)));
        // keep-retrying on the default goes on with the others, never a closed goal.
        let keep = DepthFirstRetry {
            keep_retrying: true,
            ..default
        };
        assert_eq!(choose_of(keep, &children), Some(NodeId(2)));
        // retry-open-goals never retries a closed goal, whatever retry_closed_goals says.
        let children = [(closed.clone(), 1), (press(0), 3), (press(1), 4)];
        assert_eq!(choose_of(OPEN, &children), None);
        assert_eq!(
            choose_of(
                DepthFirstRetry {
                    retry_closed_goals: false,
                    ..OPEN
                },
                &children
            ),
            None
        );
    }

    #[test]
    fn variant_fields_leave_the_config_hash_of_before_when_off() {
        let value = serde_json::to_value(ChooseSettings::default()).unwrap();
        assert_eq!(
            value,
            serde_json::json!({
                "max_attempts": 3,
                "restart_when_exhausted": true,
                "retry_closed_goals": false
            })
        );
        // retry-closed-goals is the settings of the sweeps made before closed goals kept one
        // attempt, restarts and all.
        let restarts = ChooseSettings {
            retry_closed_goals: true,
            ..ChooseSettings::default()
        };
        assert_eq!(
            serde_json::to_value(&restarts).unwrap(),
            serde_json::json!({ "max_attempts": 3, "restart_when_exhausted": true })
        );
        // With stop-when-exhausted too: the settings of the sweeps made before restarts existed.
        let before = ChooseSettings {
            restart_when_exhausted: false,
            ..restarts
        };
        assert_eq!(
            serde_json::to_value(&before).unwrap(),
            serde_json::json!({ "max_attempts": 3 })
        );
        let keep = ChooseSettings {
            keep_retrying: true,
            ..before.clone()
        };
        assert_eq!(
            serde_json::to_value(keep).unwrap(),
            serde_json::json!({ "max_attempts": 3, "keep_retrying": true })
        );
        let open = ChooseSettings {
            retry_open_goals: true,
            ..before
        };
        assert_eq!(
            serde_json::to_value(open).unwrap(),
            serde_json::json!({ "max_attempts": 3, "retry_open_goals": true })
        );
    }
}
