//! Predictive Functional Control (section 4), one implementation used by every strategy.
//!
//! A [`PfcDesign`] is computed once from a continuous linear model, the sample time and a
//! [`PfcTuning`]: the model is discretised by zero-order hold (eq. 4), the base-function
//! responses (eq. 7) are evaluated at the coincidence points (eq. 6, eq. 14), and the least-squares
//! solution of eq. 6 is folded into the gains `k0`, `km` and `vx` of eq. 12.
//! [`PfcDesign::equations`] writes the loop into a control law, the one definition of the PFC's
//! equations that the simulation steps and the stability view reads; its independent model is fed
//! the applied (saturated) input. The error prediction is flat (`ê(n+i) = e(n)`), as in the paper.
//!
//! Sign convention: with `vx` defined exactly as in eq. 12,
//! `u(n) = k0·(c(n) − yP(n)) + Σ_j v_j·(c(n+h_j) − c(n)) − vxᵀ·xM(n)`; the paper absorbs the minus
//! sign into `vx`.

use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use serde::{Deserialize, Serialize};

use super::law::{Expr, LawBuilder, ReferenceSignal, Windup};
use crate::engine::error::ScenarioError;
use crate::engine::model::discrete::zero_order_hold;

/// Largest model order a PFC design has (the strategies need 1 and 2).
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
    /// Closed-loop rise time \[s]: `α = exp(−3·Te/CLRT)` (eq. 13). Default 0.05 (100·Te), range 2·Te to 10 s.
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
    /// The internal model. Default independent (the paper's).
    pub model: ModelAlignment,
}

/// How a PFC's internal model follows the process.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ModelAlignment {
    /// An independent model, driven by the controller's output alone (the paper's). With an
    /// integrating model it never re-aligns on the process: a mismatch or dry friction leaves a
    /// static error and a slow recovery (the model's slow pole).
    #[default]
    Independent,
    /// A position loop's model whose velocity state is replaced, at every sample, by the speed
    /// measured from the encoder (the standard treatment of an integrating model in PFC
    /// practice): its position still integrates independently, so the error prediction stays
    /// the PFC's, but no speed difference between model and process builds up.
    VelocityRealigned,
}

impl Default for PfcTuning {
    fn default() -> Self {
        Self {
            clrt_s: 0.05,
            coincidence: Coincidence::RuleOfThumb,
            base_functions: 1,
            setpoint: SetpointHandling::Exact,
            integral_gain: 0.0,
            model: ModelAlignment::Independent,
        }
    }
}

