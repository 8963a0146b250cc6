//! The frequency-response experiment: an excitation for the drive's current reference, and the
//! experiment run on the workbench's own plant.
//!
//! A real axis cannot run open loop (it drifts), so the excitation is added to the current of a
//! low-gain stabilising position loop, a PD loop whose bandwidth lies well below the lowest
//! excited frequency: above it the loop barely acts, and the estimate from the excitation
//! ([`super::frf::closed_loop`]) removes what it does. The loop may follow a constant-speed ramp
//! so that the axis never reverses and dry friction acts as a constant force.
//!
//! Three excitations, each sampled every `Te`:
//! - a logarithmic chirp `A·sin φ(t)`, `f(t) = f0·(f1/f0)^(t/T)`, so
//!   `φ(t) = 2π·f0·T/ln(f1/f0)·((f1/f0)^(t/T) − 1)`: as many periods per octave at every
//!   frequency;
//! - a multisine: every line of a period of `2/f0` between `f0` and `f1`, Schroeder's phases
//!   (a low crest factor), scaled to the peak amplitude `A` and repeated;
//! - a PRBS: a maximum-length 15-bit sequence of `±A`, held for the samples of one clock period
//!   `1/(2.5·f1)`, so that its spectrum is flat to about `f1`;
//!
//! each faded in and out over the first and last 2 % of the record (a raised cosine).

use std::f64::consts::{PI, TAU};

use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, Normal};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::engine::model::plant::{Plant, PlantConfig, X2};

/// The shape of the excitation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ExcitationKind {
    /// A logarithmic sine sweep from the lowest to the highest frequency.
    #[default]
    Chirp,
    /// A periodic sum of sines with Schroeder's phases.
    Multisine,
    /// A pseudo-random binary sequence.
    Prbs,
}

impl ExcitationKind {
    /// Every kind, in the order a front end lists them.
    pub const ALL: [Self; 3] = [Self::Chirp, Self::Multisine, Self::Prbs];

    /// Its key on the command line.
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Self::Chirp => "chirp",
            Self::Multisine => "multisine",
            Self::Prbs => "prbs",
        }
    }
}

/// An excitation of the drive's current reference.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Excitation {
    /// Its shape.
    pub kind: ExcitationKind,
    /// Lowest frequency excited \[Hz], > 0, below `f_max_hz`.
    pub f_min_hz: f64,
    /// Highest frequency excited \[Hz], at most half the sampling frequency.
    pub f_max_hz: f64,
    /// Length of the record \[s], long enough for ten periods of `f_min_hz`.
    pub duration_s: f64,
    /// Peak amplitude \[A], > 0 and at most the drive's current limit.
    pub amplitude_a: f64,
    /// Sample time `Te` \[s], > 0.
    pub sample_time_s: f64,
    /// Speed of the stabilising loop's ramp [m/s] (0: the axis oscillates about its start).
    pub speed_offset_m_per_s: f64,
    /// Seed of the PRBS and of the measurement noise of a simulated experiment.
    pub seed: u64,
}

/// Share of the record over which every excitation fades in, and again out [-].
pub const FADE_SHARE: f64 = 0.02;

/// Share of the current limit the default excitation's amplitude takes [-].
pub const DEFAULT_AMPLITUDE_SHARE: f64 = 0.2;

/// Why an excitation or an experiment is refused; each names the field and what is allowed.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ExcitationError {
    /// A field outside its range.
    #[error("{field} = {value}: {allowed}")]
    OutOfRange {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What is allowed.
        allowed: String,
    },
}

impl Excitation {
    /// The default experiment for `plant` sampled every `sample_time_s`: a chirp over 0.2× to 5×
    /// the two-mass resonance (up to 0.4× the sampling frequency), 10 s or ten periods of the
    /// lowest frequency, at [`DEFAULT_AMPLITUDE_SHARE`] of the current limit, without a ramp.
    #[must_use]
    pub fn for_plant(plant: &PlantConfig, sample_time_s: f64) -> Self {
        let resonance_hz = plant.figures().resonance_rad_per_s / TAU;
        let f_min_hz = 0.2 * resonance_hz;
        Self {
            kind: ExcitationKind::Chirp,
            f_min_hz,
            f_max_hz: (5.0 * resonance_hz).min(0.4 / sample_time_s),
            duration_s: (10.0_f64).max(10.0 / f_min_hz),
            amplitude_a: DEFAULT_AMPLITUDE_SHARE * plant.current_limit_a,
            sample_time_s,
            speed_offset_m_per_s: 0.0,
            seed: 1,
        }
    }

