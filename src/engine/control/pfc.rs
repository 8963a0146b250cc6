//! Predictive Functional Control (section 4), one implementation used by every strategy.
//!
//! A [`PfcDesign`] is computed once from a continuous linear model, the sample time and a
//! [`PfcTuning`]: the model is discretised by zero-order hold (eq. 4), the base-function
//! responses (eq. 7) are evaluated at the coincidence points (eq. 6, eq. 14), and the least-squares
//! solution of eq. 6 is folded into the gains `k0`, `km` and `vx` of eq. 12. A [`Pfc`] runs that
//! design: per sample it costs a few multiply-adds, and its independent model is fed the applied
//! (saturated) input. The error prediction is flat (`ê(n+i) = e(n)`), as in the paper.
//!
//! Sign convention: with `vx` defined exactly as in eq. 12,
//! `u(n) = k0·(c(n) − yP(n)) + Σ_j v_j·(c(n+h_j) − c(n)) − vxᵀ·xM(n)`; the paper absorbs the minus
//! sign into `vx`.

use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use serde::{Deserialize, Serialize};

use crate::engine::error::ScenarioError;
use crate::engine::model::discrete::zero_order_hold;

/// Largest model order a [`Pfc`] runs (the strategies need 1 and 2).
pub const MAX_ORDER: usize = 2;
/// Most coincidence points.
pub const MAX_POINTS: usize = 5;
/// Most base functions.
pub const MAX_BASE_FUNCTIONS: usize = 3;

/// Where the coincidence points lie.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Coincidence {
    /// Eq. 14: `[CLRT/3, CLRT/2, CLRT] / Te`, rounded to whole samples.
    #[default]
    RuleOfThumb,
    /// Explicit points in samples, strictly increasing, 1 to 5 of them, each at least 1.
    Samples(Vec<u32>),
}

/// How the controller sees the future set-point.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum SetpointHandling {
    /// The planner's exact set-points at the coincidence points.
    #[default]
    Exact,
    /// The paper's polynomial approximation (eq. 10-12) of the given degree (0 to 3): the
    /// set-point's Taylor polynomial from the planner's speed, acceleration and jerk.
    Polynomial(u8),
}

/// Tuning of one PFC loop, as stored in a scenario. The allowed ranges are the scenario schema's
/// (`engine::scenario::schema`, one definition for the four tunings), which checks them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PfcTuning {
    /// Closed-loop rise time [s]: `α = exp(−3·Te/CLRT)` (eq. 13). Default 0.05 (100·Te), range 2·Te to 10 s.
    pub clrt_s: f64,
    /// Coincidence points. Default eq. 14.
    pub coincidence: Coincidence,
    /// Number of polynomial base functions `nB` (eq. 7), 1 to 3 and at most the number of
    /// coincidence points. Default 1.
    pub base_functions: u8,
    /// Set-point handling. Default exact.
    pub setpoint: SetpointHandling,
    /// Integral action on the tracking error [output unit per (output unit·s)], 0 for none.
    /// Default 0, range 0 to 1e6.
    pub integral_gain: f64,
}

impl Default for PfcTuning {
    fn default() -> Self {
        Self {
            clrt_s: 0.05,
            coincidence: Coincidence::RuleOfThumb,
            base_functions: 1,
            setpoint: SetpointHandling::Exact,
            integral_gain: 0.0,
        }
    }
}

impl PfcTuning {
    /// A default tuning with the given rise time [s].
    #[must_use]
    pub fn with_clrt(clrt_s: f64) -> Self {
        Self {
            clrt_s,
            ..Self::default()
        }
    }

    /// The coincidence points in samples for the sample time `te_s`.
    #[must_use]
    pub fn points(&self, te_s: f64) -> Vec<u32> {
        match &self.coincidence {
            Coincidence::RuleOfThumb => rule_of_thumb_points(self.clrt_s, te_s),
            Coincidence::Samples(points) => points.clone(),
        }
    }
}

/// Eq. 14: `[CLRT/3, CLRT/2, CLRT] / Te` in whole samples (at least 1, duplicates removed).
#[must_use]
pub fn rule_of_thumb_points(clrt_s: f64, te_s: f64) -> Vec<u32> {
    let mut points: Vec<u32> = [3.0, 2.0, 1.0]
        .iter()
        .map(|d| {
            // In range of u32 by the clamp.
            (clrt_s / d / te_s).round().clamp(1.0, 1e5) as u32
        })
        .collect();
    points.dedup();
    points
}

