//! Discrete linear systems: state-space realisations, their frequency responses, poles and
//! rational transfer functions.

use std::f64::consts::{PI, TAU};

use nalgebra::linalg::balancing::balance_parlett_reinsch;
use nalgebra::{Complex, DMatrix};
use serde::Serialize;

use crate::engine::error::ScenarioError;
use crate::engine::model::eigen::eigenvalues_within;

/// `z = e^{j·2π·f·Te}`, exactly `−1` at Nyquist so that responses there are exactly real.
#[must_use]
pub fn unit_circle_point(frequency_hz: f64, te_s: f64) -> Complex<f64> {
    let theta = TAU * frequency_hz * te_s;
    if (theta - PI).abs() <= 1e-12 * PI {
        Complex::new(-1.0, 0.0)
    } else {
        Complex::from_polar(1.0, theta)
    }
}

/// A named signal of a state-space export: its name and its SI unit.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct NamedSignal {
    /// What it is, e.g. `motor position y`.
    pub name: String,
    /// Its SI unit, e.g. `m`.
    pub unit: String,
}

impl NamedSignal {
    /// A signal named `name` in `unit`.
    #[must_use]
    pub fn new(name: impl Into<String>, unit: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            unit: unit.into(),
        }
    }
}

/// A [`DiscreteSystem`] as another tool rebuilds it (python-control's `ss(A, B, C, D, dt)`,
/// MATLAB's `ss(A, B, C, D, Ts)`): the matrices row by row, the sample time, and the names and
/// units of its inputs, outputs and states.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StateSpaceExport {
    /// `A`, row by row (order × order).
    pub a: Vec<Vec<f64>>,
    /// `B`, row by row (order × inputs).
    pub b: Vec<Vec<f64>>,
    /// `C`, row by row (outputs × order).
    pub c: Vec<Vec<f64>>,
    /// `D`, row by row (outputs × inputs).
    pub d: Vec<Vec<f64>>,
    /// The sample time \[s].
    pub sample_time_s: f64,
    /// The inputs, in the order of `B`'s and `D`'s columns.
    pub inputs: Vec<NamedSignal>,
    /// The outputs, in the order of `C`'s and `D`'s rows.
    pub outputs: Vec<NamedSignal>,
    /// The states, in the order of `A`'s rows.
    pub states: Vec<String>,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// A discrete linear system `x(n+1) = A x + B u`, `y = C x + D u`.
#[derive(Clone, Debug, PartialEq)]
pub struct DiscreteSystem {
    /// State matrix `A` (order × order).
    pub a: DMatrix<f64>,
    /// Input matrix `B` (order × inputs).
    pub b: DMatrix<f64>,
    /// Output matrix `C` (outputs × order).
    pub c: DMatrix<f64>,
    /// Feed-through `D` (outputs × inputs).
    pub d: DMatrix<f64>,
    /// Sample time `Te` \[s].
    pub sample_time_s: f64,
}

impl DiscreteSystem {
    /// The system as another tool rebuilds it, with the names and units given.
    #[must_use]
    pub fn export(
        &self,
        inputs: Vec<NamedSignal>,
        outputs: Vec<NamedSignal>,
        states: Vec<String>,
    ) -> StateSpaceExport {
        StateSpaceExport {
            a: rows(&self.a),
            b: rows(&self.b),
            c: rows(&self.c),
            d: rows(&self.d),
            sample_time_s: self.sample_time_s,
            inputs,
            outputs,
            states,
        }
    }

    /// Number of states.
    #[must_use]
    pub fn order(&self) -> usize {
        self.a.nrows()
    }

    /// Number of inputs.
    #[must_use]
    pub fn inputs(&self) -> usize {
        self.b.ncols()
    }

    /// Number of outputs.
    #[must_use]
    fn outputs(&self) -> usize {
        self.c.nrows()
    }

    /// The subsystem from the inputs `columns` to every output.
    #[must_use]
    pub fn with_inputs(&self, columns: std::ops::Range<usize>) -> Self {
        let cols: Vec<usize> = columns.collect();
        Self {
            a: self.a.clone(),
            b: self.b.select_columns(cols.iter()),
            c: self.c.clone(),
            d: self.d.select_columns(cols.iter()),
            sample_time_s: self.sample_time_s,
        }
    }

    /// The transfer matrix `C (zI − A)⁻¹ B + D` at the complex point `z`; `None` when `z` is an
    /// eigenvalue of `A`.
    #[must_use]
    pub fn response_at(&self, z: Complex<f64>) -> Option<DMatrix<Complex<f64>>> {
        let d = self.d.map(|v| Complex::new(v, 0.0));
        if self.order() == 0 {
            return Some(d);
        }
        let n = self.order();
        let resolvent = DMatrix::<Complex<f64>>::from_fn(n, n, |r, c| {
            let diagonal = if r == c { z } else { Complex::new(0.0, 0.0) };
            diagonal - self.a[(r, c)]
        });
        let x = resolvent
            .lu()
            .solve(&self.b.map(|v| Complex::new(v, 0.0)))?;
        let response = self.c.map(|v| Complex::new(v, 0.0)) * x + d;
        response.iter().all(|v| v.is_finite()).then_some(response)
    }

