//! The owned record of the flexible zoo ([`OwnedRecord`]) and the simulator of what the engine's
//! cannot run ([`ChainAxis`]): an exact zero-order hold of an N-mass chain with a drive's
//! current loop and delay under the engine's stabilising loop ([`Drive`]). Part of
//! `flexible_records.rs`, which builds the zoo's records on it; proved against the engine's
//! simulator and the chain's modes in `tests/flexible_records.rs`. No defect is added here.

use std::f64::consts::TAU;

use nalgebra::{DMatrix, DVector};
use pfc_workbench::engine::identification::{
    DriveSetup, Experiment, ExperimentRecord, LoadSignal, Record,
};
use pfc_workbench::engine::model::plant::{ChainMass, PlantConfig};
use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, Normal};

/// A record as a drive scope exports it, every column sampled every `sample_time_s`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct OwnedRecord {
    /// Time \[s].
    pub(crate) t_s: Vec<f64>,
    /// The excitation added to the current reference \[A]; `None` for an open-loop record,
    /// whose reference is the current itself.
    pub(crate) excitation_a: Option<Vec<f64>>,
    /// The current the drive reports \[A] (before its delay and its current loop).
    pub(crate) current_a: Vec<f64>,
    /// The motor encoder's position \[m].
    pub(crate) motor_pos_m: Vec<f64>,
    /// The load sensor's position \[m].
    pub(crate) load_pos_m: Vec<f64>,
    /// The load accelerometer's acceleration [m/s²].
    pub(crate) load_acc_m_per_s2: Vec<f64>,
    /// Sample time `Te` \[s].
    pub(crate) sample_time_s: f64,
    /// Samples at which the drive clipped the current to its limit.
    pub(crate) saturated_samples: usize,
}

/// Which load column a [`Record`] of an [`OwnedRecord`] carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Load {
    /// The motor alone.
    None,
    /// The load position.
    Position,
    /// The load accelerometer.
    Acceleration,
}

impl OwnedRecord {
    /// The engine's simulated experiment sampled every `sample_time_s`.
    pub(crate) fn of_experiment(record: ExperimentRecord, sample_time_s: f64) -> Self {
        Self {
            t_s: record.t_s,
            excitation_a: Some(record.excitation_a),
            current_a: record.current_a,
            motor_pos_m: record.motor_pos_m,
            load_pos_m: record.load_pos_m,
            load_acc_m_per_s2: record.load_acc_m_per_s2,
            sample_time_s,
            saturated_samples: record.saturated_samples,
        }
    }

    /// The record as the fit takes it, with the `load` column asked for.
    pub(crate) fn record(&self, load: Load) -> Record<'_> {
        Record {
            sample_time_s: self.sample_time_s,
            excitation_a: self.excitation_a.as_deref(),
            current_a: &self.current_a,
            motor_pos_m: &self.motor_pos_m,
            load: match load {
                Load::None => None,
                Load::Position => Some(LoadSignal::Position(&self.load_pos_m)),
                Load::Acceleration => Some(LoadSignal::Acceleration(&self.load_acc_m_per_s2)),
            },
        }
    }
}

/// A spring of a chain between two neighbouring masses: its stiffness [N/m] and damper [N·s/m].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Spring {
    /// Stiffness `k` [N/m], > 0.
    pub(crate) stiffness_n_per_m: f64,
    /// Damper `c` [N·s/m], ≥ 0.
    pub(crate) damper_n_s_per_m: f64,
}

impl Spring {
    /// The spring that holds `mass_kg` at `mode_hz` when the mass before it is held, with the
    /// damping ratio `zeta` of that mode: `k = m·(2π·f)²`, `c = 2ζ·√(k·m)` (the engine's
    /// `ChainMass`).
    pub(crate) fn holding(mass_kg: f64, mode_hz: f64, zeta: f64) -> Self {
        let k = mass_kg * (TAU * mode_hz).powi(2);
        Self {
            stiffness_n_per_m: k,
            damper_n_s_per_m: 2.0 * zeta * (k * mass_kg).sqrt(),
        }
    }
}

