//! The record zoo of `common/flexible_records.rs` proved before a fit is tried on it: its chain
//! simulator gives the engine's own simulated experiments (to 1e-9) and the chain's modes in
//! closed form, its delay lags the measured response by its samples, and each defect is what it
//! says (noise of the RMS asked for, seeded; a reversed sensor; a bounded open loop; a clipped
//! current; degenerate records). Not the fit's tests: `flexible_fuzz.rs` feeds these records to
//! it; the ignored `zoo_table` prints what the fit gives on each.

#[path = "common/flexible_records.rs"]
mod flexible_records;

use std::f64::consts::TAU;
use std::time::{Duration, Instant};

use flexible_records::{
    Axis, ChainAxis, Degenerate, Drive, OwnedRecord, PositionNoise, Subject, TE_2_KHZ, TE_4_KHZ,
    chirp_drive, chirp_record, clipped_record, engine_chirp_record, five_mass_axis,
    open_loop_record, reversed_load, reversed_motor, rms_about_mean, scaled, three_mass_axis,
    two_mass_axis, with_position_noise,
};
use pfc_workbench::engine::identification::{
    Experiment, closed_loop_frf, identify_flexible, simulate_experiment,
};
use pfc_workbench::engine::model::plant::{ChainMass, PlantConfig};

/// The largest difference between two columns over the larger's largest magnitude [-].
fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "columns of equal length");
    let scale = b.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

/// A chain mass `mass_kg` held at `mode_hz` by the mass before it, ζ 0.02.
fn chain_mass(mass_kg: f64, mode_hz: f64) -> ChainMass {
    ChainMass {
        mass_kg,
        stiffness_n_per_m: mass_kg * (TAU * mode_hz).powi(2),
        damping_ratio: 0.02,
    }
}

/// The axes both simulators run: the default plant without dry friction; with a 300 Hz current
/// loop and the extra load; with a tool of 5 kg at 40 Hz; and a five-mass chain with its load
/// sensor (end effector) on `m2`.
fn shared_plants() -> Vec<(&'static str, PlantConfig)> {
    let base = PlantConfig {
        dry_friction_n: 0.0,
        ..PlantConfig::default()
    };
    vec![
        ("two masses", base.clone()),
        (
            "current loop, extra load",
            PlantConfig {
                current_loop_bandwidth_hz: Some(300.0),
                extra_load_on: true,
                ..base.clone()
            },
        ),
        (
            "three masses",
            PlantConfig {
                chain: vec![chain_mass(5.0, 40.0)],
                ..base.clone()
            },
        ),
        (
            "five masses, sensor on m2",
            PlantConfig {
                chain: vec![
                    chain_mass(10.0, 12.0),
                    chain_mass(8.0, 25.0),
                    chain_mass(5.0, 45.0),
                ],
                end_effector_mass: Some(2),
                ..base
            },
        ),
    ]
}

/// On every axis both can run (no dry friction, no encoder rounding, whose steps would magnify a
/// difference of rounding), the chain simulator gives the engine's `simulate_experiment` record
/// column by column: the same loop, excitation, ramp, current noise and clipping, the same exact
/// zero-order hold. They differ by 1e-10 to 7e-9 of each column's largest value, the rounding of
/// two propagators accumulated over 20 000 to 40 000 samples on an axis held only by a weak
/// loop; 1e-8 is allowed.
#[test]
fn the_chain_simulator_gives_the_engines_record_to_1e_8() {
    for (name, plant) in shared_plants() {
        for te in [TE_2_KHZ, TE_4_KHZ] {
            let mut experiment = Experiment::for_plant(&plant, te);
            experiment.excitation.duration_s = 10.0;
            experiment.excitation.speed_offset_m_per_s = if te == TE_2_KHZ { 0.02 } else { 0.0 };
            experiment.current_noise_a_rms = 0.05;
            let engine = simulate_experiment(&plant, &experiment).expect("the experiment");
            let chain = ChainAxis::of(&plant).simulate(&Drive::of(&experiment), te);
            let engine = OwnedRecord::of_experiment(engine, te);
            assert_eq!(chain.t_s.len(), engine.t_s.len(), "{name}: samples");
            for (column, ours, theirs) in [
                ("current", &chain.current_a, &engine.current_a),
                ("motor position", &chain.motor_pos_m, &engine.motor_pos_m),
                ("load position", &chain.load_pos_m, &engine.load_pos_m),
                (
                    "load acceleration",
                    &chain.load_acc_m_per_s2,
                    &engine.load_acc_m_per_s2,
                ),
            ] {
                let difference = relative_difference(ours, theirs);
                eprintln!("{name} at {te} s: {column} differs by {difference:e}");
                assert!(
                    difference < 1e-8,
                    "{name} at {te} s: {column} differs by {difference:e}"
                );
            }
            assert_eq!(
                chain.excitation_a, engine.excitation_a,
                "{name}: excitation"
            );
            assert_eq!(chain.t_s, engine.t_s, "{name}: time");
        }
    }
}