/// A continuous single-input single-output model `ẋ = A x + B u`, `y = C x`.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearModel {
    /// State matrix, at most [`MAX_ORDER`] square.
    pub a: DMatrix<f64>,
    /// Input column.
    pub b: DVector<f64>,
    /// Output row.
    pub c: DVector<f64>,
}

impl LinearModel {
    /// The rigid position model of eq. 2 from current to position: `kf / (m s² + fv s)`.
    #[must_use]
    pub fn rigid_position(
        mass_kg: f64,
        viscous_n_s_per_m: f64,
        force_constant_n_per_a: f64,
    ) -> Self {
        Self {
            a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, -viscous_n_s_per_m / mass_kg]),
            b: DVector::from_column_slice(&[0.0, force_constant_n_per_a / mass_kg]),
            c: DVector::from_column_slice(&[1.0, 0.0]),
        }
    }

    /// The rigid speed model from current to speed: `kf / (m s + fv)`.
    #[must_use]
    pub fn rigid_speed(mass_kg: f64, viscous_n_s_per_m: f64, force_constant_n_per_a: f64) -> Self {
        Self {
            a: DMatrix::from_element(1, 1, -viscous_n_s_per_m / mass_kg),
            b: DVector::from_element(1, force_constant_n_per_a / mass_kg),
            c: DVector::from_element(1, 1.0),
        }
    }

    /// Eq. 15: position from speed reference with a first-order speed loop, `1 / (s (1 + τ s))`.
    #[must_use]
    pub fn speed_loop_position(tau_s: f64) -> Self {
        Self {
            a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, -1.0 / tau_s]),
            b: DVector::from_column_slice(&[0.0, 1.0 / tau_s]),
            c: DVector::from_column_slice(&[1.0, 0.0]),
        }
    }

    /// A first-order lag `gain / (1 + τ s)`.
    #[must_use]
    pub fn first_order(gain: f64, tau_s: f64) -> Self {
        Self {
            a: DMatrix::from_element(1, 1, -1.0 / tau_s),
            b: DVector::from_element(1, gain / tau_s),
            c: DVector::from_element(1, 1.0),
        }
    }

    /// Number of states.
    #[must_use]
    pub fn order(&self) -> usize {
        self.a.nrows()
    }
}

/// The gains of eq. 12 and the discrete model, computed once per parameter change.
#[derive(Clone, Debug, PartialEq)]
pub struct PfcDesign {
    /// `α = exp(−3·Te/CLRT)` (eq. 13).
    pub alpha: f64,
    /// Coincidence points [samples].
    pub points: Vec<u32>,
    /// Weights `v_j` of the set-point increments at the coincidence points.
    pub v: Vec<f64>,
    /// Gain on the current error `c(n) − yP(n)`.
    pub k0: f64,
    /// `k_m` for m = 1..3, the gains on the set-point's polynomial coefficients.
    pub km: [f64; 3],
    /// State gains `vx` of eq. 12 (padded with zeros to [`MAX_ORDER`]).
    pub vx: [f64; MAX_ORDER],
    /// The discrete model `F` (eq. 4), padded.
    pub f: SMatrix<f64, MAX_ORDER, MAX_ORDER>,
    /// The discrete model `G`, padded.
    pub g: SVector<f64, MAX_ORDER>,
    /// The output row `C`, padded.
    pub c: SVector<f64, MAX_ORDER>,
    /// Number of model states (the rest of `f`, `g`, `c`, `vx` is padding).
    pub order: usize,
    /// Sample time [s].
    pub te_s: f64,
    /// Set-point handling.
    pub setpoint: SetpointHandling,
    /// Integral gain (0 for none).
    pub integral_gain: f64,
}

