//! The mechanics of an axis as matrices: its masses and springs ([`Structure`], at most
//! [`MAX_MASSES`]), the continuous model `ẋ = a·x` of them, free or with the motor held, their
//! oscillating modes ([`Mode`]), and the layout of the state that the run steps (the indices
//! [`X1`], [`V1`], [`X2`], [`V2`], [`CURRENT`] and the other masses after them). The floor of
//! `plant`: it names no other file of it (the configuration builds a [`Structure`]). No sampling
//! here: the propagators discretise these matrices.
use std::f64::consts::TAU;

use nalgebra::DMatrix;

use crate::engine::model::eigen::eigenvalues;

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

/// A mode of the axis: its undamped natural frequency \[Hz] and damping ratio [-].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    /// `|λ|/2π` of the mode's eigenvalue `λ` \[Hz].
    pub frequency_hz: f64,
    /// `−Re λ/|λ|` [-].
    pub damping_ratio: f64,
}

/// The oscillating modes of `a` (its eigenvalues with a positive imaginary part), lowest first;
/// the rigid body's double zero, which rounding may split into a tiny pair, is none. None at all
/// when the eigenvalues cannot be computed ([`eigenvalues`]: an entry not finite, as from the
/// extreme parameters of a fit's trial step).
fn modes_of(a: &DMatrix<f64>) -> Vec<Mode> {
    let eigenvalues = eigenvalues(a).unwrap_or_default();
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

/// The most masses behind the load: four modes in all.
pub const MAX_CHAIN: usize = 3;
/// The most masses of an axis, the motor's included.
pub const MAX_MASSES: usize = MAX_CHAIN + 2;

/// Number of state variables of the largest axis: motor position and speed, end-effector position
/// and speed, actual current, then the position and speed of each other mass.
pub const STATES: usize = 2 * MAX_MASSES + 1;
/// Index of the motor position `x1` \[m] in [`PlantState::x`](super::PlantState::x).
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
    /// The index in [`PlantState::x`](super::PlantState::x) of mass `j`'s position: the motor's
    /// [`X1`], the end effector's [`X2`], the others' from [`CURRENT`]` + 1` on, in the chain's
    /// order.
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
