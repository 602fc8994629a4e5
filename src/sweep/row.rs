//! A sweep's rows: one method on one task with one planner seed, one budget and one
//! configuration, in a fixed order; and the key that identifies a row across files and re-runs.

use pylic::solve::Budget;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::time::Duration;

/// One row's budget: wall seconds, and optionally simulator calls (a row that stops on calls
/// is deterministic).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RowBudget {
    /// Wall-time limit, seconds.
    pub seconds: f64,
    /// Simulator-call limit, if any.
    pub calls: Option<u64>,
}

impl RowBudget {
    /// The runtime's budget.
    pub fn budget(&self) -> Budget {
        let time = Budget::time(Duration::from_secs_f64(self.seconds));
        Budget {
            max_calls: self.calls,
            ..time
        }
    }

    /// The key form: `60s`, or `60s+500calls`.
    pub fn key(&self) -> String {
        match self.calls {
            Some(c) => format!("{}s+{c}calls", self.seconds),
            None => format!("{}s", self.seconds),
        }
    }
}

/// What identifies a row: task, method, planner seed, budget and a hash of the configuration
/// (everything else that decides the result: settings, threads). Two lines with equal keys are
/// runs of the same row.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct RowKey {
    /// Task number (a maze seed for the marble maze).
    pub task: u64,
    /// Method name.
    pub method: String,
    /// Planner (or baseline) seed.
    pub seed: u64,
    /// [`RowBudget::key`].
    pub budget: String,
    /// [`config_hash`] of the method's configuration.
    pub config: String,
}

impl fmt::Display for RowKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "task={} method={} seed={} budget={} config={}",
            self.task, self.method, self.seed, self.budget, self.config
        )
    }
}

impl RowKey {
    /// Parses the [`Display`](fmt::Display) form (a line of `--list`).
    pub fn parse(text: &str) -> Result<RowKey, String> {
        let mut fields = [None, None, None, None, None];
        const NAMES: [&str; 5] = ["task", "method", "seed", "budget", "config"];
        for word in text.split_whitespace() {
            let (name, value) = word
                .split_once('=')
                .ok_or_else(|| format!("{word:?} is not NAME=VALUE"))?;
            let k = NAMES.iter().position(|n| *n == name).ok_or_else(|| {
                format!("unknown field {name:?}; fields are {}", NAMES.join(", "))
            })?;
            fields[k] = Some(value.to_string());
        }
        let [
            Some(task),
            Some(method),
            Some(seed),
            Some(budget),
            Some(config),
        ] = fields
        else {
            return Err(format!("a row key needs all of {}", NAMES.join(", ")));
        };
        Ok(RowKey {
            task: task
                .parse()
                .map_err(|_| format!("task {task:?} is not a number"))?,
            method,
            seed: seed
                .parse()
                .map_err(|_| format!("seed {seed:?} is not a number"))?,
            budget,
            config,
        })
    }

    /// The key of a result line (a JSON object written by the sweep harness); `None` names the
    /// first field missing.
    pub fn of_line(line: &serde_json::Value) -> Result<RowKey, String> {
        let field = |name: &str| {
            line.get(name)
                .ok_or_else(|| format!("no {name:?} field (not a line of the sweep harness)"))
        };
        let text = |name: &str| -> Result<String, String> {
            field(name)?
                .as_str()
                .map(str::to_string)
                .ok_or_else(|| format!("{name:?} is not a string"))
        };
        let number = |name: &str| -> Result<u64, String> {
            field(name)?
                .as_u64()
                .ok_or_else(|| format!("{name:?} is not a non-negative integer"))
        };
        Ok(RowKey {
            task: number("task")?,
            method: text("method")?,
            seed: number("seed")?,
            budget: text("budget")?,
            config: text("config")?,
        })
    }
}

