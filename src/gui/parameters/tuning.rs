//! The parameters panel's "Strategy tuning" group: the tuned strategy, its descriptor's sliders,
//! switches and choices, each PFC loop's rise time, coincidence points, base functions, set-point
//! handling and internal model, with the engine's gains and the tuned loop's verdict on the
//! flexible plant beside them. Not the plant or the move.

use egui::{ComboBox, RichText, Ui};

use super::editor::Editor;
use crate::engine::control::pfc::{
    Coincidence, MAX_POINTS, ModelAlignment, PfcDesign, PfcTuning, SetpointHandling,
};
use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::linear::LoopAnalysis;
use crate::engine::scenario::Scenario;
use crate::engine::scenario::schema;
use crate::engine::scenario::strategies::{PfcPart, ShownChoice, ShownNumber, TuningPart};
use crate::gui::simulator::RunSet;
use crate::gui::widgets::{
    Quantity, field_tooltip, figure_ui, fmt_gain, fmt_si, rejection_ui, strategy_color, unstable_ui,
};

/// The slider of a number of a strategy's tuning, as its descriptor shows it.
pub(super) fn shown_quantity(n: &ShownNumber) -> Quantity<Scenario> {
    Quantity::real(n.label, n.unit, n.scale, n.row).decimals(n.decimals)
}

/// The rise-time slider of a PFC loop.
pub(super) fn clrt_quantity(part: &PfcPart) -> Quantity<PfcTuning> {
    Quantity::real(part.labels.clrt, "ms", 1e3, &schema::CLRT_S)
        .decimals(2)
        .within(part.tuning)
}

/// The integral-gain slider of a PFC loop.
pub(super) fn integral_quantity(part: &PfcPart) -> Quantity<PfcTuning> {
    Quantity::real(part.labels.integral, "1/s", 1.0, &schema::INTEGRAL_GAIN)
        .decimals(3)
        .within(part.tuning)
}

/// The tuned loop on the flexible plant, live beside its sliders: margins, or a red mark when
/// the engine finds a closed-loop pole on or outside the unit circle.
fn loop_verdict_ui(ui: &mut Ui, analysis: &Result<LoopAnalysis, ScenarioError>) {
    let hover = "engine::linear: the loop without current limit, dry friction and encoder \
                 rounding, against the flexible two-mass plant; Bode plots in the Stability tab";
    match analysis {
        Ok(a) if a.stable => {
            ui.label(
                RichText::new(format!(
                    "flexible plant: stable · GM {} · PM {} · Ms {:.2}",
                    a.margins.gain_margin_summary(),
                    a.margins.phase_margin_summary(),
                    a.margins.sensitivity_peak
                ))
                .weak(),
            )
            .on_hover_text(hover);
        }
        Ok(a) => {
            unstable_ui(ui, a.spectral_radius).on_hover_text(hover);
        }
        Err(e) => figure_ui(ui, format!("no loop analysis: {e}")),
    }
}

pub(super) fn tuning_ui(
    ui: &mut Ui,
    ed: &mut Editor<'_>,
    draft: &mut Scenario,
    runs: Option<&RunSet>,
) {
    ComboBox::from_label("tuned strategy")
        .selected_text(
            RichText::new(draft.strategy.label())
                .color(strategy_color(draft.strategy))
                .strong(),
        )
        .show_ui(ui, |ui| {
            for &s in Strategy::ALL {
                ui.selectable_value(
                    &mut draft.strategy,
                    s,
                    RichText::new(s.label()).color(strategy_color(s)),
                );
            }
        })
        .response
        .on_hover_text("the scenario's strategy: its tuning is edited here and named in captions");
    if let Some(analysis) = runs
        .filter(|r| r.scenario.get().strategy == draft.strategy)
        .and_then(|r| r.stability.of(draft.strategy))
    {
        loop_verdict_ui(ui, analysis);
    }
    let designs = runs
        .and_then(|r| r.result(draft.strategy))
        .map(|r| &r.designs);
    for part in draft.strategy.descriptor().tuning {
        match part {
            TuningPart::Number(n) => ed.quantity(ui, &shown_quantity(n), draft),
            TuningPart::Switch(f) => ed.flag(ui, f.row, f.label, draft),
            TuningPart::Choice(c) => choice_ui(ui, ed, c, draft),
            TuningPart::Pfc(p) => {
                pfc_loop_ui(ui, ed, p, draft, designs.and_then(|d| p.design.of(d)))
            }
            TuningPart::Separator => {
                ui.separator();
            }
        }
    }
}