    /// The frequency response at `frequency_hz` (`z = e^{jωTe}`); `None` at a pole on the unit
    /// circle.
    #[must_use]
    pub fn frequency_response(&self, frequency_hz: f64) -> Option<DMatrix<Complex<f64>>> {
        self.response_at(unit_circle_point(frequency_hz, self.sample_time_s))
    }

    /// The eigenvalues of `A` (the poles of the realisation), from a balanced real Schur form.
    ///
    /// # Errors
    /// [`ScenarioError::Inconsistent`] if the Schur iteration does not converge.
    pub fn poles(&self) -> Result<Vec<Complex<f64>>, ScenarioError> {
        eigenvalues(&self.a)
    }

    /// The rational transfer function from input `input` to output `output`, in powers of `z`.
    ///
    /// # Errors
    /// As [`DiscreteSystem::poles`]; [`ScenarioError::Inconsistent`] for an input or output that
    /// does not exist.
    pub fn transfer_function(
        &self,
        input: usize,
        output: usize,
    ) -> Result<TransferFunction, ScenarioError> {
        if input >= self.inputs() || output >= self.outputs() {
            return Err(inconsistent(
                "linear",
                format!(
                    "no path from input {input} to output {output} in a system with {} inputs and {} outputs",
                    self.inputs(),
                    self.outputs()
                ),
            ));
        }
        let b = self.b.column(input).into_owned();
        let c = self.c.row(output).into_owned();
        let d = self.d[(output, input)];
        let denominator = characteristic_polynomial(&self.a)?;
        let mut numerator: Vec<f64> = denominator.iter().map(|p| d * p).collect();
        let bc = &b * &c;
        let bc_size = bc.amax();
        if bc_size > 0.0 {
            // det(zI − A + κ b c) − det(zI − A) = κ · c adj(zI − A) b (rank-one update): with κ
            // chosen so that κ b c is as large as A, the difference loses no digits.
            let kappa = self.a.amax().max(1.0) / bc_size;
            let perturbed = characteristic_polynomial(&(&self.a - bc * kappa))?;
            for ((n, p), q) in numerator.iter_mut().zip(&perturbed).zip(&denominator) {
                *n += (p - q) / kappa;
            }
        }
        Ok(TransferFunction {
            numerator,
            denominator,
        })
    }
}

/// A rational transfer function `N(z)/D(z)`, coefficients in descending powers of `z`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TransferFunction {
    /// `N(z)`, same length as the denominator (leading coefficients may be zero).
    pub numerator: Vec<f64>,
    /// `D(z)`, monic: the characteristic polynomial of the realisation.
    pub denominator: Vec<f64>,
}

impl TransferFunction {
    /// `N(z)/D(z)` at `z`.
    #[must_use]
    pub fn evaluate(&self, z: Complex<f64>) -> Complex<f64> {
        let horner = |p: &[f64]| {
            p.iter()
                .fold(Complex::new(0.0, 0.0), |acc, &coef| acc * z + coef)
        };
        horner(&self.numerator) / horner(&self.denominator)
    }
}

/// Eigenvalues of a real square matrix from a balanced real Schur form
/// ([`eigenvalues_within`], up to 100 000 QR iterations).
pub(crate) fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, ScenarioError> {
    let mut balanced = a.clone();
    if a.is_square() && a.iter().all(|v| v.is_finite()) {
        let _scaling = balance_parlett_reinsch(&mut balanced);
    }
    eigenvalues_within(&balanced, 100_000).ok_or_else(|| {
        inconsistent(
            "linear",
            "the eigenvalues of the closed loop did not converge".to_owned(),
        )
    })
}

/// The monic characteristic polynomial `det(zI − A)`, descending powers of `z`.
fn characteristic_polynomial(a: &DMatrix<f64>) -> Result<Vec<f64>, ScenarioError> {
    let mut poly = vec![Complex::new(1.0, 0.0)];
    for root in eigenvalues(a)? {
        let mut next = vec![Complex::new(0.0, 0.0); poly.len() + 1];
        for (i, p) in poly.iter().enumerate() {
            next[i] += p;
            next[i + 1] -= p * root;
        }
        poly = next;
    }
    Ok(poly.iter().map(|p| p.re).collect())
}

pub(crate) fn inconsistent(field: &str, message: String) -> ScenarioError {
    ScenarioError::Inconsistent {
        field: field.to_owned(),
        message,
    }
}