/// The sampled chain's modes, taken back from its propagator's eigenvalues, are the chain's
/// closed-form modes: the undamped two-mass axis's `√(k(1/m1 + 1/m2))` free and `√(k/m2)` with
/// the motor held, and the engine's `free_modes` and `clamped_modes` (frequency and damping
/// ratio) of the damped three- and five-mass chains, to 1e-9.
#[test]
fn the_chain_simulators_modes_are_the_closed_form_modes() {
    let undamped = PlantConfig {
        damping_ratio: 0.0,
        ..PlantConfig::default()
    };
    let (m1, m2, k) = (undamped.m1_kg, undamped.m2_kg, undamped.stiffness_n_per_m);
    let axis = ChainAxis::of(&undamped);
    let free = axis.modes(false, TE_2_KHZ);
    let held = axis.modes(true, TE_2_KHZ);
    let closed_free = (k * (1.0 / m1 + 1.0 / m2)).sqrt() / TAU;
    let closed_held = (k / m2).sqrt() / TAU;
    assert!(
        free.len() == 1 && (free[0].0 / closed_free - 1.0).abs() < 1e-9 && free[0].1.abs() < 1e-9,
        "free {free:?} against {closed_free} Hz"
    );
    assert!(
        held.len() == 1 && (held[0].0 / closed_held - 1.0).abs() < 1e-9,
        "held {held:?} against {closed_held} Hz"
    );
    for (name, plant) in shared_plants() {
        let axis = ChainAxis::of(&plant);
        for (what, ours, theirs) in [
            ("free", axis.modes(false, TE_4_KHZ), plant.free_modes()),
            (
                "held",
                axis.modes(true, TE_4_KHZ),
                plant.clamped_modes(true),
            ),
        ] {
            assert_eq!(ours.len(), theirs.len(), "{name}, {what}: {ours:?}");
            for ((f, zeta), mode) in ours.iter().zip(&theirs) {
                assert!(
                    (f / mode.frequency_hz - 1.0).abs() < 1e-9
                        && (zeta - mode.damping_ratio).abs() < 1e-9,
                    "{name}, {what}: {f} Hz ζ {zeta} against {mode:?}"
                );
            }
        }
    }
    // The five-mass chain's four modes lie inside its chirp's band.
    let five = five_mass_axis();
    let modes = five.modes(false, TE_2_KHZ);
    assert_eq!(modes.len(), 4, "{modes:?}");
    assert!(
        modes[0].0 > 5.0 && modes[3].0 < 70.0,
        "four modes in the excited band: {modes:?}"
    );
}

