//! The parameters panel: the scenario's fields as grouped, collapsible sliders with units, and
//! the figures derived from them beside the sliders they depend on.
//!
//! The panel edits a copy of the scenario and returns [`Command::Edit`] when something changed;
//! it never applies the edit itself. Whether a value is allowed is the engine's call
//! (`Scenario::check`, run when the command executes); a refusal comes back as a [`Rejection`]
//! shown beside the slider. Derived figures (frequencies, α, PFC gains) are the engine's, read
//! from `PlantConfig::figures` and the designs of the last run; the panel computes no physics.

use egui::{CollapsingHeader, ComboBox, Id, Response, RichText, Ui};

use super::command::Command;
use super::simulator::RunSet;
use super::widgets::{
    Quantity, Rejection, figure_ui, fmt_gain, fmt_si, rejection_ui, strategy_color, unstable_ui,
};
use crate::engine::control::pfc::{
    Coincidence, MAX_BASE_FUNCTIONS, MAX_POINTS, PfcDesign, PfcTuning, SetpointHandling,
};
use crate::engine::control::strategy::{ModelConfig, SpeedLoopTimeConstant, Strategy};
use crate::engine::error::ScenarioError;
use crate::engine::linear::LoopAnalysis;
use crate::engine::model::trajectory::Profile;
use crate::engine::scenario::Scenario;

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

    fn quantity(&mut self, ui: &mut Ui, quantity: &Quantity, value_si: &mut f64) -> Response {
        let response = quantity.ui(ui, value_si, self.rejection);
        self.track(&response);
        response
    }
}

/// The whole panel. Returns an edit command when the user changed a value.
pub fn parameters_ui(ui: &mut Ui, scenario: &Scenario, ctx: &ParamsContext<'_>) -> Option<Command> {
    let mut draft = scenario.clone();
    let mut ed = Editor {
        rejection: ctx.rejection,
        gesture: None,
    };
    ui.spacing_mut().slider_width = 150.0;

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
    CollapsingHeader::new("Simulation")
        .default_open(false)
        .show(ui, |ui| simulation_ui(ui, &mut ed, &mut draft));

    (draft != *scenario).then(|| Command::Edit {
        scenario: Box::new(draft),
        group: ed.gesture,
    })
}

const M1: Quantity = Quantity::new("m1", "kg", 1.0, 0.5..=500.0, "plant.m1_kg")
    .log()
    .decimals(2)
    .hint("motor-side mass");
const M2: Quantity = Quantity::new("m2", "kg", 1.0, 0.5..=500.0, "plant.m2_kg")
    .log()
    .decimals(2)
    .hint("load mass");
const EXTRA: Quantity = Quantity::new("extra load", "kg", 1.0, 0.0..=100.0, "plant.extra_load_kg")
    .decimals(2)
    .hint("added to m2 when on");
const STIFFNESS: Quantity = Quantity::new(
    "stiffness k",
    "kN/m",
    1e-3,
    1.0..=10_000.0,
    "plant.stiffness_n_per_m",
)
.log()
.decimals(2)
.hint("spring between motor and load");
const DAMPING: Quantity =
    Quantity::new("damping ratio ζ", "", 1.0, 0.0..=0.5, "plant.damping_ratio")
        .decimals(4)
        .hint("of the load mode");
const VISCOUS: Quantity = Quantity::new(
    "viscous friction",
    "N·s/m",
    1.0,
    0.0..=500.0,
    "plant.viscous_friction_n_s_per_m",
)
.decimals(2)
.hint("motor side");
const DRY: Quantity = Quantity::new(
    "dry friction",
    "N",
    1.0,
    0.0..=100.0,
    "plant.dry_friction_n",
)
.decimals(2)
.hint("Coulomb, motor side");
const KF: Quantity = Quantity::new(
    "force constant kf",
    "N/A",
    1.0,
    1.0..=200.0,
    "plant.force_constant_n_per_a",
)
.log()
.decimals(2);
const I_MAX: Quantity = Quantity::new(
    "current limit",
    "A",
    1.0,
    1.0..=300.0,
    "plant.current_limit_a",
)
.log()
.decimals(2)
.hint("the drive clips commands beyond it");
const BANDWIDTH: Quantity = Quantity::new(
    "current-loop bandwidth",
    "Hz",
    1.0,
    10.0..=10_000.0,
    "plant.current_loop_bandwidth_hz",
)
.log()
.decimals(0);

