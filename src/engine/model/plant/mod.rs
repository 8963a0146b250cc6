//! The flexible axis of the paper's section 2: a two-mass-spring-damper driven by a motor force,
//! with up to three further masses in a chain behind the load (up to four modes).
//!
//! The motor-side mass `m1` carries the force `kf·i`, viscous friction `fv·v1` and Coulomb friction
//! `fc`; the load `m2` hangs on a spring `k` with damper `c`, and each further mass of the
//! [`PlantConfig::chain`] on its own spring and damper from the mass before it. One mass is the end
//! effector, whose position the run reports as the load's (by default the last). The linear part is integrated exactly
//! between samples (zero-order hold of the current, see [`crate::engine::model::discrete`]); Coulomb
//! friction is handled as a hybrid system, slipping or stuck, with the instants where the motor
//! stops or breaks away located by bisection of the exact solution, so that a stopped axis really
//! sticks; a sample whose bisection absolute positions cannot resolve (a motor creeping at the
//! friction threshold far from the origin) is bisected relative to where the motor stood. This
//! module knows nothing of controllers: it is driven by an applied current.

use std::f64::consts::TAU;

use nalgebra::{DMatrix, SMatrix, SVector};

use serde::{Deserialize, Serialize};

use super::discrete::zero_order_hold;
use super::disturbance::Forces;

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

/// The most masses behind the load: four modes in all.
pub const MAX_CHAIN: usize = 3;
/// The most masses of an axis, the motor's included.
pub const MAX_MASSES: usize = MAX_CHAIN + 2;

/// A mode of the axis: its undamped natural frequency \[Hz] and damping ratio [-].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    /// `|λ|/2π` of the mode's eigenvalue `λ` \[Hz].
    pub frequency_hz: f64,
    /// `−Re λ/|λ|` [-].
    pub damping_ratio: f64,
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
}

/// The mechanics of an axis: its masses from the motor along the chain \[kg], the springs between
/// neighbours (`springs[j]` joins masses `j` and `j + 1`: stiffness [N/m], damper [N·s/m]) and
/// which mass is the end effector.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Structure {
    pub masses: Vec<f64>,
    pub springs: Vec<(f64, f64)>,
    pub end_effector: usize,
}

/// The continuous `ẋ = a·x` of the masses and springs of `structure`, viscous friction `fv_n_s_per_m`
/// on the motor, mass `j`'s position at index `slot(j)` and its speed after it (a mass without a
/// slot is held at 0), over `dim` states. Each row sums its springs from the motor's side, so that
/// the two-mass axis's entries are `−k/m1`, `−(c + fv)/m1`, `k/m2`, … to the bit.
pub(crate) fn mechanical_matrix(
    structure: &Structure,
    fv_n_s_per_m: f64,
    slot: &dyn Fn(usize) -> Option<usize>,
    dim: usize,
) -> DMatrix<f64> {
    let mut a = DMatrix::zeros(dim, dim);
    let springs = &structure.springs;
    for (j, &m) in structure.masses.iter().enumerate() {
        let Some(x) = slot(j) else { continue };
        let v = x + 1;
        a[(x, v)] = 1.0;
        let before = j.checked_sub(1).map(|i| (i, springs[i]));
        let after = springs.get(j).map(|&spring| (j + 1, spring));
        let (mut k_sum, mut c_sum) = (0.0, 0.0);
        for (other, (k, c)) in before.into_iter().chain(after) {
            k_sum += k;
            c_sum += c;
            if let Some(xo) = slot(other) {
                a[(v, xo)] = k / m;
                a[(v, xo + 1)] = c / m;
            }
        }
        if j == 0 {
            c_sum += fv_n_s_per_m;
        }
        a[(v, x)] = -k_sum / m;
        a[(v, v)] = -c_sum / m;
    }
    a
}

/// The axis with the motor held at 0: [`mechanical_matrix`] of the masses behind the motor, mass
/// `j`'s position at `2(j − 1)`.
pub(crate) fn clamped_matrix(structure: &Structure) -> DMatrix<f64> {
    let n = structure.masses.len() - 1;
    mechanical_matrix(structure, 0.0, &|j| j.checked_sub(1).map(|i| 2 * i), 2 * n)
}

