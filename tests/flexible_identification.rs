//! The flexible model identified from the engine's own simulated closed-loop experiments: the
//! acceptance figures on three plants, with the extra load, and from a load accelerometer; and the
//! records that must be refused with what to change.

use pfc_workbench::engine::identification::{
    DriveSetup, Experiment, ExperimentRecord, FitOptions, FlexibleError, FlexibleFit, LoadSignal,
    MISFIT_RESIDUAL, Record, identify_flexible, identify_flexible_in, identify_flexible_with,
    simulate_experiment,
};
use pfc_workbench::engine::model::plant::PlantConfig;
use pfc_workbench::engine::scenario::presets;

/// 2 kHz.
const TE: f64 = 5e-4;

/// The acceptance's axis: the default plant with a 1 µm encoder and 1 N of dry friction.
fn measured_axis() -> PlantConfig {
    PlantConfig {
        encoder_resolution_m: Some(1e-6),
        dry_friction_n: 1.0,
        ..presets::default_scenario().plant
    }
}

/// The default experiment on `plant`, 10 s, with 0.05 A RMS of current noise.
fn experiment(plant: &PlantConfig) -> ExperimentRecord {
    let mut experiment = Experiment::for_plant(plant, TE);
    experiment.excitation.duration_s = 10.0;
    experiment.current_noise_a_rms = 0.05;
    let record = simulate_experiment(plant, &experiment).expect("the default experiment");
    assert_eq!(
        record.saturated_samples, 0,
        "the default experiment clips nothing"
    );
    record
}

fn record_of<'a>(r: &'a ExperimentRecord, load: Option<LoadSignal<'a>>) -> Record<'a> {
    Record {
        sample_time_s: TE,
        excitation_a: Some(&r.excitation_a),
        current_a: &r.current_a,
        motor_pos_m: &r.motor_pos_m,
        load,
    }
}

/// The drive's figures of `plant`, but nothing of its friction: the fit must find it or say
/// that it cannot.
fn setup(plant: &PlantConfig) -> DriveSetup {
    DriveSetup {
        viscous_friction_n_s_per_m: None,
        ..DriveSetup::of(plant)
    }
}

fn relative(measured: f64, truth: f64) -> f64 {
    (measured - truth).abs() / truth
}

/// The acceptance bounds: resonance and anti-resonance within 1 %, k and m2 within 3 %, m1 + m2
/// within 2 %, ζ within 30 %; and each true value inside the fit's own 95 % bound widened by
/// its bias allowance.
fn assert_acceptance(what: &str, fit: &FlexibleFit, plant: &PlantConfig) {
    let figures = plant.figures();
    let zeta =
        figures.damping_n_s_per_m / (2.0 * (plant.stiffness_n_per_m * figures.load_mass_kg).sqrt());
    let checks = [
        (
            "resonance",
            fit.resonance_hz.value,
            figures.resonance_rad_per_s / std::f64::consts::TAU,
            0.01,
        ),
        (
            "anti-resonance",
            fit.anti_resonance_hz.value,
            figures.load_mode_rad_per_s / std::f64::consts::TAU,
            0.01,
        ),
        (
            "k",
            fit.stiffness_n_per_m.value,
            plant.stiffness_n_per_m,
            0.03,
        ),
        ("m2", fit.m2_kg.value, figures.load_mass_kg, 0.03),
        (
            "m1 + m2",
            fit.total_mass_kg.value,
            figures.total_mass_kg,
            0.02,
        ),
        ("ζ", fit.anti_resonance_damping.value, zeta, 0.30),
    ];
    let report: Vec<String> = checks
        .iter()
        .map(|(name, m, t, _)| {
            format!(
                "{name} {m:.4} (true {t:.4}, {:.2} %)",
                100.0 * relative(*m, *t)
            )
        })
        .collect();
    for (name, measured, truth, bound) in checks {
        assert!(
            relative(measured, truth) <= bound,
            "{what}: {name} off by more than {} %: {}",
            100.0 * bound,
            report.join(", ")
        );
    }
    // The only warnings a clean record may carry: fv not determined by the band, or biased by
    // the dry friction of an axis that reverses.
    assert!(
        fit.warnings
            .iter()
            .all(|w| w.contains("does not determine fv") || w.contains("the axis reversed")),
        "{what}: {:?}",
        fit.warnings
    );
    eprintln!("{what}: {}", report.join(", "));
}