fn plant_ui(ui: &mut Ui, ed: &mut Editor<'_>, draft: &mut Scenario, accepted: &Scenario) {
    let p = &mut draft.plant;
    ed.quantity(ui, &M1, &mut p.m1_kg);
    ed.quantity(ui, &M2, &mut p.m2_kg);
    ui.horizontal(|ui| {
        let r = ui.checkbox(&mut p.extra_load_on, "extra load on");
        ed.track(&r);
    });
    ed.quantity(ui, &EXTRA, &mut p.extra_load_kg);
    ed.quantity(ui, &STIFFNESS, &mut p.stiffness_n_per_m);
    ed.quantity(ui, &DAMPING, &mut p.damping_ratio);
    ed.quantity(ui, &VISCOUS, &mut p.viscous_friction_n_s_per_m);
    ed.quantity(ui, &DRY, &mut p.dry_friction_n);
    ed.quantity(ui, &KF, &mut p.force_constant_n_per_a);
    ed.quantity(ui, &I_MAX, &mut p.current_limit_a);
    let mut lag = p.current_loop_bandwidth_hz.is_some();
    if ui
        .checkbox(&mut lag, "current-loop lag (off: ideal current loop)")
        .changed()
    {
        p.current_loop_bandwidth_hz =
            lag.then_some(accepted.plant.current_loop_bandwidth_hz.unwrap_or(1000.0));
    }
    if let Some(bw) = p.current_loop_bandwidth_hz.as_mut() {
        ed.quantity(ui, &BANDWIDTH, bw);
    }
    let f = accepted.plant.figures();
    let hz = |w: f64| w / std::f64::consts::TAU;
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
}

const MODEL_MASS: Quantity = Quantity::new("model mass", "kg", 1.0, 0.5..=1000.0, "model.mass_kg")
    .log()
    .decimals(2)
    .hint("m_tot of eq. 2");
const MODEL_FV: Quantity = Quantity::new(
    "model viscous friction",
    "N·s/m",
    1.0,
    0.0..=500.0,
    "model.viscous_friction_n_s_per_m",
)
.decimals(2);

