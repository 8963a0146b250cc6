//! Parameter sweeps: a grid over scenario fields (by their `--set` paths), run in parallel, one
//! row of metrics per grid point. A grid can be split into shards (`i/n`) so that a batch
//! scheduler runs it across jobs; shard `i` takes the contiguous block `[i·N/n, (i+1)·N/n)`.

use std::str::FromStr;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use thiserror::Error;

use crate::engine::error::ScenarioError;
use crate::engine::run::{METRICS, Metrics, metric_keys};
use crate::engine::scenario::simulate;
use crate::engine::scenario::{Scenario, schema};

/// One swept field: `path=start..end:steps`.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepAxis {
    /// The field's path, as for `--set`.
    pub path: String,
    /// First value.
    pub start: f64,
    /// Last value.
    pub end: f64,
    /// Number of values (≥ 1; 1 takes `start`).
    pub steps: usize,
}

impl SweepAxis {
    /// The `k`-th value of the axis.
    #[must_use]
    fn value(&self, k: usize) -> f64 {
        if self.steps <= 1 {
            self.start
        } else {
            self.start + (self.end - self.start) * k as f64 / (self.steps - 1) as f64
        }
    }
}

/// The most values an axis may have.
pub const MAX_SWEEP_STEPS: usize = 100_000;

/// Why a `path=start..end:steps` axis was refused.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
pub enum SweepAxisError {
    /// A separator is missing.
    #[error("expected {expected}")]
    Syntax {
        /// The part that was expected, e.g. `:steps after the range`.
        expected: &'static str,
    },
    /// A bound of the range is not a finite number.
    #[error("{bound} `{text}` is not a finite number")]
    NotANumber {
        /// `start` or `end`.
        bound: &'static str,
        /// The text given.
        text: String,
    },
    /// The number of steps is not a whole number in range.
    #[error("steps `{text}` is out of range (allowed: whole numbers 1 to {max})")]
    Steps {
        /// The text given.
        text: String,
        /// The most steps allowed ([`MAX_SWEEP_STEPS`]).
        max: usize,
    },
    /// The path names no field that takes a number.
    #[error("`{path}` cannot be swept: {reason}")]
    Field {
        /// The path as given.
        path: String,
        /// What the override said.
        reason: String,
    },
}

impl FromStr for SweepAxis {
    type Err = SweepAxisError;

    fn from_str(spec: &str) -> Result<Self, Self::Err> {
        let syntax = |expected| SweepAxisError::Syntax { expected };
        let (path, range) = spec
            .split_once('=')
            .ok_or_else(|| syntax("path=start..end:steps"))?;
        let (range, steps) = range
            .split_once(':')
            .ok_or_else(|| syntax(":steps after the range"))?;
        let (start, end) = range.split_once("..").ok_or_else(|| syntax("start..end"))?;
        let number = |bound, s: &str| {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| SweepAxisError::NotANumber {
                    bound,
                    text: s.to_owned(),
                })
        };
        Ok(Self {
            path: path.to_owned(),
            start: number("start", start)?,
            end: number("end", end)?,
            steps: steps
                .trim()
                .parse()
                .ok()
                .filter(|n| (1..=MAX_SWEEP_STEPS).contains(n))
                .ok_or_else(|| SweepAxisError::Steps {
                    text: steps.to_owned(),
                    max: MAX_SWEEP_STEPS,
                })?,
        })
    }
}

/// Which part of a grid this job runs: shard `index` of `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 0-based index, below `count`.
    pub index: usize,
    /// Number of shards (≥ 1).
    pub count: usize,
}

impl Default for Shard {
    fn default() -> Self {
        Self { index: 0, count: 1 }
    }
}

/// Why an `i/n` shard was refused.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
pub enum ShardError {
    /// Not two whole numbers separated by `/`.
    #[error("expected I/N, two whole numbers such as 2/8")]
    Syntax,
    /// The index is not below the number of shards.
    #[error("shard {index} of {count} does not exist (allowed: 0 ≤ I < N)")]
    OutOfRange {
        /// The 0-based index given.
        index: usize,
        /// The number of shards given.
        count: usize,
    },
}

