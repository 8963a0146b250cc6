//! The loop of one strategy against the flexible plant: Bode data, margins, poles, verdict.

use std::f64::consts::TAU;

use nalgebra::Complex;

use super::closed_loop::{ClosedLoop, plant_model};
use super::controller::{LinearController, MinimalController};
use super::disturbance::{LoopResponses, Sensitivities, plant_model_with_forces};
use super::margins::{BodePoint, FrequencyGrid, Margins, bode, loop_margins};
use super::system::{DiscreteSystem, unit_circle_point};
use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::scenario::CheckedScenario;

/// The loop of one strategy against the flexible plant.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopAnalysis {
    /// The strategy analysed.
    pub strategy: Strategy,
    /// The equivalent controller (every state the engine runs).
    pub controller: LinearController,
    /// Its minimal realisation, the controller the loop's poles and responses are of, and the
    /// states it leaves out (each a mode of the realisation the engine runs, not a pole of the
    /// loop).
    pub minimal: MinimalController,
    /// The open loop `L = −K·P` broken at the plant input.
    pub open_loop: Vec<BodePoint>,
    /// The sensitivity `S = 1/(1 + L)`.
    pub sensitivity: Vec<BodePoint>,
    /// `T`, `KS` and the load-force responses on the same grid, with the peaks.
    pub sensitivities: Sensitivities,
    /// The set-point to motor position response of the closed loop, feed-forward included,
    /// `P·Kff/(1 + L)` for a sinusoidal set-point (planner derivatives taken exact).
    pub tracking: Vec<BodePoint>,
    /// Gain and phase margins, sensitivity peak.
    pub margins: Margins,
    /// The closed loop's poles (minimal controller, flexible plant): the eigenvalues of the loop
    /// closed from [`LoopAnalysis::minimal`] and the plant's export.
    pub closed_loop_poles: Vec<Complex<f64>>,
    /// The largest modulus of [`LoopAnalysis::closed_loop_poles`] \[-].
    pub spectral_radius: f64,
    /// Whether every closed-loop pole lies strictly inside the unit circle.
    pub stable: bool,
}

/// Analyses `strategy`'s loop on the scenario's flexible plant on the default
/// [`FrequencyGrid`].
///
/// # Errors
/// A PFC tuning that cannot be designed, naming its field; an eigenvalue computation that does
/// not converge.
pub fn analyse(
    scenario: &CheckedScenario,
    strategy: Strategy,
) -> Result<LoopAnalysis, ScenarioError> {
    analyse_with(scenario, strategy, &FrequencyGrid::default())
}

/// As [`analyse`] on the frequencies of `grid` (plus the plant's resonance and anti-resonance).
///
/// # Errors
/// As [`analyse`], and the grid's own errors ([`FrequencyGrid::frequencies_hz`]).
pub fn analyse_with(
    scenario: &CheckedScenario,
    strategy: Strategy,
    grid: &FrequencyGrid,
) -> Result<LoopAnalysis, ScenarioError> {
    let s = scenario.get();
    let te = s.simulation.sample_time_s;
    let controller = LinearController::new(scenario, strategy)?;
    let realisation = controller.minimal_realisation()?;
    let minimal = &realisation.controller;
    let plant = plant_model(&s.plant, te);
    let closed_loop_poles = ClosedLoop::new(&plant, minimal).poles()?;
    let spectral_radius = closed_loop_poles
        .iter()
        .map(|p| p.norm())
        .fold(0.0, f64::max);
    let figures = s.plant.figures();
    // The grid refined at every resonance and anti-resonance (the two-mass figures, and a
    // chain's modes free and with the motor held).
    let mut marks = vec![
        figures.resonance_rad_per_s / TAU,
        figures.load_mode_rad_per_s / TAU,
    ];
    if !s.plant.chain.is_empty() {
        let modes = s
            .plant
            .free_modes()
            .into_iter()
            .chain(s.plant.clamped_modes(true));
        marks.extend(modes.map(|m| m.frequency_hz));
    }
    let freqs = grid.frequencies_hz(te, &marks)?;
    let feedback = minimal.feedback();
    let nan = Complex::new(f64::NAN, f64::NAN);
    let at = |system: &DiscreteSystem, f: f64| {
        system
            .response_at(unit_circle_point(f, te))
            .and_then(|m| m.get((0, 0)).copied())
            .unwrap_or(nan)
    };
    let open_loop = |f: f64| -(at(&feedback, f) * at(&plant, f));
    let mut l_values = Vec::with_capacity(freqs.len());
    let mut s_values = Vec::with_capacity(freqs.len());
    let mut t_values = Vec::with_capacity(freqs.len());
    for &f in &freqs {
        let l = open_loop(f);
        let ff = minimal.setpoint_feedforward_response(f).unwrap_or(nan);
        let one_plus_l = Complex::new(1.0, 0.0) + l;
        l_values.push(l);
        s_values.push(Complex::new(1.0, 0.0) / one_plus_l);
        t_values.push(at(&plant, f) * ff / one_plus_l);
    }
    let forced_plant = plant_model_with_forces(&s.plant, te);
    Ok(LoopAnalysis {
        strategy,
        sensitivities: Sensitivities::new(
            &freqs,
            &LoopResponses {
                feedback: &feedback,
                plant: &forced_plant,
            },
        ),
        open_loop: bode(&freqs, &l_values),
        sensitivity: bode(&freqs, &s_values),
        tracking: bode(&freqs, &t_values),
        margins: loop_margins(&open_loop, &freqs),
        stable: spectral_radius < 1.0,
        spectral_radius,
        closed_loop_poles,
        controller,
        minimal: realisation,
    })
}
