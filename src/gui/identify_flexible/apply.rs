//! What the flexible window writes: "Apply to plant" (the fitted model into the plant, and as
//! ticked the controllers' model and the cancelling jerk time, as one undoable edit), gated by
//! the engine's [`FlexibleFit::apply_concerns`] behind "apply anyway" and saying on hover what it
//! writes and removes; and "Place notches from this record". It builds the edit from the engine's
//! [`FlexibleFit::applied_to`]; it decides nothing about the model.

use egui::{RichText, Ui};

use super::super::command::Command;
use super::super::filters::{placement_edit, placement_outcome, placement_ui};
use super::super::widgets::{BAD, GOOD, WARNING};
use super::window::FlexibleWindow;
use crate::engine::identification::{FlexibleFit, figure_text};
use crate::engine::linear::{DEFAULT_TARGET_DB, place_notches_on};
use crate::engine::model::plant::PlantConfig;
use crate::engine::scenario::Scenario;

/// What an Apply of `fit` writes into `plant` and what it removes, a sentence for its hover:
/// the masses, the springs and their damping ratios of `applied` (the plant with the fit
/// applied), and `fv` written or kept.
pub(super) fn plant_edit_text(
    fit: &FlexibleFit,
    plant: &PlantConfig,
    applied: &PlantConfig,
) -> String {
    let kg = |m: f64| format!("{} kg", figure_text(m, 3));
    let mut masses = vec![
        format!("m1 {}", kg(applied.m1_kg)),
        format!("m2 {}", kg(applied.m2_kg)),
    ];
    // The springs named as the fitted table names them: k of the two-mass model, k1, k2, … of
    // a chain.
    let numbered = !applied.chain.is_empty();
    let name = |j: usize| {
        if numbered {
            format!("{}", j + 1)
        } else {
            String::new()
        }
    };
    let mut springs = vec![format!(
        "k{} {} N/m with ζ{} {:.4}",
        name(0),
        figure_text(applied.stiffness_n_per_m, 0),
        name(0),
        applied.damping_ratio
    )];
    for (j, c) in applied.chain.iter().enumerate() {
        masses.push(format!("m{} {}", j + 3, kg(c.mass_kg)));
        springs.push(format!(
            "k{} {} N/m with ζ{} {:.4}",
            name(j + 1),
            figure_text(c.stiffness_n_per_m, 0),
            name(j + 1),
            c.damping_ratio
        ));
    }
    let fv = fit.trusted_viscous_friction().map_or_else(
        || {
            format!(
                "fv kept at {} N·s/m: not determined by the fit",
                figure_text(plant.viscous_friction_n_s_per_m, 3)
            )
        },
        |fv| format!("fv {} N·s/m", figure_text(fv, 3)),
    );
    let removed = if plant.masses() > applied.masses() {
        let names: Vec<String> = (applied.masses() + 1..=plant.masses())
            .map(|j| format!("m{j}"))
            .collect();
        format!(
            "; removes {} and their springs from the plant",
            names.join(", ")
        )
    } else {
        String::new()
    };
    format!(
        "writes the fitted model into the simulated plant: {}; {}; {fv}{removed} (one undoable \
         edit; the extra load, when on, comes off m2)",
        masses.join(", "),
        springs.join(", ")
    )
}

impl FlexibleWindow {
    /// The scenario with the fit applied as the window's options say: the plant
    /// ([`FlexibleFit::applied_to`]), the controllers' model (the moving mass, and `fv` where
    /// the fit determines it, else the model's kept) and the cancelling jerk time.
    #[must_use]
    pub fn applied(&self, scenario: &Scenario) -> Option<Scenario> {
        let fit = self.fit()?;
        let mut candidate = scenario.clone();
        candidate.plant = fit.applied_to(&scenario.plant);
        if self.apply_model {
            candidate.model.mass_kg = fit.moving_mass_kg();
            if let Some(fv) = fit.trusted_viscous_friction() {
                candidate.model.viscous_friction_n_s_per_m = fv;
            }
        }
        if self.apply_jerk_time {
            candidate.trajectory.jerk_time_s = fit.cancelling_jerk_time_s();
        }
        Some(candidate)
    }