/// A 16-hex-digit FNV-1a hash of `value` in canonical form (object keys sorted at every
/// level), stable across runs, builds and machines.
pub fn config_hash(value: &serde_json::Value) -> String {
    fn canonical(v: &serde_json::Value, out: &mut String) {
        match v {
            serde_json::Value::Object(m) => {
                let mut keys: Vec<&String> = m.keys().collect();
                keys.sort();
                out.push('{');
                for (i, k) in keys.into_iter().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    out.push_str(&serde_json::Value::String(k.clone()).to_string());
                    out.push(':');
                    canonical(&m[k], out);
                }
                out.push('}');
            }
            serde_json::Value::Array(a) => {
                out.push('[');
                for (i, x) in a.iter().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    canonical(x, out);
                }
                out.push(']');
            }
            other => out.push_str(&other.to_string()),
        }
    }
    let mut text = String::new();
    canonical(value, &mut text);
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// One row as the harness hands it to a method.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Position in the sweep's fixed order (0-based; shards take every N-th).
    pub index: usize,
    /// Task number.
    pub task: u64,
    /// Method name.
    pub method: &'static str,
    /// Planner (or baseline) seed.
    pub seed: u64,
    /// The row's budget.
    pub budget: RowBudget,
    /// Hash of the method's configuration (with the thread count).
    pub config: String,
}

impl Row {
    /// The row's key.
    pub fn key(&self) -> RowKey {
        RowKey {
            task: self.task,
            method: self.method.to_string(),
            seed: self.seed,
            budget: self.budget.key(),
            config: self.config.clone(),
        }
    }
}

/// The rows of a sweep in its fixed order: tasks outermost, then seeds, then budgets, then
/// methods (so shards mix methods and tasks); `configs[m]` is method `m`'s config hash.
pub fn enumerate(
    tasks: &[u64],
    seeds: &[u64],
    budgets: &[RowBudget],
    methods: &[(&'static str, String)],
) -> Vec<Row> {
    let mut rows = Vec::new();
    for &task in tasks {
        for &seed in seeds {
            for &budget in budgets {
                for (method, config) in methods {
                    rows.push(Row {
                        index: rows.len(),
                        task,
                        method,
                        seed,
                        budget,
                        config: config.clone(),
                    });
                }
            }
        }
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn keys_round_trip_and_order_is_fixed() {
        let b = [RowBudget {
            seconds: 2.5,
            calls: Some(40),
        }];
        let rows = enumerate(
            &[3, 1],
            &[0, 7],
            &b,
            &[("pylic", "aa".into()), ("cem", "bb".into())],
        );
        assert_eq!(rows.len(), 8);
        assert_eq!(
            rows[1].key().to_string(),
            "task=3 method=cem seed=0 budget=2.5s+40calls config=bb"
        );
        assert_eq!((rows[2].seed, rows[4].task, rows[7].index), (7, 1, 7));
        for r in &rows {
            assert_eq!(RowKey::parse(&r.key().to_string()).unwrap(), r.key());
        }
        assert!(
            RowKey::parse("task=1 method=x")
                .unwrap_err()
                .contains("needs all")
        );
        assert!(
            RowKey::parse("task=1 colour=x")
                .unwrap_err()
                .contains("colour")
        );
    }

    #[test]
    fn config_hash_ignores_key_order_and_sees_values() {
        let a = config_hash(&json!({"a": 1, "b": {"c": [1, 2], "d": null}}));
        let b = config_hash(&json!({"b": {"d": null, "c": [1, 2]}, "a": 1}));
        assert_eq!(a, b);
        assert_eq!(a.len(), 16);
        assert_ne!(
            a,
            config_hash(&json!({"a": 1, "b": {"c": [2, 1], "d": null}}))
        );
        assert_eq!(config_hash(&json!({})), config_hash(&json!({})));
    }

    #[test]
    fn a_line_key_needs_every_field() {
        let line = json!({"task": 4, "method": "cem", "seed": 1, "budget": "60s", "config": "ab"});
        assert_eq!(
            RowKey::of_line(&line).unwrap().to_string(),
            "task=4 method=cem seed=1 budget=60s config=ab"
        );
        let old = json!({"maze": 4, "method": "cem", "solved": true});
        assert!(RowKey::of_line(&old).unwrap_err().contains("\"task\""));
    }
}
