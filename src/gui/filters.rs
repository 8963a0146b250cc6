//! The Stability tab's drive filters: one strategy's sections (where each sits, its kind, its
//! frequency, depth or damping and width), added, edited and removed as undoable edits (a notch
//! added by hand goes to the resonance whose margin is least, `linear::worst_mode_margin`);
//! the placement's phase budget (`tuning.filters.phase_budget_deg`, an undoable edit too);
//! **Place notches**, the engine's placement (`linear::place_notches`) run on a worker and applied
//! as one edit when it arrives (unless the scenario changed meanwhile), with each mode's margin
//! before and after and why it has its notch or none shown while the scenario is the one it
//! wrote (red only for a mode left short of the margin that is not phase-stabilised); and the
//! filters' own response, which the Bode view draws beside the loops. Whether a value is allowed
//! is the engine's check, run when the edit executes.

use std::f64::consts::FRAC_1_SQRT_2;

use egui::{ComboBox, DragValue, Grid, Id, RichText, Ui};

use super::command::Command;
use super::job::Worker;
use super::widgets::BAD;
use crate::engine::control::filter::{DriveFilter, FilterConfig, FilterPlace, MAX_SECTIONS};
use crate::engine::control::strategy::{Strategy, law_filters};
use crate::engine::linear::{DEFAULT_TARGET_DB, NotchPlacement, place_notches, worst_mode_margin};
use crate::engine::scenario::Scenario;
use crate::engine::scenario::schema::{PHASE_BUDGET_DEG, filter_numbers};

/// The panel's state: whose filters it edits, the margin a placement asks, the placement
/// running, and the last placement with the scenario it wrote.
#[derive(Debug)]
pub struct FiltersPanel {
    /// The strategy edited; `None` follows the scenario's.
    pub strategy: Option<Strategy>,
    /// The margin a placement gives every mode \[dB].
    pub target_db: f64,
    /// The placement asked for, on its worker (the workbench polls it with the tabs' studies).
    pub placing: Worker<Placed>,
    /// The last placement: the scenario it wrote and what it found (or why it failed).
    placement: Option<PlacementOutcome>,
    /// The scenario a placement arrived into after it had changed meanwhile (so it was not
    /// applied): said while the scenario stays that one.
    discarded: Option<Scenario>,
}

impl Default for FiltersPanel {
    fn default() -> Self {
        Self {
            strategy: None,
            target_db: DEFAULT_TARGET_DB,
            placing: Worker::default(),
            placement: None,
            discarded: None,
        }
    }
}

/// A placement that finished on the worker: the scenario it was placed on and its result.
#[derive(Debug)]
pub struct Placed {
    from: Scenario,
    strategy: Strategy,
    result: Result<NotchPlacement, String>,
}

impl FiltersPanel {
    /// The strategy edited on `scenario`.
    #[must_use]
    pub fn strategy(&self, scenario: &Scenario) -> Strategy {
        self.strategy.unwrap_or(scenario.strategy)
    }
}

/// The buttons that add a filter: their label, the kind they add and what they say of it.
const ADD_BUTTONS: [(&str, &str, &str); 2] = [
    (
        "add a notch",
        KINDS[0],
        "a notch at the resonance above the loop's crossover whose margin is least",
    ),
    (
        "add a low-pass",
        KINDS[1],
        "a low-pass at a tenth of the sampling frequency",
    ),
];

/// The kinds of filter the panel offers, with a new one of each at `frequency_hz`.
const KINDS: [&str; 3] = ["notch", "low-pass", "biquad"];

fn kind(filter: &FilterConfig) -> &'static str {
    match filter {
        FilterConfig::Notch { .. } => KINDS[0],
        FilterConfig::LowPass { .. } => KINDS[1],
        FilterConfig::Biquad { .. } => KINDS[2],
    }
}

/// The main frequency of `filter` \[Hz].
fn frequency_of(filter: &FilterConfig) -> f64 {
    match *filter {
        FilterConfig::Notch { frequency_hz, .. } | FilterConfig::LowPass { frequency_hz, .. } => {
            frequency_hz
        }
        FilterConfig::Biquad { denominator_hz, .. } => denominator_hz,
    }
}

/// A new filter of `kind` at `frequency_hz`.
fn new_filter(kind: &str, frequency_hz: f64) -> FilterConfig {
    match kind {
        "low-pass" => FilterConfig::LowPass {
            frequency_hz,
            damping_ratio: FRAC_1_SQRT_2,
        },
        "biquad" => FilterConfig::Biquad {
            numerator_hz: frequency_hz,
            numerator_damping: 0.1,
            denominator_hz: frequency_hz,
            denominator_damping: 0.5,
        },
        _ => FilterConfig::Notch {
            frequency_hz,
            depth: 0.1,
            width_hz: 0.5 * frequency_hz,
        },
    }
}

