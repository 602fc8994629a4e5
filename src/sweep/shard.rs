//! Which share of a sweep's rows this process runs: `--shard K/N` (0-based, as cargo-mutants
//! spells it), or the index and count a cluster scheduler gives an array task.

use std::fmt;

/// Shard `index` of `count`: the rows `index`, `index + count`, `index + 2·count`, ... of the
/// sweep's fixed row order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 0-based, below `count`.
    pub index: usize,
    /// How many shards the sweep is split into (at least 1).
    pub count: usize,
    /// Where the shard came from: `--shard`, `Slurm (SLURM_ARRAY_TASK_ID=...)`, ... or `none`.
    pub source: String,
}

impl Shard {
    /// The whole sweep in one process.
    pub fn whole() -> Shard {
        Shard {
            index: 0,
            count: 1,
            source: "none".into(),
        }
    }

    /// Whether row `k` (0-based position in the sweep's order) belongs to this shard.
    pub fn owns(&self, k: usize) -> bool {
        k % self.count == self.index
    }

    /// The form the `{shard}` placeholder of `--out` becomes: `K-of-N`.
    pub fn file_tag(&self) -> String {
        format!("{}-of-{}", self.index, self.count)
    }

    /// Parses `K/N` (0-based `K < N`), as given to `--shard`.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || format!("--shard {text:?}: expected K/N with 0 <= K < N, e.g. 0/4");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        Shard::new(index, count, "--shard".into()).map_err(|e| format!("--shard {text:?}: {e}"))
    }

    fn new(index: usize, count: usize, source: String) -> Result<Shard, String> {
        if count == 0 {
            return Err("the shard count must be at least 1".into());
        }
        if index >= count {
            return Err(format!(
                "shard index {index} is not below the count {count} (shards are 0-based)"
            ));
        }
        Ok(Shard {
            index,
            count,
            source,
        })
    }

    /// The shard a scheduler's variables name (read through `var`, e.g. `std::env::var`), in
    /// this order: Slurm job arrays (`SLURM_ARRAY_TASK_ID`, `_MIN`, `_STEP`, `_COUNT`: shard
    /// `(ID - MIN) / STEP` of `COUNT`), Kubernetes Indexed Jobs (`JOB_COMPLETION_INDEX`; the
    /// count is not set by Kubernetes, so it comes from `count`, `--shard-count`), AWS Batch
    /// (`AWS_BATCH_JOB_ARRAY_INDEX` of `AWS_BATCH_JOB_ARRAY_SIZE`) and Google Batch
    /// (`BATCH_TASK_INDEX` of `BATCH_TASK_COUNT`). `None` when none is set.
    pub fn from_scheduler(
        var: &dyn Fn(&str) -> Option<String>,
        count: Option<usize>,
    ) -> Result<Option<Shard>, String> {
        let num = |name: &str| -> Result<Option<usize>, String> {
            match var(name) {
                None => Ok(None),
                Some(v) => v
                    .trim()
                    .parse()
                    .map(Some)
                    .map_err(|_| format!("{name}={v:?} is not a non-negative integer")),
            }
        };
        let need = |name: &str, what: &str| -> Result<usize, String> {
            num(name)?.ok_or_else(|| format!("{what} is set but {name} is not"))
        };
        if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let step = num("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
            let total = need("SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_ID")?;
            if id < min || (id - min) % step != 0 {
                return Err(format!(
                    "SLURM_ARRAY_TASK_ID={id} is not MIN + k*STEP (MIN {min}, STEP {step}); \
                     give --shard K/N for an array with gaps"
                ));
            }
            let source = format!(
                "Slurm (SLURM_ARRAY_TASK_ID={id}, _MIN={min}, _STEP={step}, _COUNT={total})"
            );
            return Shard::new((id - min) / step, total, source).map(Some);
        }
        if let Some(index) = num("JOB_COMPLETION_INDEX")? {
            let total = count.ok_or_else(|| {
                "JOB_COMPLETION_INDEX is set (a Kubernetes Indexed Job) but Kubernetes does not \
                 set the count: give --shard-count N (the Job's completions)"
                    .to_string()
            })?;
            let source =
                format!("Kubernetes (JOB_COMPLETION_INDEX={index}, --shard-count {total})");
            return Shard::new(index, total, source).map(Some);
        }
        if let Some(index) = num("AWS_BATCH_JOB_ARRAY_INDEX")? {
            let total = need("AWS_BATCH_JOB_ARRAY_SIZE", "AWS_BATCH_JOB_ARRAY_INDEX")?;
            let source = format!("AWS Batch (AWS_BATCH_JOB_ARRAY_INDEX={index}, _SIZE={total})");
            return Shard::new(index, total, source).map(Some);
        }
        if let Some(index) = num("BATCH_TASK_INDEX")? {
            let total = need("BATCH_TASK_COUNT", "BATCH_TASK_INDEX")?;
            let source =
                format!("Google Batch (BATCH_TASK_INDEX={index}, BATCH_TASK_COUNT={total})");
            return Shard::new(index, total, source).map(Some);
        }
        Ok(None)
    }

    /// The shard to run: `--shard` if given, else the scheduler's, else the whole sweep.
    pub fn resolve(
        flag: Option<&str>,
        count: Option<usize>,
        var: &dyn Fn(&str) -> Option<String>,
    ) -> Result<Shard, String> {
        if let Some(text) = flag {
            return Shard::parse(text);
        }
        Ok(Shard::from_scheduler(var, count)?.unwrap_or_else(Shard::whole))
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let map: HashMap<String, String> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |k| map.get(k).cloned()
    }

    #[test]
    fn flag_is_zero_based_and_checked() {
        let s = Shard::parse("2/5").unwrap();
        assert_eq!((s.index, s.count), (2, 5));
        assert!(s.owns(2) && s.owns(7) && !s.owns(3));
        assert_eq!(s.file_tag(), "2-of-5");
        for bad in ["5/5", "1/0", "x/2", "3", "-1/2"] {
            let e = Shard::parse(bad).unwrap_err();
            assert!(e.contains(bad), "{e}");
        }
    }

    #[test]
    fn slurm_array_with_offset_and_step() {
        let v = env(&[
            ("SLURM_ARRAY_TASK_ID", "15"),
            ("SLURM_ARRAY_TASK_MIN", "5"),
            ("SLURM_ARRAY_TASK_STEP", "5"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]);
        let s = Shard::from_scheduler(&v, None).unwrap().unwrap();
        assert_eq!((s.index, s.count), (2, 4));
        assert!(s.source.starts_with("Slurm"), "{}", s.source);
        let gap = env(&[
            ("SLURM_ARRAY_TASK_ID", "7"),
            ("SLURM_ARRAY_TASK_MIN", "5"),
            ("SLURM_ARRAY_TASK_STEP", "5"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]);
        assert!(Shard::from_scheduler(&gap, None).is_err());
        let no_count = env(&[("SLURM_ARRAY_TASK_ID", "1")]);
        let e = Shard::from_scheduler(&no_count, None).unwrap_err();
        assert!(e.contains("SLURM_ARRAY_TASK_COUNT"), "{e}");
    }

    #[test]
    fn kubernetes_needs_a_count_and_others_bring_theirs() {
        let k = env(&[("JOB_COMPLETION_INDEX", "3")]);
        let e = Shard::from_scheduler(&k, None).unwrap_err();
        assert!(e.contains("--shard-count"), "{e}");
        let s = Shard::from_scheduler(&k, Some(4)).unwrap().unwrap();
        assert_eq!((s.index, s.count), (3, 4));
        assert!(Shard::from_scheduler(&k, Some(3)).is_err(), "index 3 of 3");
        let aws = env(&[
            ("AWS_BATCH_JOB_ARRAY_INDEX", "0"),
            ("AWS_BATCH_JOB_ARRAY_SIZE", "2"),
        ]);
        assert_eq!(Shard::from_scheduler(&aws, None).unwrap().unwrap().count, 2);
        let g = env(&[("BATCH_TASK_INDEX", "1"), ("BATCH_TASK_COUNT", "3")]);
        assert_eq!(Shard::from_scheduler(&g, None).unwrap().unwrap().index, 1);
        let bad = env(&[("BATCH_TASK_INDEX", "one"), ("BATCH_TASK_COUNT", "3")]);
        assert!(
            Shard::from_scheduler(&bad, None)
                .unwrap_err()
                .contains("\"one\"")
        );
        assert_eq!(Shard::from_scheduler(&env(&[]), None).unwrap(), None);
    }

    #[test]
    fn the_flag_wins_over_the_scheduler() {
        let g = env(&[("BATCH_TASK_INDEX", "1"), ("BATCH_TASK_COUNT", "3")]);
        assert_eq!(
            Shard::resolve(Some("0/2"), None, &g).unwrap().to_string(),
            "0/2"
        );
        assert_eq!(Shard::resolve(None, None, &g).unwrap().to_string(), "1/3");
        assert_eq!(
            Shard::resolve(None, None, &env(&[])).unwrap(),
            Shard::whole()
        );
    }
}
