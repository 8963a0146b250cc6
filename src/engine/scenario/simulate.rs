//! A checked scenario turned into the parts of a run (the discretised plant, the strategy's
//! controller, the planned and sampled move, the scoring) and run: the one path every front end
//! and every study takes to a simulation.

use super::CheckedScenario;
use crate::engine::control::law::ReferenceSignal;
use crate::engine::control::strategy::{Controller, Designs, Strategy};
use crate::engine::error::ScenarioError;
use crate::engine::model::disturbance::Disturbance;
use crate::engine::model::plant::Plant;
use crate::engine::model::trajectory::{OnDemand, Series, Trajectory};
use crate::engine::run::{
    Disturbed, DivergenceBounds, ExternalLaw, Metrics, RunSetup, Scoring, SimResult, run_streamed,
    run_traced,
};

/// Most samples of a run whose traces are kept (about 100 bytes each with the sampled move:
/// some 50 MB): every entry point that shows or stores traces refuses longer runs.
pub const MAX_TRACED_SAMPLES: usize = 500_000;
/// Most samples of a run scored without traces ([`score_strategy`]): 5000 s of simulated time at
/// the paper's 0.5 ms, about 2 s of computing. Every scenario is checked against it, so no entry
/// point starts a run longer than that.
pub const MAX_STREAMED_SAMPLES: usize = 10_000_000;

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

    /// How many samples a run of `trajectory` takes: the move and the settling window, or the
    /// disturbance's last change and the settling window when that is later.
    #[must_use]
    pub fn samples(&self, trajectory: &Trajectory) -> usize {
        let sim = &self.get().simulation;
        let last = self
            .disturbance(trajectory)
            .map_or(0.0, |d| d.last_change_s())
            .max(trajectory.duration_s());
        ((last + sim.settling_window_s) / sim.sample_time_s).ceil() as usize + 1
    }

    /// The scenario's disturbances on the time axis of a run of `trajectory`, if any.
    #[must_use]
    pub fn disturbance(&self, trajectory: &Trajectory) -> Option<Disturbance> {
        let s = self.get();
        Disturbance::new(
            &s.disturbance,
            trajectory.duration_s(),
            s.simulation.sample_time_s,
        )
    }

    /// The axis the undisturbed run of `disturbance` uses: the scenario's, or without its dry
    /// friction for the friction case.
    #[must_use]
    fn reference_plant(&self, disturbance: &Disturbance) -> Plant {
        let s = self.get();
        let mut config = s.plant.clone();
        if disturbance.without_friction_as_reference() {
            config.dry_friction_n = 0.0;
        }
        Plant::new(&config, s.simulation.sample_time_s)
    }

    /// The samples of a run of `trajectory`, if at most `limit`.
    ///
    /// # Errors
    /// [`ScenarioError::RunTooLong`], naming the fields that set the run's length.
    pub fn run_length(
        &self,
        trajectory: &Trajectory,
        limit: usize,
    ) -> Result<usize, ScenarioError> {
        let samples = self.samples(trajectory);
        if samples <= limit {
            return Ok(samples);
        }
        let s = self.get();
        Err(ScenarioError::RunTooLong {
            samples,
            limit,
            move_s: trajectory.duration_s(),
            disturbance_delay_s: self
                .disturbance(trajectory)
                .map(|d| d.last_change_s() - trajectory.duration_s())
                .filter(|&delay| delay > 0.0),
            stroke_m: s.trajectory.stroke_m,
            max_velocity_m_per_s: s.trajectory.max_velocity_m_per_s,
            settling_window_s: s.simulation.settling_window_s,
            sample_time_s: s.simulation.sample_time_s,
        })
    }

    /// The samples of a run of the scenario's own move, if a study can run it: every study
    /// (auto-tune, map, comparison, envelope, jerk and shaper designers) runs its cases as
    /// [`simulate_strategy`] does, with their traces, so none can run a move longer than
    /// [`MAX_TRACED_SAMPLES`]. A front end calls this before a study starts, so that a move too
    /// long is refused up front with the message `simulate` gives, not scored as if it never came
    /// into position.
    ///
    /// # Errors
    /// [`ScenarioError::RunTooLong`] with the limit [`MAX_TRACED_SAMPLES`], naming the fields that
    /// set the run's length.
    pub fn study_run_length(&self) -> Result<usize, ScenarioError> {
        self.run_length(&self.trajectory(), MAX_TRACED_SAMPLES)
    }

    /// The parts of a run of `controller` on `plant` over `samples` samples of `trajectory`.
    #[must_use]
    pub(crate) fn setup<'a>(
        &self,
        plant: &'a Plant,
        controller: &'a Controller,
        trajectory: &Trajectory,
        samples: usize,
    ) -> RunSetup<'a> {
        let t = &self.get().trajectory;
        RunSetup {
            plant,
            controller,
            samples,
            start_m: trajectory.start_m(),
            scoring: self.scoring(trajectory),
            bounds: DivergenceBounds {
                distance_m: DIVERGENCE_STROKES * t.stroke_m.abs() + 0.01,
                speed_m_per_s: DIVERGENCE_SPEED_FACTOR * t.max_velocity_m_per_s + 1.0,
            },
            feedforward: None,
            disturbed: None,
        }
    }

    /// What the runs of `trajectory` are scored against.
    #[must_use]
    fn scoring(&self, trajectory: &Trajectory) -> Scoring {
        let s = self.get();
        Scoring {
            target_m: trajectory.target_m(),
            direction: s.trajectory.stroke_m.signum(),
            trajectory_duration_s: trajectory.duration_s(),
            motor_window_m: s.spec.motor_window_m,
            load_window_m: s.spec.load_window_m,
            dwell_s: s.spec.dwell_s,
            overshoot_limit_m: s.spec.overshoot_limit_m,
            current_limit_a: s.plant.current_limit_a,
            sample_time_s: s.simulation.sample_time_s,
            load_mode_period_s: s.plant.figures().cancelling_jerk_time_s,
            further_mode_periods_s: s.plant.further_mode_periods_s(),
            disturbance_from_s: self.disturbance(trajectory).map(|d| d.scored_from_s()),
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

/// Runs `strategy` on the scenario (its own tuning from the scenario), keeping its traces.
///
/// # Errors
/// A PFC tuning that cannot be designed, naming its field; a run longer than
/// [`MAX_TRACED_SAMPLES`], naming the fields that set its length.
pub fn simulate_strategy(
    checked: &CheckedScenario,
    strategy: Strategy,
) -> Result<SimResult, ScenarioError> {
    traced(checked, strategy, None)
}

/// [`simulate_strategy`] with `law` computing the currents in place of the strategy's own law
/// (`run_traced`): the same plant, set-points, disturbances and scoring, so a law
/// outside the engine that computes the same currents gets the same traces and metrics.
///
/// # Errors
/// As [`simulate_strategy`].
pub fn simulate_strategy_external(
    checked: &CheckedScenario,
    strategy: Strategy,
    law: &mut dyn ExternalLaw,
) -> Result<SimResult, ScenarioError> {
    traced(checked, strategy, Some(law))
}

/// A run of `strategy` with its traces, stepping `external` instead of its law if given.
fn traced(
    checked: &CheckedScenario,
    strategy: Strategy,
    external: Option<&mut dyn ExternalLaw>,
) -> Result<SimResult, ScenarioError> {
    let trajectory = checked.trajectory();
    let samples = checked.run_length(&trajectory, MAX_TRACED_SAMPLES)?;
    let te = checked.get().simulation.sample_time_s;
    let plant = Plant::new(&checked.get().plant, te);
    let controller = checked.controller(strategy)?;
    let reads = |signal| controller.law.references.contains(&signal);
    let series = Series {
        acceleration: reads(ReferenceSignal::Acceleration),
        jerk: reads(ReferenceSignal::Jerk),
    };
    let reference = trajectory.sampled_series(te, samples + controller.horizon() + 1, series);
    let feedforward = controller.law.feedforward(&reference, samples);
    let disturbance = checked.disturbance(&trajectory);
    let reference_plant = disturbance.as_ref().map(|d| checked.reference_plant(d));
    let setup = RunSetup {
        feedforward: Some(&feedforward),
        disturbed: disturbed(disturbance.as_ref(), reference_plant.as_ref()),
        ..checked.setup(&plant, &controller, &trajectory, samples)
    };
    let (traces, metrics) = run_traced(&setup, reference, external);
    Ok(SimResult {
        strategy,
        traces,
        metrics,
        designs: controller.designs,
        target_m: trajectory.target_m(),
    })
}

/// A run scored without keeping its traces or its sampled move, for long runs whose metrics
/// alone are wanted: memory does not grow with the run's length.
#[derive(Clone, Debug)]
pub struct Scored {
    /// The strategy that ran.
    pub strategy: Strategy,
    /// The scores (the same as [`simulate_strategy`]'s).
    pub metrics: Metrics,
    /// The PFC designs the strategy used.
    pub designs: Designs,
    /// How many samples ran.
    pub samples: usize,
}

/// Scores `strategy` on the scenario without keeping traces, up to [`MAX_STREAMED_SAMPLES`].
///
/// # Errors
/// As [`simulate_strategy`], with the larger limit.
pub fn score_strategy(
    checked: &CheckedScenario,
    strategy: Strategy,
) -> Result<Scored, ScenarioError> {
    let trajectory = checked.trajectory();
    let samples = checked.run_length(&trajectory, MAX_STREAMED_SAMPLES)?;
    let te = checked.get().simulation.sample_time_s;
    let plant = Plant::new(&checked.get().plant, te);
    let controller = checked.controller(strategy)?;
    let setpoints = OnDemand {
        trajectory: &trajectory,
        te_s: te,
    };
    let disturbance = checked.disturbance(&trajectory);
    let reference_plant = disturbance.as_ref().map(|d| checked.reference_plant(d));
    let setup = RunSetup {
        disturbed: disturbed(disturbance.as_ref(), reference_plant.as_ref()),
        ..checked.setup(&plant, &controller, &trajectory, samples)
    };
    let metrics = run_streamed(&setup, &setpoints);
    Ok(Scored {
        strategy,
        metrics,
        designs: controller.designs,
        samples,
    })
}

/// The disturbed part of a run's setup from its disturbance and undisturbed axis.
fn disturbed<'a>(
    disturbance: Option<&'a Disturbance>,
    reference_plant: Option<&'a Plant>,
) -> Option<Disturbed<'a>> {
    disturbance
        .zip(reference_plant)
        .map(|(disturbance, reference_plant)| Disturbed {
            disturbance,
            reference_plant,
        })
}

