//! The load's response when the motor follows the profile exactly (the premise of eq. 3).
//!
//! With `x1` imposed, the load error `e = x2 − x1` obeys `ë + (c/m2)·ė + (k/m2)·e = −ẍ1`. Over each
//! piece of constant jerk the state `[e, ė, ẍ1]` is propagated exactly (matrix exponential), so
//! the residual vibration of a profile is a closed-form property of the profile and the load
//! mode, free of any controller. This is the reference against which the jerk time is chosen.
//! With a chain behind the load each mass `j` has its own deflection `e_j = x_j − x1`, and
//! `M·ë + C·ė + K·e = −M·1·ẍ1` with the motor held ([`crate::engine::model::plant::PlantConfig::
//! clamped_modes`]); the load error is the end effector's.

use std::f64::consts::TAU;

use nalgebra::{DMatrix, DVector};

use super::discrete::zero_order_hold;
use super::plant::{Mode, PlantConfig, clamped_matrix};
use super::trajectory::Trajectory;

/// Largest |x2 − x1| after the move ends, with the motor following `trajectory` exactly, over
/// `window_s` after the end sampled every `step_s` \[m].
#[must_use]
pub fn residual_vibration_m(
    plant: &PlantConfig,
    trajectory: &Trajectory,
    window_s: f64,
    step_s: f64,
) -> f64 {
    let (mut z, free) = end_state(plant, trajectory, step_s);
    let mut largest = z[0].abs();
    let steps = (window_s / step_s).ceil() as usize;
    for _ in 0..steps {
        z = &free * &z;
        largest = largest.max(z[0].abs());
    }
    largest
}

/// The load ringing with the motor following `trajectory` exactly, read as the scorecard reads
/// it ([`crate::engine::run::Metrics::load_ringing_m`]): the largest |x2 − x1| from half
/// a load-mode period after the move's end over `window_s`, sampled every `step_s` \[m]. The motor
/// is at rest then, so the deflection is the free oscillation alone, with no stretch to remove.
#[must_use]
pub fn ringing_m(plant: &PlantConfig, trajectory: &Trajectory, window_s: f64, step_s: f64) -> f64 {
    let (mut z, free) = end_state(plant, trajectory, step_s);
    let skip = (0.5 * plant.figures().cancelling_jerk_time_s / step_s).round() as usize;
    let steps = (window_s / step_s).ceil() as usize;
    let mut largest: f64 = 0.0;
    for n in 1..=steps.max(skip) {
        z = &free * &z;
        if n >= skip {
            largest = largest.max(z[0].abs());
        }
    }
    largest
}

/// The amplitude of the load's free oscillation after the move, with the motor following
/// `trajectory` exactly: `√(e² + ((ė + σ·e)/ωd)²)` from the deflection `e = x2 − x1` and its
/// rate at the move's end, with `σ = c/(2·m2)` and `ωd = √(k/m2 − σ²)` of the load as carried:
/// the envelope the oscillation decays from, its phase left out. For an underdamped mode \[m].
/// With a chain, whose modes beat, the end effector's largest deflection over two periods of its
/// lowest mode after the move.
#[must_use]
pub fn residual_amplitude_m(plant: &PlantConfig, trajectory: &Trajectory) -> f64 {
    if !plant.chain.is_empty() {
        // Several modes beat: the largest deflection over two periods of the lowest.
        let period_s = plant.figures().cancelling_jerk_time_s;
        return residual_vibration_m(plant, trajectory, 2.0 * period_s, period_s / 200.0);
    }
    let (z, _) = end_state(plant, trajectory, 1e-3);
    let m2 = plant.load_mass_kg();
    let sigma = plant.damping_n_s_per_m() / (2.0 * m2);
    let wd = (plant.stiffness_n_per_m / m2 - sigma * sigma).sqrt();
    z[0].hypot((z[1] + sigma * z[0]) / wd)
}

