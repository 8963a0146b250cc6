//! `sweep`: a grid over scenario fields, run in parallel (or one shard of it), as CSV.

use super::studies::progress_bar;
use super::{CliError, Outcome, SweepArgs};
use crate::engine::scenario::write_atomically;
use crate::engine::studies::{
    Shard, SweepAxis, run_sweep, shard_range, sweep_csv, sweep_grid_len, validate_sweep_axis,
};

/// Runs the grid (or the shard asked for) and prints or writes its CSV.
pub(super) fn run(args: &SweepArgs) -> Result<Outcome, CliError> {
    let base = args.scenario.load()?.get().clone();
    let axes = args
        .vary
        .iter()
        .map(|spec| {
            let vary = |reason| CliError::Vary {
                spec: spec.clone(),
                reason,
            };
            let axis: SweepAxis = spec.parse().map_err(vary)?;
            validate_sweep_axis(&base, &axis).map_err(vary)?;
            Ok(axis)
        })
        .collect::<Result<Vec<_>, CliError>>()?;
    let shard: Shard = match &args.shard {
        Some(spec) => spec.parse().map_err(|reason| CliError::Shard {
            spec: spec.clone(),
            reason,
        })?,
        None => Shard::default(),
    };
    let total = shard_range(sweep_grid_len(&axes), shard).len();
    let bar = progress_bar("{bar:40} {pos}/{len} points, {elapsed} elapsed, eta {eta}");
    bar.set_length(total as u64);
    let rows = run_sweep(&base, &axes, shard, &|done| bar.set_position(done as u64));
    bar.finish_and_clear();
    let csv = sweep_csv(&axes, &rows);
    let failed = rows.iter().filter(|r| r.outcome.is_err()).count();
    Ok(match &args.out {
        Some(path) => {
            write_atomically(path, csv.as_bytes())?;
            format!(
                "wrote {} rows to {} ({failed} points refused)",
                rows.len(),
                path.display()
            )
        }
        None => csv,
    }
    .into())
}
