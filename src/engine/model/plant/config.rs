//! The axis as a scenario stores it: the masses, spring, damper, friction, force constant,
//! current loop and encoder of [`PlantConfig`], a chain's further masses ([`ChainMass`]), and
//! what is read from them without a simulation: its figures ([`PlantFigures`]), its modes free
//! and held ([`Mode`]), the periods the scorer averages over, the names of its states. Above
//! `structure`: it builds the axis's [`Structure`] and reads the modes and the state's layout
//! from it. Checked by the scenario's schema; discretised by [`super::Plant`].
use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};

use super::structure::{CURRENT, MAX_CHAIN, Mode, Structure};

/// Physical parameters of the axis, as stored in a scenario (SI units). The allowed ranges are the
/// scenario schema's (`engine::scenario::schema`), which checks them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantConfig {
    /// Motor-side mass `m1`: carriage plus reflected rotor inertia \[kg]. Default 30, range 0.1 to 10 000.
    pub m1_kg: f64,
    /// Load mass `m2` \[kg]. Default 20, range 0.1 to 10 000.
    pub m2_kg: f64,
    /// Whether the extra load is carried (added to `m2` in the plant only). Default `false`.
    pub extra_load_on: bool,
    /// The extra load's mass \[kg], the paper's robustness test. Default 12, range 0 to 10 000.
    pub extra_load_kg: f64,
    /// Spring stiffness `k` between motor and load [N/m]. Default 1.27e5 (the paper's), range 1 to 1e9.
    pub stiffness_n_per_m: f64,
    /// Damping ratio `ζ` of the load mode; the damper is `c = 2ζ·√(k·m2)` with the unloaded `m2`
    /// (a property of the structure, unchanged by the extra load) [-]. Default 0.03, range 0 to 2.
    pub damping_ratio: f64,
    /// Viscous friction `fv` on the motor side [N·s/m]. Default 50, range 0 to 1e5.
    pub viscous_friction_n_s_per_m: f64,
    /// Coulomb (dry) friction `fc` on the motor side \[N]. Default 1 (the paper's "light dry
    /// friction"), range 0 to 1e5.
    pub dry_friction_n: f64,
    /// Motor force constant `kf` [N/A]: force = kf·current. Default 20, range 0.01 to 1e4.
    pub force_constant_n_per_a: f64,
    /// Largest current the drive delivers \[A]; commands beyond it are clipped. Default 30, range 0.01 to 1e5.
    pub current_limit_a: f64,
    /// Bandwidth of the current loop as a first-order lag \[Hz]; `None` is an ideal current loop,
    /// as in the paper. Default `None`, range 1 to 1e6.
    pub current_loop_bandwidth_hz: Option<f64>,
    /// Motor encoder resolution \[m]; the measured position is rounded to it. `None` is an exact
    /// measurement. Default `None`, range 1e-10 to 1e-2.
    pub encoder_resolution_m: Option<f64>,
    /// Further masses behind the load, each on its own spring from the mass before it: a chain
    /// `m1 – m2 – m3 – …`, at most [`MAX_CHAIN`] (four modes in all). Default none (the paper's
    /// two-mass axis).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub chain: Vec<ChainMass>,
    /// Which mass is the end effector, numbered from the motor (`1`) along the chain: the mass
    /// whose position the run reports as the load's, that the ringing and in-position metrics
    /// judge. `None` is the last mass. Default `None`, range 2 to the number of masses.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end_effector_mass: Option<usize>,
}

/// One further mass of the chain behind the load ([`PlantConfig::chain`]), on a spring and
/// damper from the mass before it. The allowed ranges are the scenario schema's
/// (`engine::scenario::schema::CHAIN_FIELDS`), which checks them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ChainMass {
    /// The mass \[kg]. Default 5, range 0.1 to 10 000.
    pub mass_kg: f64,
    /// The spring from the mass before it [N/m]. Default 3.2e5 (a 40 Hz mode of the default 5 kg
    /// held at its base), range 1 to 1e9.
    pub stiffness_n_per_m: f64,
    /// The damping ratio `ζ` of this mass on its spring; the damper is `c = 2ζ·√(k·m)` [-].
    /// Default 0.02, range 0 to 2.
    pub damping_ratio: f64,
}

impl Default for ChainMass {
    fn default() -> Self {
        Self {
            mass_kg: 5.0,
            stiffness_n_per_m: 3.2e5,
            damping_ratio: 0.02,
        }
    }
}