impl FromStr for Shard {
    type Err = ShardError;

    fn from_str(spec: &str) -> Result<Self, Self::Err> {
        let (i, n) = spec.split_once('/').ok_or(ShardError::Syntax)?;
        let (index, count) = (
            i.trim().parse().map_err(|_| ShardError::Syntax)?,
            n.trim().parse().map_err(|_| ShardError::Syntax)?,
        );
        if index >= count {
            return Err(ShardError::OutOfRange { index, count });
        }
        Ok(Self { index, count })
    }
}

/// One grid point's outcome.
#[derive(Clone, Debug)]
pub struct SweepRow {
    /// Index in the whole grid (row-major, last axis fastest).
    pub index: usize,
    /// The axes' values at this point.
    pub values: Vec<f64>,
    /// The metrics, or why this point could not run (a value out of range, a bad tuning).
    pub outcome: Result<Metrics, ScenarioError>,
}

/// Number of points of the grid.
#[must_use]
pub fn sweep_grid_len(axes: &[SweepAxis]) -> usize {
    axes.iter().map(|a| a.steps).product()
}

/// The grid indices of `shard`.
#[must_use]
pub fn shard_range(total: usize, shard: Shard) -> std::ops::Range<usize> {
    (shard.index * total / shard.count)..((shard.index + 1) * total / shard.count)
}

fn values_at(axes: &[SweepAxis], mut index: usize) -> Vec<f64> {
    let mut values = vec![0.0; axes.len()];
    for (slot, axis) in values.iter_mut().zip(axes).rev() {
        *slot = axis.value(index % axis.steps);
        index /= axis.steps;
    }
    values
}

/// Checks that `axis` names a numeric field of `base`.
///
/// # Errors
/// [`SweepAxisError::Field`] when its path is not a field or does not take its start value.
pub fn validate_sweep_axis(base: &Scenario, axis: &SweepAxis) -> Result<(), SweepAxisError> {
    let mut s = base.clone();
    s.set(&format!("{}={}", axis.path, axis.start))
        .map_err(|e| SweepAxisError::Field {
            path: axis.path.clone(),
            reason: match e {
                ScenarioError::Override { message, .. } => message,
                ScenarioError::UnknownField { .. } => format!(
                    "no such scenario field (nearest: {})",
                    schema::nearest_number(&axis.path).join(", ")
                ),
                other => other.to_string(),
            },
        })
}

/// Runs `shard` of the grid over `base` in parallel; `progress` is called with the number of
/// points done so far (from any thread).
#[must_use]
pub fn run_sweep(
    base: &Scenario,
    axes: &[SweepAxis],
    shard: Shard,
    progress: &(dyn Fn(usize) + Sync),
) -> Vec<SweepRow> {
    let done = AtomicUsize::new(0);
    shard_range(sweep_grid_len(axes), shard)
        .into_par_iter()
        .map(|index| {
            let values = values_at(axes, index);
            let mut s = base.clone();
            let outcome = axes
                .iter()
                .zip(&values)
                .try_for_each(|(axis, v)| s.set(&format!("{}={v}", axis.path)))
                .and_then(|()| s.check())
                .and_then(|checked| simulate(&checked))
                .map(|r| r.metrics);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            SweepRow {
                index,
                values,
                outcome,
            }
        })
        .collect()
}

