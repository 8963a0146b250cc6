//! A checked scenario turned into the parts of a run (the discretised plant, the strategy's
//! controller, the planned and sampled move, the scoring) and run: the one path every front end
//! and every study takes to a simulation.

use super::CheckedScenario;
use crate::engine::control::strategy::{Controller, Strategy};
use crate::engine::error::ScenarioError;
use crate::engine::model::plant::Plant;
use crate::engine::model::trajectory::Trajectory;
use crate::engine::run::metrics::Scoring;
use crate::engine::run::sim::{self, DivergenceBounds, SimResult};

/// A run has diverged when the motor or the load is this many strokes from the target…
const DIVERGENCE_STROKES: f64 = 2.0;
/// …or the motor moves faster than this many times the speed limit.
const DIVERGENCE_SPEED_FACTOR: f64 = 10.0;

impl CheckedScenario {
    /// The planned move.
    #[must_use]
    pub fn trajectory(&self) -> Trajectory {
        Trajectory::new(&self.get().trajectory)
    }

    /// How many samples a run of `trajectory` takes: the move and the settling window.
    #[must_use]
    pub fn samples(&self, trajectory: &Trajectory) -> usize {
        let sim = &self.get().simulation;
        ((trajectory.duration_s() + sim.settling_window_s) / sim.sample_time_s).ceil() as usize + 1
    }

    /// What the runs of `trajectory` are scored against.
    #[must_use]
    pub fn scoring(&self, trajectory: &Trajectory) -> Scoring {
        let s = self.get();
        Scoring {
            target_m: trajectory.target_m(),
            direction: s.trajectory.stroke_m.signum(),
            trajectory_duration_s: trajectory.duration_s(),
            position_tolerance_m: s.simulation.position_tolerance_m,
            overshoot_spec_m: s.simulation.overshoot_spec_m,
            current_limit_a: s.plant.current_limit_a,
            sample_time_s: s.simulation.sample_time_s,
        }
    }

    /// The controller of `strategy`, at rest at the move's start.
    ///
    /// # Errors
    /// A PFC tuning that cannot be designed, naming its field.
    pub fn controller(&self, strategy: Strategy) -> Result<Controller, ScenarioError> {
        let s = self.get();
        Controller::new(
            strategy,
            &s.tuning,
            &s.model,
            &s.plant,
            s.simulation.sample_time_s,
            s.trajectory.start_m,
        )
    }
}

/// Runs several strategies on the same scenario, as the workbench does on every change; one
/// result per strategy, in the order given.
#[must_use]
pub fn simulate_all(
    scenario: &CheckedScenario,
    strategies: &[Strategy],
) -> Vec<Result<SimResult, ScenarioError>> {
    strategies
        .iter()
        .map(|&s| simulate_strategy(scenario, s))
        .collect()
}

/// Runs the scenario's selected strategy.
///
/// # Errors
/// A PFC tuning that cannot be designed, naming its field.
pub fn simulate(scenario: &CheckedScenario) -> Result<SimResult, ScenarioError> {
    simulate_strategy(scenario, scenario.get().strategy)
}

/// Runs `strategy` on the scenario (its own tuning from the scenario).
///
/// # Errors
/// A PFC tuning that cannot be designed, naming its field.
pub fn simulate_strategy(
    checked: &CheckedScenario,
    strategy: Strategy,
) -> Result<SimResult, ScenarioError> {
    let s = checked.get();
    let te = s.simulation.sample_time_s;
    let trajectory = checked.trajectory();
    let plant = Plant::new(&s.plant, te);
    let controller = checked.controller(strategy)?;
    let samples = checked.samples(&trajectory);
    let reference = trajectory.sampled(te, samples + controller.horizon() + 1);
    let bounds = DivergenceBounds {
        distance_m: DIVERGENCE_STROKES * s.trajectory.stroke_m.abs() + 0.01,
        speed_m_per_s: DIVERGENCE_SPEED_FACTOR * s.trajectory.max_velocity_m_per_s + 1.0,
    };
    Ok(sim::run(
        &plant,
        &controller,
        &reference,
        samples,
        trajectory.start_m(),
        &checked.scoring(&trajectory),
        bounds,
    ))
}