impl PfcDesign {
    /// Designs the controller of `model` for a validated `tuning` at sample time `te_s`.
    ///
    /// # Errors
    /// [`ScenarioError::Inconsistent`] naming `field` when the base-function responses at the
    /// coincidence points do not determine the control (singular least-squares problem).
    pub fn new(
        model: &LinearModel,
        tuning: &PfcTuning,
        te_s: f64,
        field: &str,
    ) -> Result<Self, ScenarioError> {
        let n = model.order();
        debug_assert!(n <= MAX_ORDER, "model order above MAX_ORDER");
        let zoh = zero_order_hold(
            &model.a,
            &DMatrix::from_column_slice(n, 1, model.b.as_slice()),
            te_s,
        );
        let points = tuning.points(te_s);
        let alpha = (-3.0 * te_s / tuning.clrt_s).exp();
        let nb = usize::from(tuning.base_functions);
        let h_max = points.last().copied().unwrap_or(1);
        // Base-function responses y_Bk(h) from zero state, u(i) = i^(k-1).
        let mut y_b = DMatrix::<f64>::zeros(points.len(), nb);
        for k in 0..nb {
            let mut x = DVector::<f64>::zeros(n);
            let mut next_point = 0;
            for i in 0..h_max {
                let u = if k == 0 {
                    1.0
                } else {
                    f64::from(i).powi(i32::try_from(k).unwrap_or(0))
                };
                x = &zoh.f * &x + zoh.g.column(0) * u;
                if points.get(next_point) == Some(&(i + 1)) {
                    y_b[(next_point, k)] = model.c.dot(&x);
                    next_point += 1;
                }
            }
        }
        let gram = y_b.transpose() * &y_b;
        let inverse = gram
            .try_inverse()
            .filter(|m| m.iter().all(|v| v.is_finite()))
            .ok_or_else(|| ScenarioError::Inconsistent {
                field: format!("{field}.coincidence"),
                message: format!(
                    "the {nb} base functions cannot be fitted at the coincidence points {points:?}: use fewer base functions or more points"
                ),
            })?;
        // v = Y (YᵀY)⁻¹ U_B(0), U_B(0) = [1, 0, 0].
        let v_col = &y_b * inverse.column(0);
        let v: Vec<f64> = v_col.iter().copied().collect();
        let k0 = points
            .iter()
            .zip(&v)
            .map(|(&h, vj)| vj * (1.0 - alpha.powf(f64::from(h))))
            .sum();
        let mut km = [0.0; 3];
        for (m, km) in km.iter_mut().enumerate() {
            let exponent = i32::try_from(m + 1).unwrap_or(1);
            *km = points
                .iter()
                .zip(&v)
                .map(|(&h, vj)| vj * f64::from(h).powi(exponent))
                .sum();
        }
        let mut vx_d = DVector::<f64>::zeros(n);
        for (&h, vj) in points.iter().zip(&v) {
            let fh = zoh.f.pow(h);
            let row = model.c.transpose() * (fh - DMatrix::<f64>::identity(n, n));
            vx_d += row.transpose() * *vj;
        }
        let mut design = Self {
            alpha,
            points,
            v,
            k0,
            km,
            vx: [0.0; MAX_ORDER],
            f: SMatrix::zeros(),
            g: SVector::zeros(),
            c: SVector::zeros(),
            order: n,
            te_s,
            setpoint: tuning.setpoint,
            integral_gain: tuning.integral_gain,
        };
        for r in 0..n {
            design.vx[r] = vx_d[r];
            design.g[r] = zoh.g[(r, 0)];
            design.c[r] = model.c[r];
            for c in 0..n {
                design.f[(r, c)] = zoh.f[(r, c)];
            }
        }
        if !(design.k0.is_finite() && design.vx.iter().all(|v| v.is_finite())) {
            return Err(ScenarioError::Inconsistent {
                field: format!("{field}.clrt_s"),
                message: "the PFC gains are not finite for this rise time and model".to_owned(),
            });
        }
        Ok(design)
    }

    /// For a first-order model: the time constant of the closed loop with a perfect model [s],
    /// from its pole `F − G·(k0 + vx)`.
    #[must_use]
    pub fn first_order_closed_loop_time_constant_s(&self) -> f64 {
        let pole = self.f[(0, 0)] - self.g[0] * (self.k0 + self.vx[0]);
        -self.te_s / pole.ln()
    }

    /// The largest coincidence point [samples]: how far ahead the set-point must be known.
    #[must_use]
    pub fn horizon(&self) -> usize {
        self.points.last().map_or(1, |&h| h as usize)
    }
}