/// The oscillating modes of `a` (its eigenvalues with a positive imaginary part), lowest first;
/// the rigid body's double zero, which rounding may split into a tiny pair, is none.
fn modes_of(a: &DMatrix<f64>) -> Vec<Mode> {
    let eigenvalues = a.complex_eigenvalues();
    let largest = eigenvalues.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let mut modes: Vec<Mode> = eigenvalues
        .iter()
        .filter(|l| l.im > 1e-9 * l.norm() && l.norm() > 1e-6 * largest)
        .map(|l| Mode {
            frequency_hz: l.norm() / TAU,
            damping_ratio: -l.re / l.norm(),
        })
        .collect();
    modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    modes
}

/// Number of state variables of the largest axis: motor position and speed, end-effector position
/// and speed, actual current, then the position and speed of each other mass.
pub const STATES: usize = 2 * MAX_MASSES + 1;
/// Index of the motor position `x1` \[m] in [`PlantState::x`].
pub const X1: usize = 0;
/// Index of the motor speed `v1` [m/s].
pub const V1: usize = 1;
/// Index of the end effector's position \[m]: the load `x2` of a two-mass axis.
pub const X2: usize = 2;
/// Index of the end effector's speed [m/s]: the load's `v2` of a two-mass axis.
pub const V2: usize = 3;
/// Index of the actual current `i` \[A] (equal to the command with an ideal current loop).
pub const CURRENT: usize = 4;

impl Structure {
    /// The index in [`PlantState::x`] of mass `j`'s position: the motor's [`X1`], the end
    /// effector's [`X2`], the others' from [`CURRENT`]` + 1` on, in the chain's order.
    pub(crate) fn slot(&self, j: usize) -> usize {
        if j == 0 {
            X1
        } else if j == self.end_effector {
            X2
        } else {
            let before = j - 1 - usize::from(self.end_effector < j);
            CURRENT + 1 + 2 * before
        }
    }

    /// The number of states of this axis: two per mass and the current.
    pub(crate) fn states(&self) -> usize {
        2 * self.masses.len() + 1
    }

    /// The modes of these masses and springs free (no friction): [`PlantConfig::free_modes`].
    pub(crate) fn free_modes(&self) -> Vec<Mode> {
        let n = self.masses.len();
        modes_of(&mechanical_matrix(self, 0.0, &|j| Some(2 * j), 2 * n))
    }

    /// Their modes with the first mass held: [`PlantConfig::clamped_modes`].
    pub(crate) fn clamped_modes(&self) -> Vec<Mode> {
        modes_of(&clamped_matrix(self))
    }
}

impl PlantConfig {
    /// The name of each state of the axis, with its unit, in the order of [`PlantState::x`]:
    /// `motor position x1 [m]`, …, `load position x2 [m]` on a two-mass axis, `end effector
    /// position x3 [m]` and `mass 2 position x2 [m]` on a chain whose end effector is `m3`.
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

/// Finest bisection level: events are located within `Te / 2^MAX_LEVEL`.
const MAX_LEVEL: usize = 16;

/// Inputs of the propagators' matrices `g`: the commanded current \[A] and a constant force on the
/// motor \[N] (the dry friction and any disturbing force). A constant force on the end effector
/// \[N], the third input, has its own column, applied only when it is not zero.
const INPUTS: usize = 2;

type Input = [f64; INPUTS];
type State = SVector<f64, STATES>;

/// The index in [`State`] of a propagator's `i`-th state: all of them in order (`full`), or the
/// mechanical ones, [`CURRENT`] left out.
#[inline(always)]
const fn row_of(i: usize, full: bool) -> usize {
    if full || i < CURRENT { i } else { i + 1 }
}

/// One propagator over `S` states, column by column as it is applied: `f`'s columns, `g`'s
/// columns (commanded current, constant motor force) and the constant load force's column.
#[derive(Clone, Copy, Debug)]
struct Columns<const S: usize> {
    f: [[f64; S]; S],
    g: [[f64; S]; INPUTS],
    load: [f64; S],
}

impl<const S: usize> Columns<S> {
    /// The propagator of `S` states (the first ones, or the mechanical ones when not `full`),
    /// from the whole `f` and `gl` (`g`'s two input columns, then the load's).
    fn new<const N: usize>(f: &SMatrix<f64, N, N>, gl: &SMatrix<f64, N, 3>, full: bool) -> Self {
        let rows: [usize; S] = std::array::from_fn(|i| row_of(i, full));
        Self {
            f: std::array::from_fn(|c| rows.map(|r| f[(r, rows[c])])),
            g: std::array::from_fn(|c| rows.map(|r| gl[(r, c)])),
            load: rows.map(|r| gl[(r, 2)]),
        }
    }