fn model_ui(ui: &mut Ui, ed: &mut Editor<'_>, draft: &mut Scenario) {
    ed.quantity(ui, &MODEL_MASS, &mut draft.model.mass_kg);
    ed.quantity(ui, &MODEL_FV, &mut draft.model.viscous_friction_n_s_per_m);
    let matching = ModelConfig::matching(&draft.plant);
    ui.horizontal(|ui| {
        if ui
            .add_enabled(
                draft.model != matching,
                egui::Button::new("match the plant"),
            )
            .on_hover_text(
                "model mass m1 + m2 (without the extra load), the plant's viscous friction",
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
                format!("plant: m1 + m2 = {}", fmt_si(matching.mass_kg, 3, "kg")),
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

const STROKE: Quantity = Quantity::new("stroke", "mm", 1e3, 1.0..=3000.0, "trajectory.stroke_m")
    .log()
    .decimals(2)
    .hint("length of the move");
const VMAX: Quantity = Quantity::new(
    "vmax",
    "m/s",
    1.0,
    0.05..=10.0,
    "trajectory.max_velocity_m_per_s",
)
.log()
.decimals(3)
.hint("speed limit");
const AMAX: Quantity = Quantity::new(
    "amax",
    "m/s²",
    1.0,
    0.1..=100.0,
    "trajectory.max_acceleration_m_per_s2",
)
.log()
.decimals(3)
.hint("acceleration limit");
const JERK_TIME: Quantity = Quantity::new(
    "jerk time Tj",
    "ms",
    1e3,
    0.0..=300.0,
    "trajectory.jerk_time_s",
)
.decimals(3)
.hint("duration of each jerk pulse of the bang-bang-jerk profile");

fn trajectory_ui(
    ui: &mut Ui,
    ed: &mut Editor<'_>,
    draft: &mut Scenario,
    accepted: &Scenario,
    runs: Option<&RunSet>,
) {
    let t = &mut draft.trajectory;
    ComboBox::from_label("profile")
        .selected_text(t.profile.label())
        .show_ui(ui, |ui| {
            for profile in Profile::ALL {
                ui.selectable_value(&mut t.profile, profile, profile.label());
            }
        });
    ed.quantity(ui, &STROKE, &mut t.stroke_m);
    ed.quantity(ui, &VMAX, &mut t.max_velocity_m_per_s);
    ed.quantity(ui, &AMAX, &mut t.max_acceleration_m_per_s2);
    ed.quantity(ui, &JERK_TIME, &mut t.jerk_time_s);
    let cancelling = accepted.plant.figures().cancelling_jerk_time_s;
    ui.horizontal(|ui| {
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

/// Names of one PFC loop's controls and fields.
struct LoopNames {
    title: &'static str,
    clrt: Quantity,
    base: &'static str,
    points: &'static str,
    rule: &'static str,
    point_prefix: &'static str,
    setpoint: Option<&'static str>,
    integral: Quantity,
    field: &'static str,
}

const fn clrt(label: &'static str, field: &'static str) -> Quantity {
    Quantity::new(label, "ms", 1e3, 1.0..=1000.0, field)
        .log()
        .decimals(2)
        .hint("closed-loop rise time: α = exp(−3·Te/CLRT)")
}

const fn integral(label: &'static str, field: &'static str) -> Quantity {
    Quantity::new(label, "1/s", 1.0, 0.0..=100.0, field)
        .decimals(3)
        .hint("integral action on the tracking error, 0 for none")
}

const GLOBAL_PFC: LoopNames = LoopNames {
    title: "PFC on the rigid model kf / (m s² + fv s)",
    clrt: clrt("CLRT", "tuning.pfc.clrt_s"),
    base: "base functions",
    points: "coincidence points",
    rule: "rule of thumb (eq. 14)",
    point_prefix: "h",
    setpoint: Some("set-point"),
    integral: integral("integral gain", "tuning.pfc.integral_gain"),
    field: "tuning.pfc",
};
const CASCADED_SPEED: LoopNames = LoopNames {
    title: "Speed loop: PFC on kf / (m s + fv)",
    clrt: clrt("CLRT", "tuning.cascaded.speed.clrt_s"),
    base: "base functions",
    points: "coincidence points",
    rule: "rule of thumb (eq. 14)",
    point_prefix: "h",
    setpoint: None,
    integral: integral("integral gain", "tuning.cascaded.speed.integral_gain"),
    field: "tuning.cascaded.speed",
};
const CASCADED_POSITION: LoopNames = LoopNames {
    title: "Position loop: PFC on 1 / (s (1 + τ s)) (eq. 15)",
    clrt: clrt("position-loop CLRT", "tuning.cascaded.position.clrt_s"),
    base: "position-loop base functions",
    points: "position-loop coincidence points",
    rule: "position-loop rule of thumb (eq. 14)",
    point_prefix: "position h",
    setpoint: Some("position-loop set-point"),
    integral: integral(
        "position-loop integral gain",
        "tuning.cascaded.position.integral_gain",
    ),
    field: "tuning.cascaded.position",
};
const COMPOSITE_SPEED: LoopNames = LoopNames {
    title: "Speed loop: PFC on kf / (m s + fv)",
    clrt: clrt("CLRT", "tuning.composite.speed.clrt_s"),
    base: "base functions",
    points: "coincidence points",
    rule: "rule of thumb (eq. 14)",
    point_prefix: "h",
    setpoint: None,
    integral: integral("integral gain", "tuning.composite.speed.integral_gain"),
    field: "tuning.composite.speed",
};

const KP: Quantity = Quantity::new("kp", "1/s", 1.0, 0.1..=1000.0, "tuning.industrial.kp_per_s")
    .log()
    .decimals(3)
    .hint("position-loop gain");
const KV: Quantity = Quantity::new(
    "kv",
    "A/(m/s)",
    1.0,
    1.0..=10_000.0,
    "tuning.industrial.kv_a_per_m_per_s",
)
.log()
.decimals(2)
.hint("speed-loop gain");
const TI: Quantity = Quantity::new(
    "integral time",
    "ms",
    1e3,
    0.1..=1000.0,
    "tuning.industrial.integral_time_s",
)
.log()
.decimals(3)
.hint("speed-loop integral time τv");
const COMPOSITE_KP: Quantity =
    Quantity::new("kp", "1/s", 1.0, 0.1..=1000.0, "tuning.composite.kp_per_s")
        .log()
        .decimals(3)
        .hint("position-loop gain");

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
    let te = draft.simulation.sample_time_s;
    ComboBox::from_label("tuned strategy")
        .selected_text(
            RichText::new(draft.strategy.label())
                .color(strategy_color(draft.strategy))
                .strong(),
        )
        .show_ui(ui, |ui| {
            for s in Strategy::ALL {
                ui.selectable_value(
                    &mut draft.strategy,
                    s,
                    RichText::new(s.label()).color(strategy_color(s)),
                );
            }
        })
        .response
        .on_hover_text("the scenario's strategy: its tuning is edited here and named in captions");
    if let Some(r) = runs.filter(|r| r.scenario.get().strategy == draft.strategy) {
        loop_verdict_ui(ui, r.stability.of(draft.strategy));
    }
    let designs = runs
        .and_then(|r| r.result(draft.strategy))
        .map(|r| &r.designs);
    let inner = designs.and_then(|d| d.inner.as_ref());
    let outer = designs.and_then(|d| d.outer.as_ref());
    let t = &mut draft.tuning;
    match draft.strategy {
        Strategy::Industrial => {
            let i = &mut t.industrial;
            ed.quantity(ui, &KP, &mut i.kp_per_s);
            ed.quantity(ui, &KV, &mut i.kv_a_per_m_per_s);
            ed.quantity(ui, &TI, &mut i.integral_time_s);
            let r = ui.checkbox(&mut i.velocity_feedforward, "speed feed-forward");
            ed.track(&r);
            let r = ui.checkbox(&mut i.acceleration_feedforward, "acceleration feed-forward");
            ed.track(&r);
        }
        Strategy::Pfc => pfc_loop_ui(ui, ed, &GLOBAL_PFC, &mut t.pfc, te, inner),
        Strategy::CascadedPfc => {
            let c = &mut t.cascaded;
            pfc_loop_ui(ui, ed, &CASCADED_SPEED, &mut c.speed, te, inner);
            ui.separator();
            ComboBox::from_label("speed-loop τ in eq. 15")
                .selected_text(tau_label(c.speed_loop_time_constant))
                .show_ui(ui, |ui| {
                    for tau in [
                        SpeedLoopTimeConstant::FromDesign,
                        SpeedLoopTimeConstant::ClrtOverThree,
                    ] {
                        ui.selectable_value(&mut c.speed_loop_time_constant, tau, tau_label(tau));
                    }
                });
            pfc_loop_ui(ui, ed, &CASCADED_POSITION, &mut c.position, te, outer);
        }
        Strategy::CompositePfc => {
            let c = &mut t.composite;
            ed.quantity(ui, &COMPOSITE_KP, &mut c.kp_per_s);
            let r = ui.checkbox(&mut c.velocity_feedforward, "speed feed-forward");
            ed.track(&r);
            pfc_loop_ui(ui, ed, &COMPOSITE_SPEED, &mut c.speed, te, inner);
        }
    }
}

fn tau_label(tau: SpeedLoopTimeConstant) -> &'static str {
    match tau {
        SpeedLoopTimeConstant::FromDesign => "from the speed PFC's design",
        SpeedLoopTimeConstant::ClrtOverThree => "CLRT / 3 (the paper's)",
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
    names: &LoopNames,
    tuning: &mut PfcTuning,
    te: f64,
    design: Option<&PfcDesign>,
) {
    ui.label(RichText::new(names.title).strong());
    ed.quantity(ui, &names.clrt, &mut tuning.clrt_s);
    let alpha = design.map_or_else(String::new, |d| format!(" · α = {:.5}", d.alpha));
    figure_ui(
        ui,
        format!(
            "CLRT = {:.1} samples of Te = {}{alpha}",
            tuning.clrt_s / te,
            fmt_si(te * 1e3, 3, "ms")
        ),
    );

    // Coincidence points.
    ui.horizontal_wrapped(|ui| match &mut tuning.coincidence {
        Coincidence::RuleOfThumb => {
            let points = tuning.points(te);
            ui.label(format!("{}: eq. 14, h = {}", names.points, join(&points)));
            if ui
                .button(format!("edit {}", names.points))
                .on_hover_text("place the points by hand")
                .clicked()
            {
                tuning.coincidence = Coincidence::Samples(points);
            }
        }
        Coincidence::Samples(points) => {
            ui.label(format!("{} [samples]:", names.points));
            for (i, h) in points.iter_mut().enumerate() {
                let label = ui.label(format!("{}{}", names.point_prefix, i + 1));
                let r = ui
                    .add(egui::DragValue::new(h).range(1..=100_000).speed(0.5))
                    .labelled_by(label.id);
                ed.track(&r);
            }
            if points.len() < MAX_POINTS
                && ui
                    .small_button(format!("add {} point", names.points))
                    .clicked()
            {
                let next = points.last().map_or(1, |&h| h.saturating_mul(2).max(h + 1));
                points.push(next);
            }
            if points.len() > 1
                && ui
                    .small_button(format!("remove last of {}", names.points))
                    .clicked()
            {
                points.pop();
            }
            if ui
                .button(names.rule)
                .on_hover_text("[CLRT/3, CLRT/2, CLRT] / Te")
                .clicked()
            {
                tuning.coincidence = Coincidence::RuleOfThumb;
            }
        }
    });
    let field = format!("{}.coincidence", names.field);
    rejection_ui(ui, ed.rejection, &field);

    let mut nb = tuning.base_functions;
    let r = ui.add(
        egui::Slider::new(&mut nb, 1..=u8::try_from(MAX_BASE_FUNCTIONS).unwrap_or(3))
            .text(names.base),
    );
    if nb != tuning.base_functions {
        tuning.base_functions = nb;
        ed.track(&r);
    }
    rejection_ui(ui, ed.rejection, &format!("{}.base_functions", names.field));

    if let Some(label) = names.setpoint {
        ComboBox::from_label(label)
            .selected_text(setpoint_label(tuning.setpoint))
            .show_ui(ui, |ui| {
                ui.selectable_value(
                    &mut tuning.setpoint,
                    SetpointHandling::Exact,
                    setpoint_label(SetpointHandling::Exact),
                );
                for d in 0..=3 {
                    let s = SetpointHandling::Polynomial(d);
                    ui.selectable_value(&mut tuning.setpoint, s, setpoint_label(s));
                }
            });
    }
    ed.quantity(ui, &names.integral, &mut tuning.integral_gain);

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

fn join(points: &[u32]) -> String {
    points
        .iter()
        .map(u32::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

const TE: Quantity = Quantity::new("Te", "ms", 1e3, 0.05..=5.0, "simulation.sample_time_s")
    .log()
    .decimals(4)
    .hint("control sample time");
const SETTLING: Quantity = Quantity::new(
    "settling window",
    "s",
    1.0,
    0.0..=5.0,
    "simulation.settling_window_s",
)
.decimals(3)
.hint("time simulated after the move ends");
const ENCODER: Quantity = Quantity::new(
    "encoder resolution",
    "µm",
    1e6,
    0.01..=100.0,
    "plant.encoder_resolution_m",
)
.log()
.decimals(3)
.hint("the measured motor position is rounded to it");
const TOLERANCE: Quantity = Quantity::new(
    "position tolerance",
    "mm",
    1e3,
    0.01..=10.0,
    "simulation.position_tolerance_m",
)
.log()
.decimals(3)
.hint("band around the target that ends the cycle");
const OVERSHOOT_SPEC: Quantity = Quantity::new(
    "overshoot spec",
    "mm",
    1e3,
    0.0..=2.0,
    "simulation.overshoot_spec_m",
)
.decimals(3)
.hint("largest motor overshoot allowed");

fn simulation_ui(ui: &mut Ui, ed: &mut Editor<'_>, draft: &mut Scenario) {
    let s = &mut draft.simulation;
    ed.quantity(ui, &TE, &mut s.sample_time_s);
    ed.quantity(ui, &SETTLING, &mut s.settling_window_s);
    ed.quantity(ui, &TOLERANCE, &mut s.position_tolerance_m);
    ed.quantity(ui, &OVERSHOOT_SPEC, &mut s.overshoot_spec_m);
    let p = &mut draft.plant;
    let mut quantised = p.encoder_resolution_m.is_some();
    if ui
        .checkbox(
            &mut quantised,
            "encoder quantisation (off: exact measurement)",
        )
        .changed()
    {
        p.encoder_resolution_m = quantised.then_some(1e-6);
    }
    if let Some(res) = p.encoder_resolution_m.as_mut() {
        ed.quantity(ui, &ENCODER, res);
    }
}
