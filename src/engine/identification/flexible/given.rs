//! A frequency response given to the flexible fit instead of a time record ([`GivenFrf`]): what a
//! drive tool's or an analyser's export holds once read (its lines, the signal it ends at, its
//! coherence when exported, the drive's sample time), checked line by line and turned into the
//! response to the motor position the fit compares its models with. It reads no file (that is
//! the record reader) and fits nothing.

use realfft::num_complex::Complex64;

use super::error::FlexibleError;
use crate::engine::identification::frf::Frf;
use crate::engine::identification::record::{AxisFrf, GivenOutput};

/// Fewest lines a given response must hold: the two-mass model has five parameters, each line
/// gives two residuals, and the shape of a resonance and an anti-resonance takes more.
pub const MIN_GIVEN_LINES: usize = 16;

/// A frequency response from the current command to the motor, measured elsewhere.
///
/// The fit's models hold the current over `sample_time_s` as the drive does (the exact sampled
/// response), so the sample time is the drive's, the one the response was measured at. A speed
/// or an acceleration is turned into the position by `1/(jω)` or `−1/ω²`: a drive whose speed
/// is the position's backward difference shows it half a sample later, a phase lag of
/// `ω·Te/2` the fit reads as part of the motor's response.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GivenFrf {
    /// Each line's frequency \[Hz]: positive, increasing, below the Nyquist frequency
    /// `1/(2·sample_time_s)`; at least [`MIN_GIVEN_LINES`] lines.
    pub frequency_hz: Vec<f64>,
    /// The response at each line, in [`GivenOutput::unit`] (the axis's linear terms: a rotary
    /// response is converted by the caller through the transmission): finite and non-zero.
    pub response: Vec<Complex64>,
    /// The signal the response ends at.
    pub output: GivenOutput,
    /// The coherence at each line, in `[0, 1]`, when the export holds one: lines below
    /// 0.2 are left out and the others weighted by it. `None` weighs every line alike.
    pub coherence: Option<Vec<f64>>,
    /// The drive's sample time \[s], > 0.
    pub sample_time_s: f64,
}

impl GivenFrf {
    /// The response a file held, read in the axis's linear terms (its lines, output, coherence
    /// and the drive's sample time): per unit of the drive's command, whose force per unit the
    /// drive's set-up takes as its force constant.
    #[must_use]
    pub fn of_axis(response: &AxisFrf) -> Self {
        Self {
            frequency_hz: response.frequency_hz.clone(),
            response: response.response.clone(),
            output: response.output,
            coherence: response.coherence.clone(),
            sample_time_s: response.sample_time_s,
        }
    }