/// An axis as a chain of masses `m1 – m2 – … – mN` on springs, the motor force `kf·i` and viscous
/// friction `fv` on `m1` (no dry friction), sampled by an exact zero-order hold (the matrix
/// exponential of the continuous model with the current held over a sample). What a drive adds:
/// a first-order current loop, and a pure delay of whole samples between the current it reports
/// and the force (its computation and its current loop's dead time).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ChainAxis {
    /// The masses from the motor's along the chain \[kg], at least two.
    pub(crate) masses_kg: Vec<f64>,
    /// `springs[j]` joins mass `j` and mass `j + 1`; one fewer than the masses.
    pub(crate) springs: Vec<Spring>,
    /// Viscous friction on the motor [N·s/m].
    pub(crate) viscous_friction_n_s_per_m: f64,
    /// Force constant `kf` [N/A].
    pub(crate) force_constant_n_per_a: f64,
    /// The current loop as a first-order lag of this bandwidth \[Hz]; `None` is ideal.
    pub(crate) current_loop_bandwidth_hz: Option<f64>,
    /// Samples between the reported current and the force it makes (0: none).
    pub(crate) delay_samples: usize,
    /// The mass the load sensor (position and accelerometer) is on, from the motor's (0).
    pub(crate) load_mass: usize,
    /// Motor encoder resolution \[m]: the position is rounded to it; `None` is exact.
    pub(crate) encoder_resolution_m: Option<f64>,
    /// The drive's current limit \[A]: a larger command is clipped to it.
    pub(crate) current_limit_a: f64,
}

/// The stabilising loop and the excitation of a [`ChainAxis`] experiment, as the engine's
/// `Experiment`: a critically damped PD position loop of `loop_bandwidth_hz` on the rigid axis
/// (the loop off at 0 Hz), the excitation added to its current, white noise on the current.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Drive {
    /// The excitation at every sample \[A].
    pub(crate) excitation_a: Vec<f64>,
    /// Bandwidth of the PD loop on the rigid axis \[Hz], ≥ 0.
    pub(crate) loop_bandwidth_hz: f64,
    /// Speed of the loop's ramp [m/s].
    pub(crate) speed_offset_m_per_s: f64,
    /// RMS of white noise added to the applied current \[A], ≥ 0.
    pub(crate) current_noise_a_rms: f64,
    /// Seed of that noise (the engine's: the excitation's seed).
    pub(crate) seed: u64,
    /// Whether the record carries the excitation column (a closed-loop measurement) or only the
    /// current (an open-loop one).
    pub(crate) records_excitation: bool,
    /// Whether the excitation drives the loop's position set-point instead of adding to its
    /// command: the set-point moves by `∫e dt / kd` (so that the loop's command carries about
    /// `e` where the loop is weak) and the record's excitation column is that set-point \[m], the
    /// reference of an indirect estimate. Needs a loop (a bandwidth > 0).
    pub(crate) through_set_point: bool,
}

impl Drive {
    /// The engine's experiment: its excitation, loop, ramp and current noise.
    pub(crate) fn of(experiment: &Experiment) -> Self {
        Self {
            excitation_a: experiment.excitation.signal(),
            loop_bandwidth_hz: experiment.loop_bandwidth_hz,
            speed_offset_m_per_s: experiment.excitation.speed_offset_m_per_s,
            current_noise_a_rms: experiment.current_noise_a_rms,
            seed: experiment.excitation.seed,
            records_excitation: true,
            through_set_point: false,
        }
    }
}

impl ChainAxis {
    /// The engine's axis `plant` (as carried: the extra load on `m2` when it is on), without
    /// its dry friction, the load sensor on its end effector.
    pub(crate) fn of(plant: &PlantConfig) -> Self {
        let mut masses_kg = vec![plant.m1_kg, plant.load_mass_kg()];
        let mut springs = vec![Spring {
            stiffness_n_per_m: plant.stiffness_n_per_m,
            damper_n_s_per_m: plant.damping_n_s_per_m(),
        }];
        for c in &plant.chain {
            masses_kg.push(c.mass_kg);
            springs.push(Spring {
                stiffness_n_per_m: c.stiffness_n_per_m,
                damper_n_s_per_m: c.damping_n_s_per_m(),
            });
        }
        Self {
            masses_kg,
            springs,
            viscous_friction_n_s_per_m: plant.viscous_friction_n_s_per_m,
            force_constant_n_per_a: plant.force_constant_n_per_a,
            current_loop_bandwidth_hz: plant.current_loop_bandwidth_hz,
            delay_samples: 0,
            load_mass: plant.end_effector(),
            encoder_resolution_m: plant.encoder_resolution_m,
            current_limit_a: plant.current_limit_a,
        }
    }