/// The drive's delay of `d` samples multiplies the measured response from the current to the
/// motor by `e^(−jω·d·Te)`: at every line the chirp excites, its phase lags the undelayed
/// axis's by `360°·f·d·Te` (11° at 41 Hz for 0.75 ms) and its magnitude is the same.
#[test]
fn a_drive_delay_lags_the_measured_response_by_its_samples() {
    let exact = ChainAxis {
        encoder_resolution_m: None,
        ..two_mass_axis()
    };
    let drive = chirp_drive(&exact, TE_4_KHZ, 6.0);
    let delayed_axis = ChainAxis {
        delay_samples: 3,
        ..exact.clone()
    };
    let response = |record: &OwnedRecord| {
        closed_loop_frf(
            record
                .excitation_a
                .as_deref()
                .expect("an excitation column"),
            &record.current_a,
            &record.motor_pos_m,
            TE_4_KHZ,
            2.0,
        )
        .expect("a response")
    };
    let plain = response(&exact.simulate(&drive, TE_4_KHZ));
    let delayed = response(&delayed_axis.simulate(&drive, TE_4_KHZ));
    let mut checked = 0;
    for (j, &f) in plain.frequency_hz.iter().enumerate() {
        if !(4.0..=40.0).contains(&f) {
            continue;
        }
        let ratio = delayed.response[j] / plain.response[j];
        let lag_deg = 360.0 * f * 3.0 * TE_4_KHZ;
        assert!(
            (ratio.arg().to_degrees() + lag_deg).abs() < 0.5 && (ratio.norm() - 1.0).abs() < 0.01,
            "{f} Hz: ratio {ratio} against a lag of {lag_deg}°"
        );
        checked += 1;
    }
    assert!(checked > 100, "lines checked: {checked}");
}

/// Position noise has the RMS asked for (2 µm, 20 µm, or 1 % of the signal's own RMS), within
/// 3 % over 20 000 samples, on the motor and on the load; the same seed gives the same record,
/// another seed another.
#[test]
fn position_noise_has_the_rms_asked_for_and_is_seeded() {
    let clean = chirp_record(&two_mass_axis(), TE_2_KHZ);
    for noise in [
        PositionNoise::Absolute(2e-6),
        PositionNoise::Absolute(20e-6),
        PositionNoise::Share(0.01),
    ] {
        let noisy = with_position_noise(clean.clone(), noise, 3);
        for (column, ours, theirs) in [
            ("motor", &noisy.motor_pos_m, &clean.motor_pos_m),
            ("load", &noisy.load_pos_m, &clean.load_pos_m),
        ] {
            let added: Vec<f64> = ours.iter().zip(theirs).map(|(a, b)| a - b).collect();
            let wanted = match noise {
                PositionNoise::Absolute(rms) => rms,
                PositionNoise::Share(share) => share * rms_about_mean(theirs),
            };
            let rms = rms_about_mean(&added);
            assert!(
                (rms / wanted - 1.0).abs() < 0.03,
                "{noise:?}, {column}: {rms:e} m against {wanted:e} m"
            );
        }
        assert_eq!(noisy.current_a, clean.current_a, "the current untouched");
        assert_eq!(
            noisy,
            with_position_noise(clean.clone(), noise, 3),
            "seeded"
        );
        assert_ne!(
            noisy,
            with_position_noise(clean.clone(), noise, 4),
            "another seed"
        );
    }
}

/// A reversed motor encoder negates the motor's position alone; a reversed load sensor the
/// load's position and acceleration alone; a scale multiplies every position.
#[test]
fn reversed_sensors_and_a_scale_change_only_their_columns() {
    let clean = chirp_record(&two_mass_axis(), TE_2_KHZ);
    let negated = |x: &[f64]| x.iter().map(|v| -v).collect::<Vec<f64>>();
    let motor = reversed_motor(clean.clone());
    assert_eq!(motor.motor_pos_m, negated(&clean.motor_pos_m), "motor");
    assert_eq!(motor.load_pos_m, clean.load_pos_m, "the load untouched");
    let load = reversed_load(clean.clone());
    assert_eq!(load.load_pos_m, negated(&clean.load_pos_m), "load");
    assert_eq!(
        load.load_acc_m_per_s2,
        negated(&clean.load_acc_m_per_s2),
        "accelerometer"
    );
    assert_eq!(load.motor_pos_m, clean.motor_pos_m, "the motor untouched");
    let big = scaled(clean.clone(), 1e12);
    assert!(
        big.motor_pos_m
            .iter()
            .zip(&clean.motor_pos_m)
            .all(|(b, c)| *b == c * 1e12 && b.is_finite()),
        "scaled and finite"
    );
}

