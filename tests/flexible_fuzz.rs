//! The flexible fit always answers: a property test over the record zoo
//! (`common/flexible_records.rs`), each case a random combination of axis, measurement, sample
//! time, drive delay and lag, position noise, reversed sensor, unit scale, load column, band and
//! number of modes, or a degenerate record. Each fit runs on its own thread and must return (a fit
//! or an error) within 60 s, and no text it gives (its rows, its chain's and its model's rows, its
//! warnings, its order note, what it does not determine, the error) may hold a `NaN` or an
//! infinity. Not a test of the figures: only that the fit is bounded and says nothing undefined.

#[path = "common/flexible_records.rs"]
mod flexible_records;

use std::sync::mpsc;
use std::time::Duration;

use flexible_records::{
    Axis, Case, Degenerate, Load, Measurement, PositionNoise, Sign, Subject, TE_2_KHZ, TE_4_KHZ,
};
use pfc_workbench::engine::identification::{FitOptions, identify_flexible_with};
use pfc_workbench::engine::model::plant::PlantConfig;
use proptest::prelude::*;
use proptest::test_runner::{RngAlgorithm, RngSeed, TestCaseError};

/// How long a fit may take at the test profile's speed before it counts as hanging.
const ANSWER_WITHIN: Duration = Duration::from_secs(60);

/// Every text the fit's outcome gives: each row of the fit, of its chain and of the model it
/// chose, its warnings, order note, model name, coherence, what it does not determine and what an
/// Apply to the default plant would need confirmed; or the error's message.
fn texts(subject: &Subject, options: FitOptions) -> Vec<String> {
    let (record, setup) = subject.build();
    match identify_flexible_with(&record.record(subject.load()), &setup, options) {
        Ok(fit) => {
            let mut texts: Vec<String> = fit
                .rows()
                .into_iter()
                .map(|(name, value)| format!("{name}: {value}"))
                .collect();
            if let Some(chain) = &fit.chain {
                texts.extend(chain.rows().into_iter().map(|(n, v)| format!("{n}: {v}")));
            }
            texts.extend(
                fit.model_rows()
                    .into_iter()
                    .map(|(name, value)| format!("{name}: {value}")),
            );
            texts.extend(fit.warnings.iter().cloned());
            texts.push(fit.order_note.clone());
            texts.push(fit.model_name());
            texts.push(fit.coherence_text());
            texts.extend(fit.undetermined());
            texts.extend(fit.undetermined_note());
            texts.extend(fit.apply_concerns(&PlantConfig::default()));
            texts
        }
        Err(error) => vec![format!("error: {error}")],
    }
}

/// Whether `text` holds a number Rust prints for an undefined or infinite value (`NaN`, `inf`,
/// `-inf`) or the sign `∞`, as a word of its own.
fn undefined(text: &str) -> bool {
    text.contains('∞')
        || text
            .split(|c: char| !c.is_alphanumeric())
            .any(|word| matches!(word, "NaN" | "nan" | "inf" | "infinity" | "Infinity"))
}

/// The fit of `subject` with `options`, run on a thread of its own: its texts, or an error when
/// it gives no answer within [`ANSWER_WITHIN`] or panics.
fn answer(subject: Subject, options: FitOptions) -> Result<Vec<String>, TestCaseError> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(texts(&subject, options));
    });
    rx.recv_timeout(ANSWER_WITHIN).map_err(|e| {
        TestCaseError::fail(format!(
            "{} with {options:?}: no answer within {} s ({e})",
            subject.name(),
            ANSWER_WITHIN.as_secs()
        ))
    })
}

fn noise() -> impl Strategy<Value = Option<PositionNoise>> {
    prop_oneof![
        Just(None),
        Just(Some(PositionNoise::Absolute(2e-6))),
        Just(Some(PositionNoise::Absolute(20e-6))),
        Just(Some(PositionNoise::Share(0.01))),
    ]
}