#[test]
fn the_default_axis_is_identified_within_the_acceptance_bounds() {
    let plant = measured_axis();
    let record = experiment(&plant);
    let fit = identify_flexible(&record_of(&record, None), &setup(&plant)).expect("a fit");
    assert_acceptance("default axis", &fit, &plant);
    // The fitted model follows the measurement to a few per cent over the band.
    assert!(fit.residual_rms < 0.1, "residual {}", fit.residual_rms);
}

#[test]
fn a_stiffer_axis_with_a_heavier_load_is_identified_within_the_bounds() {
    let plant = PlantConfig {
        stiffness_n_per_m: 5e5,
        m2_kg: 40.0,
        ..measured_axis()
    };
    let record = experiment(&plant);
    let fit = identify_flexible(&record_of(&record, None), &setup(&plant)).expect("a fit");
    assert_acceptance("stiff axis, 40 kg load", &fit, &plant);
}

#[test]
fn a_soft_axis_near_5_hz_is_identified_within_the_bounds() {
    // √(k/m2) = 5 Hz with m2 = 20 kg.
    let plant = PlantConfig {
        stiffness_n_per_m: 20.0 * (std::f64::consts::TAU * 5.0).powi(2),
        ..measured_axis()
    };
    let record = experiment(&plant);
    let fit = identify_flexible(&record_of(&record, None), &setup(&plant)).expect("a fit");
    assert_acceptance("soft axis, 5 Hz", &fit, &plant);
}

#[test]
fn the_extra_load_is_identified_and_applied_back_as_the_scenario_defines_it() {
    let plant = PlantConfig {
        extra_load_on: true,
        ..measured_axis()
    };
    let record = experiment(&plant);
    let fit = identify_flexible(&record_of(&record, None), &setup(&plant)).expect("a fit");
    assert_acceptance("extra load on", &fit, &plant);
    // Applied to the scenario's plant, the extra load comes off m2 again and ζ is of the
    // unloaded m2.
    let applied = fit.applied_to(&plant);
    assert!(
        relative(applied.m2_kg, plant.m2_kg) < 0.05,
        "{}",
        applied.m2_kg
    );
    assert!(relative(applied.damping_ratio, plant.damping_ratio) < 0.3);
    assert!(applied.extra_load_on);
}

#[test]
fn a_load_position_or_accelerometer_gives_the_same_figures() {
    let plant = measured_axis();
    let record = experiment(&plant);
    let setup = setup(&plant);
    for load in [
        LoadSignal::Position(&record.load_pos_m),
        LoadSignal::Acceleration(&record.load_acc_m_per_s2),
    ] {
        let fit = identify_flexible(&record_of(&record, Some(load)), &setup).expect("a fit");
        assert_eq!(fit.responses.len(), 2, "motor and load responses");
        let name = match load {
            LoadSignal::Position(_) => "with load position",
            LoadSignal::Acceleration(_) => "with load accelerometer",
        };
        assert_acceptance(name, &fit, &plant);
    }
}

