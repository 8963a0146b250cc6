//! The axis the notch-placement tests identify: a 10 kg motor on a 5.2 MN/m coupling to a 20 kg
//! carriage under the industrial cascade, a 140 Hz resonance the motor sees far above the
//! cascade's crossover. Only the scenario edit; what is identified and placed is each test's.

use egui_kittest::Harness;
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::scenario::Scenario;
use pfc_workbench::gui::{Command, WorkbenchApp};

use super::common::settle;

/// Edits the harness's scenario to the stiff axis (one edit, settled); the scenario edited.
pub(crate) fn stiff_industrial_axis(harness: &mut Harness<'static, WorkbenchApp>) -> Scenario {
    let mut scenario = harness.state().scenario().clone();
    scenario.strategy = Strategy::Industrial;
    scenario.plant.m1_kg = 10.0;
    scenario.plant.m2_kg = 20.0;
    scenario.plant.stiffness_n_per_m = 5.2e6;
    scenario.plant.damping_ratio = 0.02;
    harness.state_mut().queue(Command::Edit {
        scenario: Box::new(scenario.clone()),
        group: None,
    });
    settle(harness);
    scenario
}
