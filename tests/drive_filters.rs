//! Drive filters placed from the axis: notches on the current set-point that keep every resonance
//! above the loop's bandwidth at least 6 dB below |L| = 1 on every plant of the uncertainty set, on
//! the two-mode gantry.

use pfc_workbench::engine::control::filter::FilterConfig;
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::linear::{analyse, place_notches};
use pfc_workbench::engine::scenario::{Scenario, presets, simulate_strategy};

#[path = "common/open_loop.rs"]
mod open_loop;
use open_loop::peak_db_over;

/// The gantry preset with the industrial speed loop's gain `kv` [A·s/m].
fn gantry(kv: f64) -> Scenario {
    let mut s = presets::builtin("gantry_two_modes")
        .expect("the preset")
        .get()
        .clone();
    s.tuning.industrial.kv_a_per_m_per_s = kv;
    s
}

/// The second mode's margin the placement reports: (without, with, its notch), the scenario
/// with the placed filters, and the band the margin is read over.
fn second_mode(kv: f64) -> (f64, f64, Option<FilterConfig>, Scenario, (f64, f64)) {
    let s = gantry(kv);
    let placed = place_notches(
        &s.clone().check().expect("checks"),
        Strategy::Industrial,
        6.0,
    )
    .expect("placed");
    assert_eq!(
        placed.plants, 17,
        "the nominal plant and the uncertainty set's 16"
    );
    let mode = placed
        .modes
        .iter()
        .find(|m| (m.frequency_hz - 40.26).abs() < 0.05)
        .expect("the tool's mode above the bandwidth");
    let mut filtered = s;
    *filtered.tuning.filters.of_mut(Strategy::Industrial) = placed.filters.clone();
    (
        mode.margin_without_db,
        mode.margin_with_db,
        mode.notch.clone(),
        filtered,
        mode.band_hz,
    )
}

#[test]
fn a_stiffer_cascade_gets_a_notch_that_gives_the_second_mode_six_db_on_every_plant() {
    let (without, with, notch, filtered, band) = second_mode(200.0);
    assert!(
        (3.0..4.0).contains(&without),
        "kv 200: the tool's mode leaves {without:.2} dB"
    );
    assert!(with >= 6.0 - 1e-9, "with the notch: {with:.2} dB");
    let Some(FilterConfig::Notch { frequency_hz, .. }) = notch else {
        panic!("a notch is placed: {notch:?}");
    };
    assert!((frequency_hz - 40.26).abs() < 0.05, "at the mode");
    // Read back independently: the analysis of the filtered scenario on the nominal plant keeps
    // |L| at least 6 dB below 1 around the mode, stays stable and its gain margin is 6 dB too.
    let checked = filtered.check().expect("the written filters check");
    let analysis = analyse(&checked, Strategy::Industrial).expect("analysed");
    let peak_db = peak_db_over(&analysis, band);
    assert!(
        peak_db <= -6.0,
        "nominal |L| around the mode: {peak_db:.2} dB"
    );
    assert!(analysis.stable, "stable with the notch");
    let upward = analysis
        .margins
        .upward_gain_margin
        .expect("a phase crossover limits the gain");
    assert!(upward.margin_db >= 6.0, "gain margin {upward:?}");
    let run = simulate_strategy(&checked, Strategy::Industrial).expect("runs");
    assert!(run.metrics.diverged_at_s.is_none() && run.metrics.cycle_time_s.is_some());
}

#[test]
fn the_shipped_cascade_needs_no_notch_and_the_margin_is_the_gain_the_loop_may_gain() {
    let (without, with, notch, filtered, _) = second_mode(100.0);
    assert!(notch.is_none(), "no notch needed: {notch:?}");
    assert!((9.0..10.0).contains(&without), "{without:.2} dB");
    assert_eq!(without, with);
    assert!(filtered.tuning.filters.of(Strategy::Industrial).is_empty());
    // The margin means its name: the speed loop's gain raised by (margin − 3 dB) leaves 3 dB.
    let kv = 100.0 * 10f64.powf((without - 3.0) / 20.0);
    let (raised, ..) = second_mode(kv);
    assert!((raised - 3.0).abs() < 0.02, "kv {kv:.1}: {raised:.3} dB");
}