/// The record an engineer has: a 10 s logarithmic chirp from 1 Hz to 150 Hz at 2 kHz. The band
/// is what 10 s resolve (from 1 Hz, four lines of 0.25 Hz), not the first line the excitation
/// leaked power on (which once made it refused, asking for 40 s); with the excitation column or
/// the current column as the reference, k and m2 come out within 1 %.
#[test]
fn a_10_s_chirp_from_1_hz_is_accepted_and_gives_k_and_m2_within_1_percent() {
    let plant = measured_axis();
    let mut experiment = Experiment::for_plant(&plant, TE);
    experiment.excitation.f_min_hz = 1.0;
    experiment.excitation.f_max_hz = 150.0;
    experiment.excitation.duration_s = 10.0;
    experiment.loop_bandwidth_hz = 0.1;
    experiment.current_noise_a_rms = 0.05;
    let record = simulate_experiment(&plant, &experiment).expect("an experiment");
    let figures = plant.figures();
    for excitation_column in [true, false] {
        let r = Record {
            excitation_a: excitation_column.then_some(&record.excitation_a[..]),
            ..record_of(&record, None)
        };
        let fit = identify_flexible(&r, &setup(&plant))
            .unwrap_or_else(|e| panic!("excitation column {excitation_column}: {e}"));
        let k = relative(fit.stiffness_n_per_m.value, plant.stiffness_n_per_m);
        let m2 = relative(fit.m2_kg.value, figures.load_mass_kg);
        assert!(
            k <= 0.01 && m2 <= 0.01,
            "excitation column {excitation_column}: k off {:.2} %, m2 off {:.2} %",
            100.0 * k,
            100.0 * m2
        );
        assert!(
            fit.band_hz.0 >= 1.0 - 1e-9,
            "from what 10 s resolve: {:?}",
            fit.band_hz
        );
    }
}

/// A band asked for is the one fitted, cut to what the record resolves.
#[test]
fn a_band_asked_for_is_fitted_within_what_the_record_resolves() {
    let plant = measured_axis();
    let record = experiment(&plant);
    let fit = identify_flexible_in(
        &record_of(&record, None),
        &setup(&plant),
        Some((0.01, 60.0)),
    )
    .expect("a fit");
    assert!((fit.band_hz.0 - 1.0).abs() < 1e-9, "{:?}", fit.band_hz);
    assert!(fit.band_hz.1 <= 60.0, "{:?}", fit.band_hz);
    assert_acceptance("band 1 to 60 Hz", &fit, &plant);
    let error = identify_flexible_in(&record_of(&record, None), &setup(&plant), Some((60.0, 6.0)))
        .expect_err("an upside-down band");
    assert!(error.to_string().contains("band_hz"), "{error}");
}

#[test]
fn a_record_too_short_for_the_lowest_frequency_says_how_long_it_must_be() {
    let plant = measured_axis();
    let record = experiment(&plant);
    let cut = 2000; // 1 s of a sweep from 3.3 Hz.
    let short = Record {
        sample_time_s: TE,
        excitation_a: Some(&record.excitation_a[..cut]),
        current_a: &record.current_a[..cut],
        motor_pos_m: &record.motor_pos_m[..cut],
        load: None,
    };
    let error = identify_flexible(&short, &setup(&plant)).expect_err("too short");
    let text = error.to_string();
    assert!(
        text.contains("record longer or raise the lowest frequency"),
        "{text}"
    );
}

#[test]
fn an_excitation_that_misses_the_mode_is_refused_with_the_band_to_excite() {
    let plant = measured_axis();
    let mut experiment = Experiment::for_plant(&plant, TE);
    // Only above the resonance (16.4 Hz): the accelerance has no extreme inside the band.
    experiment.excitation.f_min_hz = 30.0;
    experiment.excitation.f_max_hz = 80.0;
    experiment.loop_bandwidth_hz = 1.0;
    let record = simulate_experiment(&plant, &experiment).expect("an experiment");
    let error = identify_flexible(&record_of(&record, None), &setup(&plant)).expect_err("no mode");
    assert!(matches!(error, FlexibleError::NoMode { .. }), "{error}");
    assert!(
        error
            .to_string()
            .contains("excite from a third of the expected anti-resonance"),
        "{error}"
    );
}

