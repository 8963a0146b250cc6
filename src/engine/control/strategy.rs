//! The control strategies of sections 3, 4.3 and 5, each a control law composed of one PFC
//! implementation and the P/PI blocks. What a strategy is called, drawn as and tuned by (key,
//! label, colour, schema rows, auto-tuner knobs, caption, drive terms, C module name) is its
//! descriptor, `engine::scenario::strategies`; this module holds its law alone.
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

use super::filter::{Biquad, DriveFilter, FilterPlace, MAX_SECTIONS, Sections};
use super::industrial::{IndustrialTuning, speed_pi};
use super::law::{ControlLaw, Expr, LawBuilder, LawFilters, ReferenceSignal};
use super::pfc::{Coincidence, Future, LinearModel, LoopOutput, PfcDesign, PfcTuning};
use crate::engine::error::ScenarioError;
use crate::engine::model::plant::PlantConfig;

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
    /// Every strategy, in the paper's order. What each is called, shown as and tuned by is its
    /// descriptor, `engine::scenario::strategies` (`Strategy::descriptor`).
    pub const ALL: &'static [Self] = &[
        Self::Industrial,
        Self::Pfc,
        Self::CascadedPfc,
        Self::CompositePfc,
    ];
}

/// The controllers' rigid model of the axis (eq. 2), by default the unloaded plant. The allowed
/// ranges are the scenario schema's (`engine::scenario::schema`), which checks them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelConfig {
    /// Total moving mass `m_tot` \[kg]. Default 50 (m1 + m2 of the default plant), range 0.1 to 2e4.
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
            mass_kg: plant.rigid_mass_kg(),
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
    /// How the speed PFC is read. Default literal.
    pub speed_loop: SpeedLoopReading,
    /// The speed PFC. Default CLRT 0.075 s (150·Te, the paper's best).
    pub speed: PfcTuning,
}

impl Default for CompositeTuning {
    fn default() -> Self {
        Self {
            kp_per_s: 14.0,
            velocity_feedforward: false,
            speed_loop: SpeedLoopReading::Literal,
            speed: PfcTuning::with_clrt(0.075),
        }
    }
}

/// How the speed PFC of cascaded and composite PFC is read from the paper.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum SpeedLoopReading {
    /// As tuned (the paper's literal text: the eq. 14 coincidence points). On the slow rigid
    /// speed model (`m/fv` = 1 s) that loop closes about 2.5 times slower than its reference
    /// trajectory, against eq. 15's assumption.
    #[default]
    Literal,
    /// The speed loop follows its reference trajectory: one coincidence point one sample ahead
    /// (and one base function), so that the closed loop on the model is the reference trajectory
    /// itself, `τ = CLRT/3`, the assumption of eq. 15. The tuning's coincidence points and base
    /// functions are then not used; its CLRT, set-point handling and integral are.
    FollowsReference,
}