/// The numbers of `filter`, editable within the ranges the check allows at sample time `te_s`
/// \[s]; the id of the one changed.
fn numbers_ui(ui: &mut Ui, filter: &mut FilterConfig, te_s: f64) -> Option<Id> {
    let mut changed = None;
    for n in filter_numbers(filter, te_s) {
        let speed = (n.value.abs() * 0.005).max(1e-3);
        let unit = if n.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", n.unit)
        };
        let response = ui
            .add(
                DragValue::new(n.value)
                    .range(n.range.0..=n.range.1)
                    .speed(speed)
                    .max_decimals(3)
                    .prefix(format!("{} ", n.name))
                    .suffix(unit),
            )
            .on_hover_text(n.doc);
        if response.changed() {
            changed = Some(response.id);
        }
    }
    changed
}

/// The filters' own response of `strategy` on `scenario` at `frequencies_hz`, as Bode points
/// `(log10 f, dB)` and `(log10 f, deg)`; empty without filters.
#[must_use]
pub(super) fn filters_response(
    scenario: &Scenario,
    strategy: Strategy,
    frequencies_hz: &[f64],
) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    let te = scenario.simulation.sample_time_s;
    let filters = law_filters(scenario.tuning.filters.of(strategy), te);
    if filters.is_empty() {
        return (Vec::new(), Vec::new());
    }
    frequencies_hz
        .iter()
        .map(|&f| {
            let h = filters.speed.response(f, te) * filters.current.response(f, te);
            let x = f.log10();
            ([x, 20.0 * h.norm().log10()], [x, h.arg().to_degrees()])
        })
        .unzip()
}

/// Draws the panel for `scenario`, the strategies that may be chosen `choices`; the edit, if one
/// was made.
pub(super) fn filters_ui(
    ui: &mut Ui,
    scenario: &Scenario,
    choices: &[Strategy],
    panel: &mut FiltersPanel,
) -> Option<Command> {
    let strategy = panel.strategy(scenario);
    let te = scenario.simulation.sample_time_s;
    let mut draft = scenario.clone();
    ui.horizontal(|ui| {
        ComboBox::from_id_salt("filters-strategy")
            .selected_text(strategy.label())
            .show_ui(ui, |ui| {
                for &s in choices {
                    ui.selectable_value(&mut panel.strategy, Some(s), s.label());
                }
            })
            .response
            .on_hover_text("whose drive filters are edited")
            .accessible_name("filters of");
        let filters = draft.tuning.filters.of(strategy);
        ui.label(format!(
            "{} of {MAX_SECTIONS} sections, in the order the signal passes them",
            filters.len()
        ));
    });
    let mut budget_deg = draft.tuning.filters.phase_budget_deg;
    let filters = draft.tuning.filters.of_mut(strategy);
    let mut group = rows_ui(ui, filters, te);
    let full = filters.len() >= MAX_SECTIONS;
    ui.horizontal(|ui| {
        for (label, k, hover) in ADD_BUTTONS {
            if ui
                .add_enabled(!full, egui::Button::new(label))
                .on_hover_text(hover)
                .clicked()
            {
                let f = notch_frequency_hz(scenario, strategy);
                filters.push(DriveFilter {
                    place: FilterPlace::CurrentSetpoint,
                    filter: new_filter(k, if k == KINDS[1] { 0.1 / te } else { f }),
                });
            }
        }
        ui.separator();
        ui.label("margin at every mode");
        ui.add(
            DragValue::new(&mut panel.target_db)
                .range(1.0..=20.0)
                .speed(0.1)
                .suffix(" dB"),
        );
        if let Some(id) = phase_budget_ui(ui, &mut budget_deg, te) {
            group = Some(id);
        }
        let running = panel.placing.job.is_running();
        let button = ui
            .add_enabled(!running, egui::Button::new("Place notches"))
            .on_hover_text(
                "a notch on the current set-point at each resonance above twice the loop's \
                 crossover that is short of the margin on every plant of the uncertainty set (one \
                 undoable edit)",
            );
        if running {
            ui.spinner();
            ui.label(format!(
                "placing on {} plants",
                scenario.uncertainty.cases()
            ));
        }
        if button.clicked() {
            let (from, target_db) = (scenario.clone(), panel.target_db);
            panel.discarded = None;
            panel.placing.start(ui.ctx(), move |_| Placed {
                result: from
                    .clone()
                    .check()
                    .and_then(|c| place_notches(&c, strategy, target_db))
                    .map_err(|e| e.to_string()),
                from,
                strategy,
            });
        }
    });
    draft.tuning.filters.phase_budget_deg = budget_deg;
    if let Some(error) = &panel.placing.error {
        ui.colored_label(BAD, format!("Place notches: {error}"));
    }
    if let Some(edit) = arrived(panel, scenario) {
        return Some(edit);
    }
    if panel.discarded.as_ref() == Some(scenario) {
        ui.colored_label(
            BAD,
            "the scenario changed while the notches were placed: nothing applied; place them again",
        );
    }
    placement_ui(ui, scenario, panel.placement.as_ref());
    (draft != *scenario).then(|| Command::Edit {
        scenario: Box::new(draft),
        group,
    })
}