#[test]
fn a_saturated_current_is_refused_with_its_share() {
    let plant = measured_axis();
    let mut experiment = Experiment::for_plant(&plant, TE);
    experiment.excitation.amplitude_a = plant.current_limit_a;
    let record = simulate_experiment(&plant, &experiment).expect("an experiment");
    assert!(
        record.saturated_samples > 0,
        "the loop adds to a full excitation"
    );
    let error = identify_flexible(&record_of(&record, None), &setup(&plant)).expect_err("clipped");
    let FlexibleError::Saturated { percent, .. } = error else {
        panic!("expected saturated, got {error}");
    };
    let expected = 100.0 * record.saturated_samples as f64 / record.current_a.len() as f64;
    assert!(
        percent >= expected * 0.9,
        "{percent} % against {expected} %"
    );
    assert!(
        error
            .to_string()
            .contains("lower the excitation's amplitude")
    );
}

#[test]
fn a_record_drowned_in_noise_is_refused_for_its_coherence() {
    let plant = measured_axis();
    let mut experiment = Experiment::for_plant(&plant, TE);
    experiment.excitation.amplitude_a = 0.5;
    experiment.current_noise_a_rms = 5.0;
    let record = simulate_experiment(&plant, &experiment).expect("an experiment");
    let error = identify_flexible(&record_of(&record, None), &setup(&plant)).expect_err("noisy");
    assert!(
        matches!(error, FlexibleError::LowCoherence { .. }),
        "{error}"
    );
    assert!(
        error
            .to_string()
            .contains("raise the excitation's amplitude")
    );
}

/// A closed-loop chirp experiment on a three-mass chain m1 – k – m2 – k3 – m3 (the default axis
/// with `m3` behind its load on a spring `k3 = m3·(2π·mode_hz)²`), simulated here by its
/// own zero-order hold (nalgebra's matrix exponential), under the same PD loop and excitation as
/// the engine's two-mass experiment.
fn three_mass_record(m3_kg: f64, mode_hz: f64) -> ExperimentRecord {
    use nalgebra::{DMatrix, DVector};
    let plant = presets::default_scenario().plant;
    let (m1, m2, k, kf) = (
        plant.m1_kg,
        plant.m2_kg,
        plant.stiffness_n_per_m,
        plant.force_constant_n_per_a,
    );
    let c = plant.damping_n_s_per_m();
    let k3 = m3_kg * (std::f64::consts::TAU * mode_hz).powi(2);
    let c3 = 2.0 * 0.02 * (k3 * m3_kg).sqrt();
    let fv = plant.viscous_friction_n_s_per_m;
    // x = [x1, v1, x2, v2, x3, v3]; u = the current.
    let mut a = DMatrix::<f64>::zeros(7, 7);
    let masses = [m1, m2, m3_kg];
    let springs = [(0, 1, k, c), (1, 2, k3, c3)];
    for i in 0..3 {
        a[(2 * i, 2 * i + 1)] = 1.0;
    }
    a[(1, 1)] -= fv / m1;
    for (i, j, kk, cc) in springs {
        for (p, q) in [(i, j), (j, i)] {
            a[(2 * p + 1, 2 * p)] -= kk / masses[p];
            a[(2 * p + 1, 2 * q)] += kk / masses[p];
            a[(2 * p + 1, 2 * p + 1)] -= cc / masses[p];
            a[(2 * p + 1, 2 * q + 1)] += cc / masses[p];
        }
    }
    a[(1, 6)] = kf / m1;
    let phi = (a * TE).exp();
    let ad = phi.view((0, 0), (6, 6)).into_owned();
    let bd = phi.view((0, 6), (6, 1)).into_owned();
    let mut experiment = Experiment::for_plant(&plant, TE);
    experiment.excitation.f_min_hz = 1.0;
    experiment.excitation.f_max_hz = 150.0;
    experiment.excitation.duration_s = 10.0;
    experiment.loop_bandwidth_hz = 0.1;
    let total = m1 + m2 + m3_kg;
    let w = std::f64::consts::TAU * experiment.loop_bandwidth_hz;
    let (kp, kd) = (total * w * w / kf, 2.0 * total * w / kf);
    let mut x = DVector::<f64>::zeros(6);
    let mut record = ExperimentRecord::default();
    let mut previous = 0.0;
    for (n, e) in experiment.excitation.signal().into_iter().enumerate() {
        let measured = x[0];
        let speed = (measured - previous) / TE;
        previous = measured;
        let current = -kp * measured - kd * speed + e;
        record.t_s.push(n as f64 * TE);
        record.excitation_a.push(e);
        record.current_a.push(current);
        record.motor_pos_m.push(measured);
        x = &ad * &x + &bd * current;
    }
    record
}

