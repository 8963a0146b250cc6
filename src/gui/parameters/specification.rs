//! The parameters panel's groups of what a move is judged by and under: "Specification" (the
//! limits, the in-position windows and dwell, the headroom), "Uncertainty" (the set of plants
//! the studies hold the specification over), "Simulation" (the sample time, the settling window,
//! the encoder) and "Disturbance" (a force, dry friction or encoder noise). Not the plant or the
//! move.

use egui::{ComboBox, Ui};

use super::editor::Editor;
use crate::engine::model::disturbance::{DisturbanceKind, ForcePoint};
use crate::engine::scenario::Scenario;
use crate::engine::scenario::schema;
use crate::gui::widgets::{Quantity, field_tooltip, figure_ui};

const TE: Quantity<Scenario> = Quantity::real("Te", "ms", 1e3, &schema::SAMPLE_TIME_S).decimals(4);
const SETTLING: Quantity<Scenario> =
    Quantity::real("settling window", "s", 1.0, &schema::SETTLING_WINDOW_S).decimals(3);
const ENCODER: Quantity<Scenario> = Quantity::optional(
    "encoder resolution",
    "µm",
    1e6,
    &schema::ENCODER_RESOLUTION_M,
)
.decimals(3);
const OVERSHOOT_LIMIT: Quantity<Scenario> =
    Quantity::real("overshoot limit", "mm", 1e3, &schema::OVERSHOOT_LIMIT_M).decimals(3);
const RINGING_BOUND: Quantity<Scenario> =
    Quantity::real("load ringing bound", "µm", 1e6, &schema::RINGING_BOUND_M).decimals(2);
const MOTOR_WINDOW: Quantity<Scenario> =
    Quantity::real("motor window", "mm", 1e3, &schema::MOTOR_WINDOW_M).decimals(3);
const LOAD_WINDOW: Quantity<Scenario> =
    Quantity::real("end-effector window", "mm", 1e3, &schema::LOAD_WINDOW_M).decimals(3);
const DWELL: Quantity<Scenario> =
    Quantity::real("in-position dwell", "ms", 1e3, &schema::DWELL_S).decimals(1);
const HEADROOM: Quantity<Scenario> = Quantity::optional(
    "peak-current headroom",
    "%",
    1e2,
    &schema::PEAK_CURRENT_HEADROOM,
)
.decimals(1);

/// What a move must meet: the limits, the in-position windows and dwell, the headroom.
pub(super) fn spec_ui(ui: &mut Ui, ed: &mut Editor<'_>, draft: &mut Scenario) {
    ed.quantity(ui, &OVERSHOOT_LIMIT, draft);
    ed.quantity(ui, &RINGING_BOUND, draft);
    ed.quantity(ui, &MOTOR_WINDOW, draft);
    ed.quantity(ui, &LOAD_WINDOW, draft);
    ed.quantity(ui, &DWELL, draft);
    ed.optional(
        ui,
        &HEADROOM,
        "keep peak-current headroom (off: none asked)",
        draft,
    );
    figure_ui(
        ui,
        "in position: the move has ended and motor and end effector have stayed in their windows \
         for the dwell"
            .to_owned(),
    );
}

const STIFFNESS_MIN: Quantity<Scenario> =
    Quantity::real("stiffness ×min", "", 1.0, &schema::STIFFNESS_FACTOR_MIN).decimals(3);
const STIFFNESS_MAX: Quantity<Scenario> =
    Quantity::real("stiffness ×max", "", 1.0, &schema::STIFFNESS_FACTOR_MAX).decimals(3);
const LOAD_MIN: Quantity<Scenario> =
    Quantity::real("load change min", "%", 1e2, &schema::LOAD_MASS_FRACTION_MIN).decimals(1);
const LOAD_MAX: Quantity<Scenario> =
    Quantity::real("load change max", "%", 1e2, &schema::LOAD_MASS_FRACTION_MAX).decimals(1);
const DAMPING_MIN: Quantity<Scenario> =
    Quantity::real("damping ×min", "", 1.0, &schema::DAMPING_FACTOR_MIN).decimals(3);
const DAMPING_MAX: Quantity<Scenario> =
    Quantity::real("damping ×max", "", 1.0, &schema::DAMPING_FACTOR_MAX).decimals(3);