    pub(super) fn apply_ui(&mut self, ui: &mut Ui, scenario: &Scenario) -> Option<Command> {
        let fit = self.fit()?;
        let model_hover = format!(
            "m = {} kg, the moving mass of the fitted model, and {}, into the rigid model the \
             PFC controllers use",
            figure_text(fit.moving_mass_kg(), 3),
            fit.trusted_viscous_friction().map_or_else(
                || format!(
                    "fv kept at the model's {} N·s/m (the fit does not determine it)",
                    figure_text(scenario.model.viscous_friction_n_s_per_m, 3)
                ),
                |fv| format!("fv {} N·s/m", figure_text(fv, 3))
            )
        );
        let concerns = fit.apply_concerns(&scenario.plant);
        let candidate = self.applied(scenario)?;
        let fit = self.fit()?;
        let hover = plant_edit_text(fit, &scenario.plant, &candidate.plant);
        if !concerns.is_empty() {
            ui.label(RichText::new("Before applying, know that:").color(WARNING));
            for concern in &concerns {
                ui.label(RichText::new(format!("• {concern}.")).color(WARNING));
            }
        }
        let refusal = candidate.clone().check().err();
        if let Some(e) = &refusal {
            ui.label(RichText::new(format!("Cannot apply: {e}")).color(BAD));
        }
        let mut apply = None;
        ui.horizontal_wrapped(|ui| {
            if !concerns.is_empty() {
                ui.checkbox(&mut self.apply_anyway, "apply anyway")
                    .on_hover_text("let Apply to plant write the fit despite the points above");
            }
            let confirmed = concerns.is_empty() || self.apply_anyway;
            let disabled_hover = if confirmed {
                hover.clone()
            } else {
                format!("tick \"apply anyway\" first; Apply {hover}")
            };
            apply = Some(
                ui.add_enabled(
                    refusal.is_none() && confirmed && candidate != *scenario,
                    egui::Button::new("Apply to plant"),
                )
                .on_hover_text(hover)
                .on_disabled_hover_text(disabled_hover),
            );
            ui.checkbox(&mut self.apply_model, "also the controllers' model")
                .on_hover_text(model_hover);
            ui.checkbox(&mut self.apply_jerk_time, "also the cancelling jerk time")
                .on_hover_text("Tj = 1/f of the (first) anti-resonance, the load's mode");
        });
        if self.applied_plant.as_ref() == Some(&scenario.plant) && candidate == *scenario {
            ui.label(
                RichText::new(
                    "Applied: the plant holds this fit (Edit > Undo reverts it); the experiment \
                     is not simulated again on the plant it wrote.",
                )
                .color(GOOD),
            );
        }
        if !apply.is_some_and(|a| a.clicked()) {
            return None;
        }
        self.applied_plant = Some(candidate.plant.clone());
        let also = match (self.apply_model, self.apply_jerk_time) {
            (true, true) => ", the controllers' model and the cancelling jerk time",
            (true, false) => " and the controllers' model",
            (false, true) => " and the cancelling jerk time",
            (false, false) => "",
        };
        Some(Command::Apply {
            scenario: Box::new(candidate),
            what: "applying the identified flexible model".to_owned(),
            done: format!(
                "Applied the identified flexible model to the plant{also} (Edit > Undo reverts \
                 it)."
            ),
        })
    }

    /// "Place notches from this record": the engine's placement for the tuned strategy, judged
    /// on the record's measured motor response instead of the model (one undoable edit of its
    /// filters), and what it found while the scenario is the one it wrote.
    pub(super) fn notches_ui(&mut self, ui: &mut Ui, scenario: &Scenario) -> Option<Command> {
        let te = scenario.simulation.sample_time_s;
        let axis = self
            .fit()
            .and_then(|fit| fit.measured_axis(&scenario.plant, te));
        let strategy = scenario.strategy;
        let place = ui
            .add_enabled(
                axis.is_some(),
                egui::Button::new("Place notches from this record"),
            )
            .on_hover_text(format!(
                "{}: a notch on the current set-point at each measured resonance above twice the \
                 loop's crossover that is short of {DEFAULT_TARGET_DB} dB of margin on the \
                 record's own response (one undoable edit; edit them in the Stability tab)",
                strategy.label()
            ));
        let placed = match (place.clicked(), axis) {
            (true, Some(axis)) => {
                let result = scenario
                    .clone()
                    .check()
                    .and_then(|c| place_notches_on(&c, strategy, DEFAULT_TARGET_DB, &[axis]))
                    .map_err(|e| e.to_string());
                Some(placement_outcome(scenario, strategy, result))
            }
            _ => None,
        };
        let command = placed.and_then(|outcome| {
            let edit = placement_edit(&outcome, scenario, strategy, " from the record");
            self.placed = Some(outcome);
            edit
        });
        placement_ui(ui, scenario, self.placed.as_ref());
        command
    }
}