/// The rows as CSV: the axes' paths, then the metrics (empty where a point failed, with the
/// reason in `error`).
#[must_use]
pub fn sweep_csv(axes: &[SweepAxis], rows: &[SweepRow]) -> String {
    use std::fmt::Write as _;
    let mut out = String::from("index,");
    for a in axes {
        out.push_str(&a.path);
        out.push(',');
    }
    out.push_str(&metric_keys().join(","));
    out.push_str(",diverged_at_s,error\n");
    for row in rows {
        let _ = write!(out, "{},", row.index);
        for v in &row.values {
            let _ = write!(out, "{v},");
        }
        match &row.outcome {
            Ok(m) => {
                let cells: Vec<String> = METRICS
                    .iter()
                    .map(|d| {
                        d.metric
                            .value(m)
                            .map_or_else(String::new, |v| format!("{v}"))
                    })
                    .collect();
                let _ = writeln!(
                    out,
                    "{},{},",
                    cells.join(","),
                    m.diverged_at_s.map_or_else(String::new, |t| format!("{t}"))
                );
            }
            Err(e) => {
                let _ = writeln!(
                    out,
                    "{}\"{}\"",
                    ",".repeat(METRICS.len() + 1),
                    e.to_string().replace('"', "'")
                );
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_and_shard_parse() {
        let a: SweepAxis = "plant.m2_kg=20..40:5".parse().expect("axis");
        assert_eq!(
            (a.start, a.end, a.steps, a.value(4)),
            (20.0, 40.0, 5, 40.0),
            "parsed"
        );
        assert!(
            "plant.m2_kg=20..x:5".parse::<SweepAxis>().is_err(),
            "bad end"
        );
        assert_eq!(
            "2/3".parse::<Shard>().expect("shard"),
            Shard { index: 2, count: 3 },
            "parsed"
        );
        assert!("3/3".parse::<Shard>().is_err(), "index below count");
    }

    #[test]
    fn each_bad_spec_is_refused_with_its_own_kind() {
        assert_eq!(
            "plant.m2_kg=20..x:5".parse::<SweepAxis>(),
            Err(SweepAxisError::NotANumber {
                bound: "end",
                text: "x".to_owned()
            }),
            "a bad bound names the bound"
        );
        assert_eq!(
            "plant.m2_kg=20..40".parse::<SweepAxis>(),
            Err(SweepAxisError::Syntax {
                expected: ":steps after the range"
            }),
            "a missing part says which"
        );
        assert_eq!(
            "plant.m2_kg=20..40:0".parse::<SweepAxis>(),
            Err(SweepAxisError::Steps {
                text: "0".to_owned(),
                max: MAX_SWEEP_STEPS
            }),
            "zero steps"
        );
        assert_eq!(
            "9/8".parse::<Shard>(),
            Err(ShardError::OutOfRange { index: 9, count: 8 }),
            "an index past the count"
        );
        assert_eq!(
            "0/0".parse::<Shard>(),
            Err(ShardError::OutOfRange { index: 0, count: 0 }),
            "no shards at all"
        );
        assert_eq!("2-8".parse::<Shard>(), Err(ShardError::Syntax), "no slash");
        let axis: SweepAxis = "plant.nothing=1..2:2".parse().expect("parses");
        assert!(
            matches!(
                validate_sweep_axis(&Scenario::default(), &axis),
                Err(SweepAxisError::Field { path, .. }) if path == "plant.nothing"
            ),
            "an unknown path is a field error naming the path"
        );
    }

    #[test]
    fn shards_cover_the_grid_exactly_once() {
        for total in [0, 1, 7, 100] {
            let mut covered: Vec<usize> = (0..3)
                .flat_map(|i| shard_range(total, Shard { index: i, count: 3 }))
                .collect();
            covered.sort_unstable();
            assert_eq!(covered, (0..total).collect::<Vec<_>>(), "total {total}");
        }
    }

    #[test]
    fn grid_is_row_major() {
        let axes = [
            "a=0..1:2".parse().expect("a"),
            "b=10..30:3".parse().expect("b"),
        ];
        assert_eq!(values_at(&axes, 0), vec![0.0, 10.0], "first");
        assert_eq!(values_at(&axes, 1), vec![0.0, 20.0], "last axis fastest");
        assert_eq!(values_at(&axes, 5), vec![1.0, 30.0], "last");
    }
}
