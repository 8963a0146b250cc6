//! The frequency-response experiment on the workbench's own plant, against the two-mass model's
//! closed form: the excitations are what they say, and the response estimated from a simulated
//! closed-loop record is the plant's.

use std::f64::consts::{PI, TAU};

use pfc_workbench::engine::identification::{
    DriveSetup, Excitation, ExcitationKind, Experiment, Frf, OutputSignal, TwoMass,
    closed_loop_frf, simulate_experiment,
};
use pfc_workbench::engine::model::plant::PlantConfig;
use pfc_workbench::engine::scenario::presets;
use realfft::num_complex::Complex64;

const TE: f64 = 5e-4;

/// The default scenario's plant, linear: no dry friction, exact encoder, ideal current loop.
fn linear_plant() -> PlantConfig {
    PlantConfig {
        dry_friction_n: 0.0,
        encoder_resolution_m: None,
        current_loop_bandwidth_hz: None,
        ..presets::default_scenario().plant
    }
}

/// `X1/I(jω)` of eq. 1-2: `kf·(m2 s² + c s + k) / ((m1 s² + fv s)(m2 s² + c s + k) + (k + c s)·m2 s²)`.
fn motor_response(p: &PlantConfig, f_hz: f64) -> Complex64 {
    let s = Complex64::new(0.0, TAU * f_hz);
    let (m1, m2, k) = (p.m1_kg, p.load_mass_kg(), p.stiffness_n_per_m);
    let c = p.figures().damping_n_s_per_m;
    let load = m2 * s * s + c * s + k;
    p.force_constant_n_per_a * load
        / ((m1 * s * s + p.viscous_friction_n_s_per_m * s) * load + (k + c * s) * m2 * s * s)
}

/// Zero crossings of `signal` between samples `from` and `to`, linearly interpolated [samples].
fn crossings(signal: &[f64], from: usize, to: usize) -> Vec<f64> {
    (from..to)
        .filter(|&n| signal[n] <= 0.0 && signal[n + 1] > 0.0)
        .map(|n| n as f64 + signal[n] / (signal[n] - signal[n + 1]))
        .collect()
}

#[test]
fn the_sampled_model_is_eq_1_2_behind_the_holds_half_sample() {
    // The zero-order hold delays by Te/2 and otherwise departs from the closed form by terms
    // of order (ωTe)²: the sampled model is the closed form times e^(−jωTe/2) to (ωTe)²/10.
    let plant = linear_plant();
    let frequencies: Vec<f64> = (1..400).map(|i| 0.25 * f64::from(i)).collect();
    let model = TwoMass::of(&plant).response(
        OutputSignal::MotorPosition,
        &DriveSetup::of(&plant),
        TE,
        &frequencies,
    );
    for (f, h) in frequencies.iter().zip(&model) {
        let exact = motor_response(&plant, *f) * Complex64::from_polar(1.0, -PI * f * TE);
        let error = (h - exact).norm() / exact.norm();
        let bound = (TAU * f * TE).powi(2) / 10.0;
        assert!(error < bound, "{f} Hz: {error:e}, bound {bound:e}");
    }
}

#[test]
fn the_chirp_sweeps_logarithmically_from_the_lowest_to_the_highest_frequency() {
    let ex = Excitation {
        f_min_hz: 2.0,
        f_max_hz: 80.0,
        duration_s: 10.0,
        ..Excitation::for_plant(&linear_plant(), TE)
    };
    let signal = ex.signal();
    assert_eq!(signal.len(), 20_000);
    let peak = signal.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(
        (peak - ex.amplitude_a).abs() < 1e-3 * ex.amplitude_a,
        "peak {peak}"
    );
    // The instantaneous frequency f0·(f1/f0)^(t/T) from the spacing of rising zero crossings at
    // a quarter, a half and three quarters of the sweep.
    for share in [0.25, 0.5, 0.75] {
        let centre = (share * signal.len() as f64) as usize;
        let window = (4.0 / (2.0 * 40.0_f64.powf(share) * TE)) as usize;
        let zeros = crossings(&signal, centre - window, centre + window);
        let (first, last) = (zeros[0], zeros[zeros.len() - 1]);
        let measured_hz = (zeros.len() - 1) as f64 / ((last - first) * TE);
        // The mean of f0·e^(a·t), a = ln(f1/f0)/T, between the crossings: its value at their
        // midpoint times sinh(x)/x, x = a·(t_last − t_first)/2.
        let a = 40.0_f64.ln() / 10.0;
        let x = 0.5 * a * (last - first) * TE;
        let expected_hz = 2.0 * (a * 0.5 * (first + last) * TE).exp() * x.sinh() / x;
        assert!(
            (measured_hz - expected_hz).abs() < 1e-3 * expected_hz,
            "at {share} of the sweep: {measured_hz} Hz, expected {expected_hz}"
        );
    }
}

