//! `shapers`: the vibration-suppression designer's table, the jerk time and every input shaper
//! side by side, and its curves as CSV.

use super::{CliError, Outcome, ShapersArgs};
use crate::engine::model::shaper::{Shaper, ShaperKind};
use crate::engine::run::Metric;
use crate::engine::scenario::caption::mode_shaper_text;
use crate::engine::scenario::write_atomically;
use crate::engine::studies::{
    KLIPPER_DAMPINGS, KLIPPER_DESIGN_DAMPING, SecondMode, SuppressionConfig, SuppressionStudy,
    ToleranceBand, klipper_basis, suppression_study,
};

/// Runs the study on the scenario and prints its table (or JSON).
pub(super) fn run(args: &ShapersArgs) -> Result<Outcome, CliError> {
    let checked = args.scenario.load_for_study()?;
    let strategy = args.strategy.unwrap_or(checked.get().strategy);
    let defaults = SuppressionConfig::default();
    let config = SuppressionConfig {
        max_error_pct: args.max_error_pct.unwrap_or(defaults.max_error_pct),
        ..defaults
    };
    let study = suppression_study(&checked, strategy, &config)?;
    if let Some(path) = &args.csv {
        write_atomically(path, study.to_csv().as_bytes())?;
    }
    Ok(if args.json {
        serde_json::to_string(&study).unwrap_or_default()
    } else {
        table(&study, checked.get())
    }
    .into())
}

/// One line per suppressor: its price in time, what the strategy makes of it, its bands.
fn table(study: &SuppressionStudy, scenario: &crate::engine::scenario::Scenario) -> String {
    let t = &scenario.trajectory;
    let ms = |v: Option<f64>| Metric::EndEffectorReadyTime.descriptor().format(v);
    let um = |v: Option<f64>| Metric::LoadRinging.descriptor().format(v);
    let within = 20.0;
    let at_design = |kind| {
        Shaper::design(
            kind,
            t.shaper_frequency_hz,
            t.shaper_damping_ratio,
            t.shaper_vibration_tolerance,
        )
        .vibration(t.shaper_frequency_hz, t.shaper_damping_ratio)
    };
    let mut lines = vec![format!(
        "Load mode {:.3} Hz; jerk time {:.2} ms; shapers designed for {:.3} Hz{}, ζ {}, EI \
             tolerance {} % (EI leaves {:.1} % at this damped design mode, 2-hump EI {:.1} %); \
             strategy {}",
        study.load_mode_hz,
        t.jerk_time_s * 1e3,
        t.shaper_frequency_hz,
        if t.shaper_follows_load_mode {
            " (following the load mode)"
        } else {
            ""
        },
        t.shaper_damping_ratio,
        t.shaper_vibration_tolerance * 100.0,
        at_design(ShaperKind::Ei) * 100.0,
        at_design(ShaperKind::TwoHumpEi) * 100.0,
        study.strategy.label()
    )];
    if let Some(second) = &study.second_mode {
        lines.push(second_mode_text(second));
    }
    let second = study.second_mode.is_some();
    lines.push(
        format!(
            "{:<30} {:>9} {:>9} {:>13} {:>14} {:>16} {:>21} {:>21}",
            "suppressor",
            "move",
            "added",
            "ready time",
            "load ringing",
            format!("worst ±{within:.0} %"),
            "band ≤ 5 %",
            "band ≤ 10 %"
        ) + if second {
            "       mode 2 band ≤ 5 %      mode 2 band ≤ 10 %"
        } else {
            ""
        },
    );
    for row in &study.rows {
        let band = |b: Option<ToleranceBand>| b.map_or_else(|| "-".to_owned(), |b| b.text());
        let mut line = format!(
            "{:<30} {:>6.1} ms {:>6.1} ms {:>13} {:>14} {:>16} {:>21} {:>21}",
            row.suppressor.label(),
            row.move_duration_s * 1e3,
            row.added_duration_s * 1e3,
            ms(row.nominal.end_effector_ready_time_s),
            um(row.nominal.load_ringing_m),
            um(row.worst_ringing_within_m(within)),
            band(row.band_5pct),
            band(row.band_10pct),
        );
        if second {
            line.push_str(&format!(
                " {:>23} {:>23}",
                band(row.second_band_5pct),
                band(row.second_band_10pct)
            ));
        }
        lines.push(line);
    }
    lines.push(
        "ready time and load ringing: the strategy on the nominal plant; worst: its largest load \
         ringing with the load mode off by up to that much; bands: the mode-frequency errors over \
         which the vibration left (ideal tracking, relative to the move the suppressor filters) \
         stays at or below 5 % and 10 %."
            .to_owned(),
    );
    lines.push(String::new());
    lines.extend(klipper_table());
    lines.join("\n")
}

/// What the study's second mode is and what every row carries for it.
fn second_mode_text(second: &SecondMode) -> String {
    let carried = second.shaper.map_or_else(
        || "no shaper for it (the rows leave it as their first-mode suppressor does)".to_owned(),
        |m| format!("every row's move also carries the {}", mode_shaper_text(&m)),
    );
    format!(
        "Second mode {:.3} Hz (ζ {:.3}): {carried}; mode 2 bands: the errors of that mode's \
         frequency over which its vibration left stays at or below 5 % and 10 %.",
        second.frequency_hz, second.damping_ratio
    )
}

/// The shapers on Klipper's basis beside the bands its documentation publishes.
fn klipper_table() -> Vec<String> {
    let band = |b: Option<ToleranceBand>| b.map_or_else(|| "-".to_owned(), |b| b.text());
    let published = |p: Option<(f64, f64)>| {
        p.map_or_else(
            || "-".to_owned(),
            |(lo, hi)| format!("{lo:+.0} … {hi:+.0} %"),
        )
    };
    let mut lines = vec![
        format!(
            "On Klipper's basis: designed for ζ {} (EI tolerance 5 %), bands held for every ζ \
             from {} to {}",
            KLIPPER_DESIGN_DAMPING,
            KLIPPER_DAMPINGS[0],
            KLIPPER_DAMPINGS[KLIPPER_DAMPINGS.len() - 1],
        ),
        format!(
            "{:<12} {:>10} {:>12} {:>21} {:>21} {:>17} {:>17}",
            "shaper",
            "at design",
            "worst there",
            "band ≤ 5 %",
            "band ≤ 10 %",
            "Klipper's 5 %",
            "Klipper's 10 %"
        ),
    ];
    let rows = klipper_basis();
    for row in &rows {
        lines.push(format!(
            "{:<12} {:>8.1} % {:>10.1} % {:>21} {:>21} {:>17} {:>17}",
            row.kind.label(),
            row.at_design * 100.0,
            row.worst_at_design * 100.0,
            band(row.band_5pct),
            band(row.band_10pct),
            published(row.published.0),
            published(row.published.1),
        ));
    }
    lines.push(
        "at design: the vibration left at the design mode (ζ 0.1); worst there: the largest at the \
         design frequency over the dampings (a level below it has no band); Klipper's bands: its \
         documentation's, for dampings \"approx. from 0.05 to 0.2\"."
            .to_owned(),
    );
    lines
}
