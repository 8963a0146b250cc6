//! The "Identify rigid model" window: the engine's least-squares fit of total mass, viscous and
//! (optionally) dry friction and a constant force to a record, from the measured trace or from a
//! simulated run, each figure with its 95 % bound, the method and the warnings, and "Apply as
//! controllers' model" through the normal, undoable scenario edit: disabled while the fit has
//! warnings, until "apply anyway" confirms it.
//!
//! The fit is [`fit_rigid_model`] (the command line's `identify`); the window only chooses the
//! record and the options, caches the fit until they change ([`IdentifyWindow::refresh`], run by
//! the workbench after the layout, where it starts work), and draws the engine's two sides of the
//! fitted equation against time. Nothing here fits, filters or integrates.

use egui::{Color32, ComboBox, DragValue, Grid, RichText, Ui};
use egui_plot::{Corner, Legend, Line, LineStyle, Plot, PlotPoints};

use super::command::Command;
use super::measured::Measured;
use super::record_choice::{self, MeasuredChoice, record_row_ui};
use super::simulator::RunSet;
use super::widgets::{BAD, WARNING, fmt_si, nice_axes, side_window, strategy_color};
use crate::engine::control::strategy::Strategy;
use crate::engine::identification::{
    AxisUnits, RigidFit, RigidMethod, RigidOptions, fit_rigid_model, force_from_current,
};
use crate::engine::scenario::Scenario;

/// Which record is fitted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// The imported measured trace (it needs a current column).
    Measured,
    /// The current simulated run of this strategy.
    Simulated(Strategy),
}

/// What a fit depends on; the fit is redone when it changes.
#[derive(Clone, Debug, PartialEq)]
struct Key {
    source: Source,
    record_id: u64,
    force_constant_n_per_a: f64,
    count_m: f64,
    dry_friction: bool,
    constant_force: bool,
    method: RigidMethod,
}

/// A fit and the record's time base, for the plot.
#[derive(Debug)]
struct Fitted {
    key: Key,
    outcome: Result<(RigidFit, Vec<f64>), String>,
}

/// The identification window's state.
#[derive(Debug)]
pub struct IdentifyWindow {
    /// The record fitted.
    pub source: Source,
    /// Fit the dry friction `fc` too.
    pub dry_friction: bool,
    /// Fit the constant force `f0` too.
    pub constant_force: bool,
    /// The regression (chosen from the record by default).
    pub method: RigidMethod,
    /// The user confirmed applying a fit that has warnings.
    pub apply_anyway: bool,
    /// Force constant `kf` used to turn current into force [N/A].
    pub force_constant_n_per_a: f64,
    /// Encoder count for the direction's dead band \[m] (0: exact positions).
    pub count_m: f64,
    fitted: Option<Fitted>,
}

impl IdentifyWindow {
    /// A window on the measured trace if it holds a current, else on the tuned strategy's run;
    /// `kf` and the encoder count start from the scenario's plant.
    #[must_use]
    pub fn new(scenario: &Scenario, measured: Option<&Measured>) -> Self {
        Self {
            source: record_choice::initial(
                measured,
                Source::Measured,
                Source::Simulated(scenario.strategy),
            ),
            dry_friction: true,
            constant_force: true,
            method: RigidMethod::Auto,
            apply_anyway: false,
            force_constant_n_per_a: scenario.plant.force_constant_n_per_a,
            count_m: scenario.plant.encoder_resolution_m.unwrap_or(0.0),
            fitted: None,
        }
    }

    /// The current fit, if one could be made.
    #[must_use]
    pub fn fit(&self) -> Option<&RigidFit> {
        self.fitted
            .as_ref()
            .and_then(|f| f.outcome.as_ref().ok())
            .map(|(fit, _)| fit)
    }

