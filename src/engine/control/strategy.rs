//! The four control strategies of sections 3, 4.3 and 5, built from one PFC implementation.
//!
//! 1. [`Strategy::Industrial`]: P position loop → PI speed loop → current.
//! 2. [`Strategy::Pfc`]: one PFC on the rigid model `kf / (m s² + fv s)` (eq. 2) → current.
//! 3. [`Strategy::CompositePfc`]: P position loop → speed PFC on `kf / (m s + fv)`.
//! 4. [`Strategy::CascadedPfc`]: position PFC on eq. 15, `1 / (s (1 + τ s))` with `τ = CLRT_speed/3`
//!    → speed PFC.
//!
//! The controllers' rigid model ([`ModelConfig`]) is separate from the plant, so an extra load
//! in the plant is a model mismatch, as in the paper's robustness test.

use serde::{Deserialize, Serialize};

use super::industrial::{IndustrialTuning, SpeedPi};
use super::pfc::{Future, LinearModel, Pfc, PfcDesign, PfcTuning, SetpointHandling};
use crate::engine::error::ScenarioError;
use crate::engine::model::plant::PlantConfig;
use crate::engine::model::trajectory::SampledReference;

/// Which controller drives the axis.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize,
)]
pub enum Strategy {
    /// P position loop, PI speed loop.
    Industrial,
    /// One global PFC on the rigid model.
    Pfc,
    /// PFC in the position loop and in the speed loop.
    #[default]
    CascadedPfc,
    /// P position loop over a speed-loop PFC.
    CompositePfc,
}

impl Strategy {
    /// All strategies, in the paper's order.
    pub const ALL: [Self; 4] = [
        Self::Industrial,
        Self::Pfc,
        Self::CascadedPfc,
        Self::CompositePfc,
    ];

    /// A short human name.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::Industrial => "Industrial P/PI",
            Self::Pfc => "PFC",
            Self::CascadedPfc => "Cascaded PFC",
            Self::CompositePfc => "Composite PFC",
        }
    }

    /// A machine name, as used for preset files and table columns.
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Self::Industrial => "industrial",
            Self::Pfc => "pfc",
            Self::CascadedPfc => "cascaded_pfc",
            Self::CompositePfc => "composite_pfc",
        }
    }
}

/// The controllers' rigid model of the axis (eq. 2), by default the unloaded plant. The allowed
/// ranges are the scenario schema's (`engine::scenario::schema`), which checks them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelConfig {
    /// Total moving mass `m_tot` [kg]. Default 50 (m1 + m2 of the default plant), range 0.1 to 2e4.
    pub mass_kg: f64,
    /// Viscous friction `fv` [N·s/m]. Default 50, range 0 to 1e5.
    pub viscous_friction_n_s_per_m: f64,
}

impl Default for ModelConfig {
    fn default() -> Self {
        Self::matching(&PlantConfig::default())
    }
}

impl ModelConfig {
    /// The model that matches the plant without its extra load.
    #[must_use]
    pub fn matching(plant: &PlantConfig) -> Self {
        Self {
            mass_kg: plant.m1_kg + plant.m2_kg,
            viscous_friction_n_s_per_m: plant.viscous_friction_n_s_per_m,
        }
    }
}

/// Composite PFC: P position loop over a speed PFC.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CompositeTuning {
    /// Position-loop gain `kp` [1/s]. Default 14, range 0.01 to 1e4.
    pub kp_per_s: f64,
    /// Add the planner's speed to the speed reference. Default off (the paper's).
    pub velocity_feedforward: bool,
    /// The speed PFC. Default CLRT 0.075 s (150·Te, the paper's best).
    pub speed: PfcTuning,
}

impl Default for CompositeTuning {
    fn default() -> Self {
        Self {
            kp_per_s: 14.0,
            velocity_feedforward: false,
            speed: PfcTuning::with_clrt(0.075),
        }
    }
}

/// Which time constant `τ` the position PFC of the cascade assumes for the speed loop (eq. 15).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum SpeedLoopTimeConstant {
    /// The speed PFC's real closed-loop time constant, from its gains on its model (pole
    /// `F − G·(k0 + vx)`). With the eq. 14 points on the slow rigid speed model it is about
    /// 2.6 × CLRT/3: the closed loop is slower than the reference trajectory.
    #[default]
    FromDesign,
    /// `τ = CLRT/3`, the time constant of the speed loop's reference trajectory (eq. 13), the
    /// literal reading of the paper's "perfect tracking" assumption.
    ClrtOverThree,
}

/// Cascaded PFC: position PFC over a speed PFC.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CascadedTuning {
    /// The speed-loop time constant in the position model. Default from the design.
    pub speed_loop_time_constant: SpeedLoopTimeConstant,
    /// The position PFC on eq. 15. Default CLRT 0.05 s (100·Te).
    pub position: PfcTuning,
    /// The speed PFC on the rigid speed model. Default CLRT 0.05 s (100·Te).
    pub speed: PfcTuning,
}