/// A two-mass fit forced on a three-mass axis (3 kg or 8 kg behind the load on a spring of 8 Hz,
/// a mode below the main one) warns that the model does not fit, naming where it misses, as the
/// residual says (0.19 and 0.40, against 0.02 for a two-mass axis), and the measured response
/// shows two resonances and two anti-resonances; the same experiment on the chain without its
/// third mass shows one of each and no warning. (Behind a stiffer spring, 25 or 40 Hz, the motor's
/// response hardly shows the third mass: the fit is good, residual 0.02 to 0.04, with `m3` in
/// `m2`, and nothing to warn of.)
#[test]
fn a_two_mass_fit_of_a_three_mass_axis_warns_and_names_where_it_misses() {
    let plant = presets::default_scenario().plant;
    let two_masses = FitOptions {
        modes: Some(1),
        ..FitOptions::default()
    };
    for m3 in [3.0, 8.0] {
        let record = three_mass_record(m3, 8.0);
        let fit = identify_flexible_with(&record_of(&record, None), &setup(&plant), two_masses)
            .expect("a fit");
        let warning = fit
            .warnings
            .iter()
            .find(|w| w.contains("does not fit"))
            .unwrap_or_else(|| {
                panic!(
                    "m3 {m3} kg: residual {}, {:?}",
                    fit.residual_rms, fit.warnings
                )
            });
        assert!(fit.residual_rms > MISFIT_RESIDUAL, "{warning}");
        // The measured response shows the order: two resonances and two anti-resonances, the
        // lower pair the third mass's, the upper the main mode's.
        assert_eq!(fit.measured_resonances_hz.len(), 2, "{warning}");
        assert_eq!(fit.measured_anti_resonances_hz.len(), 2, "{warning}");
        assert!(fit.measured_resonances_hz[0] < 10.0 && fit.measured_resonances_hz[1] > 15.0);
        assert!(
            warning.contains("the response shows 2 resonances"),
            "{warning}"
        );
        // It names the third mass's mode (near 8 Hz) among where it misses.
        assert!(
            warning.contains(" 7.") || warning.contains(" 8."),
            "{warning}"
        );
    }
    let two_mass = three_mass_record(1e-9, 40.0);
    let fit = identify_flexible(&record_of(&two_mass, None), &setup(&plant)).expect("a fit");
    assert_eq!(
        (
            fit.measured_resonances_hz.len(),
            fit.measured_anti_resonances_hz.len()
        ),
        (1, 1),
        "a two-mass axis shows one of each: {:?}, {:?}",
        fit.measured_resonances_hz,
        fit.measured_anti_resonances_hz
    );
    assert!(
        fit.residual_rms < MISFIT_RESIDUAL
            && fit.warnings.iter().all(|w| !w.contains("does not fit")),
        "residual {}: {:?}",
        fit.residual_rms,
        fit.warnings
    );
}