    /// `x` propagated with the inputs `u` and the load force `load_n` \[N] held: `f·x + g·u`,
    /// each product summed column after column as nalgebra's matrix product sums it (the
    /// propagator the linear analysis reads is applied to the same bits), then the load's
    /// column when the force is not zero. Inlined into the step, a few dozen instructions every
    /// sample.
    #[inline(always)]
    fn apply(&self, x: &[f64; S], u: Input, load_n: f64) -> [f64; S] {
        let mut next = self.f[0].map(|c| c * x[0]);
        for (column, &value) in self.f[1..].iter().zip(&x[1..]) {
            for (sum, c) in next.iter_mut().zip(column) {
                *sum += c * value;
            }
        }
        for ((sum, g0), g1) in next.iter_mut().zip(&self.g[0]).zip(&self.g[1]) {
            *sum += g0 * u[0] + g1 * u[1];
        }
        if load_n != 0.0 {
            for (sum, c) in next.iter_mut().zip(&self.load) {
                *sum += c * load_n;
            }
        }
        next
    }
}

/// Exact one-interval propagators for one mode (slipping or stuck) at every bisection level, of an
/// axis of `S` states (`M = S − 1` of them mechanical).
#[derive(Clone, Debug)]
struct Propagators<const S: usize, const M: usize> {
    /// `full[l]` propagates over `Te / 2^l`.
    full: Vec<Columns<S>>,
    /// The same for the mechanical states alone, when the current state is the commanded
    /// current (an ideal current loop, whose state the step sets) and feeds none of them: the
    /// terms left out are exact zeros. Not for a lagging current loop, whose current changes
    /// even where it moves nothing (a motor held by dry friction).
    mechanical: Option<Vec<Columns<M>>>,
}

impl<const S: usize, const M: usize> Propagators<S, M> {
    /// The propagators of `ẋ = a·x + b·u` (`S` states) over `period_s / 2^l`, `b`'s columns the
    /// current, the motor force and the load force; `ideal_current` when the current state is
    /// the commanded current.
    fn new(a: &DMatrix<f64>, b: &DMatrix<f64>, period_s: f64, ideal_current: bool) -> Self {
        // One exponential at the finest level, then squaring: F(2h) = F(h)², G(2h) = F(h)G(h) + G(h).
        let finest = zero_order_hold(a, b, period_s / f64::from(1_u32 << MAX_LEVEL));
        let mut f = vec![SMatrix::<f64, S, S>::from_fn(|r, c| finest.f[(r, c)])];
        let mut g = vec![SMatrix::<f64, S, 3>::from_fn(|r, c| finest.g[(r, c)])];
        for _ in 0..MAX_LEVEL {
            let (fl, gl) = (f[f.len() - 1], g[g.len() - 1]);
            f.push(fl * fl);
            g.push(fl * gl + gl);
        }
        f.reverse();
        g.reverse();
        let decoupled = ideal_current
            && f.iter()
                .all(|fl| (0..M).all(|i| fl[(row_of(i, false), CURRENT)] == 0.0));
        let levels = f.iter().zip(&g);
        Self {
            full: levels
                .clone()
                .map(|(fl, gl)| Columns::new(fl, gl, true))
                .collect(),
            mechanical: decoupled
                .then(|| levels.map(|(fl, gl)| Columns::new(fl, gl, false)).collect()),
        }
    }

    /// `x` propagated over `Te / 2^level` with the inputs `u` and the load force `load_n` \[N]
    /// held (inlined like [`Columns::apply`]); the states beyond the axis's are left as they are.
    #[inline(always)]
    fn apply(&self, level: usize, x: &State, input: (Input, f64)) -> State {
        let mut next = *x;
        self.apply_in_place(level, &mut next, input);
        next
    }

    /// [`Self::apply`] in place: `x`'s states of the axis propagated, the others left as they are.
    #[inline(always)]
    fn apply_in_place(&self, level: usize, x: &mut State, (u, load_n): (Input, f64)) {
        match &self.mechanical {
            Some(mechanical) => {
                let part = std::array::from_fn(|i| x[row_of(i, false)]);
                let part = mechanical[level].apply(&part, u, load_n);
                for (i, value) in part.into_iter().enumerate() {
                    x[row_of(i, false)] = value;
                }
            }
            None => {
                let part = std::array::from_fn(|i| x[i]);
                let part = self.full[level].apply(&part, u, load_n);
                x.as_mut_slice()[..S].copy_from_slice(&part);
            }
        }
    }

