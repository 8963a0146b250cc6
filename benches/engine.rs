//! Engine benchmarks: one 2-s run through the public path (check, design, run, metrics), with a
//! force step on the load, with four drive filters, the same run of each strategy, the GUI's re-simulation of four strategies, the paper's
//! comparison (16 runs), a 200-case robustness envelope, the loop analysis of the stability view,
//! the notch placement, one auto-tune, the flexible model's identification from a frequency-response record,
//! and the reading of a 10-minute record at 4 kHz.

use std::hint::black_box;
use std::sync::atomic::AtomicBool;

use criterion::{Criterion, criterion_group, criterion_main};
use pfc_workbench::engine::control::filter::{DriveFilter, FilterConfig, FilterPlace};
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::identification::{
    AxisSetup, DriveSetup, Experiment, ExperimentRecord, ReadOptions, Record, identify_flexible,
    read_record, simulate_experiment,
};
use pfc_workbench::engine::linear;
use pfc_workbench::engine::model::disturbance::DisturbanceKind;
use pfc_workbench::engine::model::plant::{ChainMass, PlantConfig};
use pfc_workbench::engine::scenario::presets;
use pfc_workbench::engine::scenario::{simulate, simulate_all};
use pfc_workbench::engine::studies::{
    AutoTuneConfig, Comparison, MapConfig, MismatchRanges, MoveSearch, Sampling, Suppressor,
    autotune, ideal_curves, run_envelope, run_map,
};
use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, Normal};

/// The binary's allocator (`src/main.rs`), so that a run costs here what it costs there.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// Four sections: a low-pass and a biquad on the speed feedback, a notch and a low-pass on the
/// current set-point.
fn four_filters() -> Vec<DriveFilter> {
    let on = |place, filter| DriveFilter { place, filter };
    vec![
        on(
            FilterPlace::SpeedFeedback,
            FilterConfig::LowPass {
                frequency_hz: 300.0,
                damping_ratio: 0.7,
            },
        ),
        on(
            FilterPlace::SpeedFeedback,
            FilterConfig::Biquad {
                numerator_hz: 90.0,
                numerator_damping: 0.1,
                denominator_hz: 120.0,
                denominator_damping: 0.5,
            },
        ),
        on(
            FilterPlace::CurrentSetpoint,
            FilterConfig::Notch {
                frequency_hz: 40.0,
                depth: 0.1,
                width_hz: 25.0,
            },
        ),
        on(
            FilterPlace::CurrentSetpoint,
            FilterConfig::LowPass {
                frequency_hz: 400.0,
                damping_ratio: 0.7,
            },
        ),
    ]
}

