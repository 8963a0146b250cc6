//! Scores of one run, computed from its traces and a small [`Scoring`] configuration: cycle
//! time, overshoot, static error, load vibration and current. Every field carries its unit in
//! its name, as in the JSON output.

use serde::Serialize;

use super::traces::Traces;

/// The scores of one simulation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Metrics {
    /// Duration of the planned move [s].
    pub trajectory_duration_s: f64,
    /// From the start until the motor enters the tolerance band around the target and stays in it
    /// to the end of the run [s]; `None` when it never settles.
    pub cycle_time_s: Option<f64>,
    /// Largest motor excursion beyond the target, in the direction of the move [m] (≥ 0).
    pub motor_overshoot_m: f64,
    /// Whether the motor overshoot meets the specification (the paper's 0.2 mm).
    pub overshoot_within_spec: bool,
    /// Target minus final motor position, in the direction of the move [m]: positive when the
    /// motor stops short.
    pub static_error_m: f64,
    /// Largest |reference − motor position| [m].
    pub max_tracking_error_m: f64,
    /// Largest load excursion beyond the target, in the direction of the move [m] (≥ 0).
    pub load_overshoot_m: f64,
    /// Largest |x2 − x1| after the move has ended [m].
    pub load_residual_vibration_m: f64,
    /// When the load enters the tolerance band for good [s]; `None` when it never settles.
    pub load_settling_time_s: Option<f64>,
    /// Largest |current| [A].
    pub peak_current_a: f64,
    /// Root mean square of the current over the run [A].
    pub rms_current_a: f64,
    /// Time spent with the current clipped at its limit [s].
    pub time_at_current_limit_s: f64,
    /// When the run was stopped because it diverged [s]; `None` for a run that stayed bounded.
    pub diverged_at_s: Option<f64>,
}

/// The metric keys that can be expected (the numeric ones of [`Metrics`]).
pub const METRIC_KEYS: [&str; 11] = [
    "trajectory_duration_s",
    "cycle_time_s",
    "motor_overshoot_m",
    "static_error_m",
    "max_tracking_error_m",
    "load_overshoot_m",
    "load_residual_vibration_m",
    "load_settling_time_s",
    "peak_current_a",
    "rms_current_a",
    "time_at_current_limit_s",
];

/// The value of a metric by key; `None` for an unknown key or a metric without a value
/// (a cycle that never settled).
#[must_use]
pub fn metric(metrics: &Metrics, key: &str) -> Option<f64> {
    serde_json::to_value(metrics).ok()?.get(key)?.as_f64()
}

/// The first time from which `signal` stays within `tolerance` of `target`; `None` if the last
/// sample is outside.
fn settling_time(t: &[f64], signal: &[f64], target: f64, tolerance: f64) -> Option<f64> {
    match signal.iter().rposition(|x| (x - target).abs() > tolerance) {
        None => t.first().copied(),
        Some(last_out) => t.get(last_out + 1).copied(),
    }
}

/// What the scores are measured against: the move's target and direction, the tolerance band,
/// the overshoot specification and the drive's limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scoring {
    /// The move's target [m].
    pub target_m: f64,
    /// The sign of the move (+1 or −1): overshoot and static error are measured along it.
    pub direction: f64,
    /// When the planned move ends [s].
    pub trajectory_duration_s: f64,
    /// Band around the target that ends the cycle [m].
    pub position_tolerance_m: f64,
    /// Largest motor overshoot allowed [m].
    pub overshoot_spec_m: f64,
    /// The drive's current limit [A].
    pub current_limit_a: f64,
    /// Sample time `Te` [s].
    pub sample_time_s: f64,
}

impl Metrics {
    /// Scores `traces` against `scoring`; `diverged_at_s` is when the run was stopped, if it was.
    #[must_use]
    pub fn compute(traces: &Traces, scoring: &Scoring, diverged_at_s: Option<f64>) -> Self {
        let target = scoring.target_m;
        let dir = scoring.direction;
        let tol = scoring.position_tolerance_m;
        let trajectory_duration_s = scoring.trajectory_duration_s;
        let beyond = |x: &[f64]| x.iter().map(|x| dir * (x - target)).fold(0.0_f64, f64::max);
        let motor_overshoot_m = beyond(&traces.motor_pos_m);
        let after_move = traces.t_s.partition_point(|&t| t < trajectory_duration_s);
        let load_residual_vibration_m = traces.load_pos_m[after_move..]
            .iter()
            .zip(&traces.motor_pos_m[after_move..])
            .map(|(x2, x1)| (x2 - x1).abs())
            .fold(0.0, f64::max);
        let max_tracking_error_m = traces
            .ref_pos_m
            .iter()
            .zip(&traces.motor_pos_m)
            .map(|(r, x)| (r - x).abs())
            .fold(0.0, f64::max);
        let limit = scoring.current_limit_a;
        let at_limit = traces
            .current_a
            .iter()
            .filter(|i| i.abs() >= limit * (1.0 - 1e-12))
            .count();
        let n = traces.current_a.len().max(1);
        let sum_sq: f64 = traces.current_a.iter().map(|i| i * i).sum();
        let (cycle_time_s, load_settling_time_s) = if diverged_at_s.is_some() {
            (None, None)
        } else {
            (
                settling_time(&traces.t_s, &traces.motor_pos_m, target, tol),
                settling_time(&traces.t_s, &traces.load_pos_m, target, tol),
            )
        };
        Self {
            trajectory_duration_s,
            cycle_time_s,
            motor_overshoot_m,
            overshoot_within_spec: motor_overshoot_m <= scoring.overshoot_spec_m,
            static_error_m: traces
                .motor_pos_m
                .last()
                .map_or(0.0, |x| dir * (target - x)),
            max_tracking_error_m,
            load_overshoot_m: beyond(&traces.load_pos_m),
            load_residual_vibration_m,
            load_settling_time_s,
            peak_current_a: traces
                .current_a
                .iter()
                .fold(0.0, |m: f64, i| m.max(i.abs())),
            rms_current_a: (sum_sq / n as f64).sqrt(),
            time_at_current_limit_s: at_limit as f64 * scoring.sample_time_s,
            diverged_at_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settling_time_is_first_sample_inside_for_good() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        let x = [0.0, 0.9, 1.2, 0.99, 1.0];
        assert_eq!(
            settling_time(&t, &x, 1.0, 0.05),
            Some(3.0),
            "enters at 3 s and stays"
        );
        assert_eq!(
            settling_time(&t, &[0.0, 0.0, 0.0, 0.0, 0.5], 1.0, 0.05),
            None,
            "never settles"
        );
    }
}
