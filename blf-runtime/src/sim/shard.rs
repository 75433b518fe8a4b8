//! Sweeps across machines: each process of a job array runs a
//! deterministic share of a sweep's cases ([`Shard`]), chosen by its index
//! in the array (Slurm job arrays, Kubernetes Indexed Jobs, or by hand).

use core::fmt;

/// A share of a sweep's cases: case k (0-based, in input order) belongs to
/// shard k mod `count`, so every shard gets an even mix of a grid's cases.
/// The same cases give the same shares on every machine, and the shards
/// together run every case once.
///
/// ```
/// use blf_runtime::sim::Shard;
///
/// let shard = Shard::new(1, 4)?;
/// let mine: Vec<usize> = (0..10).filter(|&k| shard.contains(k)).collect();
/// assert_eq!(mine, [1, 5, 9]);
/// assert!(Shard::new(4, 4).is_err());
/// # Ok::<(), blf_runtime::sim::ShardError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    index: usize,
    count: usize,
}

/// Why a shard could not be set, or read from the environment.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum ShardError {
    /// Not 0 ≤ index < count.
    OutOfRange {
        /// The shard's index.
        index: usize,
        /// The number of shards.
        count: usize,
    },
    /// An environment variable that is not a non-negative integer.
    NotANumber {
        /// The variable.
        var: &'static str,
        /// Its value.
        value: String,
    },
    /// One variable of a pair without the other.
    Missing {
        /// The variable that is not set.
        var: &'static str,
        /// The variable that is.
        with: &'static str,
    },
}

impl fmt::Display for ShardError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ShardError::OutOfRange { index, count } => write!(
                f,
                "shard {index} of {count} is out of range: the index must be 0 <= index < count"
            ),
            ShardError::NotANumber { var, value } => {
                write!(f, "{var} = {value:?} is not a non-negative integer")
            }
            ShardError::Missing { var, with } => {
                write!(f, "{with} is set but {var} is not: a shard needs both")
            }
        }
    }
}

impl std::error::Error for ShardError {}

impl Shard {
    /// Shard `index` of `count` (0 ≤ index < count).
    pub fn new(index: usize, count: usize) -> Result<Shard, ShardError> {
        if index >= count {
            return Err(ShardError::OutOfRange { index, count });
        }
        Ok(Shard { index, count })
    }

    /// The shard's index, 0-based.
    pub fn index(&self) -> usize {
        self.index
    }

    /// The number of shards.
    pub fn count(&self) -> usize {
        self.count
    }

    /// Whether case number `case` (0-based, in input order) is this
    /// shard's.
    pub fn contains(&self, case: usize) -> bool {
        case % self.count == self.index
    }

    /// The shard this process is, from its environment; `None` when none
    /// of the variables below is set (run every case):
    ///
    /// * a Slurm job array: `SLURM_ARRAY_TASK_ID` and
    ///   `SLURM_ARRAY_TASK_COUNT`, the index counted from
    ///   `SLURM_ARRAY_TASK_MIN` in steps of `SLURM_ARRAY_TASK_STEP` where
    ///   Slurm sets them (`--array=1-8` and `--array=0-30:2` work as
    ///   `--array=0-7`);
    /// * a Kubernetes Indexed Job: `JOB_COMPLETION_INDEX`, with the count
    ///   in `BLF_SHARD_COUNT` (Kubernetes does not export `completions`:
    ///   the Job's manifest sets it);
    /// * by hand: `BLF_SHARD_INDEX` and `BLF_SHARD_COUNT`.
    ///
    /// # Errors
    ///
    /// A value that is not a non-negative integer, an index without its
    /// count (or the other way round), an index out of range.
    pub fn from_env() -> Result<Option<Shard>, ShardError> {
        Self::from_vars(|name| std::env::var(name).ok())
    }