fn engine(c: &mut Criterion) {
    let raw = presets::default_scenario();
    // What the GUI, a sweep or an auto-tune pays per run: check the edited scenario, design the
    // controller, discretise the plant, plan and sample the move, run it and score it.
    c.bench_function("public_run__check_and_simulate_default_scenario", |b| {
        b.iter(|| black_box(&raw).check().and_then(|c| simulate(&c)))
    });
    let scenario = raw.check().expect("default checks");
    c.bench_function("simulate__default_scenario", |b| {
        b.iter(|| simulate(black_box(&scenario)))
    });
    for &strategy in Strategy::ALL {
        let s = scenario.with_strategy(strategy);
        c.bench_function(&format!("simulate__{}_jerk", strategy.key()), |b| {
            b.iter(|| simulate(black_box(&s)))
        });
    }
    // A 50 N step on the load 0.2 s after the move: the undisturbed run is stepped alongside,
    // and the run lasts 0.2 s longer.
    let mut disturbed = raw.clone();
    disturbed.disturbance.kind = DisturbanceKind::ForceStep;
    // An axis with a second mode (a tool on a spring behind the load): three masses.
    let gantry = presets::builtin("gantry_two_modes")
        .expect("the preset")
        .get()
        .clone();
    c.bench_function("public_run__gantry_two_modes", |b| {
        b.iter(|| black_box(&gantry).check().and_then(|c| simulate(&c)))
    });
    // The default run with four drive filters in its speed loop (two on the speed feedback,
    // two on the current set-point), against the same run without (the first bench above).
    let mut filtered = raw.clone();
    *filtered.tuning.filters.of_mut(Strategy::CascadedPfc) = four_filters();
    c.bench_function("public_run__four_drive_filters", |b| {
        b.iter(|| black_box(&filtered).check().and_then(|c| simulate(&c)))
    });
    c.bench_function("public_run__force_step_on_the_load", |b| {
        b.iter(|| black_box(&disturbed).check().and_then(|c| simulate(&c)))
    });
    c.bench_function("gui_resimulate__four_strategies", |b| {
        b.iter(|| simulate_all(black_box(&scenario), Strategy::ALL))
    });
    c.bench_function("compare__paper_16_runs", |b| {
        b.iter(|| Comparison::run(black_box(&scenario)))
    });
    let ranges = MismatchRanges::default();
    let sampling = Sampling::Random {
        cases: 200,
        seed: 1,
    };
    c.bench_function("envelope__cascaded_pfc_200_cases", |b| {
        b.iter(|| {
            run_envelope(
                black_box(&scenario),
                Strategy::CascadedPfc,
                &ranges,
                sampling,
            )
        })
    });
    c.bench_function("stability__four_strategies", |b| {
        b.iter(|| {
            Strategy::ALL
                .iter()
                .copied()
                .map(|strategy| linear::analyse(black_box(&scenario), strategy).is_ok())
                .collect::<Vec<bool>>()
        })
    });
    // The notch placement of the window's Place notches: the gantry's stiffer cascade over the
    // uncertainty set's 17 plants.
    let mut stiff = gantry.clone();
    stiff.tuning.industrial.kv_a_per_m_per_s = 200.0;
    let stiff = stiff.check().expect("the stiffer gantry checks");
    c.bench_function("place_notches__gantry_industrial_17_plants", |b| {
        b.iter(|| linear::place_notches(black_box(&stiff), Strategy::Industrial, 6.0))
    });
}

fn tuning(c: &mut Criterion) {
    let scenario = presets::default_scenario().check().expect("default checks");
    let mut group = c.benchmark_group("autotune");
    group.sample_size(10);
    let config = AutoTuneConfig {
        nominal: true,
        ..AutoTuneConfig::default()
    };
    let cancel = AtomicBool::new(false);
    group.bench_function("cascaded_pfc_nominal", |b| {
        b.iter(|| {
            autotune(
                black_box(&scenario),
                Strategy::CascadedPfc,
                &config,
                &|_| {},
                &cancel,
            )
        })
    });
    // Over the default uncertainty set: the nominal plant, 8 corners, 8 samples.
    let robust = AutoTuneConfig {
        tune_jerk_time: true,
        ..AutoTuneConfig::default()
    };
    group.bench_function("cascaded_pfc_jerk_uncertainty_17_cases", |b| {
        b.iter(|| {
            autotune(
                black_box(&scenario),
                Strategy::CascadedPfc,
                &robust,
                &|_| {},
                &cancel,
            )
        })
    });
    // The co-design (issue 12): the move searched with the tuning, every suppressor.
    let co_design = AutoTuneConfig {
        moves: Some(MoveSearch::default()),
        nominal: true,
        ..AutoTuneConfig::default()
    };
    group.bench_function("co_design__cascaded_pfc_nominal", |b| {
        b.iter(|| {
            autotune(
                black_box(&scenario),
                Strategy::CascadedPfc,
                &co_design,
                &|_| {},
                &cancel,
            )
        })
    });
    let co_design_robust = AutoTuneConfig {
        nominal: false,
        ..co_design
    };
    group.bench_function("co_design__cascaded_pfc_uncertainty_17_cases", |b| {
        b.iter(|| {
            autotune(
                black_box(&scenario),
                Strategy::CascadedPfc,
                &co_design_robust,
                &|_| {},
                &cancel,
            )
        })
    });
    group.finish();
    // The robustness curves of the jerk time and every shaper with ideal tracking (201 errors).
    let errors: Vec<f64> = (0..=200).map(|k| -50.0 + 0.5 * f64::from(k)).collect();
    c.bench_function("suppression__ideal_curves_all_shapers", |b| {
        b.iter(|| ideal_curves(black_box(scenario.get()), &errors))
    });
}