    /// The excitation's amplitude as a share of `current_limit_a` [-].
    #[must_use]
    pub fn amplitude_share(&self, current_limit_a: f64) -> f64 {
        self.amplitude_a / current_limit_a
    }

    /// Checks every field against the drive's `current_limit_a` \[A].
    ///
    /// # Errors
    /// The first field out of its range, with what is allowed.
    pub fn check(&self, current_limit_a: f64) -> Result<(), ExcitationError> {
        let out = |field, value, allowed: String| {
            Err(ExcitationError::OutOfRange {
                field,
                value,
                allowed,
            })
        };
        let te = self.sample_time_s;
        if !(te.is_finite() && te > 0.0) {
            return out("sample_time_s", te, "a positive time in s".into());
        }
        let nyquist_hz = 0.5 / te;
        if !(self.f_min_hz.is_finite() && self.f_min_hz > 0.0) {
            return out("f_min_hz", self.f_min_hz, "a positive frequency".into());
        }
        if !(self.f_max_hz > self.f_min_hz && self.f_max_hz <= nyquist_hz) {
            return out(
                "f_max_hz",
                self.f_max_hz,
                format!(
                    "above f_min_hz ({} Hz) and at most half the sampling frequency ({nyquist_hz} Hz)",
                    self.f_min_hz
                ),
            );
        }
        let shortest_s = 10.0 / self.f_min_hz;
        if !(self.duration_s.is_finite() && self.duration_s >= shortest_s) {
            return out(
                "duration_s",
                self.duration_s,
                format!("at least ten periods of f_min_hz: {shortest_s} s (or raise f_min_hz)"),
            );
        }
        if self.duration_s / te > 2e7 {
            return out(
                "duration_s",
                self.duration_s,
                format!("at most 2e7 samples: {} s at this sample time", 2e7 * te),
            );
        }
        if !(self.amplitude_a > 0.0 && self.amplitude_a <= current_limit_a) {
            return out(
                "amplitude_a",
                self.amplitude_a,
                format!("above 0 and at most the current limit, {current_limit_a} A"),
            );
        }
        if !self.speed_offset_m_per_s.is_finite() {
            return out(
                "speed_offset_m_per_s",
                self.speed_offset_m_per_s,
                "a speed in m/s".into(),
            );
        }
        Ok(())
    }

    /// How many samples the record holds.
    #[must_use]
    pub fn samples(&self) -> usize {
        (self.duration_s / self.sample_time_s).round() as usize
    }

    /// The excitation current at every sample \[A], faded in and out over the first and last
    /// [`FADE_SHARE`] of the record (a raised cosine), whatever its shape: no step at either end
    /// to ring the axis and to spread power below the band.
    #[must_use]
    pub fn signal(&self) -> Vec<f64> {
        let raw = match self.kind {
            ExcitationKind::Chirp => self.chirp(),
            ExcitationKind::Multisine => self.multisine(),
            ExcitationKind::Prbs => self.prbs(),
        };
        let t_end = self.duration_s;
        let fade_s = FADE_SHARE * t_end;
        raw.into_iter()
            .enumerate()
            .map(|(n, x)| {
                let t = n as f64 * self.sample_time_s;
                let edge = (t.min(t_end - t) / fade_s).clamp(0.0, 1.0);
                x * (0.5 - 0.5 * (PI * edge).cos())
            })
            .collect()
    }

    fn chirp(&self) -> Vec<f64> {
        let (f0, t_end) = (self.f_min_hz, self.duration_s);
        let ratio_ln = (self.f_max_hz / f0).ln();
        (0..self.samples())
            .map(|n| {
                let t = n as f64 * self.sample_time_s;
                let phase = TAU * f0 * t_end / ratio_ln * ((ratio_ln * t / t_end).exp() - 1.0);
                self.amplitude_a * phase.sin()
            })
            .collect()
    }

