//! The "Envelope" tab: the engine's robustness envelope of one strategy (plant mismatches around
//! the nominal plant, the controllers keeping their model): min-max bands of the motor error,
//! the load deflection and the current behind the nominal run, and the worst case of every
//! metric.
//!
//! "Run envelope" returns [`Command::RunEnvelope`]; the workbench then runs [`envelope_work`]
//! ([`run_envelope_with_progress`]) on a worker, and the tab shows a progress bar of the cases
//! done and a Cancel button ([`Command::CancelStudy`], which stops the cases not yet started).
//! The bands are thinned to the plot's resolution (min of the minima and max of the maxima per
//! pixel column) once, on the worker, when the result is ready. Nothing here simulates.

use std::time::{Duration, Instant};

use egui::{Color32, DragValue, Grid, RichText, Ui};
use egui_plot::{Corner, FilledArea, Legend, Line, Plot, PlotPoint, PlotPoints};

use super::command::{Command, Study};
use super::job::{Progress, Worker, fmt_elapsed};
use super::plots::decimate;
use super::widgets::{BAD, GOOD, nice_axes, strategy_choice_ui, strategy_color};
use crate::engine::control::strategy::Strategy;
use crate::engine::run::Metric;
use crate::engine::scenario::{CheckedScenario, Scenario};
use crate::engine::studies::{
    Envelope, MismatchRanges, Sampling, TraceBand, run_envelope_with_progress,
};

/// Pixel columns the bands are thinned to.
const BUCKETS: usize = 1200;

/// Most random cases the tab runs (a few minutes on two cores).
pub(super) const MAX_CASES: usize = 5000;

/// Most grid values per range (5⁵ = 3125 cases).
pub(super) const MAX_PER_AXIS: usize = 5;

/// A band thinned for drawing, in the plot's unit.
#[derive(Debug, Default)]
struct DrawnBand {
    t: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    nominal: Vec<PlotPoint>,
}

/// One finished envelope.
#[derive(Debug)]
pub struct EnvelopeOutcome {
    /// The scenario it ran on.
    pub scenario: Scenario,
    /// The strategy.
    pub strategy: Strategy,
    /// The sampling used.
    pub sampling: Sampling,
    /// The engine's envelope, or why it failed.
    pub envelope: Result<Envelope, String>,
    /// Wall time.
    pub elapsed: Duration,
    drawn: [DrawnBand; 3],
}

/// The tab's settings.
#[derive(Debug)]
pub struct EnvelopeTab {
    /// The strategy run; `None` follows the scenario's tuned strategy.
    pub strategy: Option<Strategy>,
    /// A grid over the ranges instead of random draws.
    pub grid: bool,
    /// Random cases.
    pub cases: usize,
    /// Seed of the random cases.
    pub seed: u64,
    /// Grid values per range.
    pub per_axis: usize,
}

impl Default for EnvelopeTab {
    fn default() -> Self {
        Self {
            strategy: None,
            grid: false,
            cases: 200,
            seed: 1,
            per_axis: 3,
        }
    }
}

/// Thins a band and its nominal signal to [`BUCKETS`] columns, scaled by `scale`.
fn thin(t: &[f64], band: &TraceBand, nominal: &dyn Fn(usize) -> f64, scale: f64) -> DrawnBand {
    let n = t.len().min(band.min.len()).min(band.max.len());
    let per = n.div_ceil(BUCKETS).max(1);
    let mut out = DrawnBand::default();
    let mut i = 0;
    while i < n {
        let stop = (i + per).min(n);
        let lo = band.min[i..stop]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let hi = band.max[i..stop]
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        if lo.is_finite() && hi.is_finite() {
            out.t.push(t[i]);
            out.lo.push(lo * scale);
            out.hi.push(hi * scale);
        }
        i = stop;
    }
    out.nominal = decimate(&t[..n], None, BUCKETS, |k| nominal(k) * scale);
    out
}

/// The engine call of one envelope of `scenario`, to run on a worker; the bands are thinned
/// there too.
pub(super) fn envelope_work(
    scenario: CheckedScenario,
    strategy: Strategy,
    sampling: Sampling,
) -> impl FnOnce(&Progress) -> EnvelopeOutcome + Send + 'static {
    move |progress| {
        let start = Instant::now();
        let envelope = run_envelope_with_progress(
            &scenario,
            strategy,
            &MismatchRanges::default(),
            sampling,
            &|done, total| progress.set_of(done, total),
            &progress.cancel,
        )
        .map_err(|e| e.to_string());
        let drawn = match &envelope {
            Ok(e) => {
                let tr = &e.nominal.traces;
                [
                    thin(&tr.t_s, &e.motor_error_m, &|k| tr.tracking_error_m(k), 1e3),
                    thin(&tr.t_s, &e.load_deflection_m, &|k| tr.deflection_m(k), 1e3),
                    thin(&tr.t_s, &e.current_a, &|k| tr.current_a[k], 1.0),
                ]
            }
            Err(_) => Default::default(),
        };
        EnvelopeOutcome {
            scenario: scenario.get().clone(),
            strategy,
            sampling,
            envelope,
            elapsed: start.elapsed(),
            drawn,
        }
    }
}