/// What the controller knows of the set-point's future.
#[derive(Clone, Copy, Debug)]
pub enum Future<'a> {
    /// Nothing: the set-point is taken as constant (an inner loop fed by an outer one).
    Constant,
    /// The set-point from now on: `samples[0] = c(n)`, `samples[i] = c(n+i)`, long enough for the
    /// horizon (it is held at its last value beyond the end).
    Samples(&'a [f64]),
    /// The set-point's derivatives now: speed, acceleration and jerk of the set-point signal
    /// [unit/s, unit/s², unit/s³], for the polynomial handling.
    Derivatives([f64; 3]),
}

/// A running PFC loop: a design, its independent model's state and the integral of the error.
#[derive(Clone, Debug)]
pub struct Pfc {
    design: PfcDesign,
    state: SVector<f64, MAX_ORDER>,
    integral: f64,
}

impl Pfc {
    /// A loop at rest; the model output starts at `output` (the position of a position model).
    #[must_use]
    pub fn new(design: PfcDesign) -> Self {
        Self {
            design,
            state: SVector::zeros(),
            integral: 0.0,
        }
    }

    /// The design the loop runs.
    #[must_use]
    pub fn design(&self) -> &PfcDesign {
        &self.design
    }

    /// The model output `yM(n)`.
    #[must_use]
    pub fn model_output(&self) -> f64 {
        self.design.c.dot(&self.state)
    }

    /// Sets the model's state so that its output is `y` (the first state is the output for every
    /// model the strategies use).
    pub fn set_model_output(&mut self, y: f64) {
        self.state[0] = y;
    }

    /// The unsaturated control `u(n)` of eq. 12 plus the integral action, for set-point `c_now`
    /// with `future`, and process output `y_process`.
    #[must_use]
    pub fn control(&self, c_now: f64, future: Future<'_>, y_process: f64) -> f64 {
        let d = &self.design;
        let setpoint_term = match (future, d.setpoint) {
            (Future::Constant, _) => 0.0,
            (Future::Samples(s), SetpointHandling::Exact) => d
                .points
                .iter()
                .zip(&d.v)
                .map(|(&h, vj)| {
                    vj * (s.get(h as usize).or(s.last()).copied().unwrap_or(c_now) - c_now)
                })
                .sum(),
            (Future::Samples(s), SetpointHandling::Polynomial(degree)) => {
                // Derivatives by finite differences of the samples (the planner's own values are
                // passed as Future::Derivatives where available).
                let at = |i: usize| s.get(i).or(s.last()).copied().unwrap_or(c_now);
                let te = d.te_s;
                let d1 = (at(1) - at(0)) / te;
                let d2 = (at(2) - 2.0 * at(1) + at(0)) / (te * te);
                let d3 = (at(3) - 3.0 * at(2) + 3.0 * at(1) - at(0)) / (te * te * te);
                self.polynomial_term([d1, d2, d3], degree)
            }
            (Future::Derivatives(derivs), SetpointHandling::Polynomial(degree)) => {
                self.polynomial_term(derivs, degree)
            }
            (Future::Derivatives(derivs), SetpointHandling::Exact) => {
                self.polynomial_term(derivs, 3)
            }
        };
        let vx_term: f64 = d.vx.iter().zip(self.state.iter()).map(|(a, b)| a * b).sum();
        d.k0 * (c_now - y_process) + setpoint_term - vx_term + self.integral
    }

    /// `Σ k_m c_m` with `c_m = c^(m)(n)·Te^m/m!` up to `degree`.
    fn polynomial_term(&self, derivs: [f64; 3], degree: u8) -> f64 {
        let te = self.design.te_s;
        let coeffs = [
            derivs[0] * te,
            derivs[1] * te * te / 2.0,
            derivs[2] * te * te * te / 6.0,
        ];
        (0..usize::from(degree).min(3))
            .map(|m| self.design.km[m] * coeffs[m])
            .sum()
    }