#[test]
fn the_load_mode_near_the_cascades_crossover_gets_no_notch_but_a_warning() {
    // The stiffer cascade's crossover (8.6 Hz) lies within half the load's mode (15.2 Hz): the
    // mode is the loop's own. The shipped one's (6.5 Hz) lies below half of it, but
    // gain-stabilising the mode would cost more than 15° at the crossover.
    for (kv, says) in [
        (200.0, "within 2 times the crossover"),
        (100.0, "at most 15°"),
    ] {
        let checked = gantry(kv).check().expect("checks");
        let placed = place_notches(&checked, Strategy::Industrial, 6.0).expect("placed");
        assert!(
            placed
                .warnings
                .iter()
                .any(|w| w.contains("15.18 Hz") && w.contains(says)),
            "kv {kv}: {:?}",
            placed.warnings
        );
        assert!(
            placed
                .modes
                .iter()
                .all(|m| m.frequency_hz > 30.0 || m.notch.is_none()),
            "no notch at the load's mode"
        );
    }
}

#[test]
fn a_notch_placed_on_the_identified_response_sits_where_the_models_does() {
    use pfc_workbench::engine::identification::{
        DriveSetup, Experiment, Record, identify_flexible, simulate_experiment,
    };
    use pfc_workbench::engine::linear::{AxisResponse, place_notches_on};
    use pfc_workbench::engine::model::plant::ChainMass;
    // A drive-train resonance the motor sees: a light motor on a stiff coupling to the carriage,
    // the load behind it (137 Hz above a 16 Hz load mode).
    let mut s = presets::default_scenario();
    s.plant.m1_kg = 3.0;
    s.plant.m2_kg = 27.0;
    s.plant.stiffness_n_per_m = 2e6;
    s.plant.damping_ratio = 0.02;
    s.plant.chain = vec![ChainMass {
        mass_kg: 20.0,
        stiffness_n_per_m: 1.27e5,
        damping_ratio: 0.03,
    }];
    s.model.mass_kg = s.plant.rigid_mass_kg();
    let te = s.simulation.sample_time_s;
    let checked = s.clone().check().expect("checks");
    let mut experiment = Experiment::for_plant(&s.plant, te);
    experiment.excitation.duration_s = 10.0;
    experiment.excitation.f_max_hz = 300.0;
    let record = simulate_experiment(&s.plant, &experiment).expect("the experiment");
    let fit = identify_flexible(
        &Record {
            sample_time_s: te,
            excitation_a: Some(&record.excitation_a),
            current_a: &record.current_a,
            motor_pos_m: &record.motor_pos_m,
            load: None,
        },
        &DriveSetup::of(&s.plant),
    )
    .expect("identified");
    let measured = fit.measured_axis(&s.plant, te).expect("a motor response");
    assert!(
        measured
            .modes
            .iter()
            .any(|m| (m.frequency_hz - 137.0).abs() < 3.0),
        "the coupling's resonance shows: {:?}",
        measured.modes
    );
    // Its damping ratio read from its own half-power width, near the axis's.
    let truth = s.plant.free_modes()[1];
    let seen = measured
        .modes
        .iter()
        .find(|m| (m.frequency_hz - 137.0).abs() < 3.0)
        .expect("the coupling's resonance");
    assert!(
        (seen.damping_ratio / truth.damping_ratio - 1.0).abs() < 0.3,
        "ζ {:.4} measured, {:.4} the axis's",
        seen.damping_ratio,
        truth.damping_ratio
    );
    let strategy = Strategy::CompositePfc;
    let on_model = place_notches_on(
        &checked,
        strategy,
        6.0,
        &[AxisResponse::of_plant(&s.plant, te)],
    )
    .expect("placed on the model");
    let on_record = place_notches_on(&checked, strategy, 6.0, &[measured]).expect("placed");
    let notch_at = |p: &pfc_workbench::engine::linear::NotchPlacement| {
        p.modes
            .iter()
            .filter(|m| m.frequency_hz > 100.0)
            .find_map(|m| match m.notch {
                Some(FilterConfig::Notch { frequency_hz, .. }) => Some(frequency_hz),
                _ => None,
            })
    };
    let (model_hz, record_hz) = (
        notch_at(&on_model).expect("a notch on the model"),
        notch_at(&on_record).expect("a notch on the record"),
    );
    assert!(
        (record_hz - model_hz).abs() < 0.02 * model_hz,
        "{record_hz:.2} Hz on the record, {model_hz:.2} Hz on the model"
    );
    // The record's notches, on the model plant, give the coupling's mode its margin within a dB.
    let band = on_model
        .modes
        .iter()
        .find(|m| m.frequency_hz > 100.0)
        .expect("the coupling's mode")
        .band_hz;
    let mut notched = s.clone();
    *notched.tuning.filters.of_mut(Strategy::CompositePfc) = on_record.filters.clone();
    let analysis = analyse(&notched.check().expect("checks"), strategy).expect("analysed");
    let peak_db = peak_db_over(&analysis, band);
    assert!(
        peak_db <= -5.0,
        "|L| peaks at {peak_db:.2} dB over {band:?}"
    );
    assert!(analysis.stable);
}