/// How far the real axis may differ from the plant: the set the auto-tuner, the co-design and
/// the map judge their results over.
pub(super) fn uncertainty_ui(ui: &mut Ui, ed: &mut Editor<'_>, draft: &mut Scenario) {
    ed.quantity(ui, &STIFFNESS_MIN, draft);
    ed.quantity(ui, &STIFFNESS_MAX, draft);
    ed.quantity(ui, &LOAD_MIN, draft);
    ed.quantity(ui, &LOAD_MAX, draft);
    ed.quantity(ui, &DAMPING_MIN, draft);
    ed.quantity(ui, &DAMPING_MAX, draft);
    ui.horizontal(|ui| {
        let label = ui.label("random samples");
        ui.add(
            egui::DragValue::new(&mut draft.uncertainty.samples)
                .range(schema::UNCERTAINTY_SAMPLES.min..=schema::UNCERTAINTY_SAMPLES.max),
        )
        .labelled_by(label.id)
        .on_hover_text(schema::UNCERTAINTY_SAMPLES.doc);
        let label = ui.label("seed");
        ui.add(egui::DragValue::new(&mut draft.uncertainty.seed))
            .labelled_by(label.id)
            .on_hover_text(schema::UNCERTAINTY_SEED.doc);
    });
    figure_ui(
        ui,
        format!(
            "searches and maps hold the spec over: {}",
            draft.uncertainty.describe()
        ),
    );
}

pub(super) fn simulation_ui(ui: &mut Ui, ed: &mut Editor<'_>, draft: &mut Scenario) {
    ed.quantity(ui, &TE, draft);
    ed.quantity(ui, &SETTLING, draft);
    ed.optional(
        ui,
        &ENCODER,
        "encoder quantisation (off: exact measurement)",
        draft,
    );
}

const FORCE: Quantity<Scenario> =
    Quantity::real("force", "N", 1.0, &schema::DISTURBANCE_FORCE_N).decimals(2);
const DELAY: Quantity<Scenario> = Quantity::real(
    "start after the move",
    "s",
    1.0,
    &schema::DISTURBANCE_DELAY_AFTER_MOVE_S,
)
.decimals(3);
const PULSE: Quantity<Scenario> = Quantity::real(
    "pulse duration",
    "ms",
    1e3,
    &schema::DISTURBANCE_PULSE_DURATION_S,
)
.decimals(3);
const NOISE: Quantity<Scenario> =
    Quantity::optional("encoder noise σ", "µm", 1e6, &schema::ENCODER_NOISE_M).decimals(4);

pub(super) fn disturbance_ui(ui: &mut Ui, ed: &mut Editor<'_>, draft: &mut Scenario) {
    let d = &mut draft.disturbance;
    ComboBox::from_label("disturbance")
        .selected_text(d.kind.label())
        .show_ui(ui, |ui| {
            for k in DisturbanceKind::ALL {
                ui.selectable_value(&mut d.kind, k, k.label());
            }
        })
        .response
        .on_hover_text(field_tooltip(
            schema::DISTURBANCE_KIND.doc,
            schema::DISTURBANCE_KIND.path,
        ));
    if matches!(
        d.kind,
        DisturbanceKind::ForceStep | DisturbanceKind::ForcePulse
    ) {
        ComboBox::from_label("acts on")
            .selected_text(d.acts_on.label())
            .show_ui(ui, |ui| {
                for p in ForcePoint::ALL {
                    ui.selectable_value(&mut d.acts_on, p, p.label());
                }
            })
            .response
            .on_hover_text(field_tooltip(
                schema::DISTURBANCE_ACTS_ON.doc,
                schema::DISTURBANCE_ACTS_ON.path,
            ));
        let pulse = d.kind == DisturbanceKind::ForcePulse;
        ed.quantity(ui, &FORCE, draft);
        ed.quantity(ui, &DELAY, draft);
        if pulse {
            ed.quantity(ui, &PULSE, draft);
        }
    } else if d.kind == DisturbanceKind::DryFriction {
        figure_ui(
            ui,
            "scored against the same run without dry friction (the dry friction slider under Plant)",
        );
    }
    ed.optional(ui, &NOISE, "noise on the encoder", draft);
}