    /// [`Shard::from_env`] with the variables looked up by `var`.
    fn from_vars(var: impl Fn(&str) -> Option<String>) -> Result<Option<Shard>, ShardError> {
        let number = |name: &'static str| -> Result<Option<usize>, ShardError> {
            var(name)
                .map(|value| {
                    value
                        .trim()
                        .parse::<usize>()
                        .map_err(|_| ShardError::NotANumber { var: name, value })
                })
                .transpose()
        };
        let pair = |index: &'static str, count: &'static str| match (number(index)?, number(count)?)
        {
            (Some(i), Some(n)) => Ok(Some((i, n))),
            (None, None) => Ok(None),
            (Some(_), None) => Err(ShardError::Missing {
                var: count,
                with: index,
            }),
            (None, Some(_)) => Err(ShardError::Missing {
                var: index,
                with: count,
            }),
        };
        let slurm = pair("SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_COUNT")?;
        if let Some((id, count)) = slurm {
            let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let step = number("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
            let index = id
                .checked_sub(min)
                .filter(|d| d % step == 0)
                .map(|d| d / step)
                .ok_or(ShardError::OutOfRange { index: id, count })?;
            return Shard::new(index, count).map(Some);
        }
        if let Some(index) = number("JOB_COMPLETION_INDEX")? {
            let count = number("BLF_SHARD_COUNT")?.ok_or(ShardError::Missing {
                var: "BLF_SHARD_COUNT",
                with: "JOB_COMPLETION_INDEX",
            })?;
            return Shard::new(index, count).map(Some);
        }
        pair("BLF_SHARD_INDEX", "BLF_SHARD_COUNT")?
            .map(|(index, count)| Shard::new(index, count))
            .transpose()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn from(vars: &[(&str, &str)]) -> Result<Option<Shard>, ShardError> {
        Shard::from_vars(|name| {
            vars.iter()
                .find(|(k, _)| *k == name)
                .map(|(_, v)| v.to_string())
        })
    }

    #[test]
    fn the_environment_names_the_shard() {
        assert_eq!(from(&[]), Ok(None));
        let shard = |i, n| Ok(Some(Shard::new(i, n).unwrap()));
        // Slurm: --array=0-3, --array=1-4, --array=0-6:2.
        let slurm = |id, min, step| {
            from(&[
                ("SLURM_ARRAY_TASK_ID", id),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
                ("SLURM_ARRAY_TASK_MIN", min),
                ("SLURM_ARRAY_TASK_STEP", step),
            ])
        };
        assert_eq!(slurm("2", "0", "1"), shard(2, 4));
        assert_eq!(slurm("4", "1", "1"), shard(3, 4));
        assert_eq!(slurm("6", "0", "2"), shard(3, 4));
        assert_eq!(
            slurm("5", "0", "2"),
            Err(ShardError::OutOfRange { index: 5, count: 4 })
        );
        assert_eq!(
            from(&[
                ("SLURM_ARRAY_TASK_ID", "1"),
                ("SLURM_ARRAY_TASK_COUNT", "2")
            ]),
            shard(1, 2)
        );
        // Kubernetes Indexed Job.
        assert_eq!(
            from(&[("JOB_COMPLETION_INDEX", "3"), ("BLF_SHARD_COUNT", "5")]),
            shard(3, 5)
        );
        assert_eq!(
            from(&[("JOB_COMPLETION_INDEX", "3")]),
            Err(ShardError::Missing {
                var: "BLF_SHARD_COUNT",
                with: "JOB_COMPLETION_INDEX"
            })
        );
        // By hand.
        assert_eq!(
            from(&[("BLF_SHARD_INDEX", "0"), ("BLF_SHARD_COUNT", "1")]),
            shard(0, 1)
        );
        let e = from(&[("BLF_SHARD_INDEX", "x"), ("BLF_SHARD_COUNT", "2")]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "BLF_SHARD_INDEX = \"x\" is not a non-negative integer"
        );
        assert!(matches!(
            from(&[("BLF_SHARD_INDEX", "2"), ("BLF_SHARD_COUNT", "2")]),
            Err(ShardError::OutOfRange { index: 2, count: 2 })
        ));
        assert!(matches!(
            from(&[("BLF_SHARD_COUNT", "2")]),
            Err(ShardError::Missing {
                var: "BLF_SHARD_INDEX",
                ..
            })
        ));
    }

    #[test]
    fn the_shards_cover_every_case_once() {
        for count in 1..6 {
            for case in 0..50 {
                let owners = (0..count)
                    .filter(|&i| Shard::new(i, count).unwrap().contains(case))
                    .count();
                assert_eq!(owners, 1);
            }
        }
        assert!(Shard::new(0, 0).is_err());
    }
}