    /// The response to the motor position at the given lines, as the fit's estimate (one
    /// average, the coherence given or 1, every line carrying the same reference power).
    ///
    /// # Errors
    /// [`FlexibleError::GivenLine`] for the first line out of range, naming its field;
    /// [`FlexibleError::TooFewLines`] for fewer than [`MIN_GIVEN_LINES`];
    /// [`FlexibleError::DriveSetup`] for a sample time that is not positive.
    pub(super) fn position_frf(&self) -> Result<Frf, FlexibleError> {
        let te = self.sample_time_s;
        if !(te.is_finite() && te > 0.0) {
            return Err(FlexibleError::DriveSetup {
                field: "sample_time_s",
                value: te,
                allowed: "the drive's sample time in s, > 0",
            });
        }
        let lines = self.frequency_hz.len();
        if lines < MIN_GIVEN_LINES {
            return Err(FlexibleError::TooFewLines {
                lines,
                needed: MIN_GIVEN_LINES,
            });
        }
        let line_error = |line: usize, field: &'static str, value: f64, allowed: &'static str| {
            FlexibleError::GivenLine {
                line: line + 1,
                field,
                value,
                allowed,
            }
        };
        if self.response.len() != lines {
            return Err(line_error(
                self.response.len().min(lines),
                "response",
                self.response.len() as f64,
                "one response per frequency",
            ));
        }
        let nyquist_hz = 0.5 / te;
        let mut previous = 0.0;
        for (k, &f) in self.frequency_hz.iter().enumerate() {
            if !(f.is_finite() && f > previous && f < nyquist_hz) {
                return Err(line_error(
                    k,
                    "frequency_hz",
                    f,
                    "positive, increasing and below the Nyquist frequency 1/(2·Te)",
                ));
            }
            previous = f;
        }
        for (k, h) in self.response.iter().enumerate() {
            if !(h.re.is_finite() && h.im.is_finite() && h.norm() > 0.0) {
                return Err(line_error(
                    k,
                    "response",
                    h.norm(),
                    "a finite, non-zero response",
                ));
            }
        }
        let coherence = match &self.coherence {
            Some(c) if c.len() != lines => {
                return Err(line_error(
                    c.len().min(lines),
                    "coherence",
                    c.len() as f64,
                    "one coherence per frequency",
                ));
            }
            Some(c) => {
                if let Some(k) = c.iter().position(|g| !(0.0..=1.0).contains(g)) {
                    return Err(line_error(k, "coherence", c[k], "between 0 and 1"));
                }
                c.clone()
            }
            None => vec![1.0; lines],
        };
        let response = self
            .frequency_hz
            .iter()
            .zip(&self.response)
            .map(|(f, h)| {
                let jw = Complex64::new(0.0, std::f64::consts::TAU * f);
                match self.output {
                    GivenOutput::Position => *h,
                    GivenOutput::Speed => h / jw,
                    GivenOutput::Acceleration => h / (jw * jw),
                }
            })
            .collect();
        Ok(Frf {
            frequency_hz: self.frequency_hz.clone(),
            response,
            coherence,
            input_power: vec![1.0; lines],
            segment_samples: 0,
            averages: 1,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn given(output: GivenOutput, response: impl Fn(f64) -> Complex64) -> GivenFrf {
        let frequency_hz: Vec<f64> = (1..=20).map(f64::from).collect();
        GivenFrf {
            response: frequency_hz.iter().map(|f| response(*f)).collect(),
            frequency_hz,
            output,
            coherence: None,
            sample_time_s: 1e-3,
        }
    }

    #[test]
    fn a_speed_and_an_acceleration_become_the_position_of_the_same_mass() {
        // A free mass of 2 kg: X/I = 1/(m·s²), V/I = 1/(m·s), A/I = 1/m.
        let m = 2.0;
        let s = |f: f64| Complex64::new(0.0, std::f64::consts::TAU * f);
        let position = given(GivenOutput::Position, |f| 1.0 / (m * s(f) * s(f)));
        let speed = given(GivenOutput::Speed, |f| 1.0 / (m * s(f)));
        let acceleration = given(GivenOutput::Acceleration, |_| Complex64::new(1.0 / m, 0.0));
        let expected = position.position_frf().expect("valid").response;
        for other in [speed, acceleration] {
            let got = other.position_frf().expect("valid").response;
            for (g, e) in got.iter().zip(&expected) {
                assert!((g - e).norm() <= 1e-12 * e.norm(), "{g} against {e}");
            }
        }
    }

    #[test]
    fn each_bad_line_is_refused_with_its_field_and_line() {
        let good = given(GivenOutput::Position, |f| Complex64::new(1.0 / f, 0.0));
        assert!(good.position_frf().is_ok(), "the good response is taken");
        let mut decreasing = good.clone();
        decreasing.frequency_hz[4] = 3.5;
        let mut above_nyquist = good.clone();
        above_nyquist.sample_time_s = 0.04; // Nyquist 12.5 Hz
        let mut zero = good.clone();
        zero.response[7] = Complex64::new(0.0, 0.0);
        let mut nan = good.clone();
        nan.response[2] = Complex64::new(f64::NAN, 0.0);
        let mut coherence = good.clone();
        coherence.coherence = Some(vec![0.9; 20]);
        coherence.coherence.as_mut().expect("set")[9] = 1.5;
        let cases = [
            (decreasing, "frequency_hz", 5),
            (above_nyquist, "frequency_hz", 13),
            (zero, "response", 8),
            (nan, "response", 3),
            (coherence, "coherence", 10),
        ];
        for (case, field, line) in cases {
            match case.position_frf() {
                Err(FlexibleError::GivenLine {
                    field: f, line: l, ..
                }) => assert_eq!((f, l), (field, line), "the first bad line is named"),
                other => panic!("{field} at line {line} not refused: {other:?}"),
            }
        }
        let mut short = good;
        short.frequency_hz.truncate(10);
        short.response.truncate(10);
        assert!(
            matches!(
                short.position_frf(),
                Err(FlexibleError::TooFewLines { lines: 10, .. })
            ),
            "ten lines are too few"
        );
    }
}
