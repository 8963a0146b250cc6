//! The loop's answer to what disturbs it: forces on the two masses and noise on the encoder.
//!
//! [`DisturbanceLoop`] closes the strategy's linear controller around the flexible axis with the
//! disturbances as inputs, `[force on the motor [N], force on the load [N], encoder noise [m]]`,
//! and the motor position, the load position \[m] and the current \[A] as outputs; the planner's
//! reference is zero (by superposition the disturbance's effect is what a disturbed run adds to
//! the undisturbed one): its time response is what the simulation's disturbed run deviates from
//! its undisturbed one, with the nonlinear elements off, and its frequency responses are the
//! open-loop algebra [`Sensitivities`] reads (from the feedback and the plant alone, cheaper per
//! frequency; the tests hold the two equal).

use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

use super::controller::LinearController;
use super::margins::{BodePoint, bode, refined_maximum};
use super::system::{DiscreteSystem, unit_circle_point};
use crate::engine::model::disturbance::Forces;
use crate::engine::model::plant::{PlantConfig, X1, X2};

/// Input of [`DisturbanceLoop`]: a force on the motor \[N].
pub const MOTOR_FORCE: usize = 0;
/// Input: a force on the load \[N].
pub const LOAD_FORCE: usize = 1;
/// Input: noise added to the measured motor position \[m].
pub const ENCODER_NOISE: usize = 2;
/// Output of [`DisturbanceLoop`]: the motor position `x1` \[m].
pub const MOTOR_POSITION: usize = 0;
/// Output: the load position `x2` \[m].
pub const LOAD_POSITION: usize = 1;
/// Output: the current \[A].
pub const CURRENT_OUT: usize = 2;

/// The flexible axis of [`super::plant_model`] with the disturbing forces as its inputs 1 (on
/// the motor) and 2 (on the load) \[N] after the current \[A], and the load position as its
/// second output: the matrices the simulation steps.
#[must_use]
pub fn plant_model_with_forces(config: &PlantConfig, sample_time_s: f64) -> DiscreteSystem {
    let (f, g) = super::closed_loop::slipping(config, sample_time_s);
    let n = f.nrows();
    let mut out = DMatrix::zeros(2, n);
    out[(0, X1)] = 1.0;
    out[(1, X2)] = 1.0;
    DiscreteSystem {
        a: f,
        b: g,
        c: out,
        d: DMatrix::zeros(2, 3),
        sample_time_s,
    }
}

/// The loop closed around the axis with the disturbances as inputs (see the module's
/// documentation); states the plant's, then the controller's.
#[derive(Clone, Debug, PartialEq)]
pub struct DisturbanceLoop {
    /// The closed-loop realisation: inputs [`MOTOR_FORCE`], [`LOAD_FORCE`], [`ENCODER_NOISE`];
    /// outputs [`MOTOR_POSITION`], [`LOAD_POSITION`], [`CURRENT_OUT`].
    pub system: DiscreteSystem,
}

/// A disturbance's effect over a run, one entry per sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DisturbanceResponse {
    /// Motor position \[m].
    pub motor_pos_m: Vec<f64>,
    /// Load position \[m].
    pub load_pos_m: Vec<f64>,
    /// Current \[A].
    pub current_a: Vec<f64>,
}

