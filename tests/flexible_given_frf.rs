//! The flexible model identified from a frequency response measured elsewhere (a drive tool's
//! export) instead of a time record: the exact sampled response of a known axis, computed here
//! from its state space, recovered with a per cent of noise on every line; the response a time
//! record's fit estimated giving that fit's figures again, as a compliance, a mobility or an
//! accelerance; and the responses that must be refused.

use nalgebra::{DMatrix, DVector};
use pfc_workbench::engine::identification::{
    DriveSetup, Experiment, FitOptions, FlexibleError, FlexibleFit, GivenFrf, GivenOutput, Record,
    ResponseSource, identify_flexible, identify_flexible_from_frf, simulate_experiment,
};
use pfc_workbench::engine::model::plant::PlantConfig;
use pfc_workbench::engine::scenario::presets;
use realfft::num_complex::Complex64;

/// The axis of the state-space test: m1, m2, k, c, fv, kf.
const AXIS: [f64; 6] = [12.0, 8.0, 2.0e5, 40.0, 30.0, 25.0];
/// 4 kHz.
const TE: f64 = 2.5e-4;

fn setup() -> DriveSetup {
    DriveSetup {
        force_constant_n_per_a: AXIS[5],
        current_loop_bandwidth_hz: None,
        current_limit_a: None,
        viscous_friction_n_s_per_m: None,
    }
}

/// The two-mass axis's motor position per current held over `TE`, at `f_hz`, from the
/// zero-order-hold discretisation of its state space `[x1, v1, x2, v2]` (the matrix
/// exponential of the augmented system): independent of the fit's modal form.
fn exact_compliance(f_hz: &[f64]) -> Vec<Complex64> {
    let [m1, m2, k, c, fv, kf] = AXIS;
    #[rustfmt::skip]
    let augmented = DMatrix::from_row_slice(5, 5, &[
        0.0, 1.0, 0.0, 0.0, 0.0,
        -k / m1, -(fv + c) / m1, k / m1, c / m1, kf / m1,
        0.0, 0.0, 0.0, 1.0, 0.0,
        k / m2, c / m2, -k / m2, -c / m2, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0,
    ]) * TE;
    let phi = augmented.exp();
    let ad = phi.view((0, 0), (4, 4)).map(|v| Complex64::new(v, 0.0));
    let bd = DVector::from_iterator(4, (0..4).map(|r| Complex64::new(phi[(r, 4)], 0.0)));
    f_hz.iter()
        .map(|f| {
            let z = Complex64::from_polar(1.0, std::f64::consts::TAU * f * TE);
            let system = DMatrix::<Complex64>::identity(4, 4) * z - &ad;
            let x = system.lu().solve(&bd).expect("z is not a pole");
            x[0]
        })
        .collect()
}

/// A deterministic multiplicative noise of about `relative` RMS on each line.
fn noisy(response: &[Complex64], relative: f64) -> Vec<Complex64> {
    let mut state = 0x2545_f491_u64;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    // A uniform variable on ±0.5 has an RMS of 1/√12.
    let scale = relative * 12f64.sqrt();
    response
        .iter()
        .map(|h| h * Complex64::new(1.0 + scale * uniform(), scale * uniform()))
        .collect()
}

fn relative(measured: f64, truth: f64) -> f64 {
    (measured - truth).abs() / truth
}

#[test]
fn the_exact_sampled_response_of_a_known_axis_with_noise_gives_its_masses_and_spring() {
    let [m1, m2, k, ..] = AXIS;
    // Lines every 0.25 Hz from 2 to 300 Hz: the anti-resonance √(k/m2)/2π = 25.2 Hz, the
    // resonance 32.5 Hz.
    let frequency_hz: Vec<f64> = (8..=1200).map(|n| f64::from(n) * 0.25).collect();
    let given = GivenFrf {
        response: noisy(&exact_compliance(&frequency_hz), 0.01),
        frequency_hz,
        output: GivenOutput::Position,
        coherence: None,
        sample_time_s: TE,
    };
    let fit = identify_flexible_from_frf(&given, &setup(), FitOptions::default()).expect("fits");
    assert_eq!(fit.source, ResponseSource::Given, "the source is said");
    assert_eq!(fit.modes, 1, "a two-mass axis: {}", fit.order_note);
    for (name, got, truth) in [
        ("m1", fit.m1_kg.value, m1),
        ("m2", fit.m2_kg.value, m2),
        ("k", fit.stiffness_n_per_m.value, k),
    ] {
        assert!(
            relative(got, truth) < 0.01,
            "{name} {got} against {truth}: {:?}",
            fit.warnings
        );
    }
    for (name, estimate, truth) in [
        ("m1", fit.m1_kg, m1),
        ("m2", fit.m2_kg, m2),
        ("k", fit.stiffness_n_per_m, k),
    ] {
        let bound = estimate.relative_95.expect("the bound is computed");
        assert!(bound > 0.0, "{name}'s bound is positive: {estimate:?}");
        assert!(
            relative(estimate.value, truth) <= 2.0 * bound + 1e-3,
            "{name} {} ± {} % against {truth}: the bound holds the truth",
            estimate.value,
            100.0 * bound
        );
    }
    // fv/(m1 + m2) = 1.5 rad/s, 0.24 Hz: far below the lowest line, held and said, the only
    // warning.
    assert!(fit.viscous_friction_fixed, "fv is held");
    assert!(
        fit.warnings.len() == 1 && fit.warnings[0].contains("does not determine fv"),
        "a good response warns only of fv: {:?}",
        fit.warnings
    );
}