/// A move map as issue 13 sizes it: 40 strokes × 20 payloads × the four strategies, bang-bang
/// jerk (3200 runs on the nominal plants, rayon on both cores), and the same over the
/// uncertainty set.
fn maps(c: &mut Criterion) {
    let scenario = presets::default_scenario().check().expect("default checks");
    let config = MapConfig {
        suppressors: vec![Suppressor::JerkTime],
        nominal: true,
        ..MapConfig::of(scenario.get())
    };
    let cancel = AtomicBool::new(false);
    let mut group = c.benchmark_group("map");
    group.sample_size(10);
    group.bench_function("40_strokes_x_20_payloads_x_4_strategies", |b| {
        b.iter(|| run_map(black_box(&scenario), &config, &|_| {}, &cancel))
    });
    // The map as it runs by default: each cell the worst case over the uncertainty set (17 plants).
    let robust = MapConfig {
        nominal: false,
        ..config.clone()
    };
    group.bench_function(
        "40_strokes_x_20_payloads_x_4_strategies_uncertainty_17",
        |b| b.iter(|| run_map(black_box(&scenario), &robust, &|_| {}, &cancel)),
    );
    group.finish();
}

/// The flexible model identified from the experiment: a 10 s closed-loop chirp at 2 kHz
/// on the default axis (1 µm encoder, 1 N dry friction, 0.05 A RMS of current noise); the
/// estimate (Welch H1 from the excitation) and the fit, not the simulated experiment; the same on
/// three-mass axes, with position noise, and 20 s at 4 kHz.
fn identification(c: &mut Criterion) {
    let plant = PlantConfig {
        encoder_resolution_m: Some(1e-6),
        ..presets::default_scenario().plant
    };
    let mut experiment = Experiment::for_plant(&plant, 5e-4);
    experiment.excitation.duration_s = 10.0;
    experiment.current_noise_a_rms = 0.05;
    let record = simulate_experiment(&plant, &experiment).expect("the default experiment");
    let setup = DriveSetup::of(&plant);
    c.bench_function("identify_flexible__10_s_at_2_khz", |b| {
        b.iter(|| {
            let measured = Record {
                sample_time_s: 5e-4,
                excitation_a: Some(&record.excitation_a),
                current_a: &record.current_a,
                motor_pos_m: &record.motor_pos_m,
                load: None,
            };
            black_box(identify_flexible(&measured, &setup).expect("a fit"))
        });
    });
    // A third mass, 3 kg on an 8 Hz spring behind the load: the two-mass fit, then the 2-mode
    // chain the response asks for.
    let three = PlantConfig {
        chain: behind_the_load_at_8_hz(3.0),
        ..plant
    };
    let record = simulate_experiment(&three, &experiment).expect("the experiment");
    c.bench_function("identify_flexible__three_masses_10_s_at_2_khz", |b| {
        b.iter(|| {
            let measured = Record {
                sample_time_s: 5e-4,
                excitation_a: Some(&record.excitation_a),
                current_a: &record.current_a,
                motor_pos_m: &record.motor_pos_m,
                load: None,
            };
            let fit = identify_flexible(&measured, &setup).expect("a fit");
            assert_eq!(fit.modes, 2, "the chain is fitted");
            black_box(fit)
        });
    });
    // Issue 37's speed: a three-mass 10 s record at 2 kHz (5 kg behind the load on a spring
    // that holds it at 8 Hz), clean and with 2 µm RMS of white noise on the motor position (a
    // noisy record no slower than a clean one); and a 20 s two-mass record at 4 kHz.
    let three = PlantConfig {
        chain: behind_the_load_at_8_hz(5.0),
        ..three
    };
    let record = experiment_record(&three, 5e-4, 10.0);
    let setup = DriveSetup::of(&three);
    bench_flexible_fit(
        c,
        "identify_flexible__three_mass_10_s_at_2_khz",
        5e-4,
        &record,
        &setup,
    );
    let noise = Normal::new(0.0, 2e-6).expect("a noise RMS");
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut noisy = record;
    for x in &mut noisy.motor_pos_m {
        *x += noise.sample(&mut rng);
    }
    bench_flexible_fit(
        c,
        "identify_flexible__three_mass_10_s_at_2_khz__noisy",
        5e-4,
        &noisy,
        &setup,
    );
    let two = PlantConfig {
        chain: Vec::new(),
        ..three
    };
    let record = experiment_record(&two, 2.5e-4, 20.0);
    bench_flexible_fit(
        c,
        "identify_flexible__two_mass_20_s_at_4_khz",
        2.5e-4,
        &record,
        &DriveSetup::of(&two),
    );
}