impl DisturbanceLoop {
    /// Closes `controller` around `plant` ([`plant_model_with_forces`]).
    #[must_use]
    pub fn new(plant: &DiscreteSystem, controller: &LinearController) -> Self {
        let (np, nc) = (plant.order(), controller.system.order());
        let ctrl = &controller.system;
        let gu = plant.b.column(0);
        let gf = plant.b.columns(1, 2);
        let c1 = plant.c.row(0);
        let c2 = plant.c.row(1);
        let dy = ctrl.d[(0, 0)];
        let by = ctrl.b.column(0);
        let mut a = DMatrix::zeros(np + nc, np + nc);
        a.view_mut((0, 0), (np, np))
            .copy_from(&(&plant.a + gu * c1 * dy));
        a.view_mut((0, np), (np, nc)).copy_from(&(gu * &ctrl.c));
        a.view_mut((np, 0), (nc, np)).copy_from(&(by * c1));
        a.view_mut((np, np), (nc, nc)).copy_from(&ctrl.a);
        let mut b = DMatrix::zeros(np + nc, 3);
        b.view_mut((0, 0), (np, 2)).copy_from(&gf);
        b.view_mut((0, ENCODER_NOISE), (np, 1))
            .copy_from(&(gu * dy));
        b.view_mut((np, ENCODER_NOISE), (nc, 1)).copy_from(&by);
        let mut c = DMatrix::zeros(3, np + nc);
        c.view_mut((MOTOR_POSITION, 0), (1, np)).copy_from(&c1);
        c.view_mut((LOAD_POSITION, 0), (1, np)).copy_from(&c2);
        c.view_mut((CURRENT_OUT, 0), (1, np)).copy_from(&(c1 * dy));
        c.view_mut((CURRENT_OUT, np), (1, nc)).copy_from(&ctrl.c);
        let mut d = DMatrix::zeros(3, 3);
        d[(CURRENT_OUT, ENCODER_NOISE)] = dy;
        Self {
            system: DiscreteSystem {
                a,
                b,
                c,
                d,
                sample_time_s: plant.sample_time_s,
            },
        }
    }

    /// The response from rest to the forces `forces(n)` held over each sample `n` and the encoder
    /// noise `noise_m(n)`, over `samples` samples.
    #[must_use]
    pub fn run(
        &self,
        forces: impl Fn(usize) -> Forces,
        noise_m: impl Fn(usize) -> f64,
        samples: usize,
    ) -> DisturbanceResponse {
        let s = &self.system;
        let mut x = DVector::zeros(s.order());
        let mut out = DisturbanceResponse {
            motor_pos_m: Vec::with_capacity(samples),
            load_pos_m: Vec::with_capacity(samples),
            current_a: Vec::with_capacity(samples),
        };
        for n in 0..samples {
            let f = forces(n);
            let input = DVector::from_column_slice(&[f.motor_n, f.load_n, noise_m(n)]);
            let y = &s.c * &x + &s.d * &input;
            out.motor_pos_m.push(y[MOTOR_POSITION]);
            out.load_pos_m.push(y[LOAD_POSITION]);
            out.current_a.push(y[CURRENT_OUT]);
            x = &s.a * &x + &s.b * &input;
        }
        out
    }

    /// The response from input `input` to output `output` at `frequency_hz`; NaN where the
    /// loop's resolvent is singular.
    #[must_use]
    pub fn response(&self, output: usize, input: usize, frequency_hz: f64) -> Complex<f64> {
        let z = unit_circle_point(frequency_hz, self.system.sample_time_s);
        self.system
            .response_at(z)
            .and_then(|m| m.get((output, input)).copied())
            .unwrap_or(Complex::new(f64::NAN, f64::NAN))
    }
}

/// The loop's sensitivity functions as Bode data on one frequency grid, and their peaks.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sensitivities {
    /// The complementary sensitivity `T = L/(1 + L)`: the share of encoder noise the motor
    /// follows [-].
    pub complementary: Vec<BodePoint>,
    /// The controller effort `KS = K/(1 + L)`: current per unit of encoder noise [A/m] (the
    /// Bode magnitude is `20·log10` of it in A/m).
    pub control_effort: Vec<BodePoint>,
    /// Load force to motor position, closed loop [m/N].
    pub load_force_to_motor: Vec<BodePoint>,
    /// Load force to load position, closed loop [m/N].
    pub load_force_to_load: Vec<BodePoint>,
    /// The peaks.
    pub peaks: SensitivityPeaks,
}

/// A peak of a frequency response: its value and where it is reached.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Peak {
    /// The largest magnitude, in the response's unit (not dB): the largest grid value, each
    /// local maximum refined between its neighbours.
    pub value: f64,
    /// Where it is reached \[Hz].
    pub frequency_hz: f64,
}