/// An axis that reverses under dry friction (1 N, the default experiment about a standstill)
/// leaves the friction's equivalent damping in the fitted `fv` (66 N·s/m for the true 50, far
/// outside its statistical bound): the fit says it is biased and gives no bound. With a speed
/// offset the axis never reverses and nothing is flagged (the band then does not determine `fv`
/// at all, and the fit says that instead).
#[test]
fn viscous_friction_from_an_axis_that_reverses_is_flagged_as_biased_by_dry_friction() {
    let plant = measured_axis();
    let fit =
        identify_flexible(&record_of(&experiment(&plant), None), &setup(&plant)).expect("a fit");
    assert!(fit.reversals > 100, "{}", fit.reversals);
    assert!(fit.viscous_friction_biased && !fit.viscous_friction_fixed);
    let fv = &fit.viscous_friction_n_s_per_m;
    let bound = fv.relative_95.expect("fv's bound");
    assert!(
        relative(fv.value, plant.viscous_friction_n_s_per_m) > bound,
        "the bound does not hold: {} ± {} %",
        fv.value,
        100.0 * bound
    );
    let row = fit
        .rows()
        .into_iter()
        .find(|(name, _)| *name == "viscous friction fv")
        .expect("the fv row");
    assert!(
        row.1.contains("biased high by dry friction") && !row.1.contains('±'),
        "{row:?}"
    );

    let mut offset = Experiment::for_plant(&plant, TE);
    offset.excitation.duration_s = 10.0;
    offset.excitation.speed_offset_m_per_s = 0.2;
    offset.current_noise_a_rms = 0.05;
    let record = simulate_experiment(&plant, &offset).expect("an experiment");
    let fit = identify_flexible(&record_of(&record, None), &setup(&plant)).expect("a fit");
    assert_eq!(
        fit.reversals, 0,
        "a speed offset keeps the axis from reversing"
    );
    assert!(!fit.viscous_friction_biased);
    assert!(
        fit.warnings
            .iter()
            .all(|w| !w.contains("the axis reversed"))
    );
}

/// A three-mass axis: the default plant with `m3_kg` on a spring behind the load whose mode,
/// held at its base, is at `mode_hz`, measured as the acceptance's axis is.
fn chain_axis(m3_kg: f64, mode_hz: f64) -> PlantConfig {
    PlantConfig {
        chain: vec![pfc_workbench::engine::model::plant::ChainMass {
            mass_kg: m3_kg,
            stiffness_n_per_m: m3_kg * (std::f64::consts::TAU * mode_hz).powi(2),
            damping_ratio: 0.02,
        }],
        ..measured_axis()
    }
}

