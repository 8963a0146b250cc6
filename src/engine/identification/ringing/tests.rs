//! The ringing fit's unit tests: known ringings, clean and noisy, read back within their bounds;
//! the start's decrement and crossings; the windows it must refuse.

use super::*;
use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, Normal};

/// 2 kHz.
const TE: f64 = 5e-4;
/// Where the ringing starts \[s].
const FROM: f64 = 0.3;

/// A known ringing: `frequency_hz`, `zeta`, 50 µm at `FROM` with a phase of 0.7 rad, on a
/// line 2 mm + (−1 mm/s)·τ, for `window_s` after `FROM`; before it, a large unrelated
/// swing the fit must not see.
struct Truth {
    frequency_hz: f64,
    zeta: f64,
    amplitude: f64,
    phase: f64,
    offset: f64,
    slope: f64,
}

const TRUTH: Truth = Truth {
    frequency_hz: 12.68,
    zeta: 0.03,
    amplitude: 5e-5,
    phase: 0.7,
    offset: 2e-3,
    slope: -1e-3,
};

impl Truth {
    fn damped_hz(&self) -> f64 {
        self.frequency_hz * (1.0 - self.zeta * self.zeta).sqrt()
    }

    fn at(&self, t: f64) -> f64 {
        if t < FROM {
            return 0.01 * (t / FROM).powi(2);
        }
        let tau = t - FROM;
        let wn = TAU * self.frequency_hz;
        self.offset
            + self.slope * tau
            + self.amplitude
                * (-self.zeta * wn * tau).exp()
                * (TAU * self.damped_hz() * tau + self.phase).cos()
    }

    /// Times and samples to `FROM + window_s`, with white noise of `noise` RMS.
    fn record(&self, window_s: f64, noise: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let normal = Normal::new(0.0, 1.0).expect("a valid normal");
        let n = ((FROM + window_s) / TE).round() as usize;
        let t: Vec<f64> = (0..=n).map(|i| i as f64 * TE).collect();
        let y = t
            .iter()
            .map(|&t| self.at(t) + noise * normal.sample(&mut rng))
            .collect();
        (t, y)
    }
}

fn relative(measured: f64, truth: f64) -> f64 {
    (measured - truth).abs() / truth.abs()
}

#[test]
fn a_damped_cosine_without_noise_is_recovered_to_a_part_in_a_million() {
    let (t, y) = TRUTH.record(1.5, 0.0, 0);
    let fit = load_mode_from_ringing(&t, &y, FROM).expect("a clean ringing");
    assert!(fit.converged, "converged in {} iterations", fit.iterations);
    for (name, measured, truth) in [
        ("frequency", fit.frequency_hz.value, TRUTH.frequency_hz),
        (
            "damped frequency",
            fit.damped_frequency_hz.value,
            TRUTH.damped_hz(),
        ),
        ("damping ratio", fit.damping_ratio.value, TRUTH.zeta),
        ("amplitude", fit.amplitude.value, TRUTH.amplitude),
        ("phase", fit.phase_rad, TRUTH.phase),
        ("offset", fit.offset, TRUTH.offset),
        ("slope", fit.slope_per_s, TRUTH.slope),
    ] {
        assert!(
            relative(measured, truth) < 1e-6,
            "{name}: {measured} against {truth}"
        );
    }
    assert!(
        fit.relative_residual_rms < 1e-6,
        "residual {}",
        fit.relative_residual_rms
    );
    assert_eq!(fit.samples, 3001, "1.5 s at 2 kHz, both ends");
    assert!(
        (fit.model_at(FROM + 0.123) - TRUTH.at(FROM + 0.123)).abs() < 1e-6 * TRUTH.amplitude,
        "the model is the fitted ringing"
    );
}

