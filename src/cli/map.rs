//! `map`: every strategy and profile over strokes × payloads, as CSV.

use std::sync::atomic::AtomicBool;

use super::studies::progress_bar;
use super::{CliError, MapArgs, Outcome};
use crate::engine::scenario::write_atomically;
use crate::engine::studies::{
    MapConfig, linear_steps, logarithmic_steps, map_csv, run_map, second_shaper_note,
};

/// `MIN..MAX:N` as its three numbers, `N` at least 1.
pub(super) fn parse_range(text: &str) -> Result<(f64, f64, usize), String> {
    let bad = || format!("`{text}` is not MIN..MAX:N (for example 0.001..0.9:40)");
    let (span, n) = text.split_once(':').ok_or_else(bad)?;
    let (min, max) = span.split_once("..").ok_or_else(bad)?;
    let number = |t: &str| t.trim().parse::<f64>().map_err(|_| bad());
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    let (min, max) = (number(min)?, number(max)?);
    if n == 0 || min.partial_cmp(&max).is_none_or(|o| o.is_gt()) {
        return Err(format!(
            "`{text}`: MIN must not exceed MAX and N must be at least 1"
        ));
    }
    Ok((min, max, n))
}

/// Runs the map and prints or writes its CSV.
pub(super) fn run(args: &MapArgs) -> Result<Outcome, CliError> {
    let checked = args.scenario.load()?;
    let defaults = MapConfig::of(checked.get());
    let config = MapConfig {
        strokes_m: args
            .strokes
            .map_or(defaults.strokes_m, |(a, b, n)| logarithmic_steps(a, b, n)),
        payloads_kg: args
            .payloads
            .map_or(defaults.payloads_kg, |(a, b, n)| linear_steps(a, b, n)),
        strategies: if args.strategies.is_empty() {
            defaults.strategies
        } else {
            args.strategies.clone()
        },
        suppressors: if args.profiles.is_empty() {
            defaults.suppressors
        } else {
            args.profiles.clone()
        },
        nominal: args.nominal,
    };
    let bar = progress_bar("{bar:40} {pos}/{len} cells, {elapsed} elapsed, eta {eta}");
    bar.set_length(config.cells() as u64);
    let cells = run_map(
        &checked,
        &config,
        &|done| bar.set_position(done as u64),
        &AtomicBool::new(false),
    )?;
    bar.finish_and_clear();
    let csv = map_csv(&cells);
    let refused = cells.iter().filter(|c| c.error.is_some()).count();
    Ok(match &args.out {
        Some(path) => {
            write_atomically(path, csv.as_bytes())?;
            format!(
                "wrote {} cells ({} strokes × {} payloads × {} strategies × {} profiles, each the \
                 worst case over {}) to {} ({refused} could not be run)",
                cells.len(),
                config.strokes_m.len(),
                config.payloads_kg.len(),
                config.strategies.len(),
                config.suppressors.len(),
                if config.nominal {
                    "the nominal plant alone".to_owned()
                } else {
                    checked.get().uncertainty.describe()
                },
                path.display()
            ) + &second_shaper_note(&checked.get().trajectory)
                .map(|note| format!("; {note}"))
                .unwrap_or_default()
        }
        None => csv,
    }
    .into())
}