/// The phase budget of a placement, `tuning.filters.phase_budget_deg` \[deg], editable within
/// its schema range at sample time `te_s` \[s]; the widget's id when it changed.
fn phase_budget_ui(ui: &mut Ui, budget_deg: &mut f64, te_s: f64) -> Option<Id> {
    let (lowest, highest) = (
        PHASE_BUDGET_DEG.range.min.at(te_s),
        PHASE_BUDGET_DEG.range.max.at(te_s),
    );
    let label = ui.label("phase budget");
    let response = ui
        .add(
            DragValue::new(budget_deg)
                .range(lowest..=highest)
                .speed(0.2)
                .max_decimals(1)
                .suffix("°"),
        )
        .labelled_by(label.id)
        .on_hover_text(format!(
            "{} ({}, {lowest} to {highest}°)",
            PHASE_BUDGET_DEG.doc, PHASE_BUDGET_DEG.path,
        ));
    response.changed().then_some(response.id)
}

/// Where a notch added by hand goes on `scenario` for `strategy` \[Hz]: the resonance above the
/// loop's crossover whose margin is least (the engine's [`worst_mode_margin`]); the plant's
/// highest resonance when there is none or the scenario does not check, 100 Hz without one.
fn notch_frequency_hz(scenario: &Scenario, strategy: Strategy) -> f64 {
    scenario
        .clone()
        .check()
        .ok()
        .and_then(|c| worst_mode_margin(&c, strategy).ok().flatten())
        .map(|m| m.frequency_hz)
        .or_else(|| scenario.plant.free_modes().last().map(|m| m.frequency_hz))
        .unwrap_or(100.0)
}

/// Takes the placement that arrived, if one did: the edit that applies it to `scenario` when it
/// was placed on it (none when it changes nothing); when the scenario changed meanwhile, nothing,
/// and the panel remembers that it discarded it.
fn arrived(panel: &mut FiltersPanel, scenario: &Scenario) -> Option<Command> {
    let placed = panel.placing.result.take()?;
    if placed.from != *scenario {
        panel.discarded = Some(scenario.clone());
        return None;
    }
    let outcome = placement_outcome(scenario, placed.strategy, placed.result);
    let edit = placement_edit(&outcome, scenario, placed.strategy, "");
    panel.placement = Some(outcome);
    edit
}

/// A placement's outcome as a window keeps it: the scenario it writes and what it found (or why
/// it failed).
pub(super) type PlacementOutcome = (Scenario, Result<NotchPlacement, String>);

/// The outcome of `result`, a placement for `strategy` on `scenario`: the scenario with the
/// placed filters (unchanged when it failed).
pub(super) fn placement_outcome(
    scenario: &Scenario,
    strategy: Strategy,
    result: Result<NotchPlacement, String>,
) -> PlacementOutcome {
    let mut written = scenario.clone();
    if let Ok(p) = &result {
        *written.tuning.filters.of_mut(strategy) = p.filters.clone();
    }
    (written, result)
}

/// The edit that applies `outcome` to `scenario` (one undoable step, confirmed as placed
/// `source`, e.g. " from the record"); none when it changes nothing.
#[must_use]
pub(super) fn placement_edit(
    outcome: &PlacementOutcome,
    scenario: &Scenario,
    strategy: Strategy,
    source: &str,
) -> Option<Command> {
    let written = &outcome.0;
    let filters = match written.tuning.filters.of(strategy).len() {
        0 => "no filters".to_owned(),
        1 => "1 filter".to_owned(),
        n => format!("{n} filters"),
    };
    (written != scenario).then(|| Command::Apply {
        scenario: Box::new(written.clone()),
        what: format!("placing notches{source}"),
        done: format!(
            "Placed {filters} for {}{source} (Edit > Undo reverts it).",
            strategy.label()
        ),
    })
}