impl SpeedLoopReading {
    /// The speed PFC's tuning under this reading.
    #[must_use]
    fn tuning(self, speed: &PfcTuning) -> PfcTuning {
        match self {
            Self::Literal => speed.clone(),
            Self::FollowsReference => PfcTuning {
                coincidence: Coincidence::Samples(vec![1]),
                base_functions: 1,
                ..speed.clone()
            },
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
    /// How the speed PFC is read. Default literal.
    pub speed_loop: SpeedLoopReading,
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
            speed_loop: SpeedLoopReading::Literal,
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
    /// Each strategy's drive filters. Default none.
    #[serde(skip_serializing_if = "FiltersConfig::is_empty")]
    pub filters: FiltersConfig,
}

/// The scenario section of the drive filters, `tuning.filters`: each strategy's list lies there
/// under its key (`tuning.filters.cascaded_pfc`). The keys are the strategies' descriptors'
/// (`engine::scenario::strategies`), and so is the file form of [`FiltersConfig`]
/// (`engine::scenario::filters`); a law names this section for a list it refuses.
pub const FILTERS_SECTION: &str = "tuning.filters";

/// Each strategy's drive filters, in the order the signal passes them: at most
/// [`MAX_SECTIONS`] second-order sections per strategy, on its speed loop's feedback and its
/// current set-point together. One list per strategy of [`Strategy::ALL`], read and edited by
/// strategy ([`of`](Self::of), [`of_mut`](Self::of_mut)); in a file, a struct whose fields are
/// the strategies' keys, each written only when it holds a filter (`engine::scenario::filters`).
#[derive(Clone, Debug, PartialEq)]
pub struct FiltersConfig {
    /// The lists, at the strategies' places in [`Strategy::ALL`].
    by_strategy: [Vec<DriveFilter>; Strategy::ALL.len()],
    /// The most phase a placed notch may cost at the loop's crossover \[deg]
    /// (`tuning.filters.phase_budget_deg`): a mode whose notch would cost more is left without
    /// one, and the placement says so. Default [`DEFAULT_PHASE_BUDGET_DEG`], 0 to
    /// [`MAX_PHASE_BUDGET_DEG`]; written in a file only when it is not the default.
    pub phase_budget_deg: f64,
}

/// The default phase budget of a notch placement, [`FiltersConfig::phase_budget_deg`] \[deg].
pub const DEFAULT_PHASE_BUDGET_DEG: f64 = 15.0;

/// The largest phase budget a scenario may ask \[deg].
pub const MAX_PHASE_BUDGET_DEG: f64 = 90.0;

impl Default for FiltersConfig {
    fn default() -> Self {
        Self {
            by_strategy: Default::default(),
            phase_budget_deg: DEFAULT_PHASE_BUDGET_DEG,
        }
    }
}

/// [`Strategy::ALL`] is in the order of declaration, so a strategy's discriminant is its place
/// there: the build fails otherwise.
const _: () = {
    let mut i = 0;
    while i < Strategy::ALL.len() {
        assert!(
            Strategy::ALL[i] as usize == i,
            "Strategy::ALL lists the strategies in the order they are declared"
        );
        i += 1;
    }
};

impl FiltersConfig {
    /// Whether no strategy has a filter and the phase budget is the default (nothing to write).
    #[must_use]
    fn is_empty(&self) -> bool {
        self.by_strategy.iter().all(Vec::is_empty)
            && self.phase_budget_deg == DEFAULT_PHASE_BUDGET_DEG
    }

    /// `strategy`'s filters.
    #[must_use]
    pub fn of(&self, strategy: Strategy) -> &[DriveFilter] {
        &self.by_strategy[strategy as usize]
    }

    /// `strategy`'s filters, to edit.
    pub fn of_mut(&mut self, strategy: Strategy) -> &mut Vec<DriveFilter> {
        &mut self.by_strategy[strategy as usize]
    }
}

/// Why a speed-feedback filter is refused where no speed is read.
pub const UNREAD_SPEED: &str = "this controller reads no measured speed (the global PFC reads one \
                                only with the velocity-realigned model): put its filters on the \
                                current set-point";

/// `filters` discretised at `te_s` \[s] as a law runs them: the speed feedback's and the current
/// set-point's sections, each in their order (the scenario's check keeps them at most
/// [`MAX_SECTIONS`] and below the Nyquist frequency).
#[must_use]
pub fn law_filters(filters: &[DriveFilter], te_s: f64) -> LawFilters {
    let at = |place: FilterPlace| -> Vec<Biquad> {
        filters
            .iter()
            .filter(|f| f.place == place)
            .map(|f| f.filter.discretise(te_s))
            .collect()
    };
    LawFilters {
        speed: Sections::new(&at(FilterPlace::SpeedFeedback)),
        current: Sections::new(&at(FilterPlace::CurrentSetpoint)),
    }
}

/// The PFC designs a strategy uses, for display (gains, alpha, points).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Designs {
    /// The loop that outputs the current (global PFC or speed PFC), if it is a PFC.
    pub inner: Option<PfcDesign>,
    /// The position PFC of the cascade.
    pub outer: Option<PfcDesign>,
}

/// A strategy's controller: its control law (the one definition of its equations, stepped by
/// the simulation and read by the stability view) and the PFC designs it was built from.
#[derive(Clone, Debug, PartialEq)]
pub struct Controller {
    /// The strategy.
    pub strategy: Strategy,
    /// Its law.
    pub law: ControlLaw,
    /// Its PFC designs, for display.
    pub designs: Designs,
}

impl Controller {
    /// Builds the controller of `strategy` at rest at `start_m`: the PFC designs from their
    /// tunings and the rigid model, then the strategy's equations.
    ///
    /// # Errors
    /// A PFC whose tuning cannot be designed, naming the tuning field; more than
    /// [`MAX_SECTIONS`] filters, or a filter on a speed the law does not read, naming
    /// [`FILTERS_SECTION`] (a checked scenario names the strategy's own list first).
    pub fn new(
        strategy: Strategy,
        tuning: &TuningConfig,
        model: &ModelConfig,
        plant: &PlantConfig,
        te_s: f64,
        start_m: f64,
    ) -> Result<Self, ScenarioError> {
        let rigid = RigidModel {
            mass_kg: model.mass_kg,
            viscous_n_s_per_m: model.viscous_friction_n_s_per_m,
            force_constant_n_per_a: plant.force_constant_n_per_a,
        };
        let filters = tuning.filters.of(strategy);
        if filters.len() > MAX_SECTIONS {
            return Err(ScenarioError::OutOfRange {
                field: FILTERS_SECTION.to_owned(),
                value: format!("{} filters", filters.len()),
                allowed: format!("at most {MAX_SECTIONS} sections"),
            });
        }
        let mut law = LawBuilder::new(te_s).with_filters(law_filters(filters, te_s));
        let (current, designs) = match strategy {
            Strategy::Industrial => (
                industrial(&mut law, &tuning.industrial, &rigid),
                Designs::default(),
            ),
            Strategy::Pfc => global_pfc(&mut law, &tuning.pfc, &rigid, start_m)?,
            Strategy::CompositePfc => composite_pfc(&mut law, &tuning.composite, &rigid)?,
            Strategy::CascadedPfc => cascaded_pfc(&mut law, &tuning.cascaded, &rigid, start_m)?,
        };
        if law.filters_unread_speed() {
            return Err(ScenarioError::Inconsistent {
                field: FILTERS_SECTION.to_owned(),
                message: UNREAD_SPEED.to_owned(),
            });
        }
        Ok(Self {
            strategy,
            law: law.finish(current, plant.current_limit_a)?,
            designs,
        })
    }

