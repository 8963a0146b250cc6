//! The parameters panel's "Plant" and "Controller model" groups: the flexible axis's masses,
//! spring, frictions, drive and current loop, the masses behind the load, and the controllers'
//! rigid model, with the plant's modes (the engine's figures) under the sliders. Not the
//! trajectory or the tuning.

use egui::{ComboBox, RichText, Ui};

use super::editor::Editor;
use crate::engine::control::strategy::ModelConfig;
use crate::engine::model::plant::{ChainMass, MAX_CHAIN, Mode};
use crate::engine::scenario::Scenario;
use crate::engine::scenario::schema;
use crate::gui::widgets::{Quantity, field_tooltip, figure_ui, fmt_si};

const M1: Quantity<Scenario> = Quantity::real("m1", "kg", 1.0, &schema::M1_KG).decimals(2);
const M2: Quantity<Scenario> = Quantity::real("m2", "kg", 1.0, &schema::M2_KG).decimals(2);
const EXTRA: Quantity<Scenario> =
    Quantity::real("extra load", "kg", 1.0, &schema::EXTRA_LOAD_KG).decimals(2);
const STIFFNESS: Quantity<Scenario> =
    Quantity::real("stiffness k", "kN/m", 1e-3, &schema::STIFFNESS_N_PER_M).decimals(2);
const DAMPING: Quantity<Scenario> =
    Quantity::real("damping ratio ζ", "", 1.0, &schema::DAMPING_RATIO).decimals(4);
const VISCOUS: Quantity<Scenario> = Quantity::real(
    "viscous friction",
    "N·s/m",
    1.0,
    &schema::VISCOUS_FRICTION_N_S_PER_M,
)
.decimals(2);
const DRY: Quantity<Scenario> =
    Quantity::real("dry friction", "N", 1.0, &schema::DRY_FRICTION_N).decimals(2);
const KF: Quantity<Scenario> = Quantity::real(
    "force constant kf",
    "N/A",
    1.0,
    &schema::FORCE_CONSTANT_N_PER_A,
)
.decimals(2);
const I_MAX: Quantity<Scenario> =
    Quantity::real("current limit", "A", 1.0, &schema::CURRENT_LIMIT_A).decimals(2);
const BANDWIDTH: Quantity<Scenario> = Quantity::optional(
    "current-loop bandwidth",
    "Hz",
    1.0,
    &schema::CURRENT_LOOP_BANDWIDTH_HZ,
)
.decimals(0);

pub(super) fn plant_ui(
    ui: &mut Ui,
    ed: &mut Editor<'_>,
    draft: &mut Scenario,
    accepted: &Scenario,
) {
    ed.quantity(ui, &M1, draft);
    ed.quantity(ui, &M2, draft);
    ui.horizontal(|ui| ed.flag(ui, &schema::EXTRA_LOAD_ON, "extra load on", draft));
    ed.quantity(ui, &EXTRA, draft);
    ed.quantity(ui, &STIFFNESS, draft);
    ed.quantity(ui, &DAMPING, draft);
    ed.quantity(ui, &VISCOUS, draft);
    ed.quantity(ui, &DRY, draft);
    ed.quantity(ui, &KF, draft);
    ed.quantity(ui, &I_MAX, draft);
    ed.optional(
        ui,
        &BANDWIDTH,
        "current-loop lag (off: ideal current loop)",
        draft,
    );
    chain_ui(ui, ed, draft);
    let f = accepted.plant.figures();
    let hz = |w: f64| w / std::f64::consts::TAU;
    if accepted.plant.chain.is_empty() {
        figure_ui(
            ui,
            format!(
                "free resonance {} · load mode √(k/m2) {} (period {}) · damper c {} · load mass {}",
                fmt_si(hz(f.resonance_rad_per_s), 3, "Hz"),
                fmt_si(hz(f.load_mode_rad_per_s), 3, "Hz"),
                fmt_si(f.cancelling_jerk_time_s * 1e3, 4, "ms"),
                fmt_si(f.damping_n_s_per_m, 3, "N·s/m"),
                fmt_si(f.load_mass_kg, 3, "kg"),
            ),
        );
    } else {
        let list = |modes: Vec<Mode>| {
            let each: Vec<String> = modes
                .iter()
                .map(|m| fmt_si(m.frequency_hz, 3, "Hz"))
                .collect();
            each.join(", ")
        };
        figure_ui(
            ui,
            format!(
                "resonances {} · modes with the motor held {} (the first's period {}) · end effector m{} · total mass {}",
                list(accepted.plant.free_modes()),
                list(accepted.plant.clamped_modes(true)),
                fmt_si(f.cancelling_jerk_time_s * 1e3, 4, "ms"),
                accepted.plant.end_effector() + 1,
                fmt_si(f.total_mass_kg, 3, "kg"),
            ),
        );
    }
}