    /// Refits when the record or an option changed (the engine's fit takes milliseconds); the
    /// workbench calls it where it starts work, after the layout. Whether it refitted.
    pub fn refresh(&mut self, runs: Option<&RunSet>, measured: Option<&Measured>) -> bool {
        let record_id = match self.source {
            Source::Measured => measured.map_or(0, |m| m.id),
            Source::Simulated(_) => runs.map_or(0, |r| r.id),
        };
        let key = Key {
            source: self.source,
            record_id,
            force_constant_n_per_a: self.force_constant_n_per_a,
            count_m: self.count_m,
            dry_friction: self.dry_friction,
            constant_force: self.constant_force,
            method: self.method,
        };
        if self.fitted.as_ref().is_some_and(|f| f.key == key) {
            return false;
        }
        let outcome = self.run_fit(runs, measured);
        self.fitted = Some(Fitted { key, outcome });
        // A new fit needs its own confirmation.
        self.apply_anyway = false;
        true
    }

    fn run_fit(
        &self,
        runs: Option<&RunSet>,
        measured: Option<&Measured>,
    ) -> Result<(RigidFit, Vec<f64>), String> {
        let (t, x, i) = match self.source {
            Source::Measured => {
                let m = record_choice::loaded(measured)?;
                let current =
                    m.trace.current_a.as_deref().ok_or(
                        "the measured trace has no current column: map one when importing it",
                    )?;
                (&m.trace.t_s, &m.trace.motor_pos_m, current)
            }
            Source::Simulated(s) => {
                let runs = runs.ok_or("the simulation has not finished yet")?;
                let r = runs
                    .result(s)
                    .ok_or_else(|| format!("{} did not run on this scenario", s.label()))?;
                (
                    &r.traces.t_s,
                    &r.traces.motor_pos_m,
                    &r.traces.current_a[..],
                )
            }
        };
        let failed = |e| format!("the fit failed: {e}");
        let force = force_from_current(i, self.force_constant_n_per_a).map_err(failed)?;
        let options = RigidOptions {
            dry_friction: self.dry_friction,
            constant_force: self.constant_force,
            count: self.count_m,
            method: self.method,
            cutoff_hz: None,
            units: AxisUnits::Linear,
        };
        let fit = fit_rigid_model(t, x, &force, &options).map_err(failed)?;
        let time = fit.sides.time_s.clone();
        Ok((fit, time))
    }

    /// Draws the window inside `area` (the central area under the tab strip), at its right so that
    /// the plots' axes stay visible; returns the edit of "Apply". `open` is cleared when it is
    /// closed.
    pub fn ui(
        &mut self,
        ui: &Ui,
        area: egui::Rect,
        open: &mut bool,
        scenario: &Scenario,
        measured: Option<&Measured>,
    ) -> Option<Command> {
        let mut command = None;
        side_window("Identify rigid model", area, 520.0, open).show(ui.ctx(), |ui| {
            command = self.contents_ui(ui, scenario, measured);
        });
        command
    }

    /// The record, `kf`, the encoder count and whether `fc` is fitted.
    fn options_ui(&mut self, ui: &mut Ui, measured: Option<&Measured>) {
        let choice = MeasuredChoice {
            on_measured: Source::Measured,
            noun: "trace",
            hover: "the imported trace; it needs a current column",
        };
        Grid::new("identify-options")
            .num_columns(2)
            .spacing([12.0, 4.0])
            .show(ui, |ui| {
                record_row_ui(ui, &mut self.source, (measured, choice), |ui, source| {
                    ui.horizontal_wrapped(|ui| {
                        for &s in Strategy::ALL {
                            ui.radio_value(
                                source,
                                Source::Simulated(s),
                                RichText::new(format!("simulated {}", s.label()))
                                    .color(strategy_color(s)),
                            );
                        }
                    });
                });

                let label = ui.label("force constant kf");
                ui.add(
                    DragValue::new(&mut self.force_constant_n_per_a)
                        .speed(0.1)
                        .suffix(" N/A")
                        .max_decimals(4),
                )
                .labelled_by(label.id)
                .on_hover_text("turns the current into force; the plant's by default");
                ui.end_row();

                let label = ui.label("encoder count");
                let mut count_um = self.count_m * 1e6;
                if ui
                    .add(
                        DragValue::new(&mut count_um)
                            .speed(0.01)
                            .suffix(" µm")
                            .max_decimals(4),
                    )
                    .labelled_by(label.id)
                    .on_hover_text(
                        "dead band of the direction of motion (3 counts); 0 for exact positions",
                    )
                    .changed()
                {
                    self.count_m = count_um * 1e-6;
                }
                ui.end_row();

                ui.label("dry friction");
                ui.checkbox(&mut self.dry_friction, "fit fc")
                    .on_hover_text("fit the dry (Coulomb) friction fc too");
                ui.end_row();

                ui.label("constant force");
                ui.checkbox(&mut self.constant_force, "fit f0")
                    .on_hover_text(
                        "fit a constant force f0 too (gravity on an inclined axis, an amplifier's \
                     offset, a cable chain)",
                    );
                ui.end_row();

                let label = ui.label("method");
                ComboBox::from_id_salt("identify-method")
                    .selected_text(self.method.label())
                    .show_ui(ui, |ui| {
                        for m in RigidMethod::ALL {
                            ui.selectable_value(&mut self.method, m, m.label());
                        }
                    })
                    .response
                    .labelled_by(label.id)
                    .on_hover_text(
                        "double integration for one move from rest, filtered derivatives for any \
                         other record; chosen from the record by default",
                    );
                ui.end_row();
            });
    }