    /// The lines `k·Δf` of the multisine's period, `Δf = f0/2`, and its period \[samples].
    fn multisine_lines(&self) -> (Vec<usize>, usize) {
        let period = (2.0 / (self.f_min_hz * self.sample_time_s))
            .round()
            .max(2.0) as usize;
        let df = 1.0 / (period as f64 * self.sample_time_s);
        let lines = (1..period / 2)
            .filter(|&k| {
                let f = k as f64 * df;
                f >= self.f_min_hz * (1.0 - 1e-9) && f <= self.f_max_hz * (1.0 + 1e-9)
            })
            .collect();
        (lines, period)
    }

    fn multisine(&self) -> Vec<f64> {
        let (lines, period) = self.multisine_lines();
        let count = lines.len().max(1) as f64;
        let one_period: Vec<f64> = (0..period)
            .map(|n| {
                lines
                    .iter()
                    .enumerate()
                    .map(|(i, &k)| {
                        let schroeder = -PI * (i * (i + 1)) as f64 / count;
                        (TAU * (k * n) as f64 / period as f64 + schroeder).cos()
                    })
                    .sum()
            })
            .collect();
        let peak = one_period.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let scale = if peak > 0.0 {
            self.amplitude_a / peak
        } else {
            0.0
        };
        (0..self.samples())
            .map(|n| scale * one_period[n % period])
            .collect()
    }

    fn prbs(&self) -> Vec<f64> {
        let hold = (1.0 / (2.5 * self.f_max_hz * self.sample_time_s))
            .floor()
            .max(1.0) as usize;
        // x^15 + x^14 + 1: a maximum-length sequence of 32767 bits; never all zeros.
        let mut register: u16 = (self.seed as u16 & 0x7fff).max(1);
        let mut bit = 0.0;
        (0..self.samples())
            .map(|n| {
                if n % hold == 0 {
                    let feedback = ((register >> 14) ^ (register >> 13)) & 1;
                    register = ((register << 1) | feedback) & 0x7fff;
                    bit = if feedback == 1 { 1.0 } else { -1.0 };
                }
                self.amplitude_a * bit
            })
            .collect()
    }
}

/// The stabilising loop and the measurement of a simulated experiment.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Experiment {
    /// The excitation added to the loop's current.
    pub excitation: Excitation,
    /// Bandwidth of the stabilising PD position loop on the rigid axis \[Hz], > 0, at most a
    /// fifth of `f_min_hz` (so that it barely acts where the response is measured).
    pub loop_bandwidth_hz: f64,
    /// RMS of white noise added to the current the drive applies \[A], ≥ 0.
    pub current_noise_a_rms: f64,
}

impl Experiment {
    /// The default experiment for `plant`: [`Excitation::for_plant`], a loop at a tenth of the
    /// lowest frequency, no noise.
    #[must_use]
    pub fn for_plant(plant: &PlantConfig, sample_time_s: f64) -> Self {
        let excitation = Excitation::for_plant(plant, sample_time_s);
        Self {
            loop_bandwidth_hz: 0.1 * excitation.f_min_hz,
            excitation,
            current_noise_a_rms: 0.0,
        }
    }
}

/// A record of an experiment, each column sampled every `Te`, as a drive scope records it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExperimentRecord {
    /// Time \[s].
    pub t_s: Vec<f64>,
    /// The excitation, the reference of the estimate \[A].
    pub excitation_a: Vec<f64>,
    /// The current the drive applied, noise included \[A].
    pub current_a: Vec<f64>,
    /// The motor position the encoder read \[m].
    pub motor_pos_m: Vec<f64>,
    /// The load position \[m].
    pub load_pos_m: Vec<f64>,
    /// The load acceleration, as an accelerometer on the load reads it [m/s²].
    pub load_acc_m_per_s2: Vec<f64>,
    /// Samples at which the drive clipped the current to its limit.
    pub saturated_samples: usize,
}