impl PfcTuning {
    /// A default tuning with the given rise time \[s].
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
fn rule_of_thumb_points(clrt_s: f64, te_s: f64) -> Vec<u32> {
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
    #[cfg(test)]
    #[must_use]
    fn first_order(gain: f64, tau_s: f64) -> Self {
        Self {
            a: DMatrix::from_element(1, 1, -1.0 / tau_s),
            b: DVector::from_element(1, gain / tau_s),
            c: DVector::from_element(1, 1.0),
        }
    }

    /// Number of states.
    #[must_use]
    fn order(&self) -> usize {
        self.a.nrows()
    }
}

/// The gains of eq. 12 and the discrete model, computed once per parameter change.
#[derive(Clone, Debug, PartialEq)]
pub struct PfcDesign {
    /// `α = exp(−3·Te/CLRT)` (eq. 13).
    pub alpha: f64,
    /// Coincidence points \[samples].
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
    /// Sample time \[s].
    pub te_s: f64,
    /// Set-point handling.
    pub setpoint: SetpointHandling,
    /// Integral gain (0 for none).
    pub integral_gain: f64,
    /// The internal model's alignment.
    pub alignment: ModelAlignment,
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
        // The model padded to MAX_ORDER (zeros beyond its order), for allocation-free loops.
        let f = SMatrix::<f64, MAX_ORDER, MAX_ORDER>::from_fn(|r, c| {
            if r < n && c < n { zoh.f[(r, c)] } else { 0.0 }
        });
        let g = SVector::<f64, MAX_ORDER>::from_fn(|r, _| if r < n { zoh.g[(r, 0)] } else { 0.0 });
        let c_row = SVector::<f64, MAX_ORDER>::from_fn(|r, _| if r < n { model.c[r] } else { 0.0 });
        // Base-function responses y_Bk(h) from zero state, u(i) = i^(k-1).
        let mut y_b = DMatrix::<f64>::zeros(points.len(), nb);
        for k in 0..nb {
            let mut x = SVector::<f64, MAX_ORDER>::zeros();
            let mut next_point = 0;
            for i in 0..h_max {
                let u = if k == 0 {
                    1.0
                } else {
                    f64::from(i).powi(i32::try_from(k).unwrap_or(0))
                };
                x = f * x + g * u;
                if points.get(next_point) == Some(&(i + 1)) {
                    y_b[(next_point, k)] = c_row.dot(&x);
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
        // vx = Σ_j v_j·(C·(F^h_j − I))ᵀ, the powers of F taken in one pass.
        let mut vx_d = SVector::<f64, MAX_ORDER>::zeros();
        let mut power = SMatrix::<f64, MAX_ORDER, MAX_ORDER>::identity();
        let mut reached = 0;
        for (&h, vj) in points.iter().zip(&v) {
            while reached < h {
                power = f * power;
                reached += 1;
            }
            let row =
                (power - SMatrix::<f64, MAX_ORDER, MAX_ORDER>::identity()).transpose() * c_row;
            vx_d += row * *vj;
        }
        let design = Self {
            alpha,
            points,
            v,
            k0,
            km,
            vx: [vx_d[0], vx_d[1]],
            f,
            g,
            c: c_row,
            order: n,
            te_s,
            setpoint: tuning.setpoint,
            integral_gain: tuning.integral_gain,
            alignment: tuning.model,
        };
        if !(design.k0.is_finite() && design.vx.iter().all(|v| v.is_finite())) {
            return Err(ScenarioError::Inconsistent {
                field: format!("{field}.clrt_s"),
                message: "the PFC gains are not finite for this rise time and model".to_owned(),
            });
        }
        Ok(design)
    }

    /// For a first-order model: the time constant of the closed loop with a perfect model \[s],
    /// from its pole `F − G·(k0 + vx)`.
    #[must_use]
    pub fn first_order_closed_loop_time_constant_s(&self) -> f64 {
        let pole = self.f[(0, 0)] - self.g[0] * (self.k0 + self.vx[0]);
        -self.te_s / pole.ln()
    }
}

/// Where a PFC loop's set-point comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Future {
    /// The loop knows nothing of the set-point's future and takes it as constant (an inner loop
    /// fed by an outer one).
    Constant,
    /// The loop reads the planner: the set-points at its coincidence points
    /// ([`SetpointHandling::Exact`]) or the planner's derivatives for the polynomial
    /// approximation.
    Planner,
}

/// What a PFC loop's output drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LoopOutput {
    /// The current: the drive may clip it, and the independent model is fed the applied value.
    Current,
    /// An inner loop's set-point, never clipped: the model is fed the loop's own output.
    Setpoint,
}

impl PfcDesign {
    /// Writes this loop into `law`: eq. 12 with the engine's sign convention,
    /// `u(n) = k0·(c(n) − yP(n)) + Σ_j v_j·(c(n+h_j) − c(n)) − vxᵀ·xM(n) + I(n)` (or `Σ km·c_m`
    /// with polynomial set-points), the independent model `xM(n+1) = F·xM(n) + G·(u_a(n) − I(n))`
    /// fed the applied input `u_a` (the clipped current when the loop drives the current, `u`
    /// itself when it feeds an inner loop; the integral compensates what the model does not
    /// contain, so the model sees the rest),
    /// and the integral action `I(n+1) = I(n) + ki·Te·(c(n) − yP(n))`, held while the current is
    /// clipped. `setpoint` is `c(n)`, `process` is `yP(n)`, and the model's output starts at
    /// `initial_output`. Returns the loop's output `u(n)`.
    #[expect(
        clippy::too_many_arguments,
        reason = "a loop's wiring: its set-point, process output, start and what it drives"
    )]
    pub fn equations(
        &self,
        law: &mut LawBuilder,
        label: &str,
        setpoint: &Expr,
        future: Future,
        process: &Expr,
        initial_output: f64,
        output: LoopOutput,
    ) -> Expr {
        // A position model (position, velocity) re-aligned on the process keeps no velocity
        // state of its own: the measured speed stands in for it wherever it is read.
        let realigned = self.alignment == ModelAlignment::VelocityRealigned && self.order == 2;
        let model: Vec<Option<usize>> = (0..self.order)
            .map(|r| {
                let initial = if r == 0 { initial_output } else { 0.0 };
                (!(realigned && r == 1))
                    .then(|| law.add_state(format!("{label} model state {r}"), initial))
            })
            .collect();
        let measured_speed = realigned.then(|| law.speed_estimate());
        let value = |state: Option<usize>| {
            state.map_or_else(
                || measured_speed.clone().unwrap_or_else(Expr::zero),
                Expr::state,
            )
        };
        let integral =
            (self.integral_gain > 0.0).then(|| law.add_state(format!("{label} integral"), 0.0));
        let integral_now = integral.map_or_else(Expr::zero, Expr::state);
        let future_term = match future {
            Future::Constant => Expr::zero(),
            Future::Planner => self.future_term(law, setpoint),
        };
        let mut vx_term = Expr::zero();
        for (r, &i) in model.iter().enumerate() {
            vx_term = vx_term + value(i) * self.vx[r];
        }
        let error = setpoint.clone() - process.clone();
        let u = law.signal(
            format!("{label} output"),
            error.clone() * self.k0 + future_term - vx_term + integral_now.clone(),
        );
        let model_input = match output {
            LoopOutput::Current => Expr::applied_current(),
            LoopOutput::Setpoint => u.clone(),
        } - integral_now.clone();
        for (r, &i) in model.iter().enumerate() {
            let Some(i) = i else { continue };
            let mut next = model_input.clone() * self.g[r];
            for (c, &j) in model.iter().enumerate() {
                next = next + value(j) * self.f[(r, c)];
            }
            law.set_next(i, next);
        }
        if let Some(i) = integral {
            law.set_next(i, integral_now + error * (self.integral_gain * self.te_s));
            law.integrate(i, Windup::WhileClipped);
        }
        u
    }

    /// The set-point's future in eq. 12: `Σ_j v_j·(c(n+h_j) − c(n))` from the planner's
    /// set-points, or `Σ_m km·c_m` with `c_m = c⁽ᵐ⁾(n)·Teᵐ/m!` from its derivatives.
    fn future_term(&self, law: &mut LawBuilder, setpoint: &Expr) -> Expr {
        let mut term = Expr::zero();
        match self.setpoint {
            SetpointHandling::Exact => {
                for (&h, &vj) in self.points.iter().zip(&self.v) {
                    let ahead = law.reference(ReferenceSignal::Position {
                        ahead_samples: h as usize,
                    });
                    term = term + (ahead - setpoint.clone()) * vj;
                }
            }
            SetpointHandling::Polynomial(degree) => {
                let te = self.te_s;
                let signals = [
                    (ReferenceSignal::Velocity, te),
                    (ReferenceSignal::Acceleration, te * te / 2.0),
                    (ReferenceSignal::Jerk, te * te * te / 6.0),
                ];
                for (m, (signal, scale)) in
                    signals.iter().enumerate().take(usize::from(degree).min(3))
                {
                    term = term + law.reference(*signal) * (self.km[m] * scale);
                }
            }
        }
        term
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::control::law::ControlLaw;
    use crate::engine::model::trajectory::SampledReference;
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

    /// One PFC loop on `design` as a law: set-point `c(n)` read as the reference position,
    /// process output the measurement, current limit `limit`.
    fn single_loop(design: &PfcDesign, future: Future, limit: f64) -> ControlLaw {
        let mut law = LawBuilder::new(design.te_s);
        let c = law.reference(ReferenceSignal::Position { ahead_samples: 0 });
        let u = design.equations(
            &mut law,
            "PFC",
            &c,
            future,
            &Expr::measured(),
            0.0,
            LoopOutput::Current,
        );
        law.finish(u, limit).expect("one loop is a small law")
    }

    /// A constant set-point `value` over `samples` samples.
    fn constant_reference(value: f64, samples: usize) -> SampledReference {
        SampledReference {
            position_m: vec![value; samples],
            velocity_m_per_s: vec![0.0; samples],
            acceleration_m_per_s2: vec![0.0; samples],
            jerk_m_per_s3: vec![0.0; samples],
        }
    }

    /// Closed loop on a process equal to the model, set-point step to 1; output per sample.
    fn step_response(model: &LinearModel, tuning: &PfcTuning, samples: usize) -> Vec<f64> {
        let design = PfcDesign::new(model, tuning, TE, "t").expect("design");
        let (f, g, c) = (design.f, design.g, design.c);
        let law = single_loop(&design, Future::Constant, f64::INFINITY);
        let reference = constant_reference(1.0, samples + 1);
        let mut state = law.rest_state(0.0);
        let mut process = SVector::<f64, MAX_ORDER>::zeros();
        let mut out = Vec::with_capacity(samples);
        for n in 0..samples {
            let y = c.dot(&process);
            let u = law.step(&mut state, y, &reference, n);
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
        let law = single_loop(&design, Future::Planner, f64::INFINITY);
        let model_state = SVector::<f64, 2>::new(0.12, 0.7);
        let y_process = 0.118;
        let setpoints: Vec<f64> = (0..100)
            .map(|i| 0.1 + 0.002 * f64::from(i) + 1e-5 * f64::from(i * i))
            .collect();
        // The law's output equation u = C·xc + D·[y; w] at the model state [0.12, 0.7].
        let reference = SampledReference {
            position_m: setpoints.clone(),
            ..constant_reference(0.0, setpoints.len())
        };
        let inputs: Vec<f64> = std::iter::once(y_process)
            .chain(law.references.iter().map(|r| r.sample(&reference, 0)))
            .collect();
        let u = (&law.c * DVector::from_column_slice(model_state.as_slice()))[0]
            + (&law.d * DVector::from_vec(inputs))[0];

        // Independently: predict free and forced responses by simulation and solve the LS problem.
        let f = design.f;
        let g = design.g;
        let c = design.c;
        let y_model = c.dot(&model_state);
        let points = [17_usize, 25, 50, 70];
        let mut rows = DMatrix::<f64>::zeros(points.len(), 2);
        let mut rhs = DVector::<f64>::zeros(points.len());
        for (j, &h) in points.iter().enumerate() {
            let mut free = model_state;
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
        let reference = SampledReference {
            position_m: samples,
            velocity_m_per_s: vec![v],
            acceleration_m_per_s2: vec![a],
            jerk_m_per_s3: vec![j],
        };
        let first_current = |setpoint: SetpointHandling| {
            let tuning = PfcTuning {
                setpoint,
                ..PfcTuning::default()
            };
            let design = PfcDesign::new(&model, &tuning, TE, "t").expect("design");
            let law = single_loop(&design, Future::Planner, f64::INFINITY);
            law.step(&mut law.rest_state(0.29), 0.29, &reference, 0)
        };
        let u_exact = first_current(SetpointHandling::Exact);
        let u_poly = first_current(SetpointHandling::Polynomial(3));
        assert_relative_eq!(u_exact, u_poly, max_relative = 1e-9);
        let u_linear = first_current(SetpointHandling::Polynomial(1));
        assert!(
            (u_linear - u_exact).abs() > 1e-6,
            "a degree-1 approximation differs"
        );
    }

    #[test]
    fn model_is_fed_the_applied_input() {
        let model = LinearModel::rigid_speed(50.0, 50.0, 20.0);
        let design = PfcDesign::new(&model, &PfcTuning::default(), TE, "t").expect("design");
        let g = design.g;
        let unlimited = single_loop(&design, Future::Constant, f64::INFINITY);
        let reference = constant_reference(10.0, 2);
        let u = unlimited.step(&mut unlimited.rest_state(0.0), 0.0, &reference, 0);
        assert!(u > 1.0, "the step asks for more than the limit");
        let limited = single_loop(&design, Future::Constant, 1.0);
        let mut state = limited.rest_state(0.0);
        let applied = limited.step(&mut state, 0.0, &reference, 0);
        assert_relative_eq!(applied, 1.0);
        assert_relative_eq!(state.states()[0], g[0] * applied, epsilon = 1e-15);
    }
}