    /// The one-sample propagator over the `S` states: `f`, and `g`'s three columns.
    fn one_sample(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let p = &self.full[0];
        (
            DMatrix::from_fn(S, S, |r, c| p.f[c][r]),
            DMatrix::from_fn(S, 3, |r, c| p.g.get(c).map_or(p.load[r], |g| g[r])),
        )
    }
}

/// The mechanical states of the largest axis.
const MECHANICAL: usize = STATES - 1;

/// The slipping and the stuck propagators of an axis of `S` states.
#[derive(Clone, Debug)]
struct Modes<const S: usize, const M: usize> {
    slip: Propagators<S, M>,
    stick: Propagators<S, M>,
}

/// An axis's propagators, for its number of states: the run of a two-mass axis steps five, a
/// chain's the fewest that hold it.
#[derive(Clone, Debug)]
enum Body {
    /// Two masses.
    Two(Modes<5, 4>),
    /// Three masses.
    Three(Modes<7, 6>),
    /// Four or five masses (a four-mass axis's last mass is held at rest, uncoupled).
    Five(Modes<STATES, MECHANICAL>),
}

impl Body {
    /// The propagators of the slipping (`matrices[0]`, `[1]`) and the stuck (`[2]`, `[3]`)
    /// axis's `ẋ = a·x + b·u` over `te` \[s].
    fn new(matrices: [&DMatrix<f64>; 4], te: f64, ideal: bool) -> Self {
        fn modes<const S: usize, const M: usize>(
            a: [&DMatrix<f64>; 4],
            te: f64,
            ideal: bool,
        ) -> Modes<S, M> {
            let grown = |m: &DMatrix<f64>, cols: usize| {
                let mut out = DMatrix::zeros(S, cols);
                out.view_mut((0, 0), (m.nrows(), m.ncols())).copy_from(m);
                out
            };
            Modes {
                slip: Propagators::new(&grown(a[0], S), &grown(a[1], 3), te, ideal),
                stick: Propagators::new(&grown(a[2], S), &grown(a[3], 3), te, ideal),
            }
        }
        match matrices[0].nrows() {
            5 => Self::Two(modes(matrices, te, ideal)),
            7 => Self::Three(modes(matrices, te, ideal)),
            _ => Self::Five(modes(matrices, te, ideal)),
        }
    }
}

/// The state of the axis during a simulation. Never stored in a scenario; reset by rebuilding it.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantState {
    /// `[x1, v1, x2, v2, i]`, see [`X1`] and the other indices.
    pub x: SVector<f64, STATES>,
    /// The motor is held by dry friction.
    pub stuck: bool,
    /// Direction of motion while slipping (+1 or -1); the dry friction opposes it.
    direction: f64,
}

/// A checked, discretised axis, ready to be stepped at its sample time.
#[derive(Clone, Debug)]
pub struct Plant {
    body: Body,
    /// The index in the state of `m2`'s position, the far end of the motor's spring.
    m2: usize,
    /// The indices of every mass's position in the state.
    positions: Vec<usize>,
    /// The number of states of this axis (the first ones of [`PlantState::x`]).
    states: usize,
    /// The springs on the end effector: the position index of the mass at the other end, the
    /// stiffness [N/m] and the damper [N·s/m].
    end_effector_springs: Vec<(usize, f64, f64)>,
    /// The end effector's mass, as carried \[kg].
    end_effector_kg: f64,
    k: f64,
    c: f64,
    fv: f64,
    fc: f64,
    kf: f64,
    ideal_current: bool,
    encoder_resolution_m: Option<f64>,
}

