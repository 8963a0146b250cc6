//! The band a flexible fit uses when none is asked: the zoo's open-loop record (white noise on
//! the current at 4 kHz, the encoder's 1 µm steps drowning the position above a few hundred Hz)
//! has a mean coherence below what a fit needs over its excited band; the fit narrows the band
//! to the stretch the coherence supports, says so, and gives the axis's figures. A band asked
//! for is fitted as asked, and its low coherence refused. (A record drowned in noise at every
//! line is refused in `flexible_identification.rs`.)

#[path = "common/flexible_records.rs"]
#[expect(
    dead_code,
    reason = "the zoo serves several test files; this one uses some builders"
)]
mod flexible_records;

use flexible_records::{Axis, Case, Load, Measurement, TE_4_KHZ};
use pfc_workbench::engine::identification::{
    FitOptions, FlexibleError, identify_flexible, identify_flexible_with,
};

/// The zoo's open-loop record of the default two-mass axis (30 kg, 20 kg, 1.27e5 N/m).
fn open_loop() -> Case {
    Case {
        measurement: Measurement::OpenLoop,
        sample_time_s: TE_4_KHZ,
        ..Case::clean(Axis::TwoMass)
    }
}

#[test]
fn the_open_loop_record_is_fitted_over_the_band_its_coherence_supports() {
    let case = open_loop();
    let (record, setup) = case.build();
    let fit = identify_flexible(&record.record(Load::None), &setup).expect("a fit");
    let (from, to) = fit.band_hz;
    assert!(
        1.0 <= from && to < 1000.0 && to - from > 20.0,
        "band {from}–{to} Hz inside 1–2000 Hz, narrowed below its top"
    );
    let narrowed = fit
        .warnings
        .iter()
        .find(|w| w.starts_with("band narrowed to"))
        .expect("the narrowing said");
    eprintln!("{narrowed}; {:?}", fit.rows());
    assert!(
        narrowed.contains("where the coherence supports it") && narrowed.contains("it is 0."),
        "{narrowed}"
    );
    assert!(
        fit.mean_coherence.is_some_and(|g| g >= 0.5),
        "coherence {:?} over the narrowed band",
        fit.mean_coherence
    );
    for (name, value, truth) in [
        ("m1", fit.m1_kg.value, 30.0),
        ("m2", fit.m2_kg.value, 20.0),
        ("k", fit.stiffness_n_per_m.value, 1.27e5),
    ] {
        assert!(
            (value / truth - 1.0).abs() < 0.05,
            "{name} {value} against {truth}: {:?}",
            fit.warnings
        );
    }
}

#[test]
fn a_band_asked_for_is_not_narrowed_and_its_low_coherence_refused() {
    let case = open_loop();
    let (record, setup) = case.build();
    let options = FitOptions {
        band_hz: Some((1.0, 1999.0)),
        ..FitOptions::default()
    };
    let error = identify_flexible_with(&record.record(Load::None), &setup, options)
        .expect_err("the band asked for is refused");
    match error {
        FlexibleError::LowCoherence {
            from_hz,
            to_hz,
            mean,
        } => {
            assert!(
                from_hz >= 1.0 && to_hz <= 1999.0 && mean < 0.5,
                "{from_hz}–{to_hz} Hz at {mean}"
            );
        }
        other => panic!("refused for its coherence, not {other}"),
    }
}