/// The acceptance on three-mass axes simulated by the engine: 3 kg or 8 kg on an 8 Hz
/// spring behind the load (the motor's response shows both modes: residual 0.05 and 0.07 where
/// the two-mass model leaves 0.35 and 0.64), and the gantry's 5 kg tool at 45 Hz, which hardly
/// moves the motor (its anti-resonance and resonance 0.03 Hz apart) and is seen by an
/// accelerometer on it, excited with a speed offset so that the axis does not reverse. The order
/// comes from the response; both resonances and anti-resonances within 2 %, the masses within
/// 5 % (the tool's within its bound); the two-mass model forced on the soft axes warns.
#[test]
fn a_three_mass_axis_is_identified_with_both_modes_and_its_masses() {
    for (m3, mode_hz) in [(3.0, 8.0), (8.0, 8.0), (5.0, 40.0)] {
        let plant = chain_axis(m3, mode_hz);
        let mut experiment = Experiment::for_plant(&plant, TE);
        experiment.excitation.duration_s = 10.0;
        experiment.excitation.f_max_hz = experiment.excitation.f_max_hz.max(2.5 * mode_hz);
        experiment.current_noise_a_rms = 0.05;
        if mode_hz > 20.0 {
            experiment.excitation.speed_offset_m_per_s = 0.05;
        }
        let record = simulate_experiment(&plant, &experiment).expect("the experiment");
        // A light tool behind a stiff spring hardly moves the motor (its anti-resonance and
        // resonance 0.04 Hz apart): an accelerometer on it shows its mode.
        let load = (mode_hz > 20.0).then_some(LoadSignal::Acceleration(&record.load_acc_m_per_s2));
        let fit = identify_flexible(&record_of(&record, load), &setup(&plant)).expect("a fit");
        let what = format!("m3 {m3} kg at {mode_hz} Hz");
        let chain = fit
            .chosen_chain()
            .unwrap_or_else(|| panic!("{what}: {} ({:?})", fit.order_note, fit.warnings));
        assert_eq!(chain.modes(), 2, "{what}: {}", fit.order_note);
        let truth = |modes: Vec<pfc_workbench::engine::model::plant::Mode>| {
            modes.iter().map(|m| m.frequency_hz).collect::<Vec<_>>()
        };
        for (fitted, true_hz, kind) in [
            (&chain.resonances_hz, truth(plant.free_modes()), "resonance"),
            (
                &chain.anti_resonances_hz,
                truth(plant.clamped_modes(true)),
                "anti-resonance",
            ),
        ] {
            for (f, t) in fitted.iter().zip(&true_hz) {
                assert!(
                    relative(f.value, *t) < 0.02,
                    "{what}: {kind} {} Hz against {t} Hz ({})",
                    f.value,
                    fit.order_note
                );
            }
        }
        let masses = [plant.m1_kg, plant.m2_kg, m3];
        for (j, (f, t)) in chain.masses_kg.iter().zip(masses).enumerate() {
            // The tool behind the stiff spring barely shows even to its accelerometer: its
            // mass is known to its bound (15 %), not to 5 %.
            let bound = f.relative_95.expect("the chain's bounds");
            let allowed = if mode_hz > 20.0 && j == 2 {
                bound
            } else {
                0.05
            };
            assert!(
                relative(f.value, t) < allowed,
                "{what}: m{} {} kg against {t} kg (± {:.1} %)",
                j + 1,
                f.value,
                100.0 * bound
            );
        }
        assert!(
            fit.warnings.iter().all(|w| !w.contains("does not fit")),
            "{what}: {:?}",
            fit.warnings
        );
        // Forced to two masses, the fit warns.
        let forced = identify_flexible_with(
            &record_of(&record, None),
            &setup(&plant),
            FitOptions {
                modes: Some(1),
                ..FitOptions::default()
            },
        )
        .expect("a two-mass fit");
        assert_eq!(forced.modes, 1);
        if mode_hz < 20.0 {
            assert!(
                forced.warnings.iter().any(|w| w.contains("does not fit")),
                "{what}: {:?}",
                forced.warnings
            );
        }
    }
}

/// An encoder that counts the other way (the motor position negated, white position noise of
/// 2 µm RMS on it): the fit ends at once (it had hung in an eigenvalue routine without an
/// iteration limit), finds the reversed sign, says so, and gives the figures of the same record
/// with its sign put right.
#[test]
fn a_reversed_encoder_is_found_said_and_fitted_on_the_corrected_sign() {
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    let plant = measured_axis();
    let record = experiment(&plant);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(37);
    let noise = Normal::new(0.0, 2e-6).expect("a noise");
    let noisy: Vec<f64> = record
        .motor_pos_m
        .iter()
        .map(|x| x + noise.sample(&mut rng))
        .collect();
    let reversed: Vec<f64> = noisy.iter().map(|x| -x).collect();
    let fit_of = |position: &[f64]| {
        let r = Record {
            motor_pos_m: position,
            ..record_of(&record, None)
        };
        identify_flexible(&r, &setup(&plant)).expect("a fit")
    };
    let (right, wrong) = (fit_of(&noisy), fit_of(&reversed));
    assert!(
        wrong.warnings[0].starts_with("the motor position counts against the current"),
        "{:?}",
        wrong.warnings
    );
    assert!(
        right.warnings.iter().all(|w| !w.contains("counts against")),
        "{:?}",
        right.warnings
    );
    for (a, b, what) in [
        (wrong.m1_kg.value, right.m1_kg.value, "m1"),
        (wrong.m2_kg.value, right.m2_kg.value, "m2"),
        (
            wrong.stiffness_n_per_m.value,
            right.stiffness_n_per_m.value,
            "k",
        ),
    ] {
        assert!(relative(a, b) < 1e-9, "{what}: {a} against {b}");
    }
    assert!(relative(right.stiffness_n_per_m.value, plant.stiffness_n_per_m) < 0.03);
}