impl Plant {
    /// Discretises the axis at `sample_time_s`. The configuration must have been validated.
    #[must_use]
    pub fn new(config: &PlantConfig, sample_time_s: f64) -> Self {
        let m1 = config.m1_kg;
        let k = config.stiffness_n_per_m;
        let c = config.damping_n_s_per_m();
        let fv = config.viscous_friction_n_s_per_m;
        let kf = config.force_constant_n_per_a;
        let structure = config.structure(true);
        let states = structure.states();
        let mut a = mechanical_matrix(&structure, fv, &|j| Some(structure.slot(j)), states);
        let mut b = DMatrix::<f64>::zeros(states, 3);
        let ee = structure.slot(structure.end_effector);
        b[(V1, 1)] = 1.0 / m1;
        b[(ee + 1, 2)] = 1.0 / structure.masses[structure.end_effector];
        match config.current_loop_bandwidth_hz {
            None => b[(V1, 0)] = kf / m1,
            Some(bw) => {
                let wc = TAU * bw;
                a[(V1, CURRENT)] = kf / m1;
                a[(CURRENT, CURRENT)] = -wc;
                b[(CURRENT, 0)] = wc;
            }
        }
        let ideal_current = config.current_loop_bandwidth_hz.is_none();
        // Stuck: the motor neither moves nor accelerates; the load (and a force on it) and the
        // current loop go on.
        let mut a_stuck = a.clone();
        let mut b_stuck = b.clone();
        for row in [X1, V1] {
            a_stuck.row_mut(row).fill(0.0);
            b_stuck.row_mut(row).fill(0.0);
        }
        let body = Body::new([&a, &b, &a_stuck, &b_stuck], sample_time_s, ideal_current);
        let e = structure.end_effector;
        let end_effector_springs = (e.saturating_sub(1)..=e + 1)
            .filter(|&j| j != e && j < structure.masses.len())
            .map(|j| {
                let (k, c) = structure.springs[j.min(e)];
                (structure.slot(j), k, c)
            })
            .collect();
        Self {
            body,
            end_effector_springs,
            end_effector_kg: structure.masses[e],
            m2: structure.slot(1),
            positions: (0..structure.masses.len())
                .map(|j| structure.slot(j))
                .collect(),
            states,
            k,
            c,
            fv,
            fc: config.dry_friction_n,
            kf,
            ideal_current,
            encoder_resolution_m: config.encoder_resolution_m,
        }
    }

    /// The number of states of this axis, the first ones of [`PlantState::x`]: two per mass and
    /// the current.
    #[must_use]
    pub fn states(&self) -> usize {
        self.states
    }

    /// The one-sample zero-order-hold propagator of the slipping axis, `x(n+1) = F x(n) + G u(n)`
    /// over its [`Self::states`] (`[x1, v1, x2, v2, i]` for two masses, then the other masses'
    /// positions and speeds), the inputs `u` the commanded current \[A], a force on the motor
    /// and a force on the end effector \[N]: the very matrices [`Self::step_forced`] applies when
    /// there is no dry friction, for the linear analysis to reproduce the simulation to rounding.
    #[must_use]
    pub fn slip_propagator(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let (f, g) = match &self.body {
            Body::Two(m) => m.slip.one_sample(),
            Body::Three(m) => m.slip.one_sample(),
            Body::Five(m) => m.slip.one_sample(),
        };
        let n = self.states;
        (
            f.view((0, 0), (n, n)).into_owned(),
            g.view((0, 0), (n, 3)).into_owned(),
        )
    }

    /// The states the linear analysis keeps, as indices of [`PlantState::x`]: every state of the
    /// axis but the current when the current loop is ideal (its state is then the command, and
    /// feeds nothing through the propagator).
    #[must_use]
    pub fn analysed_states(&self) -> Vec<usize> {
        (0..self.states)
            .filter(|&i| i != CURRENT || !self.ideal_current)
            .collect()
    }

    /// The force of its springs and dampers on the end effector \[N].
    #[must_use]
    pub fn end_effector_force_n(&self, state: &PlantState) -> f64 {
        let x = &state.x;
        self.end_effector_springs
            .iter()
            .fold(0.0, |sum, &(other, k, c)| {
                sum + (k * (x[other] - x[X2]) + c * (x[other + 1] - x[V2]))
            })
    }

    /// The end effector's acceleration from its springs and dampers, no force applied to it
    /// [m/s²].
    #[must_use]
    pub fn end_effector_acceleration_m_per_s2(&self, state: &PlantState) -> f64 {
        self.end_effector_force_n(state) / self.end_effector_kg
    }

    /// The indices in [`PlantState::x`] of every mass's position, from the motor along the chain.
    #[must_use]
    pub fn positions(&self) -> &[usize] {
        &self.positions
    }

    /// An axis at rest with motor and load at `position_m`, held by dry friction if there is any.
    #[must_use]
    pub fn rest_state(&self, position_m: f64) -> PlantState {
        let mut x = SVector::<f64, STATES>::zeros();
        for &p in &self.positions {
            x[p] = position_m;
        }
        PlantState {
            x,
            stuck: self.fc > 0.0,
            direction: 1.0,
        }
    }