#[test]
fn the_logarithmic_decrement_and_the_crossings_start_close_to_the_truth() {
    let (t, y) = TRUTH.record(1.5, 0.0, 0);
    let d = load_mode_from_ringing(&t, &y, FROM)
        .expect("a clean ringing")
        .decrement;
    // δ = 2π·ζ/√(1 − ζ²) per period.
    let delta = TAU * TRUTH.zeta / (1.0 - TRUTH.zeta * TRUTH.zeta).sqrt();
    assert!(
        relative(d.damped_frequency_hz, TRUTH.damped_hz()) < 1e-4,
        "crossings: {} Hz against {} Hz",
        d.damped_frequency_hz,
        TRUTH.damped_hz()
    );
    assert!(
        relative(d.logarithmic_decrement, delta) < 1e-2,
        "decrement {} against {delta}",
        d.logarithmic_decrement
    );
    assert!(
        relative(d.damping_ratio, TRUTH.zeta) < 1e-2,
        "ζ {} against {}",
        d.damping_ratio,
        TRUTH.zeta
    );
    assert!(
        relative(d.frequency_hz, TRUTH.frequency_hz) < 1e-4,
        "fn {} Hz",
        d.frequency_hz
    );
    // 1.5 s of 12.68 Hz is 19 periods, 38 half periods; the ringing stays above the
    // rounding floor throughout.
    assert!(
        d.crossings >= 37 && d.peaks == d.crossings - 1,
        "{} crossings, {} peaks",
        d.crossings,
        d.peaks
    );
}

#[test]
fn a_noisy_ringing_is_recovered_within_its_bounds() {
    // 2 % of the initial amplitude as white noise, twenty records: every estimate within a
    // few percent, the truth inside twice the 95 % bound in each and inside the bound
    // itself in most (19 of 20 on average).
    let mut inside = 0_u64;
    let records = 20;
    for seed in 0..records {
        let (t, y) = TRUTH.record(1.5, 0.02 * TRUTH.amplitude, seed);
        let fit = load_mode_from_ringing(&t, &y, FROM).expect("a noisy ringing");
        assert!(fit.converged, "seed {seed}: converged");
        let mut all_inside = true;
        for (name, e, truth, few_percent) in [
            ("frequency", fit.frequency_hz, TRUTH.frequency_hz, 0.002),
            ("damped", fit.damped_frequency_hz, TRUTH.damped_hz(), 0.002),
            ("damping ratio", fit.damping_ratio, TRUTH.zeta, 0.03),
            ("amplitude", fit.amplitude, TRUTH.amplitude, 0.03),
        ] {
            let error = relative(e.value, truth);
            let bound = e.relative_95.expect("a noisy ringing's bound");
            assert!(
                error < few_percent && error < 2.0 * bound,
                "seed {seed}, {name}: {} against {truth}, bound {}",
                e.value,
                bound
            );
            all_inside &= error < bound;
        }
        inside += u64::from(all_inside);
        // The decrement's peaks are parabolas fitted to many samples, not the largest
        // sample, which the noise would bias up on the small late peaks. Its crossings
        // weigh the late ones, shifted by the noise, as much as the early: a start within
        // half a percent, which the fit then refines.
        let d = fit.decrement;
        assert!(
            relative(d.damping_ratio, TRUTH.zeta) < 0.05
                && relative(d.damped_frequency_hz, TRUTH.damped_hz()) < 5e-3,
            "seed {seed}: the decrement's start {d:?}"
        );
        assert!(
            (fit.relative_residual_rms - 0.02).abs() < 0.002,
            "seed {seed}: the residual is the noise, {}",
            fit.relative_residual_rms
        );
    }
    assert!(
        inside >= records * 3 / 4,
        "the truth inside every 95 % bound in {inside} of {records} records"
    );
}