/// The amplitude the end effector's deflection keeps in each mode with the motor held after the
/// move, the motor following `trajectory` exactly, lowest mode first \[m]: the free response
/// after the move is exactly `Σₖ e^{−σₖ·t}·(aₖ·cos ωdₖt + bₖ·sin ωdₖt)` over those modes (distinct
/// eigenvalues), fitted by least squares over two periods of the lowest; each mode's amplitude is
/// `√(aₖ² + bₖ²)`, the envelope it decays from. What a suppressor leaves on each mode.
#[must_use]
pub fn modal_residuals_m(plant: &PlantConfig, trajectory: &Trajectory) -> Vec<(Mode, f64)> {
    let modes = plant.clamped_modes(true);
    let Some(lowest) = modes.first() else {
        return Vec::new();
    };
    let highest = modes.last().map_or(lowest.frequency_hz, |m| m.frequency_hz);
    let step_s = (1.0 / (200.0 * lowest.frequency_hz)).min(1.0 / (20.0 * highest));
    let samples = (2.0 / (lowest.frequency_hz * step_s)).ceil() as usize;
    let (mut z, free) = end_state(plant, trajectory, step_s);
    let mut basis = DMatrix::zeros(samples, 2 * modes.len());
    let mut response = DVector::zeros(samples);
    for n in 0..samples {
        let t = n as f64 * step_s;
        for (k, m) in modes.iter().enumerate() {
            let w = TAU * m.frequency_hz;
            let (sigma, wd) = (
                m.damping_ratio * w,
                w * (1.0 - m.damping_ratio * m.damping_ratio).sqrt(),
            );
            let decay = (-sigma * t).exp();
            basis[(n, 2 * k)] = decay * (wd * t).cos();
            basis[(n, 2 * k + 1)] = decay * (wd * t).sin();
        }
        response[n] = z[0];
        z = &free * &z;
    }
    let fit = basis
        .svd(true, true)
        .solve(&response, 1e-14)
        .unwrap_or_else(|_| DVector::zeros(2 * modes.len()));
    modes
        .iter()
        .enumerate()
        .map(|(k, m)| (*m, fit[2 * k].hypot(fit[2 * k + 1])))
        .collect()
}

