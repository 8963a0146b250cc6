//! The parameters panel: the scenario's fields as grouped, collapsible sliders with units, and
//! the figures derived from them beside the sliders they depend on.
//!
//! The panel edits a copy of the scenario and returns [`Command::Edit`] when something changed;
//! it never applies the edit itself. Every control names its field by the engine's schema
//! (`engine::scenario::schema`), which also gives the sliders' ranges and scales and the
//! tooltips. Whether a value is allowed is the engine's call (`Scenario::check`, run when the
//! command executes); a refusal comes back as a [`Rejection`] shown beside the slider. Derived
//! figures (frequencies, α, PFC gains) are the engine's, read from `PlantConfig::figures` and the
//! designs of the last run; the panel computes no physics.
//!
//! This file holds the panel's frame (the groups in order, the edit tracker shared by them) and
//! [`shown_field`]; each group is its own file:
//!
//! | part | groups |
//! |---|---|
//! | `plant` | Plant (with the masses behind the load), Controller model |
//! | `trajectory` | Trajectory (profile, limits, jerk time, input shapers) |
//! | `tuning` | Strategy tuning (the descriptor's controls, each PFC loop) |
//! | `specification` | Specification, Uncertainty, Simulation, Disturbance |

use egui::{CollapsingHeader, Id, Response, Ui};

use super::command::Command;
use super::simulator::RunSet;
use super::widgets::{Quantity, Rejection, Shown, field_tooltip};
use crate::engine::control::strategy::Strategy;
use crate::engine::scenario::Scenario;
use crate::engine::scenario::schema::{Flag, Number};
use crate::engine::scenario::strategies::TuningPart;
use plant::{model_ui, plant_ui};
use specification::{disturbance_ui, simulation_ui, spec_ui, uncertainty_ui};
use trajectory::{AMAX, JERK_TIME, SHAPER_FREQUENCY, VMAX, trajectory_ui};
use tuning::{clrt_quantity, integral_quantity, shown_quantity, tuning_ui};

mod plant;
mod specification;
mod trajectory;
mod tuning;

/// What the panel shows besides the scenario.
#[derive(Clone, Copy, Debug, Default)]
pub struct ParamsContext<'a> {
    /// The last runs, for the engine's derived figures (PFC designs, move duration).
    pub runs: Option<&'a RunSet>,
    /// The value the engine refused last, shown beside its slider.
    pub rejection: Option<&'a Rejection>,
}

/// Tracks edits and the gesture they belong to.
struct Editor<'a> {
    rejection: Option<&'a Rejection>,
    gesture: Option<Id>,
}

impl Editor<'_> {
    fn track(&mut self, response: &Response) {
        if response.changed() && (response.dragged() || response.has_focus()) {
            self.gesture = Some(response.id);
        }
    }

    fn quantity<S>(&mut self, ui: &mut Ui, quantity: &Quantity<S>, section: &mut S) {
        if let Some(response) = quantity.ui(ui, section, self.rejection) {
            self.track(&response);
        }
    }

    /// A checkbox for a switch of the scenario, with the schema's doc as its tooltip.
    fn flag(&mut self, ui: &mut Ui, flag: &Flag<Scenario>, label: &str, draft: &mut Scenario) {
        let response = ui
            .checkbox((flag.get_mut)(draft), label)
            .on_hover_text(field_tooltip(flag.doc, flag.path));
        self.track(&response);
    }

    /// The switch of an optional field (on: the schema's value when switched on) and its
    /// slider while it is on.
    fn optional(
        &mut self,
        ui: &mut Ui,
        quantity: &Quantity<Scenario>,
        switch: &str,
        draft: &mut Scenario,
    ) {
        if let Number::Optional(field) = quantity.field {
            let mut on = (field.get)(draft).is_some();
            if ui
                .checkbox(&mut on, switch)
                .on_hover_text(field_tooltip(field.doc, field.path))
                .changed()
            {
                *(field.get_mut)(draft) = on.then_some(field.when_on);
            }
        }
        self.quantity(ui, quantity, draft);
    }
}

/// The whole panel. Returns an edit command when the user changed a value.
pub fn parameters_ui(ui: &mut Ui, scenario: &Scenario, ctx: &ParamsContext<'_>) -> Option<Command> {
    let mut draft = scenario.clone();
    let mut ed = Editor {
        rejection: ctx.rejection,
        gesture: None,
    };
    // Room for the longest label ("model viscous friction") and its value box beside the slider,
    // however narrow the panel is made.
    ui.spacing_mut().slider_width =
        (ui.available_width() - LABEL_AND_VALUE_WIDTH).clamp(60.0, 150.0);

    CollapsingHeader::new("Plant")
        .default_open(true)
        .show(ui, |ui| plant_ui(ui, &mut ed, &mut draft, scenario));
    CollapsingHeader::new("Controller model")
        .default_open(false)
        .show(ui, |ui| model_ui(ui, &mut ed, &mut draft));
    CollapsingHeader::new("Trajectory")
        .default_open(true)
        .show(ui, |ui| {
            trajectory_ui(ui, &mut ed, &mut draft, scenario, ctx.runs)
        });
    CollapsingHeader::new("Strategy tuning")
        .default_open(true)
        .show(ui, |ui| tuning_ui(ui, &mut ed, &mut draft, ctx.runs));
    CollapsingHeader::new("Specification")
        .default_open(false)
        .show(ui, |ui| spec_ui(ui, &mut ed, &mut draft));
    CollapsingHeader::new("Uncertainty")
        .default_open(false)
        .show(ui, |ui| uncertainty_ui(ui, &mut ed, &mut draft));
    CollapsingHeader::new("Simulation")
        .default_open(false)
        .show(ui, |ui| simulation_ui(ui, &mut ed, &mut draft));
    CollapsingHeader::new("Disturbance")
        .default_open(false)
        .show(ui, |ui| disturbance_ui(ui, &mut ed, &mut draft));

    (draft != *scenario).then(|| Command::Edit {
        scenario: Box::new(draft),
        group: ed.gesture,
    })
}

/// The width of the longest slider label and its value box, with their spacing [points].
const LABEL_AND_VALUE_WIDTH: f32 = 240.0;

/// How this panel names and shows the tuned field at `path` (its slider's label, unit and
/// decimals, with its loop for a speed loop's), so that other panels (the auto-tuner's results)
/// say it as the sliders do; `None` for a field this panel has no slider for.
#[must_use]
pub fn shown_field(path: &str) -> Option<Shown> {
    let moves = [&JERK_TIME, &VMAX, &AMAX, &SHAPER_FREQUENCY]
        .into_iter()
        .find(|q| q.path() == path)
        .map(|q| q.shown());
    let tuning = || {
        Strategy::ALL
            .iter()
            .flat_map(|s| s.descriptor().tuning)
            .find_map(|part| match part {
                TuningPart::Number(n) => {
                    let q = shown_quantity(n);
                    (q.path() == path).then(|| q.shown())
                }
                TuningPart::Pfc(p) => [clrt_quantity(p), integral_quantity(p)]
                    .into_iter()
                    .find(|q| q.path() == path)
                    .map(|q| q.shown().in_group(p.title)),
                TuningPart::Switch(_) | TuningPart::Choice(_) | TuningPart::Separator => None,
            })
    };
    moves.or_else(tuning)
}