    /// A state with the given `[x1, v1, x2, v2, i]`; the motor counts as stuck when it stands still
    /// and the forces on it do not overcome the dry friction.
    #[must_use]
    pub fn state_from(&self, x: SVector<f64, STATES>, current_a: f64) -> PlantState {
        let moving = x[V1] != 0.0;
        let force = self.motor_force(&x, &Drive::current(current_a));
        let direction = if moving {
            x[V1].signum()
        } else {
            force.signum()
        };
        PlantState {
            x,
            stuck: self.fc > 0.0 && !moving && force.abs() <= self.fc,
            direction,
        }
    }

    /// The motor position as the encoder reports it \[m].
    #[must_use]
    pub fn measure(&self, state: &PlantState) -> f64 {
        self.measure_with_noise(state, 0.0)
    }

    /// The motor position as the encoder reports it with `noise_m` \[m] added before its
    /// rounding \[m].
    #[must_use]
    pub fn measure_with_noise(&self, state: &PlantState, noise_m: f64) -> f64 {
        let x1 = state.x[X1] + noise_m;
        match self.encoder_resolution_m {
            Some(res) => (x1 / res).round() * res,
            None => x1,
        }
    }

    /// The force on the motor mass from everything but dry friction \[N].
    #[inline(always)]
    fn motor_force(&self, x: &SVector<f64, STATES>, drive: &Drive) -> f64 {
        self.motor_force_at(self.m2, x, drive)
    }

    /// [`Self::motor_force`] with `m2`'s position at index `m2` of the state (a constant in a
    /// two-mass axis's loop).
    #[inline(always)]
    fn motor_force_at(&self, m2: usize, x: &SVector<f64, STATES>, drive: &Drive) -> f64 {
        let i = if self.ideal_current {
            drive.current_a
        } else {
            x[CURRENT]
        };
        self.kf * i - self.k * (x[X1] - x[m2]) - self.c * (x[V1] - x[m2 + 1]) - self.fv * x[V1]
            + drive.forces.motor_n
    }

    /// Advances the axis by one sample with the applied current `current_a` held constant.
    #[inline(always)]
    pub fn step(&self, state: &mut PlantState, current_a: f64) {
        self.step_forced(state, current_a, Forces::default());
    }

    /// Advances the axis by one sample with the applied current `current_a` and the disturbing
    /// `forces` held constant.
    // Inlined into the run's loop with the sample's step below: 1.6 % fewer instructions a run
    // than a call (callgrind), now that the law's step is compiled into the loop as well.
    #[inline(always)]
    pub fn step_forced(&self, state: &mut PlantState, current_a: f64, forces: Forces) {
        let drive = Drive { current_a, forces };
        if self.fc == 0.0 {
            state.stuck = false;
            let input = drive.input(0.0);
            match &self.body {
                Body::Two(m) => m.slip.apply_in_place(0, &mut state.x, input),
                Body::Three(m) => m.slip.apply_in_place(0, &mut state.x, input),
                Body::Five(m) => m.slip.apply_in_place(0, &mut state.x, input),
            }
        } else {
            let _ = self.advance_sample(state, &drive);
        }
        if self.ideal_current {
            state.x[CURRENT] = current_a;
        }
    }

    /// One sample of the hybrid axis: the exact solution of the mode it is in, bisected where the
    /// mode changes.
    ///
    /// The bisection first runs on the state as it is, in absolute positions, and its result is
    /// kept wherever it is consistent. It is not always: the axis is translation-invariant (its
    /// forces depend on `x1 − x2`, never on where it stands), but a load creeping by 1e-16 m per
    /// finest interval near 1 m moves by less than the rounding of its absolute position
    /// (1.1e-16 m), so the finer levels see it stand still where the coarser ones see it move and
    /// the halves of an interval contradict it ([`Bisection`]). Left to that, a motor that integral
    /// action holds at the dry-friction threshold stuck and broke away, or bisected down to the
    /// finest level without either, at nearly every one of the 2^16 finest intervals of a sample.
    /// Such a sample is run again on positions relative to the motor's position at its start,
    /// where the creep is resolved at every level: the motor creeps or sticks as the forces say.
    ///
    /// Returns the number of propagations it took.
    #[inline(always)]
    fn advance_sample(&self, state: &mut PlantState, drive: &Drive) -> usize {
        match &self.body {
            Body::Two(m) => self.advance_in(m, state, drive),
            _ => self.advance_chain(state, drive),
        }
    }

