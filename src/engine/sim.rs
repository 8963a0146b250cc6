//! One simulation: scenario in, traces and metrics out, deterministic.
//!
//! Each sample `n`: the encoder reads the motor, a speed is derived from the last two readings,
//! the controller computes the current, the drive clips it, and the plant is integrated exactly
//! over `Te` with that current held. A run that leaves any sane bound is stopped and reported as
//! diverged, with its time; no NaN reaches a trace.

use super::control::strategy::{Controller, Designs, Inputs, Strategy};
use super::error::ScenarioError;
use super::metrics::Metrics;
use super::plant::{Plant, V1, V2, X1, X2};
use super::scenario::CheckedScenario;
use super::trajectory::Trajectory;

/// The sampled signals of one run, one entry per sample `n·Te`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Traces {
    /// Time [s].
    pub t_s: Vec<f64>,
    /// Reference position [m].
    pub ref_pos_m: Vec<f64>,
    /// Reference speed [m/s].
    pub ref_vel_m_s: Vec<f64>,
    /// Motor position `x1` [m] (true, not quantised).
    pub motor_pos_m: Vec<f64>,
    /// Motor speed `v1` [m/s].
    pub motor_vel_m_s: Vec<f64>,
    /// Load position `x2` [m].
    pub load_pos_m: Vec<f64>,
    /// Load speed `v2` [m/s].
    pub load_vel_m_s: Vec<f64>,
    /// Current applied from this sample to the next (after the drive's limit) [A].
    pub current_a: Vec<f64>,
}

impl Traces {
    fn with_capacity(n: usize) -> Self {
        Self {
            t_s: Vec::with_capacity(n),
            ref_pos_m: Vec::with_capacity(n),
            ref_vel_m_s: Vec::with_capacity(n),
            motor_pos_m: Vec::with_capacity(n),
            motor_vel_m_s: Vec::with_capacity(n),
            load_pos_m: Vec::with_capacity(n),
            load_vel_m_s: Vec::with_capacity(n),
            current_a: Vec::with_capacity(n),
        }
    }

    /// Number of samples.
    #[must_use]
    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    /// Whether there are no samples.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }

    /// The traces as CSV with a header naming each column and its unit.
    #[must_use]
    pub fn to_csv(&self) -> String {
        let mut out = String::with_capacity(self.len() * 100);
        out.push_str("t_s,ref_pos_m,ref_vel_m_s,motor_pos_m,motor_vel_m_s,load_pos_m,load_vel_m_s,current_a\n");
        for n in 0..self.len() {
            let row = [
                self.t_s[n],
                self.ref_pos_m[n],
                self.ref_vel_m_s[n],
                self.motor_pos_m[n],
                self.motor_vel_m_s[n],
                self.load_pos_m[n],
                self.load_vel_m_s[n],
                self.current_a[n],
            ];
            let line: Vec<String> = row.iter().map(|v| format!("{v:.9e}")).collect();
            out.push_str(&line.join(","));
            out.push('\n');
        }
        out
    }
}

/// The outcome of one run.
#[derive(Clone, Debug)]
pub struct SimResult {
    /// The strategy that ran.
    pub strategy: Strategy,
    /// The signals.
    pub traces: Traces,
    /// The scores.
    pub metrics: Metrics,
    /// The PFC designs the strategy used (gains for display).
    pub designs: Designs,
    /// The planned move's target [m].
    pub target_m: f64,
}

/// A run has diverged when the motor or the load is this many strokes from the target…
const DIVERGENCE_STROKES: f64 = 2.0;
/// …or the motor moves faster than this many times the speed limit.
const DIVERGENCE_SPEED_FACTOR: f64 = 10.0;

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
    let trajectory = Trajectory::new(&s.trajectory);
    let plant = Plant::new(&s.plant, te);
    let mut controller = Controller::new(
        strategy,
        &s.tuning,
        &s.model,
        &s.plant,
        te,
        trajectory.start_m(),
    )?;
    let samples =
        ((trajectory.duration_s() + s.simulation.settling_window_s) / te).ceil() as usize + 1;
    let reference = trajectory.sampled(te, samples + controller.horizon() + 1);
    let mut traces = Traces::with_capacity(samples);
    let mut state = plant.rest_state(trajectory.start_m());
    let target = trajectory.target_m();
    let bound = DIVERGENCE_STROKES * s.trajectory.stroke_m.abs() + 0.01;
    let speed_bound = DIVERGENCE_SPEED_FACTOR * s.trajectory.max_velocity_m_per_s + 1.0;
    let mut previous = plant.measure(&state);
    let mut diverged_at_s = None;
    for n in 0..samples {
        let t = n as f64 * te;
        let x = state.x;
        let bounded = (x[X1] - target).abs() < bound
            && (x[X2] - target).abs() < bound
            && x[V1].abs() < speed_bound;
        if !(x.iter().all(|v| v.is_finite()) && bounded) {
            diverged_at_s = Some(t);
            break;
        }
        let measured = plant.measure(&state);
        let velocity = if n == 0 {
            0.0
        } else {
            (measured - previous) / te
        };
        previous = measured;
        let current = controller.step(&Inputs {
            reference: &reference,
            n,
            position_m: measured,
            velocity_m_per_s: velocity,
        });
        traces.t_s.push(t);
        traces.ref_pos_m.push(reference.position_m[n]);
        traces.ref_vel_m_s.push(reference.velocity_m_per_s[n]);
        traces.motor_pos_m.push(x[X1]);
        traces.motor_vel_m_s.push(x[V1]);
        traces.load_pos_m.push(x[X2]);
        traces.load_vel_m_s.push(x[V2]);
        traces.current_a.push(current);
        plant.step(&mut state, current);
    }
    let metrics = Metrics::compute(s, &traces, trajectory.duration_s(), diverged_at_s);
    Ok(SimResult {
        strategy,
        traces,
        metrics,
        designs: controller.designs(),
        target_m: target,
    })
}
