//! One planner run on a maze: the domain, SOLVE, depth-first CHOOSE, a budget and a start.

use super::domain::{GrowOptions, MazeDomain};
use super::event::MazeEvent;
use super::goal::Goal;
use super::solver::{MazeSolver, SolveOptions};
use marble_maze_traced::{Maze, SplitMix64};
use pylic::plan::{DepthFirst, Observer, PlanError, PlanResult, Planner};
use pylic::solve::Budget;
use serde::{Deserialize, Serialize};
use std::time::Duration;

/// Everything that determines a planner run on a maze (with the maze and the thread count).
///
/// The default is Pylic as the paper describes it (Section 4.1; method `pylic`): the paper's
/// GROW ([`GrowOptions::default`]), depth-first CHOOSE, gradient SOLVE from the parent's theta
/// ([`SolveOptions::default`]); nothing known of the corridor route. [`PlanConfig::guided`] is
/// the named variant with route knowledge (`pylic-guided`). Settings may be tuned on benchmark
/// mazes 1 to 8 only; the other benchmark mazes and the held-out set
/// (`marble_maze::HELDOUT_SEEDS`) are for reporting.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanConfig {
    /// Wall-time budget in seconds.
    pub budget_s: f64,
    /// Simulator-call budget (a gradient pass is a call); `None`: only the time limits. A run
    /// that stops on calls is deterministic (no wall time involved).
    #[serde(default)]
    pub max_calls: Option<u64>,
    /// Seed of the start theta's small random thrusts (and of the planner).
    pub seed: u64,
    /// Amplitude of the start theta's random thrusts (uniform in `[-a, a]`): breaks the ties of
    /// a marble at rest, where every step of a window is equally close to a wall.
    pub start_noise: f64,
    /// GROW's settings.
    pub grow: GrowOptions,
    /// SOLVE's settings.
    pub solve: SolveOptions,
}

impl Default for PlanConfig {
    fn default() -> Self {
        PlanConfig {
            budget_s: 60.0,
            max_calls: None,
            seed: 0,
            start_noise: 0.05,
            grow: GrowOptions::default(),
            solve: SolveOptions::default(),
        }
    }
}

/// The planner methods of the maze bench and binary: `(name, what it knows beyond the paper)`.
pub const METHODS: [(&str, &str); 2] = [
    ("pylic", "the paper's Pylic: no route knowledge"),
    (
        "pylic-guided",
        "the corridor route (the baselines' waypoints): children ranked along it and cut to 4, \
         the goal first only near the route's end, pace and backtrack pruning, new thrusts \
         from a route-steering controller; walls offered again after another one (revisit)",
    ),
];

impl PlanConfig {
    /// The `pylic-guided` variant: the default with route knowledge in GROW
    /// ([`GrowOptions::guided`]) and SOLVE ([`SolveOptions::guided`]). Tuned on benchmark mazes
    /// 1 to 8.
    pub fn guided() -> Self {
        PlanConfig {
            grow: GrowOptions::guided(),
            solve: SolveOptions::guided(),
            ..PlanConfig::default()
        }
    }

    /// The configuration of planner method `name` ([`METHODS`]): `pylic` or `pylic-guided`.
    pub fn method(name: &str) -> Result<Self, String> {
        match name {
            "pylic" => Ok(PlanConfig::default()),
            "pylic-guided" => Ok(PlanConfig::guided()),
            other => Err(format!(
                "unknown planner method {other:?}; methods are {}",
                METHODS.map(|(m, _)| m).join(", ")
            )),
        }
    }

    /// Whether this configuration uses the corridor route anywhere (GROW or SOLVE).
    pub fn uses_route(&self) -> bool {
        self.grow.uses_route() || matches!(self.solve.tail, super::solver::Tail::Steer(_))
    }

    /// This configuration with the fields of the JSON object `patch` replacing its own (nested
    /// objects merge), e.g. `{"grow": {"window": 80}, "solve": {"lr": 0.1}}`: for tuning from a
    /// command line.
    pub fn patched(&self, patch: &str) -> Result<PlanConfig, String> {
        fn merge(a: &mut serde_json::Value, b: serde_json::Value) {
            match (a, b) {
                (serde_json::Value::Object(a), serde_json::Value::Object(b)) => {
                    for (k, v) in b {
                        merge(a.entry(k).or_insert(serde_json::Value::Null), v);
                    }
                }
                (a, b) => *a = b,
            }
        }
        let mut value = serde_json::to_value(self).map_err(|e| e.to_string())?;
        let patch: serde_json::Value =
            serde_json::from_str(patch).map_err(|e| format!("--config: {e}"))?;
        if !patch.is_object() {
            return Err("--config must be a JSON object".into());
        }
        merge(&mut value, patch);
        // Every settings struct denies unknown fields: a misspelt key is an error naming it
        // and the known keys, never ignored.
        serde_json::from_value(value).map_err(|e| format!("--config: {e}"))
    }
}

/// The start theta: small seeded random thrusts.
pub fn start_theta(maze: &Maze, seed: u64, noise: f64) -> Vec<f64> {
    let mut rng = SplitMix64::new(seed);
    (0..maze.theta_len())
        .map(|_| rng.uniform(-noise, noise))
        .collect()
}

/// The planner's budget: the wall time, and the calls when limited.
pub fn budget(config: &PlanConfig) -> Budget {
    let time = Budget::time(Duration::from_secs_f64(config.budget_s.max(0.0)));
    match config.max_calls {
        Some(n) => time.with_calls(n),
        None => time,
    }
}

/// Runs Algorithm 1 on `maze` with the marble-maze domain (goal `goal`), gradient SOLVE and
/// depth-first CHOOSE, reporting to `observer`; on the current rayon pool.
pub fn plan<O: Observer<MazeEvent>>(
    maze: &Maze,
    goal: Goal,
    config: &PlanConfig,
    observer: O,
) -> Result<PlanResult<MazeEvent>, PlanError> {
    let domain = MazeDomain::with(maze.clone(), goal, config.grow.clone());
    let solver = MazeSolver::new(maze.theta_len(), config.solve.clone());
    let theta0 = start_theta(maze, config.seed, config.start_noise);
    Planner::new(&domain, &solver)
        .choose(DepthFirst)
        .observe(observer)
        .budget(budget(config))
        .seed(config.seed)
        .run(&theta0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_patch_overrides_nested_settings_and_keeps_the_others() {
        let base = PlanConfig::default();
        let p = base.patched(r#"{"grow": {"max_children": 8}}"#).unwrap();
        assert_eq!(p.grow.max_children, Some(8));
        assert_eq!(p.grow.window, base.grow.window);
        assert_eq!(p.solve, base.solve);
    }

    #[test]
    fn unknown_keys_are_errors_naming_the_key_and_the_known_ones() {
        let base = PlanConfig::default();
        let e = base.patched(r#"{"grow": {"max_childrn": 8}}"#).unwrap_err();
        assert!(
            e.starts_with("--config: unknown field `max_childrn`"),
            "{e}"
        );
        assert!(e.contains("`max_children`"), "{e}");
        let e = base.patched(r#"{"budget": 3}"#).unwrap_err();
        assert!(
            e.contains("unknown field `budget`") && e.contains("`budget_s`"),
            "{e}"
        );
        let e = base.patched(r#"{"solve": {"lrr": 0.1}}"#);
        assert!(e.is_err(), "a key unknown to a nested struct: {e:?}");
        assert!(base.patched("[1]").unwrap_err().contains("JSON object"));
    }
}
