//! The flexible window's options: the record fitted, the simulated experiment's noise, the band
//! (the record's excited band, or from and to in Hz, checked as the engine checks a band) and
//! the model's order (the one the response asks for, or the two-mass model or a chain of 2 to 4
//! modes), which make the engine's [`FitOptions`]. It draws and checks the options; the fit is
//! the engine's.

use egui::{DragValue, Grid, Ui};

use super::super::record_choice::{MeasuredChoice, record_row_ui};
use super::fitting::{FlexibleSource, ModelOrder, Records};
use super::window::FlexibleWindow;
use crate::engine::identification::MAX_MODES;

impl FlexibleWindow {
    pub(super) fn options_ui(&mut self, ui: &mut Ui, (measured, response): Records<'_>) {
        let choice = MeasuredChoice {
            on_measured: FlexibleSource::Measured,
            noun: "experiment",
            hover: "the imported trace: time, current, motor position, and the excitation \
                    column of a closed-loop experiment",
        };
        Grid::new("flexible-options")
            .num_columns(2)
            .spacing([12.0, 4.0])
            .show(ui, |ui| {
                record_row_ui(ui, &mut self.source, (measured, choice), |ui, source| {
                    let text = response.map_or_else(
                        || "measured response (none imported)".to_owned(),
                        |r| {
                            format!(
                                "measured response {} ({} lines)",
                                r.file_name(),
                                r.frf.frequency_hz.len()
                            )
                        },
                    );
                    ui.add_enabled_ui(response.is_some(), |ui| {
                        ui.radio_value(source, FlexibleSource::Response, text)
                            .on_hover_text(
                                "the frequency response imported by File › Import measured \
                                 frequency response…, fitted over its lines",
                            );
                    });
                    ui.radio_value(
                        source,
                        FlexibleSource::Simulated,
                        "experiment simulated on this scenario's plant",
                    )
                    .on_hover_text(
                        "a 10 s chirp over 0.2× to 5× the resonance at a fifth of the current \
                         limit, added to a low-gain PD loop (the command line's excite --simulate)",
                    );
                });
                if self.source == FlexibleSource::Simulated {
                    let label = ui.label("current noise");
                    ui.add(
                        DragValue::new(&mut self.noise_a_rms)
                            .speed(0.005)
                            .range(0.0..=30.0)
                            .suffix(" A RMS")
                            .max_decimals(3),
                    )
                    .labelled_by(label.id)
                    .on_hover_text(
                        "white noise on the applied current of the simulated experiment",
                    );
                    ui.end_row();
                }
                self.band_ui(ui);
                self.order_ui(ui);
            });
    }

    /// The band fitted: the excited one, or one typed (its ends checked as the engine checks
    /// them when the fit would start).
    fn band_ui(&mut self, ui: &mut Ui) {
        ui.label("band");
        ui.horizontal_wrapped(|ui| {
            let mut own = self.band_hz.is_some();
            ui.checkbox(&mut own, "fit over").on_hover_text(
                "off: the band the excitation put its power in (a measured response's lines); \
                 either is cut to what the record resolves (four lines of its resolution up)",
            );
            if own != self.band_hz.is_some() {
                self.band_hz = own.then(|| self.fit().map_or((1.0, 100.0), |f| f.band_hz));
            }
            if let Some((lo, hi)) = &mut self.band_hz {
                let label = ui.label("from");
                ui.add(DragValue::new(lo).speed(0.1).range(0.0..=1e5).suffix(" Hz"))
                    .labelled_by(label.id);
                let label = ui.label("to");
                ui.add(DragValue::new(hi).speed(0.5).range(0.0..=1e5).suffix(" Hz"))
                    .labelled_by(label.id);
            } else if let Some(fit) = self.fit() {
                ui.weak(format!(
                    "the excited band, {:.2} to {:.2} Hz",
                    fit.band_hz.0, fit.band_hz.1
                ));
            }
        });
        ui.end_row();
    }

    /// The model's order: the one the response asks for, or one chosen.
    fn order_ui(&mut self, ui: &mut Ui) {
        ui.label("model order");
        ui.horizontal_wrapped(|ui| {
            ui.radio_value(&mut self.order, ModelOrder::Auto, "Auto")
                .on_hover_text(
                    "the order the response asks for: its resonances and anti-resonances, kept \
                     when a chain lowers Akaike's criterion below the two-mass model's",
                );
            ui.radio_value(&mut self.order, ModelOrder::TwoMass, "two-mass")
                .on_hover_text("the two-mass model of eq. 1-2: one mode");
            for n in 2..=MAX_MODES {
                ui.radio_value(&mut self.order, ModelOrder::Modes(n), format!("{n} modes"))
                    .on_hover_text(format!(
                        "a chain of {} masses on springs, fitted as asked",
                        n + 1
                    ));
            }
        });
        ui.end_row();
    }
}