/// `mass_kg` behind the load on a spring that holds it at 8 Hz with the load held, ζ 0.02.
fn behind_the_load_at_8_hz(mass_kg: f64) -> Vec<ChainMass> {
    vec![ChainMass {
        mass_kg,
        stiffness_n_per_m: mass_kg * (std::f64::consts::TAU * 8.0).powi(2),
        damping_ratio: 0.02,
    }]
}

/// The default experiment on `plant` sampled every `sample_time_s` for `duration_s`, with 0.05 A
/// RMS of current noise.
fn experiment_record(plant: &PlantConfig, sample_time_s: f64, duration_s: f64) -> ExperimentRecord {
    let mut experiment = Experiment::for_plant(plant, sample_time_s);
    experiment.excitation.duration_s = duration_s;
    experiment.current_noise_a_rms = 0.05;
    simulate_experiment(plant, &experiment).expect("the experiment")
}

/// The flexible fit of the motor's response in `record` (built once, outside the timed loop),
/// as bench `name`.
fn bench_flexible_fit(
    c: &mut Criterion,
    name: &str,
    sample_time_s: f64,
    record: &ExperimentRecord,
    setup: &DriveSetup,
) {
    c.bench_function(name, |b| {
        b.iter(|| {
            let measured = Record {
                sample_time_s,
                excitation_a: Some(&record.excitation_a),
                current_a: &record.current_a,
                motor_pos_m: &record.motor_pos_m,
                load: None,
            };
            black_box(identify_flexible(&measured, setup).expect("a fit"))
        });
    });
}

/// A scope export of 10 minutes at 4 kHz (2.4 million rows, 6 columns, units in the header),
/// written once to a temporary file and read by the one reader into the axis's terms.
fn records(c: &mut Criterion) {
    use std::io::Write as _;
    const ROWS: usize = 2_400_000;
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("scope.csv");
    {
        let file = std::fs::File::create(&path).expect("create the record");
        let mut out = std::io::BufWriter::new(file);
        writeln!(
            out,
            "Time [s],Position [mm],Current [A],Load position [mm],Load acceleration [m/s2],\
             Excitation [A]"
        )
        .expect("write");
        for n in 0..ROWS {
            let t = n as f64 / 4000.0;
            let (s, c) = (t * 7.0).sin_cos();
            writeln!(
                out,
                "{t:.6},{:.6},{:.5},{:.6},{:.5},{:.5}",
                120.0 * s,
                2.5 * c,
                119.9 * s,
                -3.1 * s,
                0.5 * c
            )
            .expect("write");
        }
    }
    let axis = AxisSetup::default();
    c.bench_function("read_record__10_min_at_4_khz", |b| {
        b.iter(|| {
            let trace = read_record(&path, &[], &[], ReadOptions::default(), &axis)
                .expect("the record reads");
            assert_eq!(trace.t_s.len(), ROWS, "every row");
            black_box(trace)
        });
    });
}

criterion_group!(benches, engine, tuning, maps, identification, records);
criterion_main!(benches);