/// The sliders of each mass behind the load, labelled with its number (unique in the window).
const CHAIN_QUANTITIES: [[Quantity<ChainMass>; 3]; MAX_CHAIN] = [
    chain_quantities("plant.chain[0]", ["mass m3", "spring k3", "damping ζ3"]),
    chain_quantities("plant.chain[1]", ["mass m4", "spring k4", "damping ζ4"]),
    chain_quantities("plant.chain[2]", ["mass m5", "spring k5", "damping ζ5"]),
];

/// The sliders of the chain mass at `path` with the `labels` of its mass, spring and damping
/// ratio.
const fn chain_quantities(
    path: &'static str,
    labels: [&'static str; 3],
) -> [Quantity<ChainMass>; 3] {
    [
        Quantity::real(labels[0], "kg", 1.0, &schema::CHAIN_MASS_KG)
            .decimals(2)
            .at(path),
        Quantity::real(labels[1], "kN/m", 1e-3, &schema::CHAIN_STIFFNESS)
            .decimals(2)
            .at(path),
        Quantity::real(labels[2], "", 1.0, &schema::CHAIN_DAMPING)
            .decimals(4)
            .at(path),
    ]
}

/// The masses behind the load (`plant.chain`): each with its sliders and a button that removes
/// it, a button that adds one (up to four modes), and which mass is the end effector.
fn chain_ui(ui: &mut Ui, ed: &mut Editor<'_>, draft: &mut Scenario) {
    let mut remove = None;
    for (i, mass) in draft.plant.chain.iter_mut().enumerate() {
        let n = i + 3;
        ui.push_id(("chain", i), |ui| {
            ui.horizontal(|ui| {
                ui.label(RichText::new(format!("m{n}, behind m{}", n - 1)).strong());
                if ui
                    .small_button("remove")
                    .on_hover_text(format!(
                        "remove m{n}; the masses behind it move up the chain"
                    ))
                    .clicked()
                {
                    remove = Some(i);
                }
            });
            for quantity in &CHAIN_QUANTITIES[i] {
                ed.quantity(ui, quantity, mass);
            }
        });
    }
    if let Some(i) = remove {
        draft.plant.chain.remove(i);
        draft.plant.end_effector_mass = None;
    }
    ui.horizontal(|ui| {
        let full = draft.plant.chain.len() >= MAX_CHAIN;
        if ui
            .add_enabled(!full, egui::Button::new("add a mass behind the load"))
            .on_hover_text(field_tooltip(schema::CHAIN.doc, schema::CHAIN.path))
            .clicked()
        {
            draft.plant.chain.push(ChainMass::default());
        }
    });
    ui.horizontal(|ui| {
        if !draft.plant.chain.is_empty() {
            let masses = draft.plant.masses();
            let shown = |m: Option<usize>| match m {
                None => format!("m{masses} (the last)"),
                Some(m) => format!("m{m}"),
            };
            ComboBox::from_label("end effector")
                .selected_text(shown(draft.plant.end_effector_mass))
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut draft.plant.end_effector_mass, None, shown(None));
                    for m in 2..masses {
                        ui.selectable_value(
                            &mut draft.plant.end_effector_mass,
                            Some(m),
                            shown(Some(m)),
                        );
                    }
                })
                .response
                .on_hover_text(field_tooltip(
                    schema::END_EFFECTOR_MASS.doc,
                    schema::END_EFFECTOR_MASS.path,
                ));
        }
    });
}

const MODEL_MASS: Quantity<Scenario> =
    Quantity::real("model mass", "kg", 1.0, &schema::MODEL_MASS_KG).decimals(2);
const MODEL_FV: Quantity<Scenario> = Quantity::real(
    "model viscous friction",
    "N·s/m",
    1.0,
    &schema::MODEL_VISCOUS_FRICTION_N_S_PER_M,
)
.decimals(2);

pub(super) fn model_ui(ui: &mut Ui, ed: &mut Editor<'_>, draft: &mut Scenario) {
    ed.quantity(ui, &MODEL_MASS, draft);
    ed.quantity(ui, &MODEL_FV, draft);
    let matching = ModelConfig::matching(&draft.plant);
    ui.horizontal(|ui| {
        if ui
            .add_enabled(
                draft.model != matching,
                egui::Button::new("match the plant"),
            )
            .on_hover_text(
                "model mass: every mass of the plant, m1 + m2 and any behind it (without the extra load); the plant's viscous friction",
            )
            .clicked()
        {
            draft.model = matching.clone();
        }
        if draft.model == matching {
            figure_ui(ui, "matches the unloaded plant");
        } else {
            figure_ui(
                ui,
                format!("plant: every mass {}", fmt_si(matching.mass_kg, 3, "kg")),
            );
        }
    });
    if draft.plant.extra_load_on {
        figure_ui(
            ui,
            format!(
                "extra load on: the plant carries {} more than the model",
                fmt_si(draft.plant.extra_load_kg, 3, "kg")
            ),
        );
    }
}