    fn contents_ui(
        &mut self,
        ui: &mut Ui,
        scenario: &Scenario,
        measured: Option<&Measured>,
    ) -> Option<Command> {
        ui.label(
            "Least-squares fit of m·a + fv·v + fc·sgn(v) + f0 = kf·i (a, v: motor acceleration and \
             speed): integrated twice for one move from rest, or with filtered derivatives for any \
             other record.",
        );
        self.options_ui(ui, measured);
        ui.separator();

        let Some(fitted) = &self.fitted else {
            return None;
        };
        let (fit, time) = match &fitted.outcome {
            Ok(ok) => ok,
            Err(e) => {
                ui.label(RichText::new(format!("No fit: {e}")).color(BAD));
                return None;
            }
        };
        results_ui(ui, fit, scenario);
        let warned = !fit.applicable();
        for w in &fit.warnings {
            ui.label(
                RichText::new(format!(
                    "warning: {}: likely {}",
                    w.text(fit.units),
                    w.cause()
                ))
                .color(WARNING),
            );
        }

        let mut candidate = scenario.clone();
        candidate.model.mass_kg = fit.mass_kg;
        candidate.model.viscous_friction_n_s_per_m = fit.viscous_friction_n_s_per_m.max(0.0);
        let refusal = candidate.check().err();
        if let Some(e) = &refusal {
            ui.label(RichText::new(format!("Cannot apply: {e}")).color(BAD));
        }
        let mut command = None;
        if warned {
            ui.checkbox(
                &mut self.apply_anyway,
                "apply anyway: I have read the warnings",
            )
            .on_hover_text("the fit has warnings; confirm to apply it all the same");
        }
        ui.horizontal(|ui| {
            let apply = ui
                .add_enabled(
                    refusal.is_none() && candidate != *scenario && (!warned || self.apply_anyway),
                    egui::Button::new("Apply as controllers' model"),
                )
                .on_hover_text(
                    "write the fitted mass and viscous friction into the controllers' rigid \
                     model (undoable; dry friction is not part of the model)",
                );
            if apply.clicked() {
                command = Some(Command::Apply {
                    scenario: Box::new(candidate.clone()),
                    what: "applying the identified rigid model".to_owned(),
                    done: "Applied the identified mass and viscous friction as the controllers' \
                           model (Edit > Undo reverts it)."
                        .to_owned(),
                });
            }
            if fit.viscous_friction_n_s_per_m < 0.0 {
                ui.weak("(a negative fv is applied as 0)");
            }
        });
        // The plots last: the window scrolls when it is taller than the area under the tabs, and
        // Apply stays in view.
        fit_plot_ui(ui, fit, time);
        command
    }
}