#[cfg(test)]
mod tests {
    use crate::engine::control::law::{Expr, LawBuilder};
    use crate::engine::control::strategy::{Controller, Designs, Strategy};
    use crate::engine::model::plant::Plant;
    use crate::engine::run::run_streamed;
    use crate::engine::scenario::presets::default_scenario;

    /// A controller whose own states overflow while the drive's clip still holds the axis is
    /// reported as diverged, with finite traces up to then.
    #[test]
    fn a_controller_whose_states_overflow_is_reported_as_diverged() {
        let checked = default_scenario().check().expect("checks");
        let te = checked.get().simulation.sample_time_s;
        let mut law = LawBuilder::new(te);
        let x = law.add_state("x", 1.0);
        law.set_next(x, Expr::state(x) * 2.0);
        // u = x − y: both double to infinity, and ∞ − ∞ is not a number.
        let y = law.add_state("y", 1.0);
        law.set_next(y, Expr::state(y) * 2.0);
        let u = Expr::state(x) - Expr::state(y);
        let controller = Controller {
            strategy: Strategy::Industrial,
            law: law.finish(u, 30.0).expect("a small law"),
            designs: Designs::default(),
        };
        let trajectory = checked.trajectory();
        let plant = Plant::new(&checked.get().plant, te);
        let samples = checked.samples(&trajectory);
        let reference = trajectory.sampled(te, samples + 1);
        let metrics = run_streamed(
            &checked.setup(&plant, &controller, &trajectory, samples),
            &reference,
        );
        let diverged = metrics.diverged_at_s.expect("reported as diverged");
        assert!(
            (0.4..0.6).contains(&diverged),
            "after about 1024 doublings at {te} s: {diverged} s"
        );
        assert!(metrics.peak_current_a.is_finite(), "finite scores");
    }