#[test]
fn the_multisine_puts_its_power_on_its_lines_between_the_frequencies_and_nowhere_else() {
    let ex = Excitation {
        kind: ExcitationKind::Multisine,
        f_min_hz: 4.0,
        f_max_hz: 40.0,
        duration_s: 5.0,
        ..Excitation::for_plant(&linear_plant(), TE)
    };
    let signal = ex.signal();
    let peak = signal.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(
        (peak - ex.amplitude_a).abs() < 1e-9,
        "scaled to its peak: {peak}"
    );
    // One period of 2/f0 = 0.5 s = 1000 samples, past the 0.1 s fade-in: lines every 2 Hz,
    // power on 4..=40 Hz only.
    let period: Vec<f64> = signal[1000..2000].to_vec();
    assert!(
        signal[2000..3000].iter().zip(&period).all(|(a, b)| a == b),
        "periodic"
    );
    for k in 1..100 {
        let f = 2.0 * k as f64;
        let line: Complex64 = period
            .iter()
            .enumerate()
            .map(|(n, x)| x * Complex64::from_polar(1.0, -TAU * (k * n) as f64 / 1000.0))
            .sum();
        let excited = (4.0..=40.0).contains(&f);
        assert_eq!(line.norm() > 1.0, excited, "{f} Hz: |X| = {}", line.norm());
    }
}

#[test]
fn the_prbs_is_a_binary_sequence_of_the_amplitude_held_one_clock() {
    let ex = Excitation {
        kind: ExcitationKind::Prbs,
        f_max_hz: 100.0,
        duration_s: 140.0,
        ..Excitation::for_plant(&linear_plant(), TE)
    };
    let signal = ex.signal();
    // Faded in and out over 2 % of the 140 s (5600 samples) at either end, binary between.
    let fade = 5600;
    let middle = &signal[fade..signal.len() - fade];
    assert!(middle.iter().all(|v| v.abs() == ex.amplitude_a));
    assert!(signal.iter().all(|v| v.abs() <= ex.amplitude_a));
    assert_eq!(signal[0], 0.0, "no step at the start");
    // Held 1/(2.5·f1) = 4 ms = 8 samples; a maximum-length sequence is balanced to one bit.
    assert!(
        signal
            .chunks(8)
            .all(|c| c.iter().all(|v| *v == 0.0 || v.signum() == c[7].signum()))
    );
    let ones = signal[..32_767 * 8]
        .chunks(8)
        .filter(|c| c[7] > 0.0)
        .count();
    assert_eq!(ones, 16_384, "2^14 ones in a 2^15 − 1 sequence");
}

/// The line of `frf` nearest `f_hz`.
fn line(frf: &Frf, f_hz: f64) -> usize {
    frf.frequency_hz
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - f_hz).abs().total_cmp(&(b.1 - f_hz).abs()))
        .map_or(0, |(k, _)| k)
}