/// A choice among a field's values, with the schema entry's doc as its tooltip and the
/// descriptor's note under it for the value that has one.
fn choice_ui(ui: &mut Ui, ed: &mut Editor<'_>, choice: &ShownChoice, draft: &mut Scenario) {
    let row = choice.row;
    let combo = match choice.label {
        Some(label) => ComboBox::from_label(label),
        None => ComboBox::from_id_salt(row.path),
    };
    let mut picked = None;
    let response = combo
        .selected_text(choice.selected_text(draft))
        .show_ui(ui, |ui| {
            let current = (row.text)(draft);
            for (value, text) in choice.options {
                if ui.selectable_label(current == *value, *text).clicked() {
                    picked = Some(*value);
                }
            }
        })
        .response
        .on_hover_text(field_tooltip(row.doc, row.path));
    if let Some(value) = picked
        && (row.assign)(draft, value).is_ok()
    {
        ed.track(&response);
    }
    if let Some(note) = choice.note(draft) {
        ui.weak(note);
    }
}

fn setpoint_label(s: SetpointHandling) -> String {
    match s {
        SetpointHandling::Exact => "exact (planner)".to_owned(),
        SetpointHandling::Polynomial(d) => format!("polynomial, degree {d}"),
    }
}

fn pfc_loop_ui(
    ui: &mut Ui,
    ed: &mut Editor<'_>,
    part: &PfcPart,
    draft: &mut Scenario,
    design: Option<&PfcDesign>,
) {
    let te = draft.simulation.sample_time_s;
    let tuning = (part.tuning.get_mut)(draft);
    ui.label(RichText::new(part.title).strong());
    ed.quantity(ui, &clrt_quantity(part), tuning);
    let alpha = design.map_or_else(String::new, |d| format!(" · α = {:.5}", d.alpha));
    figure_ui(
        ui,
        format!(
            "CLRT = {:.1} samples of Te = {}{alpha}",
            tuning.clrt_s / te,
            fmt_si(te * 1e3, 3, "ms")
        ),
    );
    coincidence_ui(ui, ed, part, tuning, te);
    base_functions_ui(ui, ed, part, tuning);
    if part.reads_planner {
        let label = part.labels.setpoint;
        let setpoint = &schema::SETPOINT;
        ComboBox::from_label(label)
            .selected_text(setpoint_label(tuning.setpoint))
            .show_ui(ui, |ui| {
                ui.selectable_value(
                    &mut tuning.setpoint,
                    SetpointHandling::Exact,
                    setpoint_label(SetpointHandling::Exact),
                );
                for d in 0..=schema::MAX_SETPOINT_DEGREE {
                    let s = SetpointHandling::Polynomial(d);
                    ui.selectable_value(&mut tuning.setpoint, s, setpoint_label(s));
                }
            })
            .response
            .on_hover_text(field_tooltip(
                setpoint.doc,
                &schema::join(part.tuning.path, setpoint.path),
            ));
    }
    ed.quantity(ui, &integral_quantity(part), tuning);
    if part.tuning.integrating {
        let model = &schema::MODEL;
        let label = |m: ModelAlignment| match m {
            ModelAlignment::Independent => "independent model (the paper's)",
            ModelAlignment::VelocityRealigned => "model velocity re-aligned on the measured speed",
        };
        ComboBox::new(schema::join(part.tuning.path, model.path), "internal model")
            .selected_text(label(tuning.model))
            .show_ui(ui, |ui| {
                for m in [
                    ModelAlignment::Independent,
                    ModelAlignment::VelocityRealigned,
                ] {
                    ui.selectable_value(&mut tuning.model, m, label(m));
                }
            })
            .response
            .on_hover_text(field_tooltip(
                model.doc,
                &schema::join(part.tuning.path, model.path),
            ));
    }

    if let Some(d) = design {
        let list = |v: &[f64]| {
            v.iter()
                .map(|&x| fmt_gain(x))
                .collect::<Vec<_>>()
                .join(", ")
        };
        figure_ui(
            ui,
            format!(
                "gains (eq. 12): k0 = {} · km = [{}] · vx = [{}] · h = {}",
                fmt_gain(d.k0),
                list(&d.km),
                list(&d.vx),
                join(&d.points)
            ),
        );
    }
}

