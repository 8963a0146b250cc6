//! The parameters panel's "Trajectory" group: the profile and its limits, the jerk time with the
//! load mode's cancelling one, and the input shapers (the second one on an axis with more than
//! one mode), with the move's duration from the last run. Not the plant or the tuning.

use egui::{ComboBox, Ui};

use super::editor::Editor;
use crate::engine::model::shaper::ShaperKind;
use crate::engine::model::trajectory::{ModeShaper, Profile};
use crate::engine::scenario::Scenario;
use crate::engine::scenario::schema;
use crate::gui::simulator::RunSet;
use crate::gui::widgets::{Quantity, field_tooltip, figure_ui, fmt_si};

const STROKE: Quantity<Scenario> =
    Quantity::real("stroke", "mm", 1e3, &schema::STROKE_M).decimals(2);
pub(super) const VMAX: Quantity<Scenario> =
    Quantity::real("vmax", "m/s", 1.0, &schema::MAX_VELOCITY_M_PER_S).decimals(3);
pub(super) const AMAX: Quantity<Scenario> =
    Quantity::real("amax", "m/s²", 1.0, &schema::MAX_ACCELERATION_M_PER_S2).decimals(3);
pub(super) const JERK_TIME: Quantity<Scenario> =
    Quantity::real("jerk time Tj", "ms", 1e3, &schema::JERK_TIME_S).decimals(3);
pub(super) const SHAPER_FREQUENCY: Quantity<Scenario> =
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

pub(super) fn trajectory_ui(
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