/// The state `[e, ė, ẍ1]` at the move's end and the free propagator over `step_s`; with a chain,
/// every mass's deflection and its rate, then `ẍ1`, the end effector's deflection first.
fn end_state(
    plant: &PlantConfig,
    trajectory: &Trajectory,
    step_s: f64,
) -> (DVector<f64>, DMatrix<f64>) {
    let structure = plant.structure(true);
    // The end effector first: the state's first entry is its deflection.
    let e = structure.end_effector;
    let n = structure.masses.len();
    let order: Vec<usize> = std::iter::once(e)
        .chain((1..n).filter(|&j| j != e))
        .collect();
    let clamped = clamped_matrix(&structure);
    let dim = clamped.nrows() + 1;
    let index = |j: usize| 2 * (j - 1);
    let mut a = DMatrix::zeros(dim, dim);
    for (r, &jr) in order.iter().enumerate() {
        for (c, &jc) in order.iter().enumerate() {
            for (dr, dc) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                a[(2 * r + dr, 2 * c + dc)] = clamped[(index(jr) + dr, index(jc) + dc)];
            }
        }
        a[(2 * r + 1, dim - 1)] = -1.0;
    }
    let mut b = DMatrix::zeros(dim, 1);
    b[(dim - 1, 0)] = 1.0;
    let mut z = DVector::<f64>::zeros(dim);
    for (_, duration, a0, jerk) in trajectory.pieces() {
        z[dim - 1] = a0;
        let zoh = zero_order_hold(&a, &b, duration);
        z = &zoh.f * &z + zoh.g.column(0) * jerk;
    }
    z[dim - 1] = 0.0;
    (z, zero_order_hold(&a, &b, step_s).f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::model::trajectory::{Profile, TrajectoryConfig};

    fn residual_with(plant: &PlantConfig, cfg: &TrajectoryConfig) -> f64 {
        residual_vibration_m(plant, &Trajectory::new(cfg), 1.0, 1e-5)
    }

    #[test]
    fn jerk_time_at_load_period_cancels_residual_vibration() {
        // Eq. 3 is a property of the undamped mode; every stroke, with or without a cruise phase.
        let plant = PlantConfig {
            damping_ratio: 0.0,
            ..PlantConfig::default()
        };
        let tj = plant.figures().cancelling_jerk_time_s;
        for stroke_m in [0.3, 0.5, 0.7, 0.9, 1.2, 2.0] {
            let accel = residual_with(
                &plant,
                &TrajectoryConfig {
                    profile: Profile::BangBangAcceleration,
                    stroke_m,
                    ..TrajectoryConfig::default()
                },
            );
            let jerk = residual_with(
                &plant,
                &TrajectoryConfig {
                    profile: Profile::BangBangJerk,
                    jerk_time_s: tj,
                    stroke_m,
                    ..TrajectoryConfig::default()
                },
            );
            assert!(
                jerk < 0.02 * accel,
                "stroke {stroke_m}: jerk {jerk} m is not < 2 % of {accel} m"
            );
        }
    }

    #[test]
    fn light_damping_keeps_cancellation_under_two_percent() {
        // With damping the oscillation decays during a jerk pulse and the cancellation is only
        // approximate (about (1 − e^(−2πζ))/2π of a step per pulse); at ζ = 0.01 it stays < 2 %
        // for moves whose acceleration steps do not happen to cancel each other.
        let plant = PlantConfig {
            damping_ratio: 0.01,
            ..PlantConfig::default()
        };
        let tj = plant.figures().cancelling_jerk_time_s;
        for stroke_m in [0.3, 1.2, 2.0] {
            let accel = residual_with(
                &plant,
                &TrajectoryConfig {
                    profile: Profile::BangBangAcceleration,
                    stroke_m,
                    ..TrajectoryConfig::default()
                },
            );
            let jerk = residual_with(
                &plant,
                &TrajectoryConfig {
                    profile: Profile::BangBangJerk,
                    jerk_time_s: tj,
                    stroke_m,
                    ..TrajectoryConfig::default()
                },
            );
            assert!(
                jerk < 0.02 * accel,
                "stroke {stroke_m}: jerk {jerk} m is not < 2 % of {accel} m"
            );
        }
    }

    #[test]
    fn acceleration_steps_residual_matches_closed_form() {
        // Undamped, four acceleration steps ±A at t_k: amplitude A/ω²·|Σ s_k e^{iωt_k}|.
        let plant = PlantConfig {
            damping_ratio: 0.0,
            ..PlantConfig::default()
        };
        let w = plant.figures().load_mode_rad_per_s;
        let cfg = TrajectoryConfig {
            profile: Profile::BangBangAcceleration,
            stroke_m: 2.0,
            ..TrajectoryConfig::default()
        };
        let t = Trajectory::new(&cfg);
        let timing = t.timing().expect("a move has a timing");
        let (ta, tv) = (timing.acceleration_s, timing.velocity_s);
        let steps = [
            (1.0, 0.0),
            (-1.0, ta),
            (-1.0, ta + tv),
            (1.0, 2.0 * ta + tv),
        ];
        let re: f64 = steps.iter().map(|(s, tk)| s * (w * tk).cos()).sum();
        let im: f64 = steps.iter().map(|(s, tk)| s * (w * tk).sin()).sum();
        let expected = timing.peak_acceleration_m_per_s2 / (w * w) * re.hypot(im);
        let r = residual_vibration_m(&plant, &t, 1.0, 1e-5);
        assert!(
            (r - expected).abs() < 1e-3 * expected,
            "residual {r} m, closed form {expected} m"
        );
    }
}
