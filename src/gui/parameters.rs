//! The parameters panel: the scenario's fields as grouped, collapsible sliders with units, and
//! the figures derived from them beside the sliders they depend on.
//!
//! The panel edits a copy of the scenario and returns [`Command::Edit`] when something changed;
//! it never applies the edit itself. Every control names its field by the engine's schema
//! (`engine::scenario::schema`), which also gives the sliders' ranges and scales and the
//! tooltips. Whether a value is allowed is the engine's call (`Scenario::check`, run when the
//! command executes); a refusal comes back as a [`Rejection`] shown beside the slider. Derived figures (frequencies, α, PFC gains) are the engine's, read
//! from `PlantConfig::figures` and the designs of the last run; the panel computes no physics.

use egui::{CollapsingHeader, ComboBox, Id, Response, RichText, Ui};

use super::command::Command;
use super::simulator::RunSet;
use super::widgets::{
    Quantity, Rejection, field_tooltip, figure_ui, fmt_gain, fmt_si, rejection_ui, strategy_color,
    unstable_ui,
};
use crate::engine::control::pfc::{
    Coincidence, MAX_POINTS, ModelAlignment, PfcDesign, PfcTuning, SetpointHandling,
};
use crate::engine::control::strategy::{ModelConfig, Strategy};
use crate::engine::error::ScenarioError;
use crate::engine::linear::LoopAnalysis;
use crate::engine::model::disturbance::{DisturbanceKind, ForcePoint};
use crate::engine::model::plant::{ChainMass, MAX_CHAIN, Mode};
use crate::engine::model::shaper::ShaperKind;
use crate::engine::model::trajectory::{ModeShaper, Profile};
use crate::engine::scenario::Scenario;
use crate::engine::scenario::schema::{self, Flag, Number};
use crate::engine::scenario::strategies::{PfcPart, ShownChoice, ShownNumber, TuningPart};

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

