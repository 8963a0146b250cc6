//! The "Identify flexible model" window: the engine's frequency-response identification of the
//! two-mass model (eq. 1-2) from a measured experiment, a measured frequency response or the
//! experiment simulated on the scenario's plant, and "Apply to plant" through the normal,
//! undoable scenario edit.
//!
//! The experiment is [`simulate_experiment`], the estimate and the fit [`identify_flexible_in`]
//! (the command line's `excite --simulate` and `identify --flexible [--band]`), a measured
//! response's fit [`identify_flexible_from_frf`] (`identify --frf`); the window
//! chooses the record, the noise and the band, caches the fit until they change ([`FlexibleWindow::refresh`], run by
//! the workbench after the layout) and draws the engine's measured and fitted responses, their
//! coherence, and the resonance and anti-resonance. Nothing here estimates or fits.

use egui::{Color32, DragValue, Grid, RichText, Ui};
use egui_plot::{Corner, Legend, Line, LineStyle, Plot, PlotPoints, VLine};
use realfft::num_complex::Complex64;

use super::command::Command;
use super::filters::{PlacementOutcome, placement_edit, placement_outcome, placement_ui};
use super::measured::Measured;
use super::measured_response::MeasuredFrf;
use super::record_choice::{self, MeasuredChoice, record_row_ui};
use super::widgets::{BAD, WARNING, hz, log_125_label, log_spacer, nice_grid, side_window, tick};
use crate::engine::identification::{
    AxisFrf, Chain, ChainFit, DriveSetup, Experiment, FitOptions, FlexibleFit, GivenFrf,
    LoadSignal, MeasuredResponse as Response, Record, TwoMass, figure_text,
    identify_flexible_from_frf, identify_flexible_in, simulate_experiment, unwrapped_phase_deg,
};
use crate::engine::linear::{DEFAULT_TARGET_DB, place_notches_on};
use crate::engine::model::plant::PlantConfig;
use crate::engine::scenario::Scenario;

/// Which record is identified.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FlexibleSource {
    /// The imported measured trace (it needs current and excitation columns).
    Measured,
    /// The imported measured frequency response.
    Response,
    /// The default experiment simulated on the scenario's plant (its encoder, dry friction and
    /// current limit), with the window's current noise.
    Simulated,
}

/// The records imported: the measured trace and the measured frequency response, each if any.
pub(super) type Records<'a> = (Option<&'a Measured>, Option<&'a MeasuredFrf>);

/// Why a window on the measured response has nothing to fit: none is loaded.
const NO_RESPONSE: &str =
    "no measured frequency response is loaded (File › Import measured frequency response…)";

/// What a fit depends on; the fit is redone when it changes.
#[derive(Clone, Debug, PartialEq)]
struct Key {
    source: FlexibleSource,
    record_id: u64,
    response_id: u64,
    plant: PlantConfig,
    sample_time_s: f64,
    noise_a_rms: f64,
    band_hz: Option<(f64, f64)>,
}

/// The flexible-identification window's state.
#[derive(Debug)]
pub struct FlexibleWindow {
    /// The record identified.
    pub source: FlexibleSource,
    /// RMS of the white noise on the simulated experiment's current \[A], ≥ 0.
    pub noise_a_rms: f64,
    /// Apply also writes the controllers' rigid model (`m = m1 + m2`, `fv`).
    pub apply_model: bool,
    /// Apply also sets the bang-bang-jerk profile's jerk time to the cancelling one, the
    /// anti-resonance's period.
    pub apply_jerk_time: bool,
    /// The band fitted, lowest and highest \[Hz]; `None` for the one the excitation put its
    /// power in (either cut to what the record resolves).
    pub band_hz: Option<(f64, f64)>,
    fitted: Option<(Key, Result<FlexibleFit, String>)>,
    /// The last notch placement from the record: the scenario it wrote and what it found (or
    /// why it failed), shown while the scenario is that one.
    placed: Option<PlacementOutcome>,
    /// The plant "Apply to plant" last wrote: while the scenario holds it, the fit stays the one
    /// applied (the experiment is not simulated again on the plant it wrote).
    applied: Option<PlantConfig>,
}