#[test]
fn a_quantised_ringing_is_read_like_an_encoder_s() {
    // The load position rounded to 1 µm (a fiftieth of the amplitude).
    let (t, y) = TRUTH.record(1.5, 0.0, 0);
    let y: Vec<f64> = y.iter().map(|v| (v / 1e-6).round() * 1e-6).collect();
    let fit = load_mode_from_ringing(&t, &y, FROM).expect("a quantised ringing");
    assert!(
        fit.noise_band >= 1e-6,
        "the band holds a step: {}",
        fit.noise_band
    );
    assert!(
        relative(fit.frequency_hz.value, TRUTH.frequency_hz) < 1e-3
            && relative(fit.damping_ratio.value, TRUTH.zeta) < 0.03,
        "{} Hz, ζ = {}",
        fit.frequency_hz.value,
        fit.damping_ratio.value
    );
}

#[test]
fn a_window_of_two_periods_is_refused_asking_for_a_longer_record() {
    let (t, y) = TRUTH.record(2.0 / TRUTH.frequency_hz, 0.0, 0);
    let error = load_mode_from_ringing(&t, &y, FROM).expect_err("two periods");
    let RingingError::TooShort { periods, .. } = error else {
        panic!("{error}");
    };
    assert!((periods - 2.0).abs() < 0.05, "{periods} periods");
    let text = error.to_string();
    assert!(
        text.contains("record longer after the move, or start the window earlier"),
        "{text}"
    );
}

#[test]
fn a_flat_or_noisy_signal_is_refused_as_no_oscillation() {
    let n = 4000;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * TE).collect();
    let flat = vec![0.2; n];
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let normal = Normal::new(0.0, 1e-6).expect("a valid normal");
    let noise: Vec<f64> = (0..n).map(|_| 0.2 + normal.sample(&mut rng)).collect();
    for (name, y) in [("flat", flat), ("noise", noise)] {
        let error = load_mode_from_ringing(&t, &y, 0.1).expect_err(name);
        assert!(
            matches!(error, RingingError::NoOscillation { .. }),
            "{name}: {error}"
        );
        let text = error.to_string();
        assert!(
            text.contains("below the noise or the quantisation")
                && text.contains("make the ringing larger"),
            "{name}: {text}"
        );
    }
}

#[test]
fn a_growing_oscillation_is_refused_as_no_free_ringing() {
    let growing = Truth {
        zeta: 0.02,
        ..TRUTH
    };
    let (t, y) = growing.record(1.0, 0.0, 0);
    let reversed: Vec<f64> = t
        .iter()
        .map(|&t| {
            if t < FROM {
                0.0
            } else {
                growing.at(FROM + 1.0 - (t - FROM))
            }
        })
        .collect();
    let error = load_mode_from_ringing(&t, &reversed, FROM).expect_err("growing");
    assert!(
        matches!(error, RingingError::NotDecaying { decrement } if decrement < 0.0),
        "{error}"
    );
    assert!(
        error
            .to_string()
            .contains("start the window after the move"),
        "{error}"
    );
    drop(y);
}

#[test]
fn malformed_columns_are_refused_naming_the_column() {
    let (t, y) = TRUTH.record(1.0, 0.0, 0);
    assert_eq!(
        load_mode_from_ringing(&t, &y[1..], FROM),
        Err(RingingError::LengthMismatch {
            time: t.len(),
            signal: t.len() - 1
        }),
        "lengths"
    );
    let mut repeated = t.clone();
    repeated[700] = repeated[699];
    assert!(
        matches!(
            load_mode_from_ringing(&repeated, &y, FROM),
            Err(RingingError::TimeNotIncreasing { index: 700, .. })
        ),
        "a repeated time"
    );
    let mut gap = y.clone();
    gap[900] = f64::NAN;
    assert_eq!(
        load_mode_from_ringing(&t, &gap, FROM),
        Err(RingingError::NotFinite {
            column: "signal",
            index: 900
        }),
        "a NaN"
    );
    assert!(
        matches!(
            load_mode_from_ringing(&t, &y, t[t.len() - 10]),
            Err(RingingError::TooFewSamples { samples: 10, .. })
        ),
        "a window at the record's end"
    );
}