impl EnvelopeTab {
    /// The sampling the settings ask for, the counts held to [`MAX_CASES`] and
    /// [`MAX_PER_AXIS`].
    #[must_use]
    pub fn sampling(&self) -> Sampling {
        if self.grid {
            Sampling::Grid {
                per_axis: self.per_axis.clamp(1, MAX_PER_AXIS),
            }
        } else {
            Sampling::Random {
                cases: self.cases.clamp(1, MAX_CASES),
                seed: self.seed,
            }
        }
    }

    /// What a count above its maximum becomes, said beside it.
    fn clamped_ui(ui: &mut Ui, asked: usize, max: usize, what: &str) {
        if asked > max {
            ui.label(
                RichText::new(format!(
                    "{asked} is above the maximum: {max} {what} will run"
                ))
                .color(Color32::from_rgb(200, 120, 0)),
            );
        }
    }

    /// Draws the tab from the envelope `worker`; returns Run or Cancel.
    pub fn ui(
        &mut self,
        ui: &mut Ui,
        scenario: &Scenario,
        worker: &Worker<EnvelopeOutcome>,
    ) -> Option<Command> {
        let command = self.settings_ui(ui, scenario, worker);
        if let Some(e) = &worker.error {
            ui.label(RichText::new(format!("Envelope: {e}")).color(BAD));
        }
        let Some(outcome) = &worker.result else {
            ui.centered_and_justified(|ui| {
                ui.label("Press “Run envelope” to simulate the plant mismatches.");
            });
            return command;
        };
        let envelope = match &outcome.envelope {
            Ok(e) => e,
            Err(e) => {
                ui.label(RichText::new(format!("The envelope failed: {e}")).color(BAD));
                return command;
            }
        };
        if outcome.scenario != *scenario {
            ui.label(
                RichText::new("The scenario has changed since this envelope ran: run it again.")
                    .color(Color32::from_rgb(200, 120, 0)),
            );
        }
        worst_case_ui(ui, outcome, envelope, scenario);
        bands_ui(ui, outcome);
        command
    }

    /// The strategy, the sampling, and Run (or the progress and Cancel).
    fn settings_ui(
        &mut self,
        ui: &mut Ui,
        scenario: &Scenario,
        worker: &Worker<EnvelopeOutcome>,
    ) -> Option<Command> {
        let mut command = None;
        ui.horizontal_wrapped(|ui| {
            strategy_choice_ui(ui, "strategy", &mut self.strategy, scenario.strategy);
            ui.separator();
            ui.radio_value(&mut self.grid, false, "random cases");
            ui.radio_value(&mut self.grid, true, "grid");
            if self.grid {
                let label = ui.label("values per range");
                ui.add(DragValue::new(&mut self.per_axis).range(1..=usize::MAX))
                    .labelled_by(label.id)
                    .on_hover_text(format!(
                        "grid of per_axis⁵ cases over the five mismatch ranges, at most \
                         {MAX_PER_AXIS} values per range"
                    ));
                let per_axis = self.per_axis.clamp(1, MAX_PER_AXIS);
                Self::clamped_ui(ui, self.per_axis, MAX_PER_AXIS, "values per range");
                ui.weak(format!("= {} cases", per_axis.pow(5)));
            } else {
                let label = ui.label("cases");
                ui.add(DragValue::new(&mut self.cases).range(1..=usize::MAX))
                    .labelled_by(label.id)
                    .on_hover_text(format!(
                        "number of random plant mismatches, at most {MAX_CASES}"
                    ));
                Self::clamped_ui(ui, self.cases, MAX_CASES, "cases");
                let label = ui.label("seed");
                ui.add(DragValue::new(&mut self.seed))
                    .labelled_by(label.id)
                    .on_hover_text(
                        "seed of the ChaCha8 generator: the same seed gives the same cases",
                    );
            }
            ui.separator();
            if worker.job.is_running() {
                ui.spinner();
                let (done, elapsed) = worker.job.progress().unwrap_or_default();
                let fraction = worker.job.fraction().unwrap_or(0.0);
                let total = worker
                    .job
                    .total()
                    .map_or_else(String::new, |t| format!(" of {t}"));
                ui.add(
                    egui::ProgressBar::new(fraction)
                        .desired_width(200.0)
                        .text(format!("{done}{total} cases, {}", fmt_elapsed(elapsed))),
                );
                let cancelling = worker.job.is_cancelling();
                if ui
                    .add_enabled(!cancelling, egui::Button::new("Cancel"))
                    .on_hover_text(
                        "stop: the cases not yet started are skipped, the envelope of those \
                         that finished is shown",
                    )
                    .clicked()
                {
                    command = Some(Command::CancelStudy(Study::Envelope));
                }
            } else if ui
                .button("Run envelope")
                .on_hover_text(
                    "extra load 0 to +100 % of m2, stiffness ±20 %, damping ×0.5 to ×2, viscous \
                     and dry friction ×0 to ×2; the controllers keep their nominal model",
                )
                .clicked()
            {
                command = Some(Command::RunEnvelope {
                    strategy: self.strategy.unwrap_or(scenario.strategy),
                    sampling: self.sampling(),
                });
            }
        });
        command
    }
}