impl FlexibleWindow {
    /// A window on the measured trace if it holds an excitation and a current, else on the
    /// measured response if one is loaded, else on the simulated experiment with 0.05 A RMS of
    /// current noise.
    #[must_use]
    pub fn new(measured: Option<&Measured>, response: Option<&MeasuredFrf>) -> Self {
        let otherwise = if response.is_some() {
            FlexibleSource::Response
        } else {
            FlexibleSource::Simulated
        };
        Self {
            source: record_choice::initial(measured, FlexibleSource::Measured, otherwise),
            noise_a_rms: 0.05,
            apply_model: true,
            apply_jerk_time: true,
            band_hz: None,
            fitted: None,
            placed: None,
            applied: None,
        }
    }

    /// The current fit, if one could be made.
    #[must_use]
    pub fn fit(&self) -> Option<&FlexibleFit> {
        self.fitted.as_ref().and_then(|(_, f)| f.as_ref().ok())
    }

    /// Why no fit could be made, if so.
    #[must_use]
    pub fn refusal(&self) -> Option<&str> {
        self.fitted
            .as_ref()
            .and_then(|(_, f)| f.as_ref().err())
            .map(String::as_str)
    }

    /// Re-identifies when the record, the plant or the noise changed (the engine takes tens of
    /// milliseconds); the workbench calls it where it starts work, after the layout. Whether it
    /// re-identified.
    pub fn refresh(&mut self, scenario: &Scenario, records: Records<'_>) -> bool {
        let key = Key {
            source: self.source,
            record_id: records.0.map_or(0, |m| m.id),
            response_id: records.1.map_or(0, |r| r.id),
            plant: scenario.plant.clone(),
            sample_time_s: scenario.simulation.sample_time_s,
            noise_a_rms: self.noise_a_rms,
            band_hz: self.band_hz,
        };
        if self.fitted.as_ref().is_some_and(|(k, _)| *k == key) {
            return false;
        }
        // The plant this window wrote: keep the fit it came from rather than fit again on it
        // (a fit of the fitted plant differs by the experiment's noise, and invites applying
        // again).
        if self.applied.as_ref() == Some(&scenario.plant)
            && let Some((k, _)) = &self.fitted
            && (Key {
                plant: k.plant.clone(),
                ..key.clone()
            }) == *k
        {
            return false;
        }
        let outcome = self.identify(scenario, records);
        self.fitted = Some((key, outcome));
        true
    }

    fn identify(&self, scenario: &Scenario, records: Records<'_>) -> Result<FlexibleFit, String> {
        let setup = DriveSetup::of(&scenario.plant);
        match self.source {
            FlexibleSource::Response => {
                let r = records.1.ok_or(NO_RESPONSE)?;
                let options = FitOptions {
                    band_hz: self.band_hz,
                    ..FitOptions::default()
                };
                identify_flexible_from_frf(&GivenFrf::of_axis(&r.frf), &setup, options)
                    .map_err(|e| e.to_string())
            }
            FlexibleSource::Measured => {
                let m = record_choice::loaded(records.0)?;
                let record = Record::of_trace(&m.trace).map_err(|e| e.to_string())?;
                identify_flexible_in(&record, &setup, self.band_hz).map_err(|e| e.to_string())
            }
            FlexibleSource::Simulated => {
                let mut experiment =
                    Experiment::for_plant(&scenario.plant, scenario.simulation.sample_time_s);
                experiment.current_noise_a_rms = self.noise_a_rms;
                let r = simulate_experiment(&scenario.plant, &experiment)
                    .map_err(|e| format!("the experiment is refused: {e}"))?;
                let record = Record {
                    sample_time_s: experiment.excitation.sample_time_s,
                    excitation_a: Some(&r.excitation_a),
                    current_a: &r.current_a,
                    motor_pos_m: &r.motor_pos_m,
                    load: Some(LoadSignal::Position(&r.load_pos_m)),
                };
                identify_flexible_in(&record, &setup, self.band_hz).map_err(|e| e.to_string())
            }
        }
    }