    /// Advances the model with the input that was really applied (after saturation), and the
    /// integral with the error `c_now − y_process` unless the input was clipped.
    pub fn update(&mut self, applied: f64, c_now: f64, y_process: f64, clipped: bool) {
        let d = &self.design;
        // The integral compensates what the model does not contain: the model sees the rest.
        let model_input = applied - self.integral;
        self.state = d.f * self.state + d.g * model_input;
        if d.integral_gain > 0.0 && !clipped {
            self.integral += d.integral_gain * (c_now - y_process) * d.te_s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const TE: f64 = 5e-4;

    fn tuning(clrt_s: f64, coincidence: Coincidence, base_functions: u8) -> PfcTuning {
        PfcTuning {
            clrt_s,
            coincidence,
            base_functions,
            ..PfcTuning::default()
        }
    }

    /// Closed loop on a process equal to the model, set-point step to 1; output per sample.
    fn step_response(model: &LinearModel, tuning: &PfcTuning, samples: usize) -> Vec<f64> {
        let design = PfcDesign::new(model, tuning, TE, "t").expect("design");
        let (f, g, c) = (design.f, design.g, design.c);
        let mut pfc = Pfc::new(design);
        let mut process = SVector::<f64, MAX_ORDER>::zeros();
        let mut out = Vec::with_capacity(samples);
        for _ in 0..samples {
            let y = c.dot(&process);
            let u = pfc.control(1.0, Future::Constant, y);
            pfc.update(u, 1.0, y, false);
            process = f * process + g * u;
            out.push(c.dot(&process));
        }
        out
    }

    fn time_to_95_pct(response: &[f64]) -> f64 {
        let n = response
            .iter()
            .position(|y| *y >= 0.95)
            .expect("reaches 95 %");
        (n + 1) as f64 * TE
    }

    #[test]
    fn rule_of_thumb_on_matched_first_order_reaches_95_pct_at_clrt() {
        // A first-order process whose own time constant is the reference trajectory's (CLRT/3).
        let clrt = 0.05;
        let model = LinearModel::first_order(2.0, clrt / 3.0);
        let t95 = time_to_95_pct(&step_response(
            &model,
            &tuning(clrt, Coincidence::RuleOfThumb, 1),
            400,
        ));
        assert!(
            (t95 / clrt - 1.0).abs() < 0.1,
            "95 % at {t95} s, CLRT {clrt} s"
        );
    }

    #[test]
    fn one_sample_coincidence_follows_the_reference_trajectory_exactly() {
        // With h = 1 the closed loop is the reference trajectory: y(n) = 1 − αⁿ, whatever the model.
        let clrt = 0.05;
        let model = LinearModel::rigid_speed(50.0, 50.0, 20.0);
        let t = tuning(clrt, Coincidence::Samples(vec![1]), 1);
        let alpha = (-3.0 * TE / clrt).exp();
        let response = step_response(&model, &t, 200);
        for (n, y) in response.iter().enumerate() {
            assert_relative_eq!(*y, 1.0 - alpha.powi(n as i32 + 1), epsilon = 1e-12);
        }
        let t95 = time_to_95_pct(&response);
        assert!((t95 - clrt).abs() <= TE, "95 % at {t95} s, CLRT {clrt} s");
    }

    #[test]
    fn integrator_closed_loop_pole_matches_closed_form() {
        // Model 1/s, one point h: the pole is 1 − (1 − α^h)/h.
        let model = LinearModel {
            a: DMatrix::zeros(1, 1),
            b: DVector::from_element(1, 1.0),
            c: DVector::from_element(1, 1.0),
        };
        let clrt = 0.05;
        for h in [5_u32, 33, 100] {
            let design = PfcDesign::new(
                &model,
                &tuning(clrt, Coincidence::Samples(vec![h]), 1),
                TE,
                "t",
            )
            .expect("design");
            let alpha = design.alpha;
            let pole = 1.0 - (1.0 - alpha.powf(f64::from(h))) / f64::from(h);
            assert_relative_eq!(
                design.first_order_closed_loop_time_constant_s(),
                -TE / pole.ln(),
                max_relative = 1e-9
            );
        }
    }

    #[test]
    fn law_matches_eq_12_solved_by_direct_least_squares() {
        let model = LinearModel::rigid_position(50.0, 50.0, 20.0);
        let t = PfcTuning {
            clrt_s: 0.05,
            coincidence: Coincidence::Samples(vec![17, 25, 50, 70]),
            base_functions: 2,
            ..PfcTuning::default()
        };
        let design = PfcDesign::new(&model, &t, TE, "t").expect("design");
        let mut pfc = Pfc::new(design.clone());
        pfc.state = SVector::<f64, 2>::new(0.12, 0.7);
        let y_process = 0.118;
        let setpoints: Vec<f64> = (0..100)
            .map(|i| 0.1 + 0.002 * f64::from(i) + 1e-5 * f64::from(i * i))
            .collect();
        let u = pfc.control(setpoints[0], Future::Samples(&setpoints), y_process);

        // Independently: predict free and forced responses by simulation and solve the LS problem.
        let f = design.f;
        let g = design.g;
        let c = design.c;
        let y_model = c.dot(&pfc.state);
        let points = [17_usize, 25, 50, 70];
        let mut rows = DMatrix::<f64>::zeros(points.len(), 2);
        let mut rhs = DVector::<f64>::zeros(points.len());
        for (j, &h) in points.iter().enumerate() {
            let mut free = pfc.state;
            let mut forced = [SVector::<f64, 2>::zeros(); 2];
            for i in 0..h {
                free = f * free;
                forced[0] = f * forced[0] + g;
                forced[1] = f * forced[1] + g * i as f64;
            }
            rows[(j, 0)] = c.dot(&forced[0]);
            rows[(j, 1)] = c.dot(&forced[1]);
            let reference = setpoints[h] - design.alpha.powi(h as i32) * (setpoints[0] - y_process);
            rhs[j] = reference - c.dot(&free) - (y_process - y_model);
        }
        let mu = rows
            .svd(true, true)
            .solve(&rhs, 1e-14)
            .expect("least squares");
        assert_relative_eq!(u, mu[0], max_relative = 1e-9);
    }

    #[test]
    fn cubic_polynomial_setpoint_equals_exact_setpoints() {
        // For a set-point that is a cubic in time, its Taylor polynomial is exact, so eq. 12's
        // Σ k_m c_m equals the exact Σ v_j (c(n+h_j) − c(n)).
        let model = LinearModel::rigid_position(50.0, 50.0, 20.0);
        let (c0, v, a, j) = (0.3, 1.2, -3.0, 40.0);
        let at = |t: f64| c0 + v * t + a * t * t / 2.0 + j * t * t * t / 6.0;
        let samples: Vec<f64> = (0..=100).map(|i| at(f64::from(i) * TE)).collect();
        let exact =
            Pfc::new(PfcDesign::new(&model, &PfcTuning::default(), TE, "t").expect("design"));
        let poly_tuning = PfcTuning {
            setpoint: SetpointHandling::Polynomial(3),
            ..PfcTuning::default()
        };
        let poly = Pfc::new(PfcDesign::new(&model, &poly_tuning, TE, "t").expect("design"));
        let u_exact = exact.control(c0, Future::Samples(&samples), 0.29);
        let u_poly = poly.control(c0, Future::Derivatives([v, a, j]), 0.29);
        assert_relative_eq!(u_exact, u_poly, max_relative = 1e-9);
        let u_linear = Pfc::new(
            PfcDesign::new(
                &model,
                &PfcTuning {
                    setpoint: SetpointHandling::Polynomial(1),
                    ..PfcTuning::default()
                },
                TE,
                "t",
            )
            .expect("design"),
        )
        .control(c0, Future::Derivatives([v, a, j]), 0.29);
        assert!(
            (u_linear - u_exact).abs() > 1e-6,
            "a degree-1 approximation differs"
        );
    }

    #[test]
    fn model_is_fed_the_applied_input() {
        let model = LinearModel::rigid_speed(50.0, 50.0, 20.0);
        let design = PfcDesign::new(&model, &PfcTuning::default(), TE, "t").expect("design");
        let (f, g) = (design.f, design.g);
        let mut pfc = Pfc::new(design);
        let u = pfc.control(10.0, Future::Constant, 0.0);
        let applied = u.clamp(-1.0, 1.0);
        pfc.update(applied, 10.0, 0.0, true);
        assert_relative_eq!(
            pfc.model_output(),
            (f * SVector::zeros() + g * applied)[0],
            epsilon = 1e-15
        );
        assert!(u > 1.0, "the step asks for more than the limit");
    }
}
