//! The identification windows' choice of record: the imported measured trace, offered when it
//! holds a current, or a record the engine simulates on the scenario (a strategy's run for the
//! rigid fit, the frequency-response experiment for the flexible one).
//!
//! Both "Identify" windows open on the measured trace when it can be fitted, show the same
//! "record" row (the measured trace named by its file, greyed out without a current, then the
//! window's simulated records), and refuse the same way when no trace is loaded. What a window
//! does with the record it is given is its own; nothing here fits.

use egui::Ui;

use super::measured::Measured;

/// Why a window on the measured trace has nothing to fit: none is loaded.
const NONE_LOADED: &str = "no measured trace is loaded (File › Import measured trace…)";

/// Whether the measured trace, if any, can be identified: it holds a current.
#[must_use]
fn has_current(measured: Option<&Measured>) -> bool {
    measured.is_some_and(|m| m.trace.current_a.is_some())
}

/// The record a window opens on: `on_measured` when the measured trace can be identified, else
/// `simulated`.
#[must_use]
pub(super) fn initial<S>(measured: Option<&Measured>, on_measured: S, simulated: S) -> S {
    if has_current(measured) {
        on_measured
    } else {
        simulated
    }
}

/// The loaded measured trace, or why there is none.
///
/// # Errors
/// When no measured trace is loaded.
pub(super) fn loaded(measured: Option<&Measured>) -> Result<&Measured, &'static str> {
    measured.ok_or(NONE_LOADED)
}

/// The measured trace as one choice of `source`, `on_measured`.
#[derive(Clone, Copy, Debug)]
pub(super) struct MeasuredChoice<S> {
    /// The value of `source` that picks the measured trace.
    pub(super) on_measured: S,
    /// What the window calls a measured record it can fit ("trace", "experiment").
    pub(super) noun: &'static str,
    /// The choice's tooltip: what the trace must hold.
    pub(super) hover: &'static str,
}

/// The "record" row of a window's options grid: the measured trace (enabled when it holds a
/// current), then the window's simulated records, drawn by `simulated_ui`.
pub(super) fn record_row_ui<S: PartialEq>(
    ui: &mut Ui,
    source: &mut S,
    (measured, choice): (Option<&Measured>, MeasuredChoice<S>),
    simulated_ui: impl FnOnce(&mut Ui, &mut S),
) {
    let MeasuredChoice {
        on_measured,
        noun,
        hover,
    } = choice;
    let fits = has_current(measured);
    ui.label("record");
    ui.vertical(|ui| {
        let text = measured.map_or_else(
            || format!("measured {noun} (none imported)"),
            |m| {
                let name = m.file_name();
                if fits {
                    format!("measured {noun} {name}")
                } else {
                    format!("measured trace {name} (no current column)")
                }
            },
        );
        ui.add_enabled_ui(fits, |ui| {
            ui.radio_value(source, on_measured, text)
                .on_hover_text(hover);
        });
        simulated_ui(ui, source);
    });
    ui.end_row();
}
