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
//! This file holds the panel's frame (the groups in order) and [`shown_field`]; each group is its
//! own file, and the edit tracker they all draw through is the folder's floor:
//!
//! | part | holds |
//! |---|---|
//! | `editor` | the edit tracker (the last refusal shown, the gesture noted) |
//! | `plant` | Plant (with the masses behind the load), Controller model |
//! | `trajectory` | Trajectory (profile, limits, jerk time, input shapers) |
//! | `tuning` | Strategy tuning (the descriptor's controls, each PFC loop) |
//! | `specification` | Specification, Uncertainty, Simulation, Disturbance |
//!
//! The order of the files, each using only those before it: `editor`; then the four groups, which
//! use `editor` and not each other; then this file, which uses them all.

use egui::{CollapsingHeader, Ui};

use super::command::Command;
use super::simulator::RunSet;
use super::widgets::{Rejection, Shown};
use crate::engine::control::strategy::Strategy;
use crate::engine::scenario::Scenario;
use crate::engine::scenario::strategies::TuningPart;
use editor::Editor;
use plant::{model_ui, plant_ui};
use specification::{disturbance_ui, simulation_ui, spec_ui, uncertainty_ui};
use trajectory::{AMAX, JERK_TIME, SHAPER_FREQUENCY, VMAX, trajectory_ui};
use tuning::{clrt_quantity, integral_quantity, shown_quantity, tuning_ui};

mod editor;
mod plant;
mod specification;
mod trajectory;
mod tuning;

/// What the panel shows besides the scenario.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct ParamsContext<'a> {
    /// The last runs, for the engine's derived figures (PFC designs, move duration).
    pub runs: Option<&'a RunSet>,
    /// The value the engine refused last, shown beside its slider.
    pub rejection: Option<&'a Rejection>,
}

/// The whole panel. Returns an edit command when the user changed a value.
pub(super) fn parameters_ui(
    ui: &mut Ui,
    scenario: &Scenario,
    ctx: &ParamsContext<'_>,
) -> Option<Command> {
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
pub(super) fn shown_field(path: &str) -> Option<Shown> {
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