/// The method, the fitted values with their bounds beside the controllers' model, and the
/// residual.
fn results_ui(ui: &mut Ui, fit: &RigidFit, scenario: &Scenario) {
    ui.label(format!(
        "Fitted by {} ({}){}.",
        fit.method.label(),
        fit.method_reason,
        match (fit.method, fit.cutoff) {
            (RigidMethod::InverseDynamics, Some(c)) => {
                format!("; low-pass {c}, a row every {} samples", fit.decimation)
            }
            _ => String::new(),
        }
    ));
    let rows = fit.rows();
    let now = [
        format!("{:.4} kg", scenario.model.mass_kg),
        format!("{:.4} N·s/m", scenario.model.viscous_friction_n_s_per_m),
        "(not in the model)".to_owned(),
        "(not in the model)".to_owned(),
    ];
    Grid::new("identify-results")
        .num_columns(4)
        .spacing([16.0, 4.0])
        .striped(true)
        .show(ui, |ui| {
            ui.strong("fitted");
            ui.strong("value");
            ui.strong("95 % bound");
            ui.strong("controllers' model now");
            ui.end_row();
            for (row, now) in rows.iter().zip(&now) {
                ui.label(format!("{} {}", row.name, row.symbol));
                ui.label(&row.value);
                ui.label(&row.bound);
                ui.label(now);
                ui.end_row();
            }
            ui.label("residual (RMS)");
            ui.label(format!(
                "{} {} ({:.3e} of the RMS of {})",
                fmt_si(fit.residual_rms, 3, ""),
                fit.sides_unit(),
                fit.relative_residual,
                fit.measured_side()
            ));
            ui.label("");
            ui.label(format!("over {} samples", fit.samples_used));
            ui.end_row();
        });
}

/// The engine's two sides of the fitted equation against time.
fn fit_plot_ui(ui: &mut Ui, fit: &RigidFit, time: &[f64]) {
    let measured: Vec<[f64; 2]> = time
        .iter()
        .zip(&fit.sides.measured)
        .map(|(t, y)| [*t, *y])
        .collect();
    let fitted: Vec<[f64; 2]> = time
        .iter()
        .zip(&fit.sides.fitted)
        .map(|(t, y)| [*t, *y])
        .collect();
    let residual: Vec<[f64; 2]> = time
        .iter()
        .zip(fit.sides.measured.iter().zip(&fit.sides.fitted))
        .map(|(t, (m, f))| [*t, m - f])
        .collect();
    let ink = ui.visuals().strong_text_color();
    let unit = fit.sides_unit();
    let (measured_name, fitted_name) = match fit.method {
        RigidMethod::InverseDynamics => {
            ("measured filtered force", "fit m·a + fv·v + fc·sgn(v) + f0")
        }
        RigidMethod::DoubleIntegration | RigidMethod::Auto => {
            ("measured ∫∫F", "fit m·Δx + fv·∫Δx + fc·∫∫sgn(v) + f0·t²/2")
        }
    };
    let link = egui::Id::unique("identify-time-axis");
    nice_axes(Plot::new("identify-fit"), "s")
        .height(200.0)
        // The wheel scrolls the window; Ctrl+wheel zooms, a drag pans.
        .allow_scroll(false)
        .link_axis(link, [true, false])
        .link_cursor(link, [true, false])
        .legend(
            Legend::default()
                .position(Corner::LeftTop)
                .follow_insertion_order(true)
                .text_style(egui::TextStyle::Small),
        )
        .x_axis_label("time t [s]")
        .y_axis_label(format!("{measured_name} [{unit}]"))
        .y_axis_min_width(48.0)
        .show(ui, |plot| {
            plot.line(
                Line::new(measured_name, PlotPoints::from(measured))
                    .color(ink)
                    .width(2.0),
            );
            plot.line(
                Line::new(fitted_name, PlotPoints::from(fitted))
                    .color(Color32::from_rgb(220, 100, 20))
                    .style(LineStyle::dashed_loose())
                    .width(1.6),
            );
        });
    nice_axes(Plot::new("identify-residual"), "s")
        .height(110.0)
        .allow_scroll(false)
        .link_axis(link, [true, false])
        .link_cursor(link, [true, false])
        .x_axis_label("time t [s]")
        .y_axis_label(format!("residual [{unit}]"))
        .y_axis_min_width(48.0)
        .show(ui, |plot| {
            plot.line(
                Line::new("measured − fit", PlotPoints::from(residual))
                    .color(Color32::from_rgb(200, 60, 60))
                    .width(1.4),
            );
        });
}