/// The open-loop record carries only the current, white noise of the 2 A RMS asked for (the weak
/// loop adds under 2 %), and stays within centimetres. Over 10 s the motor's viscous friction
/// alone nearly does that (the speed forgets in `(m1 + m2)/fv` = 1 s; the position wanders as a
/// random walk); over 200 s the walk has gone several times further than the weak loop lets it.
#[test]
fn the_open_loop_record_stays_bounded_and_carries_only_the_current() {
    let axis = two_mass_axis();
    let record = open_loop_record(&axis, TE_2_KHZ, 2.0, 5);
    assert!(record.excitation_a.is_none(), "no excitation column");
    let rms = rms_about_mean(&record.current_a);
    assert!((rms / 2.0 - 1.0).abs() < 0.02, "current RMS {rms} A");
    let reach = |x: &[f64]| x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let within = reach(&record.motor_pos_m);
    assert!(within < 0.05, "within {within} m");
    // 200 s of the same noise, with the weak loop and without.
    let long: Vec<f64> = (0..20)
        .flat_map(|seed| open_loop_record(&axis, TE_2_KHZ, 2.0, seed).current_a)
        .collect();
    let mut drive = chirp_drive(&axis, TE_2_KHZ, 6.0);
    drive.excitation_a = long;
    drive.current_noise_a_rms = 0.0;
    drive.loop_bandwidth_hz = 0.05;
    let held = reach(&axis.simulate(&drive, TE_2_KHZ).motor_pos_m);
    drive.loop_bandwidth_hz = 0.0;
    let drifting = reach(&axis.simulate(&drive, TE_2_KHZ).motor_pos_m);
    eprintln!(
        "open loop: 10 s within {within} m; 200 s within {held} m with the weak loop, {drifting} m without"
    );
    assert!(
        drifting > 2.0 * held,
        "over 200 s: {drifting} m without the loop, {held} m with it"
    );
}

/// A chirp at the full current limit is clipped at about 1 % of its samples (the loop's command on
/// top of the chirp's peaks), each at the limit (and the current noise).
#[test]
fn a_clipped_record_holds_the_current_at_its_limit() {
    let axis = two_mass_axis();
    let record = clipped_record(&axis, TE_2_KHZ, 1.0);
    let share = record.saturated_samples as f64 / record.t_s.len() as f64;
    assert!(share > 0.005, "clipped share {share}");
    let peak = record.current_a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(
        peak <= axis.current_limit_a + 0.3 && peak >= axis.current_limit_a - 0.3,
        "peak {peak} A at the {} A limit",
        axis.current_limit_a
    );
}

/// Each record of the zoo has columns of one length, every value finite; the degenerate ones are
/// what they say.
#[test]
fn every_record_of_the_zoo_is_finite_and_the_degenerate_ones_are_what_they_say() {
    for subject in Subject::zoo() {
        let (record, setup) = subject.build();
        let n = record.t_s.len();
        let name = subject.name();
        for column in [
            &record.current_a,
            &record.motor_pos_m,
            &record.load_pos_m,
            &record.load_acc_m_per_s2,
        ] {
            assert_eq!(column.len(), n, "{name}: a column's length");
            assert!(column.iter().all(|v| v.is_finite()), "{name}: finite");
        }
        assert!(setup.force_constant_n_per_a > 0.0, "{name}: the drive");
        let _ = record.record(subject.load());
    }
    for axis in Axis::ALL {
        // The engine's plant of the chain is the chain again, and the engine runs it.
        let chain = axis.chain();
        assert_eq!(
            ChainAxis::of(&chain.plant()),
            chain,
            "{axis:?}: the plant of the chain"
        );
        let engine = engine_chirp_record(&chain, TE_2_KHZ);
        assert!(
            engine.motor_pos_m.iter().all(|x| x.is_finite()),
            "{axis:?}: the engine's record"
        );
        let record = chirp_record(&axis.chain(), TE_2_KHZ);
        assert!(
            record
                .motor_pos_m
                .iter()
                .all(|x| x.is_finite() && x.abs() < 0.1),
            "{axis:?}: a bounded chirp record"
        );
    }
    let zeros = Degenerate::Zeros.record();
    assert!(
        zeros
            .motor_pos_m
            .iter()
            .chain(&zeros.current_a)
            .all(|v| *v == 0.0),
        "zeros"
    );
    let constant = Degenerate::ConstantPosition.record();
    assert!(
        constant.motor_pos_m.windows(2).all(|w| w[0] == w[1]),
        "constant"
    );
    assert!(
        rms_about_mean(&constant.current_a) > 1.0,
        "an exciting current"
    );
    let step = Degenerate::SingleStep.record();
    let jumps = step.motor_pos_m.windows(2).filter(|w| w[0] != w[1]).count();
    assert_eq!(jumps, 1, "a single step");
    assert_eq!(
        Degenerate::ThreeSamples.record().t_s.len(),
        3,
        "three samples"
    );
    let noise = Degenerate::PureNoise.record();
    assert!(
        (rms_about_mean(&noise.current_a) - 1.0).abs() < 0.05,
        "unit noise"
    );
    // The sensor on m2 reads the middle mass: its response to the 8 Hz mode differs from the
    // last mass's.
    let on_m2 = chirp_record(&Axis::SensorOnM2.chain(), TE_2_KHZ);
    let on_m3 = chirp_record(&three_mass_axis(3.0, 8.0), TE_2_KHZ);
    assert_eq!(on_m2.motor_pos_m, on_m3.motor_pos_m, "the same axis");
    assert!(
        relative_difference(&on_m2.load_pos_m, &on_m3.load_pos_m) > 0.05,
        "another mass"
    );
}