    /// [`Self::advance_sample`] of an axis with a chain, kept out of the two-mass axis's loop.
    #[inline(never)]
    fn advance_chain(&self, state: &mut PlantState, drive: &Drive) -> usize {
        match &self.body {
            Body::Three(m) => self.advance_in(m, state, drive),
            Body::Five(m) => self.advance_in(m, state, drive),
            Body::Two(m) => self.advance_in(m, state, drive),
        }
    }

    /// [`Self::advance_sample`] with the propagators `modes` of the axis's size: propagated in
    /// place, the axis's states kept aside for the sample that changes the mode.
    #[inline(always)]
    fn advance_in<const S: usize, const M: usize>(
        &self,
        modes: &Modes<S, M>,
        state: &mut PlantState,
        drive: &Drive,
    ) -> usize {
        let before: [f64; S] = std::array::from_fn(|i| state.x[i]);
        let (propagators, friction) = if state.stuck {
            (&modes.stick, 0.0)
        } else {
            (&modes.slip, -self.fc * state.direction)
        };
        propagators.apply_in_place(0, &mut state.x, drive.input(friction));
        // m2 is the end effector of a two-mass axis, at X2.
        let m2 = if S == 5 { X2 } else { self.m2 };
        if !self.event_at(m2, state, &state.x, drive) {
            return 1;
        }
        let next = state.x;
        state.x.as_mut_slice()[..S].copy_from_slice(&before);
        self.changing_mode(state, drive, next)
    }

    /// [`Self::advance_sample`] of a sample whose one propagation `next` changed the mode (few
    /// do: kept out of the run's loop).
    #[cold]
    #[inline(never)]
    fn changing_mode(&self, state: &mut PlantState, drive: &Drive, next: State) -> usize {
        let start = state.clone();
        let mut absolute = Bisection::strict();
        self.bisect_from(state, drive, 0, next, &mut absolute);
        if !absolute.contradicted {
            return 1 + absolute.propagations;
        }
        *state = start;
        let origin = state.x[X1];
        for &p in &self.positions {
            state.x[p] -= origin;
        }
        let mut relative = Bisection::lenient();
        self.bisect(state, drive, 0, &mut relative);
        for &p in &self.positions {
            state.x[p] += origin;
        }
        1 + absolute.propagations + relative.propagations
    }

    /// `state` propagated over `Te / 2^level` in its mode, `drive` held.
    // Inlined whole into the sample's step: a call here cost some 30 instructions a sample
    // (-4.9 % of a run's, callgrind), more than the step's inlining into the run's loop saves.
    #[inline(always)]
    fn propagate(&self, state: &PlantState, drive: &Drive, level: usize) -> State {
        match &self.body {
            Body::Two(m) => Self::propagate_in(m, state, drive, level, self.fc),
            Body::Three(m) => Self::propagate_in(m, state, drive, level, self.fc),
            Body::Five(m) => Self::propagate_in(m, state, drive, level, self.fc),
        }
    }

    /// [`Self::propagate`] with the propagators `modes` of the axis's size.
    #[inline(always)]
    fn propagate_in<const S: usize, const M: usize>(
        modes: &Modes<S, M>,
        state: &PlantState,
        drive: &Drive,
        level: usize,
        fc: f64,
    ) -> State {
        if state.stuck {
            modes.stick.apply(level, &state.x, drive.input(0.0))
        } else {
            let friction = -fc * state.direction;
            modes.slip.apply(level, &state.x, drive.input(friction))
        }
    }

    /// Whether a mode change happens within the interval that ends in `next`.
    #[inline]
    fn event(&self, state: &PlantState, next: &State, drive: &Drive) -> bool {
        self.event_at(self.m2, state, next, drive)
    }

    /// [`Self::event`] with `m2`'s position at index `m2`.
    #[inline(always)]
    fn event_at(&self, m2: usize, state: &PlantState, next: &State, drive: &Drive) -> bool {
        if state.stuck {
            self.motor_force_at(m2, next, drive).abs() > self.fc
        } else {
            next[V1] * state.direction <= 0.0
        }
    }

    /// Advances over the interval `Te / 2^level`, halving it where the mode changes.
    fn bisect(&self, state: &mut PlantState, drive: &Drive, level: usize, run: &mut Bisection) {
        if run.gave_up() {
            return;
        }
        run.propagations += 1;
        let next = self.propagate(state, drive, level);
        self.bisect_from(state, drive, level, next, run);
    }