/// The default plant's experiment, 10 s at 2 kHz, fitted from its time record.
fn time_record_fit() -> (FlexibleFit, DriveSetup, f64) {
    let plant = PlantConfig {
        encoder_resolution_m: Some(1e-6),
        ..presets::default_scenario().plant
    };
    let te = 5e-4;
    let mut experiment = Experiment::for_plant(&plant, te);
    experiment.excitation.duration_s = 10.0;
    experiment.current_noise_a_rms = 0.05;
    let record = simulate_experiment(&plant, &experiment).expect("the default experiment");
    let setup = DriveSetup {
        viscous_friction_n_s_per_m: None,
        ..DriveSetup::of(&plant)
    };
    let fit = identify_flexible(
        &Record {
            sample_time_s: te,
            excitation_a: Some(&record.excitation_a),
            current_a: &record.current_a,
            motor_pos_m: &record.motor_pos_m,
            load: None,
        },
        &setup,
    )
    .expect("the time record fits");
    (fit, setup, te)
}

#[test]
fn the_response_a_time_record_gave_fits_to_the_same_axis_as_a_compliance_a_mobility_or_an_accelerance()
 {
    let (time_fit, setup, te) = time_record_fit();
    let estimate = &time_fit.responses[0].frf;
    let (lines, response): (Vec<f64>, Vec<Complex64>) = estimate
        .frequency_hz
        .iter()
        .zip(&estimate.response)
        .filter(|(f, _)| (time_fit.band_hz.0..=time_fit.band_hz.1).contains(*f))
        .map(|(f, h)| (*f, *h))
        .unzip();
    let coherence: Vec<f64> = estimate
        .frequency_hz
        .iter()
        .zip(&estimate.coherence)
        .filter(|(f, _)| (time_fit.band_hz.0..=time_fit.band_hz.1).contains(*f))
        .map(|(_, g)| *g)
        .collect();
    let jw = |f: f64| Complex64::new(0.0, std::f64::consts::TAU * f);
    for output in GivenOutput::ALL {
        let per_output: Vec<Complex64> = lines
            .iter()
            .zip(&response)
            .map(|(f, h)| match output {
                GivenOutput::Position => *h,
                GivenOutput::Speed => h * jw(*f),
                GivenOutput::Acceleration => h * jw(*f) * jw(*f),
            })
            .collect();
        for with_coherence in [true, false] {
            let given = GivenFrf {
                frequency_hz: lines.clone(),
                response: per_output.clone(),
                output,
                coherence: with_coherence.then(|| coherence.clone()),
                sample_time_s: te,
            };
            let fit = identify_flexible_from_frf(&given, &setup, FitOptions::default())
                .expect("the exported response fits");
            let what = format!("{} with coherence {with_coherence}", output.key());
            assert_eq!(fit.modes, time_fit.modes, "{what}: the same order");
            assert!(
                fit.viscous_friction_fixed
                    || fit
                        .warnings
                        .iter()
                        .any(|w| w.contains("cannot say whether the axis reversed")),
                "{what}: a fitted fv says what the file cannot tell: {:?}",
                fit.warnings
            );
            for (name, got, truth) in [
                ("m1", fit.m1_kg.value, time_fit.m1_kg.value),
                ("m2", fit.m2_kg.value, time_fit.m2_kg.value),
                (
                    "k",
                    fit.stiffness_n_per_m.value,
                    time_fit.stiffness_n_per_m.value,
                ),
            ] {
                assert!(
                    relative(got, truth) < 0.01,
                    "{what}: {name} {got} against the time record's {truth}"
                );
            }
        }
    }
}

#[test]
fn a_response_that_cannot_be_fitted_is_refused_with_the_reason() {
    let frequency_hz: Vec<f64> = (8..=1200).map(|n| f64::from(n) * 0.25).collect();
    let good = GivenFrf {
        response: exact_compliance(&frequency_hz),
        frequency_hz,
        output: GivenOutput::Position,
        coherence: None,
        sample_time_s: TE,
    };
    // Incoherent lines.
    let mut incoherent = good.clone();
    incoherent.coherence = Some(vec![0.3; incoherent.frequency_hz.len()]);
    assert!(
        matches!(
            identify_flexible_from_frf(&incoherent, &setup(), FitOptions::default()),
            Err(FlexibleError::LowCoherence { .. })
        ),
        "a coherence of 0.3 is refused"
    );
    // A band above the mode: no anti-resonance in it.
    let above = FitOptions {
        band_hz: Some((100.0, 300.0)),
        ..FitOptions::default()
    };
    let refused = identify_flexible_from_frf(&good, &setup(), above);
    assert!(
        matches!(refused, Err(FlexibleError::NoMode { .. })),
        "a band without the mode is refused: {refused:?}"
    );
    // A band with fewer lines than the fit takes.
    let narrow = FitOptions {
        band_hz: Some((20.0, 21.0)),
        ..FitOptions::default()
    };
    assert!(
        matches!(
            identify_flexible_from_frf(&good, &setup(), narrow),
            Err(FlexibleError::TooFewLines { lines: 5, .. })
        ),
        "five lines are too few"
    );
    // A sample time whose Nyquist frequency is below the lines.
    let mut slow = good;
    slow.sample_time_s = 1e-2;
    assert!(
        matches!(
            identify_flexible_from_frf(&slow, &setup(), FitOptions::default()),
            Err(FlexibleError::GivenLine {
                field: "frequency_hz",
                ..
            })
        ),
        "lines above the Nyquist frequency are refused"
    );
}