/// What the flexible fit gives on each record of the zoo, one line each (order, residual,
/// warnings and time, the error, or that it gave no answer in 60 s). Not a check: the table the
/// fit is fixed against, run by hand (`cargo test --test flexible_records -- --ignored
/// --nocapture zoo_table`). Each record is fitted in a process of its own ([`zoo_case`]), killed
/// after 60 s, so that a hanging fit does not slow the others' times.
#[test]
#[ignore = "a table printed for the record, a minute each hanging fit"]
fn zoo_table() {
    let exe = std::env::current_exe().expect("the test binary");
    for (index, subject) in Subject::zoo().into_iter().enumerate() {
        let mut child = std::process::Command::new(&exe)
            .args(["--ignored", "--exact", "zoo_case", "--nocapture", "--quiet"])
            .env("ZOO_CASE", index.to_string())
            .stdout(std::process::Stdio::piped())
            .spawn()
            .expect("the case's process");
        let start = Instant::now();
        let finished = loop {
            if child.try_wait().expect("the case's state").is_some() {
                break true;
            }
            if start.elapsed() > Duration::from_secs(60) {
                let _ = child.kill();
                let _ = child.wait();
                break false;
            }
            std::thread::sleep(Duration::from_millis(50));
        };
        let line = if finished {
            let mut out = String::new();
            if let Some(mut stdout) = child.stdout.take() {
                let _ = std::io::Read::read_to_string(&mut stdout, &mut out);
            }
            out.lines()
                .find(|l| l.starts_with("ZOO "))
                .map_or_else(|| format!("no line: {out}"), |l| l[4..].to_owned())
        } else {
            "HANGS: no answer in 60 s".to_owned()
        };
        println!("| {} | {line} |", subject.name());
    }
}

/// The fit of the zoo's record `ZOO_CASE` (an index into `Subject::zoo()`), printed on one line
/// starting `ZOO `: what [`zoo_table`] runs in a process of its own.
#[test]
#[ignore = "run by zoo_table"]
fn zoo_case() {
    let Some(index) = std::env::var("ZOO_CASE")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
    else {
        return;
    };
    let subject = Subject::zoo()[index];
    let (record, setup) = subject.build();
    let start = Instant::now();
    let result = identify_flexible(&record.record(subject.load()), &setup);
    let seconds = start.elapsed().as_secs_f64();
    let line = match result {
        Ok(fit) => format!(
            "Ok: {} mode(s), residual {:.3}, {seconds:.2} s; warnings {:?}; order: {}",
            fit.modes,
            fit.chosen_chain()
                .map_or(fit.residual_rms, |c| c.residual_rms),
            fit.warnings,
            fit.order_note
        ),
        Err(e) => format!("Err ({seconds:.2} s): {e}"),
    };
    println!("ZOO {line}");
}