    /// The engine's axis of this chain: its masses, springs (each damper as the damping ratio
    /// `c/(2·√(k·m))` of the mass after it), friction, drive and encoder, the end effector the
    /// load sensor's mass; no dry friction, no extra load. Its delay the engine cannot run.
    pub(crate) fn plant(&self) -> PlantConfig {
        let zeta = |j: usize| {
            let s = self.springs[j];
            s.damper_n_s_per_m / (2.0 * (s.stiffness_n_per_m * self.masses_kg[j + 1]).sqrt())
        };
        PlantConfig {
            m1_kg: self.masses_kg[0],
            m2_kg: self.masses_kg[1],
            extra_load_on: false,
            stiffness_n_per_m: self.springs[0].stiffness_n_per_m,
            damping_ratio: zeta(0),
            viscous_friction_n_s_per_m: self.viscous_friction_n_s_per_m,
            dry_friction_n: 0.0,
            force_constant_n_per_a: self.force_constant_n_per_a,
            current_limit_a: self.current_limit_a,
            current_loop_bandwidth_hz: self.current_loop_bandwidth_hz,
            encoder_resolution_m: self.encoder_resolution_m,
            chain: (2..self.masses_kg.len())
                .map(|j| ChainMass {
                    mass_kg: self.masses_kg[j],
                    stiffness_n_per_m: self.springs[j - 1].stiffness_n_per_m,
                    damping_ratio: zeta(j - 1),
                })
                .collect(),
            end_effector_mass: Some(self.load_mass + 1),
            ..PlantConfig::default()
        }
    }

    /// What the drive tells the fit: its force constant, current loop and limit; the friction
    /// left for the fit to find.
    pub(crate) fn setup(&self) -> DriveSetup {
        DriveSetup {
            force_constant_n_per_a: self.force_constant_n_per_a,
            current_loop_bandwidth_hz: self.current_loop_bandwidth_hz,
            current_limit_a: Some(self.current_limit_a),
            viscous_friction_n_s_per_m: None,
        }
    }

    /// The mechanics `ẋ = a·x` over `[x1, v1, x2, v2, …]` of the masses from `first` on, each
    /// spring to the mass before `first` held at 0, friction `fv` on mass 0 when it moves.
    fn mechanics(&self, first: usize, fv: f64) -> DMatrix<f64> {
        let n = self.masses_kg.len() - first;
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        for j in 0..n {
            a[(2 * j, 2 * j + 1)] = 1.0;
        }
        for (s, spring) in self.springs.iter().enumerate() {
            let (k, c) = (spring.stiffness_n_per_m, spring.damper_n_s_per_m);
            // The slot of mass `s` and `s + 1` in this matrix, `None` when held.
            let slot = |mass: usize| mass.checked_sub(first);
            for (p, q) in [(s, s + 1), (s + 1, s)] {
                let Some(row) = slot(p) else { continue };
                let m = self.masses_kg[p];
                a[(2 * row + 1, 2 * row)] -= k / m;
                a[(2 * row + 1, 2 * row + 1)] -= c / m;
                if let Some(col) = slot(q) {
                    a[(2 * row + 1, 2 * col)] += k / m;
                    a[(2 * row + 1, 2 * col + 1)] += c / m;
                }
            }
        }
        if first == 0 {
            a[(1, 1)] -= fv / self.masses_kg[0];
        }
        a
    }

    /// The continuous model with the drive: the mechanics, then the current's state when the
    /// current loop is not ideal; and the input (the delayed current) column.
    fn continuous(&self) -> (DMatrix<f64>, DVector<f64>) {
        let mech = self.mechanics(0, self.viscous_friction_n_s_per_m);
        let n = mech.nrows();
        let kf_per_m1 = self.force_constant_n_per_a / self.masses_kg[0];
        match self.current_loop_bandwidth_hz {
            None => {
                let mut b = DVector::zeros(n);
                b[1] = kf_per_m1;
                (mech, b)
            }
            Some(bandwidth_hz) => {
                let wc = TAU * bandwidth_hz;
                let mut a = DMatrix::zeros(n + 1, n + 1);
                a.view_mut((0, 0), (n, n)).copy_from(&mech);
                a[(1, n)] = kf_per_m1;
                a[(n, n)] = -wc;
                let mut b = DVector::zeros(n + 1);
                b[n] = wc;
                (a, b)
            }
        }
    }

    /// The zero-order hold of `a`, `b` over `sample_time_s`: `exp([a b; 0 0]·Te)`'s blocks.
    fn hold(
        a: &DMatrix<f64>,
        b: &DVector<f64>,
        sample_time_s: f64,
    ) -> (DMatrix<f64>, DVector<f64>) {
        let n = a.nrows();
        let mut m = DMatrix::zeros(n + 1, n + 1);
        m.view_mut((0, 0), (n, n)).copy_from(a);
        m.view_mut((0, n), (n, 1)).copy_from(b);
        let phi = (m * sample_time_s).exp();
        (
            phi.view((0, 0), (n, n)).into_owned(),
            phi.view((0, n), (n, 1)).column(0).into_owned(),
        )
    }