fn plant_ui(ui: &mut Ui, ed: &mut Editor<'_>, draft: &mut Scenario, accepted: &Scenario) {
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

fn model_ui(ui: &mut Ui, ed: &mut Editor<'_>, draft: &mut Scenario) {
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

const STROKE: Quantity<Scenario> =
    Quantity::real("stroke", "mm", 1e3, &schema::STROKE_M).decimals(2);
const VMAX: Quantity<Scenario> =
    Quantity::real("vmax", "m/s", 1.0, &schema::MAX_VELOCITY_M_PER_S).decimals(3);
const AMAX: Quantity<Scenario> =
    Quantity::real("amax", "m/s²", 1.0, &schema::MAX_ACCELERATION_M_PER_S2).decimals(3);
const JERK_TIME: Quantity<Scenario> =
    Quantity::real("jerk time Tj", "ms", 1e3, &schema::JERK_TIME_S).decimals(3);
const SHAPER_FREQUENCY: Quantity<Scenario> =
    Quantity::real("shaper frequency", "Hz", 1.0, &schema::SHAPER_FREQUENCY_HZ).decimals(3);
const SHAPER_DAMPING: Quantity<Scenario> =
    Quantity::real("shaper damping ζ", "", 1.0, &schema::SHAPER_DAMPING_RATIO).decimals(3);
const SHAPER_TOLERANCE: Quantity<Scenario> = Quantity::real(
    "EI tolerance",
    "%",
    1e2,
    &schema::SHAPER_VIBRATION_TOLERANCE,
)
.decimals(1);

/// The input shaper: its type, and when there is one the mode it is designed for.
fn shaper_ui(ui: &mut Ui, ed: &mut Editor<'_>, draft: &mut Scenario, accepted: &Scenario) {
    let shaper = &mut draft.trajectory.shaper;
    ComboBox::from_label("input shaper")
        .selected_text(shaper.map_or("none", ShaperKind::label))
        .show_ui(ui, |ui| {
            ui.selectable_value(shaper, None, "none");
            for k in ShaperKind::ALL {
                ui.selectable_value(shaper, Some(k), k.label());
            }
        })
        .response
        .on_hover_text(field_tooltip(schema::SHAPER.doc, schema::SHAPER.path));
    let Some(kind) = draft.trajectory.shaper else {
        return;
    };
    ed.flag(
        ui,
        &schema::SHAPER_FOLLOWS_LOAD_MODE,
        "follow the load mode √(k/m2)",
        draft,
    );
    if draft.trajectory.shaper_follows_load_mode {
        // What the check designs it for: the plant's own mode, shown rather than edited.
        let designed = draft.designed_trajectory();
        let (hz, zeta) = (designed.shaper_frequency_hz, designed.shaper_damping_ratio);
        figure_ui(
            ui,
            format!(
                "designed for {} and ζ {zeta:.4}, the plant's load mode without the extra load",
                fmt_si(hz, 4, "Hz")
            ),
        );
    } else {
        ed.quantity(ui, &SHAPER_FREQUENCY, draft);
        ed.quantity(ui, &SHAPER_DAMPING, draft);
    }
    if matches!(kind, ShaperKind::Ei | ShaperKind::TwoHumpEi) {
        ed.quantity(ui, &SHAPER_TOLERANCE, draft);
    }
    let (mode_hz, mode_zeta) = accepted.plant.load_mode();
    let follows = draft.trajectory.shaper_follows_load_mode;
    ui.horizontal(|ui| {
        if !follows
            && ui
                .button("design for the load mode")
                .on_hover_text(
                    "frequency √(k/m2)/2π and damping ratio of the plant's load mode, as carried",
                )
                .clicked()
        {
            draft.trajectory.shaper_frequency_hz = mode_hz;
            draft.trajectory.shaper_damping_ratio = mode_zeta;
        }
        figure_ui(ui, format!("load mode {}", fmt_si(mode_hz, 4, "Hz")));
    });
    if draft.trajectory.profile == Profile::Step {
        figure_ui(ui, "a position step is not shaped");
    } else if let Some(s) = accepted.designed_trajectory().designed_shaper() {
        figure_ui(
            ui,
            format!(
                "{} impulses, the move {} longer",
                s.amplitudes.len(),
                fmt_si(s.duration_s() * 1e3, 4, "ms")
            ),
        );
    }
}

/// The second shaper, for a second mode (shown on an axis with more than one mode, or when the
/// scenario has one): its type, the mode it is designed for, and a button that designs it for the
/// plant's second mode with the motor held.
fn second_shaper_ui(ui: &mut Ui, draft: &mut Scenario, accepted: &Scenario) {
    let modes = accepted.plant.clamped_modes(true);
    if modes.len() < 2 && draft.trajectory.second_shaper.is_none() {
        return;
    }
    let doc = field_tooltip(schema::SECOND_SHAPER.doc, schema::SECOND_SHAPER.path);
    let second = &mut draft.trajectory.second_shaper;
    let mode = modes.get(1).or(modes.first()).copied();
    let design = |kind| {
        mode.map(|m| ModeShaper {
            kind,
            frequency_hz: m.frequency_hz,
            damping_ratio: m.damping_ratio,
        })
    };
    ComboBox::from_label("second shaper")
        .selected_text(second.map_or("none", |m| m.kind.label()))
        .show_ui(ui, |ui| {
            if ui.selectable_label(second.is_none(), "none").clicked() {
                *second = None;
            }
            for k in ShaperKind::ALL {
                let chosen = second.is_some_and(|m| m.kind == k);
                if ui.selectable_label(chosen, k.label()).clicked() {
                    *second = second.map(|m| ModeShaper { kind: k, ..m }).or(design(k));
                }
            }
        })
        .response
        .on_hover_text(doc);
    let Some(m) = second.as_mut() else {
        return;
    };
    ui.horizontal(|ui| {
        let speed = 0.01 * m.frequency_hz;
        ui.add(
            egui::DragValue::new(&mut m.frequency_hz)
                .range(0.1..=1000.0)
                .speed(speed)
                .max_decimals(3)
                .prefix("at ")
                .suffix(" Hz"),
        )
        .on_hover_text("the second mode's frequency the shaper is designed for");
        ui.add(
            egui::DragValue::new(&mut m.damping_ratio)
                .range(0.0..=0.9)
                .speed(0.001)
                .max_decimals(4)
                .prefix("ζ "),
        )
        .on_hover_text("the second mode's damping ratio the shaper assumes");
    });
    if let Some(mode) = modes.get(1) {
        ui.horizontal(|ui| {
            if ui
                .button("design for the second mode")
                .on_hover_text("its frequency and damping ratio with the motor held, as carried")
                .clicked()
            {
                m.frequency_hz = mode.frequency_hz;
                m.damping_ratio = mode.damping_ratio;
            }
            figure_ui(
                ui,
                format!("second mode {}", fmt_si(mode.frequency_hz, 4, "Hz")),
            );
        });
    }
}

fn trajectory_ui(
    ui: &mut Ui,
    ed: &mut Editor<'_>,
    draft: &mut Scenario,
    accepted: &Scenario,
    runs: Option<&RunSet>,
) {
    let profile = &mut draft.trajectory.profile;
    ComboBox::from_label("profile")
        .selected_text(profile.label())
        .show_ui(ui, |ui| {
            for p in Profile::ALL {
                ui.selectable_value(profile, p, p.label());
            }
        })
        .response
        .on_hover_text(field_tooltip(schema::PROFILE.doc, schema::PROFILE.path));
    ed.quantity(ui, &STROKE, draft);
    ed.quantity(ui, &VMAX, draft);
    ed.quantity(ui, &AMAX, draft);
    ed.quantity(ui, &JERK_TIME, draft);
    let t = &mut draft.trajectory;
    let cancelling = accepted.plant.figures().cancelling_jerk_time_s;
    // Wrapped: in a narrow panel the figure goes under the button instead of past the edge.
    ui.horizontal_wrapped(|ui| {
        if ui
            .button("cancel the load mode")
            .on_hover_text("Tj = 2π/√(k/m2), the period of the load mode (eq. 3)")
            .clicked()
        {
            t.jerk_time_s = cancelling;
        }
        figure_ui(
            ui,
            format!(
                "Tj / (2π/ω) = {:.3}   (2π/ω = {})",
                accepted.jerk_time_ratio(),
                fmt_si(cancelling * 1e3, 4, "ms")
            ),
        );
    });
    if t.profile != Profile::BangBangJerk {
        figure_ui(ui, "Tj is used by the bang-bang jerk profile only");
    }
    shaper_ui(ui, ed, draft, accepted);
    second_shaper_ui(ui, draft, accepted);
    if let Some(run) = runs.and_then(|r| r.results.first()) {
        figure_ui(
            ui,
            format!(
                "the move lasts {}",
                fmt_si(run.metrics.trajectory_duration_s, 4, "s")
            ),
        );
    }
}

/// The slider of a number of a strategy's tuning, as its descriptor shows it.
fn shown_quantity(n: &ShownNumber) -> Quantity<Scenario> {
    Quantity::real(n.label, n.unit, n.scale, n.row).decimals(n.decimals)
}

/// The rise-time slider of a PFC loop.
fn clrt_quantity(part: &PfcPart) -> Quantity<PfcTuning> {
    Quantity::real(part.labels.clrt, "ms", 1e3, &schema::CLRT_S)
        .decimals(2)
        .within(part.tuning)
}

/// The integral-gain slider of a PFC loop.
fn integral_quantity(part: &PfcPart) -> Quantity<PfcTuning> {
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

fn tuning_ui(ui: &mut Ui, ed: &mut Editor<'_>, draft: &mut Scenario, runs: Option<&RunSet>) {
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
fn spec_ui(ui: &mut Ui, ed: &mut Editor<'_>, draft: &mut Scenario) {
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
fn uncertainty_ui(ui: &mut Ui, ed: &mut Editor<'_>, draft: &mut Scenario) {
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

fn simulation_ui(ui: &mut Ui, ed: &mut Editor<'_>, draft: &mut Scenario) {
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

fn disturbance_ui(ui: &mut Ui, ed: &mut Editor<'_>, draft: &mut Scenario) {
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

/// How this panel names and shows the tuned field at `path` (its slider's label, unit and
/// decimals, with its loop for a speed loop's), so that other panels (the auto-tuner's results)
/// say it as the sliders do; `None` for a field this panel has no slider for.
#[must_use]
pub fn shown_field(path: &str) -> Option<super::widgets::Shown> {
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