    /// The scenario with the fit applied as the window's options say.
    #[must_use]
    pub fn applied(&self, scenario: &Scenario) -> Option<Scenario> {
        let fit = self.fit()?;
        let mut candidate = scenario.clone();
        candidate.plant = fit.applied_to(&scenario.plant);
        if self.apply_model {
            candidate.model.mass_kg = fit.moving_mass_kg();
            candidate.model.viscous_friction_n_s_per_m = fit.viscous_friction_n_s_per_m.value;
        }
        if self.apply_jerk_time {
            candidate.trajectory.jerk_time_s = fit.cancelling_jerk_time_s();
        }
        Some(candidate)
    }

    /// Draws the window inside `area` (the central area under the tab strip), at its right;
    /// returns the edit of "Apply to plant". `open` is cleared when it is closed.
    pub fn ui(
        &mut self,
        ui: &Ui,
        area: egui::Rect,
        open: &mut bool,
        scenario: &Scenario,
        records: Records<'_>,
    ) -> Option<Command> {
        let mut command = None;
        side_window("Identify flexible model", area, 620.0, open).show(ui.ctx(), |ui| {
            command = self.contents_ui(ui, scenario, records);
        });
        command
    }

    fn options_ui(&mut self, ui: &mut Ui, (measured, response): Records<'_>) {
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
            });
    }

    /// The band fitted: the excited one, or one typed (kept ordered, above 0).
    fn band_ui(&mut self, ui: &mut Ui) {
        ui.label("band");
        ui.horizontal(|ui| {
            let mut own = self.band_hz.is_some();
            ui.checkbox(&mut own, "fit over").on_hover_text(
                "off: the band the excitation put its power in; either is cut to what the \
                     record resolves (four lines of its resolution up)",
            );
            if own != self.band_hz.is_some() {
                self.band_hz = own.then(|| self.fit().map_or((1.0, 100.0), |f| f.band_hz));
            }
            if let Some((lo, hi)) = &mut self.band_hz {
                let label = ui.label("from");
                ui.add(
                    DragValue::new(lo)
                        .speed(0.1)
                        .range(0.01..=*hi * 0.999)
                        .suffix(" Hz"),
                )
                .labelled_by(label.id);
                let label = ui.label("to");
                ui.add(
                    DragValue::new(hi)
                        .speed(0.5)
                        .range(*lo * 1.001..=1e5)
                        .suffix(" Hz"),
                )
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

    fn contents_ui(
        &mut self,
        ui: &mut Ui,
        scenario: &Scenario,
        records: Records<'_>,
    ) -> Option<Command> {
        ui.label(
            "The response from the current to the motor position (and to the load, when \
             recorded), estimated from the excitation (Welch H1), with m1, m2, k, c and fv of \
             eq. 1-2 fitted to it (Levenberg–Marquardt, weighted by coherence).",
        );
        self.options_ui(ui, records);
        ui.separator();
        if let Some(reason) = self.refusal() {
            ui.label(RichText::new(format!("No fit: {reason}")).color(BAD));
            return None;
        }
        let fit = self.fit()?;
        // The fitted response, when it is the measured one's: its lines and coherence.
        let given = records
            .1
            .filter(|_| self.source == FlexibleSource::Response);
        if let Some(r) = given {
            ui.label(response_heading(fit, &r.frf));
        }
        match fit.chosen_chain() {
            Some(chain) => chain_results_ui(ui, fit, chain, scenario),
            None => results_ui(ui, fit, scenario),
        }
        ui.label(format!("Model order: {}.", fit.order_note));
        let listed = |f: &[f64]| {
            if f.is_empty() {
                "none".to_owned()
            } else {
                f.iter().map(|f| hz(*f)).collect::<Vec<_>>().join(", ")
            }
        };
        ui.label(format!(
            "The measured response shows resonances at {} and anti-resonances at {} (a two-mass \
             axis shows one of each).",
            listed(&fit.measured_resonances_hz),
            listed(&fit.measured_anti_resonances_hz)
        ));
        for warning in &fit.warnings {
            ui.label(RichText::new(format!("Note: {warning}.")).color(WARNING));
        }
        let command = self
            .apply_ui(ui, scenario)
            .or_else(|| self.notches_ui(ui, scenario));
        if let Some(fit) = self.fit() {
            let coherence = given.is_none_or(|r| r.frf.coherence.is_some());
            response_plots_ui(ui, fit, coherence);
        }
        command
    }

    fn apply_ui(&mut self, ui: &mut Ui, scenario: &Scenario) -> Option<Command> {
        ui.horizontal(|ui| {
            ui.checkbox(&mut self.apply_model, "also the controllers' model")
                .on_hover_text("m = m1 + m2 and fv, the rigid model the PFC controllers use");
            ui.checkbox(&mut self.apply_jerk_time, "also the cancelling jerk time")
                .on_hover_text("Tj = 1/f of the anti-resonance, the load's mode");
        });
        let candidate = self.applied(scenario)?;
        let refusal = candidate.clone().check().err();
        if let Some(e) = &refusal {
            ui.label(RichText::new(format!("Cannot apply: {e}")).color(BAD));
        }
        let apply = ui
            .add_enabled(
                refusal.is_none() && candidate != *scenario,
                egui::Button::new("Apply to plant"),
            )
            .on_hover_text(
                "write the fitted model into the simulated plant: m1, m2, k, ζ and fv, and with \
                 more modes every mass behind the load on its spring and damping ratio (one \
                 undoable edit; the extra load, when on, comes off m2)",
            );
        if self.applied.as_ref() == Some(&scenario.plant) && candidate == *scenario {
            ui.label(
                RichText::new(
                    "Applied: the plant holds this fit (Edit > Undo reverts it); the experiment \
                     is not simulated again on the plant it wrote.",
                )
                .color(super::widgets::GOOD),
            );
        }
        if !apply.clicked() {
            return None;
        }
        self.applied = Some(candidate.plant.clone());
        let also = match (self.apply_model, self.apply_jerk_time) {
            (true, true) => ", the controllers' model and the cancelling jerk time",
            (true, false) => " and the controllers' model",
            (false, true) => " and the cancelling jerk time",
            (false, false) => "",
        };
        Some(Command::Apply {
            scenario: Box::new(candidate),
            what: "applying the identified flexible model".to_owned(),
            done: format!(
                "Applied the identified flexible model to the plant{also} (Edit > Undo reverts \
                 it)."
            ),
        })
    }
}

impl FlexibleWindow {
    /// "Place notches from this record": the engine's placement for the tuned strategy, judged
    /// on the record's measured motor response instead of the model (one undoable edit of its
    /// filters), and what it found while the scenario is the one it wrote.
    fn notches_ui(&mut self, ui: &mut Ui, scenario: &Scenario) -> Option<Command> {
        let te = scenario.simulation.sample_time_s;
        let axis = self
            .fit()
            .and_then(|fit| fit.measured_axis(&scenario.plant, te));
        let strategy = scenario.strategy;
        let place = ui
            .add_enabled(
                axis.is_some(),
                egui::Button::new("Place notches from this record"),
            )
            .on_hover_text(format!(
                "{}: a notch on the current set-point at each measured resonance above twice the \
                 loop's crossover that is short of {DEFAULT_TARGET_DB} dB of margin on the \
                 record's own response (one undoable edit; edit them in the Stability tab)",
                strategy.label()
            ));
        let placed = match (place.clicked(), axis) {
            (true, Some(axis)) => {
                let result = scenario
                    .clone()
                    .check()
                    .and_then(|c| place_notches_on(&c, strategy, DEFAULT_TARGET_DB, &[axis]))
                    .map_err(|e| e.to_string());
                Some(placement_outcome(scenario, strategy, result))
            }
            _ => None,
        };
        let command = placed.and_then(|outcome| {
            let edit = placement_edit(&outcome, scenario, strategy, " from the record");
            self.placed = Some(outcome);
            edit
        });
        placement_ui(ui, scenario, self.placed.as_ref());
        command
    }
}

/// The heading of a measured response's fit, as `identify --frf` prints it: the model, the
/// response's lines, the drive's sample time and the signal it ends at, and the coherence when
/// the file holds one.
fn response_heading(fit: &FlexibleFit, frf: &AxisFrf) -> String {
    format!(
        "Flexible {} from {}; {}.",
        fit.model_name(),
        frf.description(),
        fit.coherence_text()
    )
}

/// The fitted two-mass figures beside the scenario's.
fn results_ui(ui: &mut Ui, fit: &FlexibleFit, scenario: &Scenario) {
    let plant = &scenario.plant;
    let figures = plant.figures();
    let now = TwoMass::of(plant);
    // The engine's rows, each beside the scenario's figure.
    let scenario_figures = [
        format!("{} kg", figure_text(plant.m1_kg, 3)),
        format!("{} kg", figure_text(figures.load_mass_kg, 3)),
        format!("{} kg", figure_text(figures.total_mass_kg, 3)),
        format!("{} N/m", figure_text(plant.stiffness_n_per_m, 0)),
        format!("{} N·s/m", figure_text(figures.damping_n_s_per_m, 3)),
        format!("{} N·s/m", figure_text(plant.viscous_friction_n_s_per_m, 3)),
        hz(now.resonance_hz()),
        format!("{:.4}", now.resonance_damping()),
        hz(now.anti_resonance_hz()),
        format!("{:.4}", now.anti_resonance_damping()),
        format!("{:.5} s (jerk time now)", scenario.trajectory.jerk_time_s),
    ];
    let rows = fit
        .rows()
        .into_iter()
        .map(|(name, fitted)| (name.to_owned(), fitted))
        .zip(scenario_figures);
    figures_grid(ui, "flexible-results", rows, fit, fit.residual_rms);
}

/// The fitted chain's figures beside the scenario's (a dash where its plant has no such mass).
fn chain_results_ui(ui: &mut Ui, fit: &FlexibleFit, chain: &ChainFit, scenario: &Scenario) {
    let now = Chain::of(&scenario.plant);
    let (free, held) = now.spectra();
    let dash = || "—".to_owned();
    let mut scenario_figures: Vec<String> = (0..chain.masses_kg.len())
        .map(|j| {
            now.masses_kg
                .get(j)
                .map_or_else(dash, |m| format!("{} kg", figure_text(*m, 3)))
        })
        .collect();
    for j in 0..chain.stiffness_n_per_m.len() {
        let spring = now.springs.get(j);
        scenario_figures.push(spring.map_or_else(dash, |s| format!("{} N/m", figure_text(s.0, 0))));
        scenario_figures
            .push(spring.map_or_else(dash, |s| format!("{} N·s/m", figure_text(s.1, 3))));
    }
    for j in 0..chain.resonances_hz.len() {
        scenario_figures.push(free.get(j).map_or_else(dash, |m| hz(m.frequency_hz)));
    }
    for j in 0..chain.anti_resonances_hz.len() {
        scenario_figures.push(held.get(j).map_or_else(dash, |m| {
            format!("{}, ζ {:.4}", hz(m.frequency_hz), m.damping_ratio)
        }));
    }
    let rows = chain.rows().into_iter().zip(scenario_figures);
    figures_grid(ui, "flexible-chain-results", rows, fit, chain.residual_rms);
}

/// A grid of `rows` (figure, fitted ± bound, the scenario's now), then the record's band,
/// coherence and the model's `residual_rms`.
fn figures_grid(
    ui: &mut Ui,
    id: &str,
    rows: impl Iterator<Item = ((String, String), String)>,
    fit: &FlexibleFit,
    residual_rms: f64,
) {
    Grid::new(id)
        .num_columns(3)
        .spacing([16.0, 3.0])
        .striped(true)
        .show(ui, |ui| {
            ui.strong("figure");
            ui.strong("fitted ± 95 % bound");
            ui.strong("scenario's plant now");
            ui.end_row();
            let record = (
                (
                    "record".to_owned(),
                    format!(
                        "band {} to {}, {}",
                        hz(fit.band_hz.0),
                        hz(fit.band_hz.1),
                        fit.coherence_text()
                    ),
                ),
                format!("fit residual {residual_rms:.4} (RMS of ln model/measured)"),
            );
            for ((name, fitted), now) in rows.chain(std::iter::once(record)) {
                ui.label(name);
                ui.label(fitted);
                ui.label(now);
                ui.end_row();
            }
        });
}

/// The colours of the measured responses and of the model.
const MEASURED: [Color32; 2] = [
    Color32::from_rgb(40, 110, 200),
    Color32::from_rgb(30, 150, 80),
];
const MODEL: Color32 = Color32::from_rgb(220, 100, 20);

/// The lines of a response within a quarter past the fitted band (the lines below it carry no
/// excitation).
fn shown_lines(r: &Response, band: (f64, f64)) -> Vec<usize> {
    let shown = band.0 / 1.25..=band.1 * 1.25;
    (0..r.frf.frequency_hz.len())
        .filter(|&k| shown.contains(&r.frf.frequency_hz[k]))
        .collect()
}

/// `[log10(f), value]` over the shown lines of a response.
fn series(r: &Response, band: (f64, f64), value: impl Fn(usize) -> f64) -> Vec<[f64; 2]> {
    shown_lines(r, band)
        .into_iter()
        .map(|k| [r.frf.frequency_hz[k].log10(), value(k)])
        .collect()
}

/// The resonances and the anti-resonances of the fitted model as named vertical lines.
fn mode_marks(plot: &mut egui_plot::PlotUi<'_>, fit: &FlexibleFit) {
    const RESONANCE: Color32 = Color32::from_rgb(200, 60, 60);
    const ANTI_RESONANCE: Color32 = Color32::from_rgb(140, 60, 200);
    let mark = |name: String, f_hz: f64, color: Color32| {
        VLine::new(name, f_hz.log10())
            .color(color)
            .style(LineStyle::dashed_dense())
            .width(1.0)
    };
    if let Some(chain) = fit.chosen_chain() {
        let marks = [
            ("resonance", &chain.resonances_hz, RESONANCE),
            ("anti-resonance", &chain.anti_resonances_hz, ANTI_RESONANCE),
        ];
        for (name, modes, color) in marks {
            for (j, f) in modes.iter().enumerate() {
                let label = format!("{name} {} {} {}", j + 1, hz(f.value), f.bound_text());
                plot.vline(mark(label, f.value, color));
            }
        }
        return;
    }
    for (name, f_hz, color) in [
        ("resonance", fit.resonance_hz.value, RESONANCE),
        (
            "anti-resonance",
            fit.anti_resonance_hz.value,
            ANTI_RESONANCE,
        ),
    ] {
        plot.vline(mark(format!("{name} {}", hz(f_hz)), f_hz, color));
    }
}

/// Magnitude, phase and (when measured) coherence against frequency (logarithmic), measured and
/// fitted, with the resonance and anti-resonance marked.
fn response_plots_ui(ui: &mut Ui, fit: &FlexibleFit, coherence: bool) {
    let link = egui::Id::unique("flexible-frequency-axis");
    let plot = |name: &'static str, y_label: String, height: f32| {
        Plot::new(name)
            .height(height)
            // The wheel scrolls the window; Ctrl+wheel zooms, a drag pans.
            .allow_scroll(false)
            .link_axis(link, [true, false])
            .link_cursor(link, [true, false])
            .x_axis_label("frequency f [Hz] (logarithmic)")
            .y_axis_label(y_label)
            .x_grid_spacer(log_spacer)
            .x_axis_formatter(|mark, _| log_125_label(mark))
            .y_grid_spacer(nice_grid(24.0))
            .y_axis_formatter(|mark, _| tick(mark))
            .y_axis_min_width(44.0)
            .include_x(fit.band_hz.0.log10())
            .include_x(fit.band_hz.1.log10())
    };
    let legend = Legend::default()
        .position(Corner::RightTop)
        .follow_insertion_order(true)
        .background_alpha(0.85)
        .text_style(egui::TextStyle::Small);
    for (i, r) in fit.responses.iter().enumerate() {
        let name = r.output.label();
        let mut shown = plot(
            ["flexible-magnitude-0", "flexible-magnitude-1"][i.min(1)],
            format!("|{}| [dB re 1 {}]", r.output.symbol(), r.output.unit()),
            170.0,
        );
        if i == 0 {
            shown = shown.legend(legend.clone());
        }
        shown.show(ui, |plot| {
            measured_and_model(plot, fit, i, &format!("measured {name}"), Value::Magnitude);
        });
    }
    let motor = &fit.responses[0];
    plot(
        "flexible-phase",
        format!("phase of {} [deg]", motor.output.symbol()),
        150.0,
    )
    .show(ui, |plot| {
        measured_and_model(plot, fit, 0, "measured", Value::Phase);
    });
    if !coherence {
        return;
    }
    plot("flexible-coherence", "coherence γ² [-]".to_owned(), 120.0)
        .include_y(0.0)
        .include_y(1.0)
        .show(ui, |plot| {
            for (i, r) in fit.responses.iter().enumerate() {
                plot.line(
                    Line::new(
                        format!("coherence, {}", r.output.label()),
                        PlotPoints::from(series(r, fit.band_hz, |k| r.frf.coherence[k])),
                    )
                    .color(MEASURED[i % MEASURED.len()])
                    .width(1.4),
                );
            }
            mode_marks(plot, fit);
        });
}

/// What a curve shows of a response.
#[derive(Clone, Copy)]
enum Value {
    /// `20·log10|H|` \[dB].
    Magnitude,
    /// The engine's unwrapped phase \[deg].
    Phase,
}

/// `[log10(f), value]` of `response` (measured or model) at the lines of `r` shown; the phase
/// unwrapped over those lines only, so that the measurement and the model start on the same
/// branch.
fn curve(r: &Response, band: (f64, f64), response: &[Complex64], value: Value) -> Vec<[f64; 2]> {
    let points = series(r, band, |k| k as f64);
    let shown: Vec<Complex64> = points.iter().map(|p| response[p[1] as usize]).collect();
    let values: Vec<f64> = match value {
        Value::Magnitude => shown.iter().map(|h| 20.0 * h.norm().log10()).collect(),
        Value::Phase => unwrapped_phase_deg(&shown),
    };
    points.iter().zip(values).map(|(p, v)| [p[0], v]).collect()
}

/// Response `i`'s measured and fitted `value` and the modes' marks.
fn measured_and_model(
    plot: &mut egui_plot::PlotUi<'_>,
    fit: &FlexibleFit,
    i: usize,
    name: &str,
    value: Value,
) {
    let r = &fit.responses[i];
    plot.line(
        Line::new(
            name,
            PlotPoints::from(curve(r, fit.band_hz, &r.frf.response, value)),
        )
        .color(MEASURED[i % MEASURED.len()])
        .width(1.6),
    );
    plot.line(
        Line::new(
            "fitted model",
            PlotPoints::from(curve(r, fit.band_hz, &r.model, value)),
        )
        .color(MODEL)
        .style(LineStyle::dashed_loose())
        .width(1.4),
    );
    mode_marks(plot, fit);
}