    /// The modes of the sampled chain free (no friction, `held` false) or with the motor held,
    /// lowest first: each eigenvalue `λ` of the one-sample propagator taken back to `s = ln λ/Te`,
    /// its frequency `|s|/2π` \[Hz] and damping ratio `−Re s/|s|` [-]. Below the Nyquist frequency.
    pub(crate) fn modes(&self, held: bool, sample_time_s: f64) -> Vec<(f64, f64)> {
        let a = self.mechanics(usize::from(held), 0.0);
        let phi = (a * sample_time_s).exp();
        let poles: Vec<_> = phi
            .complex_eigenvalues()
            .iter()
            .map(|l| l.ln() / sample_time_s)
            .collect();
        // The free chain's rigid-body poles at 0, which rounding may split into a tiny pair,
        // are none.
        let largest = poles.iter().map(|s| s.norm()).fold(0.0, f64::max);
        let mut modes: Vec<(f64, f64)> = poles
            .iter()
            .filter(|s| s.im > 1e-9 * s.norm() && s.norm() > 1e-6 * largest)
            .map(|s| (s.norm() / TAU, -s.re / s.norm()))
            .collect();
        modes.sort_by(|x, y| x.0.total_cmp(&y.0));
        modes
    }

    /// The motor encoder's reading of the true position `x_m` \[m].
    fn encoder(&self, x_m: f64) -> f64 {
        match self.encoder_resolution_m {
            Some(res) => (x_m / res).round() * res,
            None => x_m,
        }
    }

    /// The experiment `drive` on this axis from rest at 0 m, sampled every `sample_time_s`, as
    /// the engine's `simulate_experiment` runs it: at each sample the encoder is read, the loop's
    /// command added to the excitation, clipped to the limit, the noise added, and the result
    /// reported as the current; the force is that current `delay_samples` earlier (none before),
    /// through the current loop; the load sensor reads its mass's true position and
    /// acceleration.
    pub(crate) fn simulate(&self, drive: &Drive, sample_time_s: f64) -> OwnedRecord {
        let (a, b) = self.continuous();
        let (ad, bd) = Self::hold(&a, &b, sample_time_s);
        let te = sample_time_s;
        let total: f64 = self.masses_kg.iter().sum();
        let kf = self.force_constant_n_per_a;
        let w = TAU * drive.loop_bandwidth_hz;
        let kp_a_per_m = total * w * w / kf;
        let kd_a_s_per_m = 2.0 * total * w / kf;
        let noise = Normal::new(0.0, drive.current_noise_a_rms).expect("a noise RMS ≥ 0");
        let mut rng = ChaCha8Rng::seed_from_u64(drive.seed);
        let limit = self.current_limit_a;
        let load = 2 * self.load_mass;
        let mut x = DVector::<f64>::zeros(a.nrows());
        let mut previous_m = self.encoder(0.0);
        let mut record = OwnedRecord {
            t_s: Vec::new(),
            excitation_a: drive.records_excitation.then(Vec::new),
            current_a: Vec::new(),
            motor_pos_m: Vec::new(),
            load_pos_m: Vec::new(),
            load_acc_m_per_s2: Vec::new(),
            sample_time_s,
            saturated_samples: 0,
        };
        let mut set_point_m = 0.0;
        for (n, &e) in drive.excitation_a.iter().enumerate() {
            let t = n as f64 * te;
            let measured = self.encoder(x[0]);
            let speed = (measured - previous_m) / te;
            previous_m = measured;
            // The set-point's excursion and speed, and the excitation added to the command.
            let (excursion_m, excursion_speed, added_a, recorded) = if drive.through_set_point {
                set_point_m += e * te / kd_a_s_per_m;
                (set_point_m, e / kd_a_s_per_m, 0.0, set_point_m)
            } else {
                (0.0, 0.0, e, e)
            };
            let reference = drive.speed_offset_m_per_s * t + excursion_m;
            let command = kp_a_per_m * (reference - measured)
                + kd_a_s_per_m * (drive.speed_offset_m_per_s + excursion_speed - speed)
                + added_a;
            let clipped = command.clamp(-limit, limit);
            if clipped != command {
                record.saturated_samples += 1;
            }
            let applied = clipped + noise.sample(&mut rng);
            record.t_s.push(t);
            if let Some(excitation) = &mut record.excitation_a {
                excitation.push(recorded);
            }
            record.current_a.push(applied);
            record.motor_pos_m.push(measured);
            record.load_pos_m.push(x[load]);
            // The accelerometer reads its mass's acceleration from the springs and dampers on it
            // (no drive force acts on a mass behind the motor).
            let acceleration: f64 = (0..a.ncols()).map(|c| a[(load + 1, c)] * x[c]).sum();
            record.load_acc_m_per_s2.push(acceleration);
            let force_current = n
                .checked_sub(self.delay_samples)
                .map_or(0.0, |k| record.current_a[k]);
            x = &ad * &x + &bd * force_current;
        }
        record
    }
}