impl Default for CascadedTuning {
    fn default() -> Self {
        Self {
            speed_loop_time_constant: SpeedLoopTimeConstant::FromDesign,
            position: PfcTuning::with_clrt(0.05),
            speed: PfcTuning::with_clrt(0.05),
        }
    }
}

/// The tuning of every strategy, so that any of them can run on the same scenario. The allowed
/// ranges are the scenario schema's (`engine::scenario::schema`), which checks them.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TuningConfig {
    /// The industrial cascade.
    pub industrial: IndustrialTuning,
    /// The global PFC. Default CLRT 0.05 s (100·Te).
    pub pfc: PfcTuning,
    /// Cascaded PFC.
    pub cascaded: CascadedTuning,
    /// Composite PFC.
    pub composite: CompositeTuning,
}

/// What a controller reads at sample `n`.
#[derive(Clone, Copy, Debug)]
pub struct Inputs<'a> {
    /// The planner's reference, sampled.
    pub reference: &'a SampledReference,
    /// The sample number.
    pub n: usize,
    /// Measured motor position [m].
    pub position_m: f64,
    /// Motor speed derived from the measured position [m/s].
    pub velocity_m_per_s: f64,
}

impl Inputs<'_> {
    fn future(&self, handling: SetpointHandling) -> Future<'_> {
        let r = self.reference;
        match handling {
            SetpointHandling::Exact => Future::Samples(r.position_m.get(self.n..).unwrap_or(&[])),
            SetpointHandling::Polynomial(_) => Future::Derivatives([
                r.velocity_m_per_s.get(self.n).copied().unwrap_or(0.0),
                r.acceleration_m_per_s2.get(self.n).copied().unwrap_or(0.0),
                r.jerk_m_per_s3.get(self.n).copied().unwrap_or(0.0),
            ]),
        }
    }

    fn position_ref(&self) -> f64 {
        self.reference
            .position_m
            .get(self.n)
            .copied()
            .unwrap_or(0.0)
    }

    fn velocity_ref(&self) -> f64 {
        self.reference
            .velocity_m_per_s
            .get(self.n)
            .copied()
            .unwrap_or(0.0)
    }

    fn acceleration_ref(&self) -> f64 {
        self.reference
            .acceleration_m_per_s2
            .get(self.n)
            .copied()
            .unwrap_or(0.0)
    }
}

/// The PFC designs a strategy uses, for display (gains, alpha, points).
#[derive(Clone, Debug, PartialEq)]
pub struct Designs {
    /// The loop that outputs the current (global PFC or speed PFC), if it is a PFC.
    pub inner: Option<PfcDesign>,
    /// The position PFC of the cascade.
    pub outer: Option<PfcDesign>,
}

/// A running controller of one strategy.
#[derive(Clone, Debug)]
#[expect(
    clippy::large_enum_variant,
    reason = "one controller per run, stepped in the hot loop: no box"
)]
pub enum Controller {
    /// See [`Strategy::Industrial`].
    Industrial {
        /// Tuning.
        tuning: IndustrialTuning,
        /// The speed loop.
        pi: SpeedPi,
        /// Rigid model used by the feed-forward.
        model: ModelConfig,
        /// Force constant [N/A].
        kf: f64,
        /// Current limit [A].
        limit: f64,
    },
    /// See [`Strategy::Pfc`].
    Pfc {
        /// The loop.
        pfc: Pfc,
        /// Current limit [A].
        limit: f64,
    },
    /// See [`Strategy::CompositePfc`].
    Composite {
        /// Position gain [1/s].
        kp: f64,
        /// Speed feed-forward on.
        velocity_feedforward: bool,
        /// The speed PFC.
        speed: Pfc,
        /// Current limit [A].
        limit: f64,
    },
    /// See [`Strategy::CascadedPfc`].
    Cascaded {
        /// Position PFC, output a speed reference.
        position: Pfc,
        /// Speed PFC, output a current.
        speed: Pfc,
        /// Current limit [A].
        limit: f64,
    },
}