impl ChainMass {
    /// The damper `c = 2ζ·√(k·m)` [N·s/m].
    #[must_use]
    pub fn damping_n_s_per_m(&self) -> f64 {
        2.0 * self.damping_ratio * (self.stiffness_n_per_m * self.mass_kg).sqrt()
    }
}

impl Default for PlantConfig {
    fn default() -> Self {
        Self {
            m1_kg: 30.0,
            m2_kg: 20.0,
            extra_load_on: false,
            extra_load_kg: 12.0,
            stiffness_n_per_m: 1.27e5,
            damping_ratio: 0.03,
            viscous_friction_n_s_per_m: 50.0,
            dry_friction_n: 1.0,
            force_constant_n_per_a: 20.0,
            current_limit_a: 30.0,
            current_loop_bandwidth_hz: None,
            encoder_resolution_m: None,
            chain: Vec::new(),
            end_effector_mass: None,
        }
    }
}

/// Figures derived from a [`PlantConfig`] that an engineer tunes against.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantFigures {
    /// Load mass in the plant, with the extra load when it is on \[kg].
    pub load_mass_kg: f64,
    /// `m1 + m2` with the extra load when it is on \[kg].
    pub total_mass_kg: f64,
    /// Damper coefficient `c` [N·s/m].
    pub damping_n_s_per_m: f64,
    /// Free resonance of the two masses, `√(k(1/m1 + 1/m2))` [rad/s] (`ωn` of eq. 1's denominator
    /// of `H1`, the anti-resonance of the motor-held load is below).
    pub resonance_rad_per_s: f64,
    /// The load mode with the motor held, `√(k/m2)` [rad/s]: the mode that rings when the motor
    /// tracks well (`x2/x1` of eq. 1), and the one the jerk time cancels.
    pub load_mode_rad_per_s: f64,
    /// The jerk time that cancels the load mode, `2π/√(k/m2)` \[s] (eq. 3).
    pub cancelling_jerk_time_s: f64,
}

impl PlantConfig {
    /// Load mass in the plant \[kg]: `m2` plus the extra load when it is on.
    #[must_use]
    pub fn load_mass_kg(&self) -> f64 {
        if self.extra_load_on {
            self.m2_kg + self.extra_load_kg
        } else {
            self.m2_kg
        }
    }

    /// The number of masses: two, and the chain's.
    #[must_use]
    pub fn masses(&self) -> usize {
        2 + self.chain.len()
    }

    /// The end effector's index from the motor (0), along the chain: [`Self::end_effector_mass`]
    /// less one, the last mass by default.
    #[must_use]
    pub fn end_effector(&self) -> usize {
        self.end_effector_mass.map_or(self.masses() - 1, |m| m - 1)
    }

    /// The moving mass a rigid model sees, every mass without the extra load (the mismatch the
    /// designs do not know) \[kg].
    #[must_use]
    pub fn rigid_mass_kg(&self) -> f64 {
        self.chain
            .iter()
            .fold(self.m1_kg + self.m2_kg, |sum, c| sum + c.mass_kg)
    }

    /// The derived figures of this axis.
    #[must_use]
    pub fn figures(&self) -> PlantFigures {
        let m2 = self.load_mass_kg();
        let k = self.stiffness_n_per_m;
        let (resonance, load_mode) = if self.chain.is_empty() {
            ((k * (1.0 / self.m1_kg + 1.0 / m2)).sqrt(), (k / m2).sqrt())
        } else {
            let lowest = |modes: Vec<Mode>| modes.first().map_or(0.0, |m| TAU * m.frequency_hz);
            (lowest(self.free_modes()), lowest(self.clamped_modes(true)))
        };
        PlantFigures {
            load_mass_kg: m2,
            total_mass_kg: self.rigid_mass_kg() + (m2 - self.m2_kg),
            damping_n_s_per_m: self.damping_n_s_per_m(),
            resonance_rad_per_s: resonance,
            load_mode_rad_per_s: load_mode,
            cancelling_jerk_time_s: TAU / load_mode,
        }
    }

    /// The load mode with the motor held, as carried (the extra load included): its frequency
    /// `√(k/m2)/2π` \[Hz] and its damping ratio `c/(2·√(k·m2))` [-], what a shaper is designed for.
    /// With a chain, the lowest of [`Self::clamped_modes`].
    #[must_use]
    pub fn load_mode(&self) -> (f64, f64) {
        if !self.chain.is_empty() {
            return self
                .clamped_modes(true)
                .first()
                .map_or((0.0, 0.0), |m| (m.frequency_hz, m.damping_ratio));
        }
        let m2 = self.load_mass_kg();
        let w = (self.stiffness_n_per_m / m2).sqrt();
        (w / TAU, self.damping_n_s_per_m() / (2.0 * m2 * w))
    }

