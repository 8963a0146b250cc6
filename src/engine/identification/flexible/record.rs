//! What the flexible fit is given: the drive's set-up known to it ([`DriveSetup`]), the recorded
//! experiment ([`Record`]) with its load signal, and the outputs a response is measured at
//! ([`OutputSignal`]). The floor of the flexible models: it names no model and no fit.

use super::error::FlexibleError;
use crate::engine::identification::record::MeasuredTrace;
use crate::engine::model::plant::PlantConfig;

/// What the drive tells about itself, known to the fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveSetup {
    /// Motor force constant `kf` [N/A], > 0: the masses are in its units.
    pub force_constant_n_per_a: f64,
    /// The current loop's bandwidth as a first-order lag \[Hz]; `None` for an ideal one.
    pub current_loop_bandwidth_hz: Option<f64>,
    /// The drive's current limit \[A], to find the samples where the current was clipped;
    /// `None` when unknown.
    pub current_limit_a: Option<f64>,
    /// The motor side's viscous friction when known otherwise (the rigid fit of a move, the
    /// scenario) [N·s/m]: `fv` is held at it (or at 0 when `None`) when the band does not
    /// determine it.
    pub viscous_friction_n_s_per_m: Option<f64>,
}

impl DriveSetup {
    /// The drive of `plant`.
    #[must_use]
    pub fn of(plant: &PlantConfig) -> Self {
        Self {
            force_constant_n_per_a: plant.force_constant_n_per_a,
            current_loop_bandwidth_hz: plant.current_loop_bandwidth_hz,
            current_limit_a: Some(plant.current_limit_a),
            viscous_friction_n_s_per_m: Some(plant.viscous_friction_n_s_per_m),
        }
    }
}

/// A load signal of the record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LoadSignal<'a> {
    /// The load position \[m].
    Position(&'a [f64]),
    /// The load acceleration [m/s²], as an accelerometer on the load reads it.
    Acceleration(&'a [f64]),
}

/// A recorded experiment, every column sampled every `sample_time_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Record<'a> {
    /// Sample time `Te` \[s].
    pub sample_time_s: f64,
    /// The estimate's reference signal (`S_ry/S_ru`): an excitation added to the current
    /// reference \[A], or the position set-point a closed loop follows \[m] (an indirect
    /// estimate; the unit cancels). Without it the response is estimated from the current
    /// itself, which is biased in closed loop.
    pub excitation_a: Option<&'a [f64]>,
    /// The current the drive applied \[A].
    pub current_a: &'a [f64],
    /// The motor position \[m].
    pub motor_pos_m: &'a [f64],
    /// A load signal, when one is recorded.
    pub load: Option<LoadSignal<'a>>,
}

impl<'a> Record<'a> {
    /// The record of a measured trace: its sample time the mean step, its excitation, current,
    /// motor position and load signal (the position when both are mapped).
    ///
    /// # Errors
    /// [`FlexibleError::NoCurrent`] without a current column, [`FlexibleError::UnevenSampling`]
    /// when a step differs from the mean by more than 1 %.
    pub fn of_trace(trace: &'a MeasuredTrace) -> Result<Self, FlexibleError> {
        let current_a = trace.current_a.as_deref().ok_or(FlexibleError::NoCurrent)?;
        let t = &trace.t_s;
        let n = t.len();
        let mean = (t[n - 1] - t[0]) / (n - 1) as f64;
        if let Some(k) = t
            .windows(2)
            .position(|w| ((w[1] - w[0]) - mean).abs() > 0.01 * mean)
        {
            return Err(FlexibleError::UnevenSampling {
                row: k + 3,
                step_s: t[k + 1] - t[k],
                mean_s: mean,
            });
        }
        let load = trace
            .load_pos_m
            .as_deref()
            .map(LoadSignal::Position)
            .or_else(|| trace.load_acc_m_s2.as_deref().map(LoadSignal::Acceleration));
        Ok(Self {
            sample_time_s: mean,
            excitation_a: trace.excitation_a.as_deref(),
            current_a,
            motor_pos_m: &trace.motor_pos_m,
            load,
        })
    }
}

/// The output of a response.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputSignal {
    /// Motor position per current [m/A].
    MotorPosition,
    /// Load position per current [m/A].
    LoadPosition,
    /// Load acceleration per current [m/s²/A].
    LoadAcceleration,
}

impl OutputSignal {
    /// Its unit.
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            Self::MotorPosition | Self::LoadPosition => "m/A",
            Self::LoadAcceleration => "m/s²/A",
        }
    }

    /// Its symbol on an axis: `X1/I`, `X2/I` or `A2/I`.
    #[must_use]
    pub fn symbol(self) -> &'static str {
        match self {
            Self::MotorPosition => "X1/I",
            Self::LoadPosition => "X2/I",
            Self::LoadAcceleration => "A2/I",
        }
    }

    /// The signal in words: `motor position`, `load position`, `load acceleration`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::MotorPosition => "motor position",
            Self::LoadPosition => "load position",
            Self::LoadAcceleration => "load acceleration",
        }
    }

    /// Its name in a table or a legend.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::MotorPosition => "motor position / current",
            Self::LoadPosition => "load position / current",
            Self::LoadAcceleration => "load acceleration / current",
        }
    }
}
