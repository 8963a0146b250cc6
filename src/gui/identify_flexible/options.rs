//! The flexible window's options: the record fitted, the simulated experiment's noise, the band
//! (the record's excited band, or from and to in Hz, checked as the engine checks a band) and
//! the model's order (the one the response asks for, or the two-mass model or a chain of 2 to 4
//! modes), which make the engine's [`FitOptions`]. It draws and checks the options; the fit is
//! the engine's.

use egui::{DragValue, Grid, Ui};

use super::super::record_choice::{MeasuredChoice, record_row_ui};
use super::{FlexibleSource, FlexibleWindow, Records};
use crate::engine::identification::{FitOptions, MAX_MODES};

/// The model's order asked for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ModelOrder {
    /// The order the response asks for (the engine's choice).
    #[default]
    Auto,
    /// The two-mass model (eq. 1-2), one mode.
    TwoMass,
    /// A chain of this many modes, 2 to [`MAX_MODES`].
    Modes(usize),
}

impl ModelOrder {
    /// The engine's [`FitOptions::modes`] for this order.
    #[must_use]
    pub fn modes(self) -> Option<usize> {
        match self {
            Self::Auto => None,
            Self::TwoMass => Some(1),
            Self::Modes(n) => Some(n),
        }
    }
}

/// Why the engine would refuse `band_hz` (the check of `identify --band`: both ends above 0 and
/// finite, the lowest below the highest), in words naming the fields; `None` for a band it fits.
pub(super) fn band_refusal(band_hz: Option<(f64, f64)>) -> Option<String> {
    let (lo, hi) = band_hz?;
    (!(lo > 0.0 && hi > lo && hi.is_finite())).then(|| {
        format!(
            "the band from {lo} Hz to {hi} Hz cannot be fitted: \"from\" must be above 0 Hz and \
             below \"to\""
        )
    })
}

impl FlexibleWindow {
    /// The engine's options of the fit the window asks for.
    pub(super) fn fit_options(&self) -> FitOptions {
        FitOptions {
            band_hz: self.band_hz,
            modes: self.order.modes(),
            ..FitOptions::default()
        }
    }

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_band_is_refused_as_the_engine_refuses_it() {
        assert_eq!(band_refusal(None), None, "the excited band");
        assert_eq!(band_refusal(Some((2.0, 150.0))), None, "an ordered band");
        for bad in [(150.0, 2.0), (0.0, 50.0), (5.0, 5.0), (5.0, f64::INFINITY)] {
            let text = band_refusal(Some(bad)).expect("refused");
            assert!(text.contains("must be above 0 Hz"), "{bad:?}: {text}");
        }
    }

    #[test]
    fn each_order_asks_the_engine_for_its_modes() {
        assert_eq!(ModelOrder::Auto.modes(), None, "the engine's choice");
        assert_eq!(ModelOrder::TwoMass.modes(), Some(1), "one mode");
        assert_eq!(ModelOrder::Modes(3).modes(), Some(3), "three modes");
    }
}