impl Controller {
    /// Builds the controller of `strategy` at rest at `start_m`.
    ///
    /// # Errors
    /// A PFC whose tuning cannot be designed, naming the tuning field.
    pub fn new(
        strategy: Strategy,
        tuning: &TuningConfig,
        model: &ModelConfig,
        plant: &PlantConfig,
        te_s: f64,
        start_m: f64,
    ) -> Result<Self, ScenarioError> {
        let kf = plant.force_constant_n_per_a;
        let limit = plant.current_limit_a;
        let (m, fv) = (model.mass_kg, model.viscous_friction_n_s_per_m);
        Ok(match strategy {
            Strategy::Industrial => Self::Industrial {
                tuning: tuning.industrial.clone(),
                pi: SpeedPi::new(
                    tuning.industrial.kv_a_per_m_per_s,
                    tuning.industrial.integral_time_s,
                    te_s,
                ),
                model: model.clone(),
                kf,
                limit,
            },
            Strategy::Pfc => {
                let design = PfcDesign::new(
                    &LinearModel::rigid_position(m, fv, kf),
                    &tuning.pfc,
                    te_s,
                    "tuning.pfc",
                )?;
                let mut pfc = Pfc::new(design);
                pfc.set_model_output(start_m);
                Self::Pfc { pfc, limit }
            }
            Strategy::CompositePfc => {
                let t = &tuning.composite;
                let design = PfcDesign::new(
                    &LinearModel::rigid_speed(m, fv, kf),
                    &t.speed,
                    te_s,
                    "tuning.composite.speed",
                )?;
                Self::Composite {
                    kp: t.kp_per_s,
                    velocity_feedforward: t.velocity_feedforward,
                    speed: Pfc::new(design),
                    limit,
                }
            }
            Strategy::CascadedPfc => {
                let t = &tuning.cascaded;
                let speed = PfcDesign::new(
                    &LinearModel::rigid_speed(m, fv, kf),
                    &t.speed,
                    te_s,
                    "tuning.cascaded.speed",
                )?;
                let tau = match t.speed_loop_time_constant {
                    SpeedLoopTimeConstant::FromDesign => {
                        speed.first_order_closed_loop_time_constant_s()
                    }
                    SpeedLoopTimeConstant::ClrtOverThree => t.speed.clrt_s / 3.0,
                };
                let position = PfcDesign::new(
                    &LinearModel::speed_loop_position(tau),
                    &t.position,
                    te_s,
                    "tuning.cascaded.position",
                )?;
                let mut position = Pfc::new(position);
                position.set_model_output(start_m);
                Self::Cascaded {
                    position,
                    speed: Pfc::new(speed),
                    limit,
                }
            }
        })
    }

    /// The strategy this controller runs.
    #[must_use]
    pub fn strategy(&self) -> Strategy {
        match self {
            Self::Industrial { .. } => Strategy::Industrial,
            Self::Pfc { .. } => Strategy::Pfc,
            Self::Composite { .. } => Strategy::CompositePfc,
            Self::Cascaded { .. } => Strategy::CascadedPfc,
        }
    }

    /// The PFC designs of this controller.
    #[must_use]
    pub fn designs(&self) -> Designs {
        match self {
            Self::Industrial { .. } => Designs {
                inner: None,
                outer: None,
            },
            Self::Pfc { pfc, .. } => Designs {
                inner: Some(pfc.design().clone()),
                outer: None,
            },
            Self::Composite { speed, .. } => Designs {
                inner: Some(speed.design().clone()),
                outer: None,
            },
            Self::Cascaded {
                position, speed, ..
            } => Designs {
                inner: Some(speed.design().clone()),
                outer: Some(position.design().clone()),
            },
        }
    }

    /// How many samples of future set-points the controller reads.
    #[must_use]
    pub fn horizon(&self) -> usize {
        match self {
            Self::Industrial { .. } | Self::Composite { .. } => 0,
            Self::Pfc { pfc, .. } => pfc.design().horizon(),
            Self::Cascaded { position, .. } => position.design().horizon(),
        }
    }

    /// The applied (clipped) current for sample `inputs.n` [A]; updates the controller's state.
    pub fn step(&mut self, inputs: &Inputs<'_>) -> f64 {
        let x = inputs.position_m;
        let v = inputs.velocity_m_per_s;
        let x_ref = inputs.position_ref();
        match self {
            Self::Industrial {
                tuning,
                pi,
                model,
                kf,
                limit,
            } => {
                let ff_v = if tuning.velocity_feedforward {
                    inputs.velocity_ref()
                } else {
                    0.0
                };
                let v_ref = tuning.kp_per_s * (x_ref - x) + ff_v;
                let ff_i = if tuning.acceleration_feedforward {
                    (model.mass_kg * inputs.acceleration_ref()
                        + model.viscous_friction_n_s_per_m * inputs.velocity_ref())
                        / *kf
                } else {
                    0.0
                };
                pi.step(v_ref - v, ff_i, *limit)
            }
            Self::Pfc { pfc, limit } => {
                let u = pfc.control(x_ref, inputs.future(pfc.design().setpoint), x);
                let applied = u.clamp(-*limit, *limit);
                pfc.update(applied, x_ref, x, applied != u);
                applied
            }
            Self::Composite {
                kp,
                velocity_feedforward,
                speed,
                limit,
            } => {
                let ff_v = if *velocity_feedforward {
                    inputs.velocity_ref()
                } else {
                    0.0
                };
                let v_ref = *kp * (x_ref - x) + ff_v;
                let u = speed.control(v_ref, Future::Constant, v);
                let applied = u.clamp(-*limit, *limit);
                speed.update(applied, v_ref, v, applied != u);
                applied
            }
            Self::Cascaded {
                position,
                speed,
                limit,
            } => {
                let v_ref = position.control(x_ref, inputs.future(position.design().setpoint), x);
                let u = speed.control(v_ref, Future::Constant, v);
                let applied = u.clamp(-*limit, *limit);
                let clipped = applied != u;
                speed.update(applied, v_ref, v, clipped);
                // The speed reference is the position loop's applied output: its model sees it
                // unchanged; its integral (if any) holds while the inner loop is clipped.
                position.update(v_ref, x_ref, x, clipped);
                applied
            }
        }
    }
}