fn case() -> impl Strategy<Value = Case> {
    (
        prop::sample::select(Axis::ALL.to_vec()),
        prop::sample::select(vec![
            Measurement::Chirp,
            Measurement::Chirp,
            Measurement::OpenLoop,
            Measurement::Clipped,
            Measurement::EngineChirp,
            Measurement::SetPoint,
        ]),
        prop::sample::select(vec![TE_2_KHZ, TE_4_KHZ]),
        prop::sample::select(vec![0_usize, 0, 3]),
        prop::sample::select(vec![None, None, Some(640.0)]),
        noise(),
        prop::sample::select(vec![Sign::Right, Sign::MotorReversed, Sign::LoadReversed]),
        prop::sample::select(vec![1.0, 1.0, 1.0, 1e12]),
        prop::sample::select(vec![Load::None, Load::Position, Load::Acceleration]),
    )
        .prop_map(
            |(
                axis,
                measurement,
                sample_time_s,
                delay_samples,
                current_loop_hz,
                noise,
                sign,
                scale,
                load,
            )| Case {
                axis,
                measurement,
                sample_time_s,
                delay_samples,
                current_loop_hz,
                noise,
                sign,
                scale,
                load,
            },
        )
}

fn subject() -> impl Strategy<Value = Subject> {
    prop_oneof![
        5 => case().prop_map(Subject::Case),
        1 => prop::sample::select(Degenerate::ALL.to_vec()).prop_map(Subject::Degenerate),
    ]
}

fn options() -> impl Strategy<Value = FitOptions> {
    (
        prop::sample::select(vec![
            None,
            None,
            Some((1.0, 60.0)),
            Some((2.0, 200.0)),
            Some((0.5, 2000.0)),
        ]),
        prop::sample::select(vec![None, None, Some(1), Some(2), Some(3), Some(4)]),
    )
        .prop_map(|(band_hz, modes)| FitOptions {
            band_hz,
            modes,
            ..FitOptions::default()
        })
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 24,
        // A hanging case costs a minute: no shrinking, no file of failures, the same cases
        // every run.
        max_shrink_iters: 0,
        failure_persistence: None,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(37),
        ..ProptestConfig::default()
    })]

    /// Every record of the zoo gets an answer within a minute, with no undefined number in it.
    #[test]
    fn the_flexible_fit_answers_every_record_without_undefined_numbers(
        subject in subject(),
        options in options(),
    ) {
        let texts = answer(subject, options)?;
        for text in &texts {
            prop_assert!(
                !undefined(text),
                "{} with {:?}: {}",
                subject.name(),
                options,
                text
            );
        }
    }
}

/// Every named record of the zoo (one of each builder: noise of 2 µm, 20 µm and 1 %, reversed
/// sensors, a delay of 0.75 ms, a current loop's lag, an open loop, a clipped current, positions
/// ×1e12, stiff tool modes, a five-mass chain, a sensor on `m2`, the degenerate records) gets an
/// answer within a minute, with no undefined number in it.
#[test]
fn every_named_record_of_the_zoo_gets_an_answer_without_undefined_numbers() {
    for subject in Subject::zoo() {
        let texts = answer(subject, FitOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        for text in &texts {
            assert!(!undefined(text), "{}: {text}", subject.name());
        }
    }
}

/// The check of undefined numbers finds Rust's own printing of them, and only as words.
#[test]
fn undefined_numbers_are_found_as_words() {
    for text in [
        format!("m2 {} kg", f64::NAN),
        format!("k {} N/m", f64::INFINITY),
        format!("{} %", -f64::INFINITY),
        "± ∞".to_owned(),
    ] {
        assert!(undefined(&text), "{text}");
    }
    for text in [
        "Akaike's information criterion",
        "finance, infer, nano",
        "12.5 Hz ± 3 %",
    ] {
        assert!(!undefined(text), "{text}");
    }
}