    /// A study refuses a move whose run is longer than the traced limit with the very error a
    /// traced run gives (the message `simulate --csv` prints), and passes a move within it with
    /// its samples: (move + settling window) / sample time, rounded up, plus the first sample.
    #[test]
    fn a_study_refuses_a_move_beyond_the_traced_limit_with_the_traced_runs_error() {
        use crate::engine::error::ScenarioError;
        use crate::engine::scenario::simulate::{MAX_TRACED_SAMPLES, simulate_strategy};

        let checked = default_scenario().check().expect("checks");
        let s = checked.get();
        let expected = ((checked.trajectory().duration_s() + s.simulation.settling_window_s)
            / s.simulation.sample_time_s)
            .ceil() as usize
            + 1;
        assert_eq!(
            checked.study_run_length(),
            Ok(expected),
            "the preset's move"
        );
        // 1.3 m at 5 mm/s: a 260 s move and 1 s of settling, 522 317 samples at 0.5 ms.
        let mut long = default_scenario();
        long.trajectory.stroke_m = 1.3;
        long.trajectory.max_velocity_m_per_s = 0.005;
        let checked = long.check().expect("within the streamed limit");
        let refused = checked
            .study_run_length()
            .expect_err("beyond the traced limit");
        assert!(
            matches!(refused, ScenarioError::RunTooLong { samples, limit, .. }
                if limit == MAX_TRACED_SAMPLES && samples > 520_000 && samples < 525_000),
            "{refused}"
        );
        let traced = simulate_strategy(&checked, Strategy::CascadedPfc).expect_err("too long");
        assert_eq!(refused, traced, "the same error as the traced run");
    }
}