/// One row per filter: its place, kind and numbers, its gain at its frequency and a button that
/// removes it; the id of the number being dragged, if one changed.
fn rows_ui(ui: &mut Ui, filters: &mut Vec<DriveFilter>, te: f64) -> Option<Id> {
    let mut remove = None;
    let mut group = None;
    if !filters.is_empty() {
        Grid::new("filters-grid").striped(true).show(ui, |ui| {
            for (i, f) in filters.iter_mut().enumerate() {
                ui.push_id(("filter", i), |ui| {
                    ui.label(format!("{}", i + 1));
                    ComboBox::from_id_salt("place")
                        .selected_text(f.place.label())
                        .show_ui(ui, |ui| {
                            for place in FilterPlace::ALL {
                                ui.selectable_value(&mut f.place, place, place.label());
                            }
                        })
                        .response
                        .accessible_name(format!("filter {} place", i + 1));
                    let mut chosen = kind(&f.filter);
                    ComboBox::from_id_salt("kind")
                        .selected_text(chosen)
                        .show_ui(ui, |ui| {
                            for k in KINDS {
                                ui.selectable_value(&mut chosen, k, k);
                            }
                        })
                        .response
                        .accessible_name(format!("filter {} kind", i + 1));
                    if chosen != kind(&f.filter) {
                        f.filter = new_filter(chosen, frequency_of(&f.filter));
                    }
                    ui.horizontal(|ui| {
                        if let Some(id) = numbers_ui(ui, &mut f.filter, te) {
                            group = Some(id);
                        }
                    });
                    let at = f
                        .filter
                        .discretise(te)
                        .response(frequency_of(&f.filter), te);
                    ui.weak(format!(
                        "{:.1} dB at its frequency",
                        20.0 * at.norm().log10()
                    ));
                    if ui.small_button("remove").clicked() {
                        remove = Some(i);
                    }
                });
                ui.end_row();
            }
        });
    }
    if let Some(i) = remove {
        filters.remove(i);
    }
    group
}

/// What the placement `outcome` found, while the scenario is the one it wrote.
pub(super) fn placement_ui(ui: &mut Ui, scenario: &Scenario, outcome: Option<&PlacementOutcome>) {
    let Some((written, result)) = outcome else {
        return;
    };
    if written != scenario {
        return;
    }
    match result {
        Err(e) => {
            ui.colored_label(BAD, format!("Place notches: {e}"));
        }
        Ok(p) => placement_summary_ui(ui, p),
    }
}

/// What a placement found: the phase margin before and after, each mode's margin before and
/// after with its notch, the warnings.
fn placement_summary_ui(ui: &mut Ui, p: &NotchPlacement) {
    let deg = |v: Option<f64>| v.map_or_else(|| "none".to_owned(), |v| format!("{v:.1}°"));
    let on = p.judged_on_text();
    ui.label(
        RichText::new(format!(
            "{}: phase margin {} before, {} after ({:.1}° lost at the crossover, budget {:.1}°), \
             {on}",
            p.strategy.label(),
            deg(p.phase_margin_deg.0),
            deg(p.phase_margin_deg.1),
            p.phase_lost_deg,
            p.phase_budget_deg,
        ))
        .strong(),
    );
    if p.modes.is_empty() {
        ui.label("no resonance above twice the loop's crossover");
    }
    for m in &p.modes {
        let what = p.notch_text(m);
        ui.label(format!(
            "mode {:.2} Hz: margin {:.1} dB before, {:.1} dB after; {what}",
            m.frequency_hz, m.margin_without_db, m.margin_with_db
        ));
    }
    for w in &p.warnings {
        if p.is_concern(w) {
            ui.colored_label(BAD, w);
        } else {
            ui.label(w);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::scenario::presets;

    fn stiff_gantry() -> Scenario {
        let mut s = presets::builtin("gantry_two_modes")
            .expect("the preset")
            .get()
            .clone();
        s.tuning.industrial.kv_a_per_m_per_s = 200.0;
        s
    }

    fn placed_on(from: &Scenario) -> Placed {
        let checked = from.clone().check().expect("checks");
        Placed {
            from: from.clone(),
            strategy: Strategy::Industrial,
            result: place_notches(&checked, Strategy::Industrial, DEFAULT_TARGET_DB)
                .map_err(|e| e.to_string()),
        }
    }

    #[test]
    fn a_placement_is_applied_to_the_scenario_it_was_placed_on_and_to_no_other() {
        let lighter = stiff_gantry();
        let mut heavier = lighter.clone();
        heavier.plant.m2_kg = 24.0;
        let mut panel = FiltersPanel::default();
        assert!(arrived(&mut panel, &lighter).is_none(), "nothing arrived");
        panel.placing.result = Some(placed_on(&lighter));
        assert!(
            arrived(&mut panel, &heavier).is_none(),
            "placed for the lighter load, arriving on the heavier"
        );
        assert_eq!(panel.discarded.as_ref(), Some(&heavier));
        assert!(panel.placement.is_none());
        panel.placing.result = Some(placed_on(&lighter));
        let Some(Command::Apply { scenario, .. }) = arrived(&mut panel, &lighter) else {
            panic!("the placement applies as an edit");
        };
        let notches = scenario.tuning.filters.of(Strategy::Industrial);
        assert_eq!(notches.len(), 1, "{notches:?}");
        assert_eq!(panel.placement.as_ref().map(|p| &p.0), Some(&*scenario));
    }
}