fn worst_case_ui(ui: &mut Ui, outcome: &EnvelopeOutcome, e: &Envelope, scenario: &Scenario) {
    let nominal = &e.nominal.metrics;
    let w = &e.worst;
    let spec = scenario.spec.overshoot_limit_m;
    let cycle = |c: Option<f64>| Metric::CycleTime.descriptor().format(c);
    let mm = |v: f64| Metric::MotorOvershoot.descriptor().format(Some(v));
    let amps = |v: f64| Metric::PeakCurrent.descriptor().format(Some(v));
    let sampling = match outcome.sampling {
        Sampling::Grid { per_axis } => format!("grid, {per_axis} values per range"),
        Sampling::Random { seed, .. } => format!("random, seed {seed}"),
    };
    ui.label(
        RichText::new(format!(
            "{} over {} mismatched plants and the nominal one ({sampling}) · {}",
            outcome.strategy.label(),
            e.cases,
            fmt_elapsed(outcome.elapsed)
        ))
        .strong(),
    );
    if e.cancelled {
        ui.label(
            RichText::new(format!(
                "Cancelled after {} of {} cases: the bands and the worst case are those of the \
                 cases that ran.",
                e.cases, e.requested
            ))
            .color(Color32::from_rgb(200, 120, 0)),
        );
    }
    Grid::new("envelope-worst")
        .num_columns(3)
        .striped(true)
        .spacing([24.0, 2.0])
        .show(ui, |ui| {
            ui.strong("metric");
            ui.strong("nominal");
            ui.strong("worst case");
            ui.end_row();
            ui.label("cycle time");
            ui.label(cycle(nominal.cycle_time_s));
            ui.label(cycle(w.cycle_time_s));
            ui.end_row();
            ui.label("motor overshoot");
            // As the scorecard says it: the engine's verdict against the specification.
            let (sign, color) = if nominal.overshoot_within_spec {
                ("≤", GOOD)
            } else {
                (">", BAD)
            };
            ui.label(
                RichText::new(format!(
                    "{} {sign} spec {}",
                    mm(nominal.motor_overshoot_m),
                    mm(spec)
                ))
                .color(color),
            );
            let color = if w.motor_overshoot_m <= spec {
                GOOD
            } else {
                BAD
            };
            ui.label(
                RichText::new(format!("{} (spec {})", mm(w.motor_overshoot_m), mm(spec)))
                    .color(color),
            );
            ui.end_row();
            ui.label("|static error|");
            ui.label(mm(nominal.static_error_m.abs()));
            ui.label(mm(w.static_error_m));
            ui.end_row();
            ui.label("load ringing");
            ui.label(
                Metric::LoadRinging
                    .descriptor()
                    .format(nominal.load_ringing_m),
            );
            ui.label(Metric::LoadRinging.descriptor().format(w.load_ringing_m));
            ui.end_row();
            ui.label("peak current");
            ui.label(amps(nominal.peak_current_a));
            ui.label(amps(w.peak_current_a));
            ui.end_row();
            ui.label("cases not settled");
            ui.label(if nominal.cycle_time_s.is_some() {
                "0"
            } else {
                "1"
            });
            let color = if w.unsettled_cases == 0 { GOOD } else { BAD };
            ui.label(
                RichText::new(format!("{} of {}", w.unsettled_cases, e.cases + 1)).color(color),
            );
            ui.end_row();
        });
}

fn bands_ui(ui: &mut Ui, outcome: &EnvelopeOutcome) {
    let color = strategy_color(outcome.strategy);
    let fill = color.gamma_multiply(0.25);
    let link = egui::Id::unique("envelope-time-axis");
    let height = ui.available_height().max(140.0);
    let titles = [
        ("Motor tracking error", "tracking error ref − x1 [mm]"),
        ("Load deflection", "deflection x2 − x1 [mm]"),
        ("Current", "current [A]"),
    ];
    ui.columns(3, |cols| {
        for ((col, band), (title, y_label)) in cols.iter_mut().zip(&outcome.drawn).zip(titles) {
            col.label(RichText::new(title).strong());
            nice_axes(Plot::new(("envelope", title)), "s")
                .height(height - 24.0)
                .link_axis(link, [true, false])
                .link_cursor(link, [true, false])
                .legend(
                    Legend::default()
                        .position(Corner::RightTop)
                        .background_alpha(0.85)
                        .text_style(egui::TextStyle::Small),
                )
                .x_axis_label("time t [s]")
                .y_axis_label(y_label)
                .y_axis_min_width(36.0)
                .show(col, |plot| {
                    plot.add(
                        FilledArea::new("min-max over the cases", &band.t, &band.lo, &band.hi)
                            .fill_color(fill),
                    );
                    plot.line(
                        Line::new("nominal", PlotPoints::Borrowed(&band.nominal))
                            .color(color)
                            .width(1.8),
                    );
                });
        }
    });
}