    /// [`Self::bisect`] with the interval's propagation `next` already done.
    fn bisect_from(
        &self,
        state: &mut PlantState,
        drive: &Drive,
        level: usize,
        next: SVector<f64, STATES>,
        run: &mut Bisection,
    ) {
        if !self.event(state, &next, drive) {
            state.x = next;
        } else if level == MAX_LEVEL {
            state.x = next;
            self.resolve(state, drive);
            run.changes += 1;
        } else {
            let changes = run.changes;
            self.bisect(state, drive, level + 1, run);
            self.bisect(state, drive, level + 1, run);
            // The interval's end is its second half's end: unless a half changed the mode, they
            // must agree that it changes.
            run.contradicted |= run.changes == changes;
        }
    }

    /// Decides the mode at an event: the motor stops and sticks, reverses, or breaks away.
    fn resolve(&self, state: &mut PlantState, drive: &Drive) {
        state.x[V1] = 0.0;
        let force = self.motor_force(&state.x, drive);
        if force.abs() <= self.fc {
            state.stuck = true;
        } else {
            state.stuck = false;
            state.direction = force.signum();
        }
    }
}

/// What drives the axis over one sample: the applied current and the disturbing forces.
#[derive(Clone, Copy, Debug)]
struct Drive {
    current_a: f64,
    forces: Forces,
}

impl Drive {
    const fn current(current_a: f64) -> Self {
        Self {
            current_a,
            forces: Forces {
                motor_n: 0.0,
                load_n: 0.0,
            },
        }
    }

    /// The propagators' inputs with the dry friction `friction_n` \[N] on the motor, and the
    /// load force \[N].
    fn input(&self, friction_n: f64) -> (Input, f64) {
        (
            [self.current_a, friction_n + self.forces.motor_n],
            self.forces.load_n,
        )
    }
}

/// The bookkeeping of one sample's bisection, and what shows that rounding, not the exact
/// solution, decided it: an interval found to change the mode whose two halves both run without a
/// change. Its end is its second half's end, the same state in exact arithmetic.
#[derive(Debug)]
struct Bisection {
    /// Give up at the first contradiction (absolute positions), or go on (relative ones).
    strict: bool,
    /// Propagations done so far.
    propagations: usize,
    /// Mode changes so far in the sample.
    changes: u64,
    /// A contradiction was found.
    contradicted: bool,
}

impl Bisection {
    const fn strict() -> Self {
        Self {
            strict: true,
            propagations: 0,
            changes: 0,
            contradicted: false,
        }
    }

    const fn lenient() -> Self {
        Self {
            strict: false,
            ..Self::strict()
        }
    }

    const fn gave_up(&self) -> bool {
        self.strict && self.contradicted
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cost of a clean mode change: one propagation per half interval at each level.
    const ONE_CHANGE: usize = 2 * MAX_LEVEL + 1;

    /// A motor held at `held_at_m` just short of breaking away: the current leaves it half the
    /// pull of its load's swing of `amplitude_m` from the friction.
    fn at_the_threshold(
        plant_config: &PlantConfig,
        held_at_m: f64,
        amplitude_m: f64,
    ) -> (SVector<f64, STATES>, f64) {
        let k = plant_config.stiffness_n_per_m;
        let mode = (k / plant_config.load_mass_kg()).sqrt();
        let mut x = SVector::zeros();
        x[X1] = held_at_m;
        x[X2] = held_at_m;
        x[V2] = amplitude_m * mode;
        let current = (plant_config.dry_friction_n - 0.5 * k * amplitude_m)
            / plant_config.force_constant_n_per_a;
        (x, current)
    }

    #[test]
    fn a_motor_creeping_at_the_friction_threshold_costs_a_few_mode_changes_a_sample() {
        let config = PlantConfig::default();
        let plant = Plant::new(&config, 5e-4);
        for held_at in [0.0, 0.9] {
            for amplitude in [1e-12, 1e-11, 1e-10] {
                let (x, current) = at_the_threshold(&config, held_at, amplitude);
                let mut state = plant.state_from(x, current);
                let most = (0..2000)
                    .map(|_| plant.advance_sample(&mut state, &Drive::current(current)))
                    .max()
                    .unwrap_or(0);
                assert!(
                    most <= 4 * ONE_CHANGE,
                    "held at {held_at} m, load swinging by {amplitude} m: {most} propagations in a sample"
                );
            }
        }
    }
}
