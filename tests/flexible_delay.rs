//! What a real drive adds to a flexible fit, on records of the zoo (`common/flexible_records.rs`)
//! with known answers: a pure delay between the current the drive reports and the force
//! (its computation, 3 samples at 4 kHz: 0.75 ms) and a current loop it does not tell the fit
//! about are fitted as a delay with the two-mass model (not taken for another mode), a record
//! without either keeps no delay, and a response that leads the model is said, not fitted; and a
//! load sensor on the middle mass of a three-mass chain, fitted as the mass it measures
//! (`FitOptions::load_mass`). Not the model's arithmetic (`flexible/response.rs`,
//! `flexible/chain.rs`), only what the fit finds.

#[path = "common/flexible_records.rs"]
#[expect(dead_code, reason = "the zoo's other records are the other tests'")]
mod flexible_records;

use flexible_records::{Axis, Case, Load, TE_4_KHZ};
use pfc_workbench::engine::identification::{FitOptions, FlexibleFit, identify_flexible_with};

/// The fit of `case`'s record, told what the zoo tells it (no current loop, no friction).
fn fitted(case: &Case) -> FlexibleFit {
    let (record, setup) = case.build();
    identify_flexible_with(&record.record(case.load), &setup, FitOptions::default())
        .unwrap_or_else(|e| panic!("{}: {e}", case.name()))
}

/// The two-mass axis's chirp at 4 kHz, motor only.
fn at_4_khz() -> Case {
    Case {
        sample_time_s: TE_4_KHZ,
        ..Case::clean(Axis::TwoMass)
    }
}

fn within(got: f64, want: f64, share: f64, what: &str) {
    assert!(
        (got / want - 1.0).abs() < share,
        "{what}: {got} against {want} (beyond {} %)",
        share * 100.0
    );
}

#[test]
fn a_drive_delay_of_three_samples_is_fitted_with_the_two_mass_model() {
    let case = Case {
        delay_samples: 3,
        ..at_4_khz()
    };
    let fit = fitted(&case);
    assert_eq!(fit.modes, 1, "{}: {}", case.name(), fit.order_note);
    let delay = fit.delay_s.expect("the delay kept");
    println!(
        "delay {:.4} ms ± {:?}, m1 {:.3}, m2 {:.3}, k {:.0}",
        delay.value * 1e3,
        delay.relative_95,
        fit.m1_kg.value,
        fit.m2_kg.value,
        fit.stiffness_n_per_m.value
    );
    within(delay.value, 3.0 * TE_4_KHZ, 0.1, "delay");
    assert!(delay.determined(), "its bound: {delay:?}");
    let axis = case.axis.chain();
    within(fit.m1_kg.value, axis.masses_kg[0], 0.02, "m1");
    within(fit.m2_kg.value, axis.masses_kg[1], 0.02, "m2");
    within(
        fit.stiffness_n_per_m.value,
        axis.springs[0].stiffness_n_per_m,
        0.02,
        "k",
    );
    assert_eq!(fit.model_delay_s(), Some(delay), "the model's delay");
    let row = fit
        .model_rows()
        .into_iter()
        .find(|(name, _)| name == "drive delay")
        .expect("the delay's row");
    assert!(row.1.contains(" ms ± "), "{row:?}");
    assert!(!fit.misfit, "{:?}", fit.warnings);
}

#[test]
fn a_current_loop_the_fit_is_not_told_is_taken_as_a_delay_not_a_mode() {
    let case = Case {
        current_loop_hz: Some(212.0),
        ..at_4_khz()
    };
    let fit = fitted(&case);
    assert_eq!(fit.modes, 1, "{}: {}", case.name(), fit.order_note);
    let delay = fit.delay_s.expect("the lag kept as a delay");
    // A first-order lag of 212 Hz lags as a delay of 1/(2π·212) = 0.75 ms at low frequency.
    let lag_s = 1.0 / (std::f64::consts::TAU * 212.0);
    println!(
        "delay {:.4} ms against the lag's {:.4} ms",
        delay.value * 1e3,
        lag_s * 1e3
    );
    within(delay.value, lag_s, 0.5, "delay");
    let row = fit
        .rows()
        .into_iter()
        .find(|(name, _)| *name == "current loop")
        .expect("the current loop's row");
    assert_eq!(row.1, "ideal (none given): its lag is in the fitted delay");
}

#[test]
fn a_record_without_a_delay_keeps_none() {
    for case in [
        Case::clean(Axis::TwoMass),
        at_4_khz(),
        Case {
            load: Load::Position,
            ..Case::clean(Axis::TwoMass)
        },
    ] {
        let fit = fitted(&case);
        assert_eq!(fit.delay_s, None, "{}", case.name());
        assert_eq!(fit.model_delay_s(), None, "{}", case.name());
        let row = fit
            .model_rows()
            .into_iter()
            .find(|(name, _)| name == "drive delay")
            .expect("the delay's row");
        assert!(row.1.starts_with("none"), "{row:?}");
    }
}

#[test]
fn a_response_that_leads_the_model_is_said_and_left_out() {
    // The positions recorded two samples early: the response leads the current, which no drive
    // does.
    let case = Case {
        delay_samples: 0,
        ..at_4_khz()
    };
    let (mut record, setup) = case.build();
    let lead = 2;
    record.motor_pos_m.drain(..lead);
    let keep = record.motor_pos_m.len();
    for column in [
        &mut record.t_s,
        &mut record.current_a,
        &mut record.load_pos_m,
    ] {
        column.truncate(keep);
    }
    if let Some(e) = &mut record.excitation_a {
        e.truncate(keep);
    }
    let fit = identify_flexible_with(&record.record(Load::None), &setup, FitOptions::default())
        .expect("a fit");
    assert_eq!(fit.delay_s, None, "left out");
    assert!(
        fit.warnings.iter().any(|w| w.contains("negative delay")),
        "said: {:?}",
        fit.warnings
    );
}

#[test]
fn a_load_sensor_on_m2_of_three_masses_is_fitted_as_that_mass() {
    let case = Case {
        load: Load::Position,
        ..Case::clean(Axis::SensorOnM2)
    };
    let (record, setup) = case.build();
    let told = FitOptions {
        load_mass: Some(2),
        ..FitOptions::default()
    };
    let fit = identify_flexible_with(&record.record(Load::Position), &setup, told)
        .unwrap_or_else(|e| panic!("{}: {e}", case.name()));
    assert_eq!(fit.modes, 2, "{}", fit.order_note);
    assert!(!fit.misfit, "no misfit: {:?}", fit.warnings);
    let chain = fit.chosen_chain().expect("the chain");
    let axis = case.axis.chain();
    for (got, want) in chain.masses_kg.iter().zip(&axis.masses_kg) {
        println!("mass {:.4} kg against {want} kg", got.value);
        within(got.value, *want, 0.05, "mass");
    }
    // Not told, the fit takes the sensor for the last mass's and misfits.
    let untold = identify_flexible_with(
        &record.record(Load::Position),
        &setup,
        FitOptions::default(),
    )
    .expect("a fit");
    assert!(untold.misfit, "the misfit said: {}", untold.order_note);
    // A load mass beyond the model's is refused, naming the field.
    for options in [
        FitOptions {
            load_mass: Some(3),
            modes: Some(1),
            ..FitOptions::default()
        },
        FitOptions {
            load_mass: Some(1),
            ..FitOptions::default()
        },
    ] {
        let refused = identify_flexible_with(&record.record(Load::Position), &setup, options)
            .expect_err("refused");
        assert!(refused.to_string().contains("load_mass"), "{refused}");
    }
}