/// Runs `experiment` on the axis `plant` (its encoder, dry friction, current loop and limit),
/// from rest at 0 m.
///
/// # Errors
/// An excitation or loop field out of its range.
pub fn simulate_experiment(
    plant: &PlantConfig,
    experiment: &Experiment,
) -> Result<ExperimentRecord, ExcitationError> {
    let ex = &experiment.excitation;
    ex.check(plant.current_limit_a)?;
    let bandwidth = experiment.loop_bandwidth_hz;
    if !(bandwidth > 0.0 && bandwidth <= 0.2 * ex.f_min_hz) {
        return Err(ExcitationError::OutOfRange {
            field: "loop_bandwidth_hz",
            value: bandwidth,
            allowed: format!(
                "above 0 and at most a fifth of f_min_hz: {} Hz",
                0.2 * ex.f_min_hz
            ),
        });
    }
    let noise = Normal::new(0.0, experiment.current_noise_a_rms).map_err(|_| {
        ExcitationError::OutOfRange {
            field: "current_noise_a_rms",
            value: experiment.current_noise_a_rms,
            allowed: "0 or a positive current in A".into(),
        }
    })?;
    let te = ex.sample_time_s;
    let axis = Plant::new(plant, te);
    let figures = plant.figures();
    // A critically damped PD loop on the rigid axis: m·ω² and 2·m·ω, over the force constant.
    let w = TAU * bandwidth;
    let kp_a_per_m = figures.total_mass_kg * w * w / plant.force_constant_n_per_a;
    let kd_a_s_per_m = 2.0 * figures.total_mass_kg * w / plant.force_constant_n_per_a;
    let excitation = ex.signal();
    let mut rng = ChaCha8Rng::seed_from_u64(ex.seed);
    let mut state = axis.rest_state(0.0);
    let mut record = ExperimentRecord::default();
    let mut previous_m = axis.measure(&state);
    let limit = plant.current_limit_a;
    for (n, &e) in excitation.iter().enumerate() {
        let t = n as f64 * te;
        let measured = axis.measure(&state);
        let speed = (measured - previous_m) / te;
        previous_m = measured;
        let reference = ex.speed_offset_m_per_s * t;
        let command = kp_a_per_m * (reference - measured)
            + kd_a_s_per_m * (ex.speed_offset_m_per_s - speed)
            + e;
        let clipped = command.clamp(-limit, limit);
        if clipped != command {
            record.saturated_samples += 1;
        }
        let applied = clipped + noise.sample(&mut rng);
        record.t_s.push(t);
        record.excitation_a.push(e);
        record.current_a.push(applied);
        record.motor_pos_m.push(measured);
        record.load_pos_m.push(state.x[X2]);
        record
            .load_acc_m_per_s2
            .push(axis.end_effector_acceleration_m_per_s2(&state));
        axis.step(&mut state, applied);
    }
    Ok(record)
}

/// Formats a row of values for a CSV file.
fn csv_row(out: &mut String, values: &[f64]) {
    let cells: Vec<String> = values.iter().map(|v| format!("{v:.9e}")).collect();
    out.push_str(&cells.join(","));
    out.push('\n');
}

impl Excitation {
    /// The excitation as CSV for the drive's current reference: `t_s,excitation_a`.
    #[must_use]
    pub fn to_csv(&self) -> String {
        let signal = self.signal();
        let mut out = String::with_capacity(signal.len() * 34);
        out.push_str("t_s,excitation_a\n");
        for (n, e) in signal.iter().enumerate() {
            csv_row(&mut out, &[n as f64 * self.sample_time_s, *e]);
        }
        out
    }
}

impl ExperimentRecord {
    /// The record as CSV, in the columns the measured-trace import reads:
    /// `t_s,excitation_a,current_a,motor_pos_m,load_pos_m,load_acc_m_s2`.
    #[must_use]
    pub fn to_csv(&self) -> String {
        let mut out = String::with_capacity(self.t_s.len() * 100);
        out.push_str("t_s,excitation_a,current_a,motor_pos_m,load_pos_m,load_acc_m_s2\n");
        for n in 0..self.t_s.len() {
            csv_row(
                &mut out,
                &[
                    self.t_s[n],
                    self.excitation_a[n],
                    self.current_a[n],
                    self.motor_pos_m[n],
                    self.load_pos_m[n],
                    self.load_acc_m_per_s2[n],
                ],
            );
        }
        out
    }
}
