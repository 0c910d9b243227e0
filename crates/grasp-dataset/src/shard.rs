//! Which part of the manifest one run plans ([`Shard`]): given as `I/N`, or read from the
//! environment of the engine that runs it — a Kubernetes Indexed Job
//! (`JOB_COMPLETION_INDEX`, with the total in `FLOATGRASP_SHARD_COUNT`, which the Job sets
//! to its `completions`) or a Slurm job array (`SLURM_ARRAY_TASK_ID` of
//! `FLOATGRASP_SHARD_COUNT` when that is set — then a task resubmitted alone, `sbatch
//! --array=7`, is still shard 7 — else counted from `SLURM_ARRAY_TASK_MIN` of
//! `SLURM_ARRAY_TASK_COUNT`). Object `k` of the manifest belongs
//! to shard `k mod N`, so shards are balanced whatever the manifest's order.

use crate::error::DatasetError;

/// Shard `index` of `count` (0 ≤ index < count).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0-based.
    pub index: usize,
    /// ≥ 1.
    pub count: usize,
}

/// Most shards of one dataset.
pub const MAX_SHARDS: usize = 1_000_000;

impl Shard {
    /// The whole manifest.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Shard `index` of `count`, checked.
    pub fn new(index: usize, count: usize) -> Result<Shard, DatasetError> {
        let spec = format!("{index}/{count}");
        if count == 0 || count > MAX_SHARDS {
            return Err(DatasetError::Shard {
                spec,
                reason: format!("the count must be 1 ..= {MAX_SHARDS}"),
            });
        }
        if index >= count {
            return Err(DatasetError::Shard {
                spec,
                reason: format!(
                    "shards are numbered from 0: expected 0 ..= {} of {count}",
                    count - 1
                ),
            });
        }
        Ok(Shard { index, count })
    }

    /// Parses `I/N` (e.g. `3/8`, 0-based).
    pub fn parse(spec: &str) -> Result<Shard, DatasetError> {
        let bad = |reason: &str| DatasetError::Shard {
            spec: spec.to_string(),
            reason: reason.to_string(),
        };
        let (i, n) = spec
            .split_once('/')
            .ok_or_else(|| bad("expected I/N, e.g. 0/4 (shard I of N, counted from 0)"))?;
        let i = i.trim().parse().map_err(|_| bad("I is not a number"))?;
        let n = n.trim().parse().map_err(|_| bad("N is not a number"))?;
        Shard::new(i, n)
    }

    /// The shard the engine's environment gives (`lookup` reads a variable; pass
    /// `|k| std::env::var(k).ok()`): a Slurm array task, then a Kubernetes Indexed Job;
    /// `None` when neither is set.
    pub fn from_environment(
        lookup: impl Fn(&str) -> Option<String>,
    ) -> Result<Option<Shard>, DatasetError> {
        let number = |name: &str| -> Result<Option<usize>, DatasetError> {
            match lookup(name) {
                None => Ok(None),
                Some(v) => v.trim().parse().map(Some).map_err(|_| DatasetError::Shard {
                    spec: format!("{name}={v}"),
                    reason: "not a non-negative integer".into(),
                }),
            }
        };
        let total = number("FLOATGRASP_SHARD_COUNT")?;
        if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
            if let Some(count) = total {
                return Shard::new(id, count).map(Some);
            }
            let count = number("SLURM_ARRAY_TASK_COUNT")?.ok_or_else(|| DatasetError::Shard {
                spec: format!("SLURM_ARRAY_TASK_ID={id}"),
                reason:
                    "SLURM_ARRAY_TASK_COUNT is not set (run as a job array: sbatch --array=0-(N-1))"
                        .into(),
            })?;
            let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let index = id.checked_sub(min).ok_or_else(|| DatasetError::Shard {
                spec: format!("SLURM_ARRAY_TASK_ID={id}"),
                reason: format!("below SLURM_ARRAY_TASK_MIN={min}"),
            })?;
            return Shard::new(index, count).map(Some);
        }
        if let Some(index) = number("JOB_COMPLETION_INDEX")? {
            let count = total.ok_or_else(|| DatasetError::Shard {
                spec: format!("JOB_COMPLETION_INDEX={index}"),
                reason: "FLOATGRASP_SHARD_COUNT is not set: set it to the Job's completions".into(),
            })?;
            return Shard::new(index, count).map(Some);
        }
        Ok(None)
    }

    /// Whether manifest object `index` is this shard's.
    pub fn contains(&self, index: usize) -> bool {
        index % self.count == self.index
    }

    /// The name of this shard's result files, `shard-0003-of-0008`.
    pub fn writer_name(&self) -> String {
        format!("shard-{:04}-of-{:04}", self.index, self.count)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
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
    fn parse_and_partition() {
        let s = Shard::parse("1/3").unwrap();
        let mine: Vec<usize> = (0..8).filter(|&k| s.contains(k)).collect();
        assert_eq!(mine, [1, 4, 7]);
        assert_eq!(s.writer_name(), "shard-0001-of-0003");
        // Every object is in exactly one shard.
        for k in 0..50 {
            let n = (0..3)
                .filter(|&i| Shard::new(i, 3).unwrap().contains(k))
                .count();
            assert_eq!(n, 1);
        }
        for bad in ["3/3", "1/0", "x/2", "2", "-1/2"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        assert!(
            Shard::parse("3/3")
                .unwrap_err()
                .to_string()
                .contains("from 0")
        );
    }

    #[test]
    fn engines_environment() {
        assert_eq!(Shard::from_environment(env(&[])).unwrap(), None);
        let slurm = env(&[
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "8"),
        ]);
        assert_eq!(
            Shard::from_environment(slurm).unwrap(),
            Some(Shard { index: 4, count: 8 })
        );
        let k8s = env(&[
            ("JOB_COMPLETION_INDEX", "2"),
            ("FLOATGRASP_SHARD_COUNT", "4"),
        ]);
        assert_eq!(
            Shard::from_environment(k8s).unwrap(),
            Some(Shard { index: 2, count: 4 })
        );
        // A Slurm task resubmitted alone keeps its shard when the total is given.
        let alone = env(&[
            ("SLURM_ARRAY_TASK_ID", "7"),
            ("SLURM_ARRAY_TASK_MIN", "7"),
            ("SLURM_ARRAY_TASK_COUNT", "1"),
            ("FLOATGRASP_SHARD_COUNT", "32"),
        ]);
        assert_eq!(
            Shard::from_environment(alone).unwrap(),
            Some(Shard {
                index: 7,
                count: 32
            })
        );
        let e = Shard::from_environment(env(&[("JOB_COMPLETION_INDEX", "2")])).unwrap_err();
        assert!(e.to_string().contains("FLOATGRASP_SHARD_COUNT"), "{e}");
        let e = Shard::from_environment(env(&[
            ("SLURM_ARRAY_TASK_ID", "9"),
            ("SLURM_ARRAY_TASK_COUNT", "8"),
        ]))
        .unwrap_err();
        assert!(e.to_string().contains("0 ..= 7"), "{e}");
    }
}