    /// How many samples of future set-points the controller reads.
    #[must_use]
    pub fn horizon(&self) -> usize {
        self.law.horizon()
    }
}

/// The controllers' rigid model of eq. 2 in the units the laws need.
struct RigidModel {
    mass_kg: f64,
    viscous_n_s_per_m: f64,
    force_constant_n_per_a: f64,
}

impl RigidModel {
    fn position(&self) -> LinearModel {
        LinearModel::rigid_position(
            self.mass_kg,
            self.viscous_n_s_per_m,
            self.force_constant_n_per_a,
        )
    }

    fn speed(&self) -> LinearModel {
        LinearModel::rigid_speed(
            self.mass_kg,
            self.viscous_n_s_per_m,
            self.force_constant_n_per_a,
        )
    }
}

/// The speed reference of a P position loop, `kp·(x_ref − y)`, plus the planner's speed when
/// `velocity_feedforward`.
fn p_position_loop(law: &mut LawBuilder, kp_per_s: f64, velocity_feedforward: bool) -> Expr {
    let x_ref = law.reference(ReferenceSignal::Position { ahead_samples: 0 });
    let mut v_ref = (x_ref - Expr::measured()) * kp_per_s;
    if velocity_feedforward {
        v_ref = v_ref + law.reference(ReferenceSignal::Velocity);
    }
    v_ref
}

/// [`Strategy::Industrial`]: P position loop → PI speed loop, with the optional current
/// feed-forward `(m·a_ref + fv·v_ref)/kf` on the rigid model.
fn industrial(law: &mut LawBuilder, t: &IndustrialTuning, rigid: &RigidModel) -> Expr {
    let speed = law.speed_estimate();
    let v_ref = p_position_loop(law, t.kp_per_s, t.velocity_feedforward);
    let mut u = speed_pi(law, &(v_ref - speed), t.kv_a_per_m_per_s, t.integral_time_s);
    if t.acceleration_feedforward {
        let kf = rigid.force_constant_n_per_a;
        let a_ref = law.reference(ReferenceSignal::Acceleration);
        let v_traj = law.reference(ReferenceSignal::Velocity);
        u = u + a_ref * (rigid.mass_kg / kf) + v_traj * (rigid.viscous_n_s_per_m / kf);
    }
    u
}

/// [`Strategy::Pfc`]: one PFC on the rigid position model, reading the planner.
fn global_pfc(
    law: &mut LawBuilder,
    tuning: &PfcTuning,
    rigid: &RigidModel,
    start_m: f64,
) -> Result<(Expr, Designs), ScenarioError> {
    let design = PfcDesign::new(&rigid.position(), tuning, law.sample_time_s(), "tuning.pfc")?;
    let c_now = law.reference(ReferenceSignal::Position { ahead_samples: 0 });
    let u = design.equations(
        law,
        "PFC",
        &c_now,
        Future::Planner,
        &Expr::measured(),
        start_m,
        LoopOutput::Current,
    );
    let designs = Designs {
        inner: Some(design),
        outer: None,
    };
    Ok((u, designs))
}

/// [`Strategy::CompositePfc`]: P position loop → speed PFC on the rigid speed model.
fn composite_pfc(
    law: &mut LawBuilder,
    t: &CompositeTuning,
    rigid: &RigidModel,
) -> Result<(Expr, Designs), ScenarioError> {
    let design = PfcDesign::new(
        &rigid.speed(),
        &t.speed_loop.tuning(&t.speed),
        law.sample_time_s(),
        "tuning.composite.speed",
    )?;
    let speed = law.speed_estimate();
    let v_ref = p_position_loop(law, t.kp_per_s, t.velocity_feedforward);
    let u = design.equations(
        law,
        "speed PFC",
        &v_ref,
        Future::Constant,
        &speed,
        0.0,
        LoopOutput::Current,
    );
    let designs = Designs {
        inner: Some(design),
        outer: None,
    };
    Ok((u, designs))
}

/// [`Strategy::CascadedPfc`]: position PFC on eq. 15 → speed PFC on the rigid speed model. The
/// speed reference is the position loop's own output: its model sees it unchanged; its integral
/// (if any) holds while the inner loop is clipped.
fn cascaded_pfc(
    law: &mut LawBuilder,
    t: &CascadedTuning,
    rigid: &RigidModel,
    start_m: f64,
) -> Result<(Expr, Designs), ScenarioError> {
    let te = law.sample_time_s();
    let speed_design = PfcDesign::new(
        &rigid.speed(),
        &t.speed_loop.tuning(&t.speed),
        te,
        "tuning.cascaded.speed",
    )?;
    let tau = match t.speed_loop_time_constant {
        SpeedLoopTimeConstant::FromDesign => speed_design.first_order_closed_loop_time_constant_s(),
        SpeedLoopTimeConstant::ClrtOverThree => t.speed.clrt_s / 3.0,
    };
    let position_design = PfcDesign::new(
        &LinearModel::speed_loop_position(tau),
        &t.position,
        te,
        "tuning.cascaded.position",
    )?;
    let speed = law.speed_estimate();
    let c_now = law.reference(ReferenceSignal::Position { ahead_samples: 0 });
    let v_ref = position_design.equations(
        law,
        "position PFC",
        &c_now,
        Future::Planner,
        &Expr::measured(),
        start_m,
        LoopOutput::Setpoint,
    );
    let u = speed_design.equations(
        law,
        "speed PFC",
        &v_ref,
        Future::Constant,
        &speed,
        0.0,
        LoopOutput::Current,
    );
    let designs = Designs {
        inner: Some(speed_design),
        outer: Some(position_design),
    };
    Ok((u, designs))
}