/// The peaks of the sensitivity functions (`Ms` is the margins').
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SensitivityPeaks {
    /// `Mt = max|T|` [-].
    pub complementary: Peak,
    /// `max|KS|` [A/m]: the current a unit of encoder noise can cost, at worst.
    pub control_effort_a_per_m: Peak,
    /// The load's largest closed-loop compliance to a force on it [m/N].
    pub load_compliance_m_per_n: Peak,
    /// The motor's largest closed-loop compliance to a force on the load [m/N].
    pub motor_compliance_m_per_n: Peak,
}

/// The loop's feedback and plant, from which the sensitivities are read at any frequency.
#[derive(Clone, Copy, Debug)]
pub struct LoopResponses<'a> {
    /// The feedback `K = u/y` [A/m] (first input and output of the controller).
    pub feedback: &'a DiscreteSystem,
    /// The plant with its force inputs ([`plant_model_with_forces`]).
    pub plant: &'a DiscreteSystem,
}

/// The sensitivities at one frequency.
#[derive(Clone, Copy, Debug)]
struct Point {
    complementary: Complex<f64>,
    control_effort: Complex<f64>,
    to_motor: Complex<f64>,
    to_load: Complex<f64>,
}

impl LoopResponses<'_> {
    /// `T`, `KS` and the load-force responses at `f` \[Hz] from the open-loop algebra (`L = −K·P_u1`,
    /// `x1/F = P_F1/(1 + L)`, `x2/F = P_F2 + P_u2·K·x1/F`, which the tests hold equal to the
    /// closed loop [`DisturbanceLoop`]); NaN where a resolvent is singular.
    fn at(&self, f: f64) -> Point {
        let nan = Complex::new(f64::NAN, f64::NAN);
        let z = unit_circle_point(f, self.plant.sample_time_s);
        let k = self
            .feedback
            .response_at(z)
            .and_then(|m| m.get((0, 0)).copied())
            .unwrap_or(nan);
        let Some(p) = self.plant.response_at(z) else {
            return Point {
                complementary: nan,
                control_effort: nan,
                to_motor: nan,
                to_load: nan,
            };
        };
        let one = Complex::new(1.0, 0.0);
        let l = -(k * p[(0, 0)]);
        let to_motor = p[(0, 2)] / (one + l);
        Point {
            complementary: l / (one + l),
            control_effort: k / (one + l),
            to_motor,
            to_load: p[(1, 2)] + p[(1, 0)] * k * to_motor,
        }
    }
}

impl Sensitivities {
    /// The responses on the grid `freqs` and their peaks.
    #[must_use]
    pub fn new(freqs: &[f64], loop_: &LoopResponses<'_>) -> Self {
        let points: Vec<Point> = freqs.iter().map(|&f| loop_.at(f)).collect();
        let series = |pick: fn(&Point) -> Complex<f64>| -> Vec<Complex<f64>> {
            points.iter().map(pick).collect()
        };
        let t = series(|p| p.complementary);
        let ks = series(|p| p.control_effort);
        let to_motor = series(|p| p.to_motor);
        let to_load = series(|p| p.to_load);
        let peak = |values: &[Complex<f64>], pick: fn(&Point) -> Complex<f64>| {
            let magnitudes: Vec<f64> = values.iter().map(|h| h.norm()).collect();
            let (frequency_hz, value) =
                refined_maximum(freqs, &magnitudes, &|f| pick(&loop_.at(f)).norm());
            Peak {
                value,
                frequency_hz,
            }
        };
        let peaks = SensitivityPeaks {
            complementary: peak(&t, |p| p.complementary),
            control_effort_a_per_m: peak(&ks, |p| p.control_effort),
            load_compliance_m_per_n: peak(&to_load, |p| p.to_load),
            motor_compliance_m_per_n: peak(&to_motor, |p| p.to_motor),
        };
        Self {
            complementary: bode(freqs, &t),
            control_effort: bode(freqs, &ks),
            load_force_to_motor: bode(freqs, &to_motor),
            load_force_to_load: bode(freqs, &to_load),
            peaks,
        }
    }
}