/// The coincidence points: eq. 14's, or placed by hand.
fn coincidence_ui(
    ui: &mut Ui,
    ed: &mut Editor<'_>,
    part: &PfcPart,
    tuning: &mut PfcTuning,
    te: f64,
) {
    let path = schema::join(part.tuning.path, schema::COINCIDENCE.path);
    ui.horizontal_wrapped(|ui| match &mut tuning.coincidence {
        Coincidence::RuleOfThumb => {
            let points = tuning.points(te);
            ui.label(format!(
                "{}: eq. 14, h = {}",
                part.labels.points,
                join(&points)
            ))
            .on_hover_text(field_tooltip(schema::COINCIDENCE.doc, &path));
            if ui
                .button(format!("edit {}", part.labels.points))
                .on_hover_text("place the points by hand")
                .clicked()
            {
                tuning.coincidence = Coincidence::Samples(points);
            }
        }
        Coincidence::Samples(points) => {
            ui.label(format!("{} [samples]:", part.labels.points))
                .on_hover_text(field_tooltip(schema::COINCIDENCE.doc, &path));
            for (i, h) in points.iter_mut().enumerate() {
                // A point's name and value wrap together.
                ui.horizontal(|ui| {
                    let label = ui.label(format!("{}{}", part.labels.point_prefix, i + 1));
                    let r = ui
                        .add(
                            egui::DragValue::new(h)
                                .range(1..=schema::MAX_POINT_SAMPLES)
                                .speed(0.5)
                                .update_while_editing(false),
                        )
                        .labelled_by(label.id);
                    ed.track(&r);
                });
            }
            if points.len() < MAX_POINTS
                && ui
                    .small_button(format!("add a {}", part.labels.point))
                    .clicked()
            {
                let next = points.last().map_or(1, |&h| h.saturating_mul(2).max(h + 1));
                points.push(next);
            }
            if points.len() > 1
                && ui
                    .small_button(format!("remove the last {}", part.labels.point))
                    .clicked()
            {
                points.pop();
            }
            if ui
                .button(part.labels.rule)
                .on_hover_text("[CLRT/3, CLRT/2, CLRT] / Te")
                .clicked()
            {
                tuning.coincidence = Coincidence::RuleOfThumb;
            }
        }
    });
    rejection_ui(ui, ed.rejection, &path);
}

/// The number of base functions; a typed value beyond the slider is the engine's to judge.
fn base_functions_ui(ui: &mut Ui, ed: &mut Editor<'_>, part: &PfcPart, tuning: &mut PfcTuning) {
    let field = &schema::BASE_FUNCTIONS;
    let path = schema::join(part.tuning.path, field.path);
    let mut nb = tuning.base_functions;
    let r = ui
        .add(
            egui::Slider::new(&mut nb, field.min..=field.max)
                .text(part.labels.base_functions)
                .clamping(egui::SliderClamping::Never)
                .update_while_editing(false),
        )
        .on_hover_text(format!(
            "{} — scenario field {path}, allowed {} to {}, at most the number of coincidence \
             points",
            field.doc, field.min, field.max
        ));
    if nb != tuning.base_functions {
        tuning.base_functions = nb;
        ed.track(&r);
    }
    rejection_ui(ui, ed.rejection, &path);
}

fn join(points: &[u32]) -> String {
    points
        .iter()
        .map(u32::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}