    /// The load mode of the axis as designed, without the extra load (a mismatch the designs do
    /// not know): `√(k/m2)/2π` \[Hz] and the damping ratio `ζ` [-], what a shaper that follows
    /// the plant is designed for. With a chain, the lowest of its modes with the motor held.
    #[must_use]
    pub fn design_mode(&self) -> (f64, f64) {
        if !self.chain.is_empty() {
            return self
                .clamped_modes(false)
                .first()
                .map_or((0.0, 0.0), |m| (m.frequency_hz, m.damping_ratio));
        }
        (
            (self.stiffness_n_per_m / self.m2_kg).sqrt() / TAU,
            self.damping_ratio,
        )
    }

    /// The damper `c = 2ζ·√(k·m2)` with the unloaded `m2` [N·s/m].
    #[must_use]
    pub fn damping_n_s_per_m(&self) -> f64 {
        2.0 * self.damping_ratio * (self.stiffness_n_per_m * self.m2_kg).sqrt()
    }

    /// The modes of the free axis (the motor free, no friction), as carried: one per spring,
    /// lowest first; the two-mass axis's `√(k(1/m1 + 1/m2))` among them. What the motor's
    /// frequency response shows as resonances.
    #[must_use]
    pub fn free_modes(&self) -> Vec<Mode> {
        self.structure(true).free_modes()
    }

    /// The modes of the axis with the motor held (`x1` fixed), lowest first, as carried
    /// (`carried`: with the extra load when it is on) or as designed: the modes that ring when
    /// the motor tracks well, the two-mass axis's `√(k/m2)`; what the motor's response shows as
    /// anti-resonances.
    #[must_use]
    pub fn clamped_modes(&self, carried: bool) -> Vec<Mode> {
        self.structure(carried).clamped_modes()
    }

    /// The periods of the modes with the motor held above the lowest, as carried \[s], 0 for the
    /// modes a shorter chain does not have: the ringing's further averaging windows.
    #[must_use]
    pub fn further_mode_periods_s(&self) -> [f64; MAX_CHAIN] {
        let mut periods = [0.0; MAX_CHAIN];
        if !self.chain.is_empty() {
            let modes = self.clamped_modes(true);
            for (period, mode) in periods.iter_mut().zip(modes.iter().skip(1)) {
                *period = 1.0 / mode.frequency_hz;
            }
        }
        periods
    }

    /// The masses (the extra load on `m2` when `carried` and it is on) and the springs between
    /// neighbours, each its stiffness and damper.
    pub(crate) fn structure(&self, carried: bool) -> Structure {
        let m2 = if carried {
            self.load_mass_kg()
        } else {
            self.m2_kg
        };
        let mut masses = vec![self.m1_kg, m2];
        let mut springs = vec![(self.stiffness_n_per_m, self.damping_n_s_per_m())];
        for c in &self.chain {
            masses.push(c.mass_kg);
            springs.push((c.stiffness_n_per_m, c.damping_n_s_per_m()));
        }
        Structure {
            masses,
            springs,
            end_effector: self.end_effector(),
        }
    }

    /// The name of each state of the axis, with its unit, in the order of
    /// [`PlantState::x`](super::PlantState::x): `motor position x1 [m]`, …, `load position x2
    /// [m]` on a two-mass axis, `end effector position x3 [m]` and `mass 2 position x2 [m]` on a
    /// chain whose end effector is `m3`.
    #[must_use]
    pub fn state_names(&self) -> Vec<String> {
        let structure = self.structure(false);
        let mut names = vec![String::new(); structure.states()];
        for j in 0..structure.masses.len() {
            let n = j + 1;
            let what = match j {
                0 => "motor".to_owned(),
                _ if j == structure.end_effector && self.chain.is_empty() => "load".to_owned(),
                _ if j == structure.end_effector => "end effector".to_owned(),
                _ => format!("mass {n}"),
            };
            let slot = structure.slot(j);
            names[slot] = format!("{what} position x{n} [m]");
            names[slot + 1] = format!("{what} speed v{n} [m/s]");
        }
        names[CURRENT] = "current i [A]".to_owned();
        names
    }
}