#[test]
fn a_simulated_closed_loop_chirp_gives_the_two_mass_response() {
    let plant = linear_plant();
    let experiment = Experiment::for_plant(&plant, TE);
    let record = simulate_experiment(&plant, &experiment).expect("the default experiment");
    assert_eq!(record.saturated_samples, 0);
    let ex = &experiment.excitation;
    let frf = closed_loop_frf(
        &record.excitation_a,
        &record.current_a,
        &record.motor_pos_m,
        TE,
        ex.f_min_hz,
    )
    .expect("a long record");
    let figures = plant.figures();
    let (anti_hz, resonance_hz) = (
        figures.load_mode_rad_per_s / TAU,
        figures.resonance_rad_per_s / TAU,
    );
    // Magnitude and phase match the sampled model over the excited band, to 3 % of the larger
    // of the response and the rigid body's `kf/(m·ω²)` (in the anti-resonance's notch the
    // response is far below it). Between the anti-resonance and the resonance the sweep passes
    // the lightly damped mode faster than it rings out (0.3 s at ζ = 0.03, while the sweep
    // moves 1.5 Hz), so that each segment's window weighs the excitation and the ringing it left
    // differently: there the estimate is off by up to 10 %, and the coherence dips to 0.93.
    let model = TwoMass::of(&plant).response(
        OutputSignal::MotorPosition,
        &DriveSetup::of(&plant),
        TE,
        &frf.frequency_hz,
    );
    let (mut checked, mut worst_outside, mut worst_between) = (0, 0.0_f64, 0.0_f64);
    for (k, &f) in frf.frequency_hz.iter().enumerate() {
        if f < 1.2 * ex.f_min_hz || f > 0.8 * ex.f_max_hz {
            continue;
        }
        let rigid = plant.force_constant_n_per_a / (figures.total_mass_kg * (TAU * f).powi(2));
        let error = (frf.response[k] - model[k]).norm() / model[k].norm().max(rigid);
        if (anti_hz..1.25 * resonance_hz).contains(&f) {
            worst_between = worst_between.max(error);
        } else {
            worst_outside = worst_outside.max(error);
        }
        checked += 1;
    }
    assert!(
        worst_outside < 0.03,
        "outside the modes: {worst_outside:.4}"
    );
    assert!(
        worst_between < 0.10,
        "between the modes: {worst_between:.4}"
    );
    assert!(checked > 100, "{checked} lines checked");
    // The resonance is the largest |ω²·X1/I| (the motor's accelerance), the anti-resonance the
    // smallest: within a line of the undamped figures.
    let df = frf.frequency_hz[1] - frf.frequency_hz[0];
    let band = line(&frf, 0.5 * anti_hz)..line(&frf, 2.0 * resonance_hz);
    let measured = |k: usize| frf.response[k].norm() * frf.frequency_hz[k].powi(2);
    let extremes = |a: &dyn Fn(usize) -> f64| {
        let by = |x: &usize, y: &usize| a(*x).total_cmp(&a(*y));
        let peak = band.clone().max_by(by).expect("lines");
        let notch = band.clone().min_by(by).expect("lines");
        (frf.frequency_hz[peak], frf.frequency_hz[notch])
    };
    let (peak_hz, notch_hz) = extremes(&measured);
    assert!(
        (peak_hz - resonance_hz).abs() <= df,
        "resonance at {peak_hz} Hz, not {resonance_hz}"
    );
    assert!(
        (notch_hz - anti_hz).abs() <= df,
        "anti-resonance at {notch_hz} Hz, not {anti_hz}"
    );
}

#[test]
fn an_excitation_out_of_range_names_its_field() {
    let plant = linear_plant();
    let mut experiment = Experiment::for_plant(&plant, TE);
    experiment.excitation.amplitude_a = 2.0 * plant.current_limit_a;
    let error = simulate_experiment(&plant, &experiment).expect_err("above the limit");
    assert!(error.to_string().starts_with("amplitude_a = "), "{error}");
    experiment = Experiment::for_plant(&plant, TE);
    experiment.excitation.duration_s = 1.0;
    let error = simulate_experiment(&plant, &experiment).expect_err("too short");
    assert!(
        error.to_string().contains("ten periods of f_min_hz"),
        "{error}"
    );
    experiment = Experiment::for_plant(&plant, TE);
    experiment.loop_bandwidth_hz = experiment.excitation.f_min_hz;
    let error = simulate_experiment(&plant, &experiment).expect_err("a loop too fast");
    assert!(
        error.to_string().starts_with("loop_bandwidth_hz"),
        "{error}"
    );
}
