//! The flexible fit on records with the defects real ones have (the record zoo,
//! `common/flexible_records.rs`): white position noise of 2 µm, 20 µm and 1 % of the signal
//! leaves the order and the figures of a two-mass axis as they are and warns of no misfit; a
//! three-mass axis keeps its two modes under noise; a stiff tool mode's mass split, which the
//! response hardly shows, is said not determined, with what is, and an Apply needs confirmation;
//! reversals are counted on the motion, not on the noise.

#[path = "common/flexible_records.rs"]
#[expect(
    dead_code,
    reason = "the zoo serves several test files; this one uses some builders"
)]
mod flexible_records;

use flexible_records::{Axis, Case, Load, Measurement, PositionNoise};
use pfc_workbench::engine::identification::{FitOptions, FlexibleFit, identify_flexible_with};

/// Each mass of `fit`'s chain is within its 95 % bound (or 5 %) of `truth` or said not
/// determined.
fn assert_masses_hold_or_are_undetermined(fit: &FlexibleFit, truth: &[f64], what: &str) {
    let chain = fit.chosen_chain().expect("a chain");
    let undetermined = fit.undetermined();
    for (j, (got, want)) in chain.masses_kg.iter().zip(truth).enumerate() {
        if undetermined.contains(&format!("m{}", j + 1)) {
            continue;
        }
        let bound = got.relative_95.expect("a determined mass has a bound");
        assert!(
            relative(got.value, *want) < bound.max(0.05),
            "{what}: m{} {} kg ± {:.1} % against {want} kg",
            j + 1,
            got.value,
            100.0 * bound
        );
    }
}

/// The fit of `case`, with the default options.
fn fit_of(case: &Case) -> FlexibleFit {
    let (record, setup) = case.build();
    identify_flexible_with(&record.record(case.load), &setup, FitOptions::default())
        .unwrap_or_else(|e| panic!("{}: {e}", case.name()))
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The noise the issue names, on the default two-mass axis's closed-loop chirp (the zoo's and the
/// engine's, with 1 N of dry friction): the two-mass model, no misfit said, no mode added, the
/// resonance and the anti-resonance within 1 % of the axis's.
#[test]
fn position_noise_leaves_a_two_mass_axis_its_order_and_its_figures() {
    let truth = Axis::TwoMass.chain();
    let (free, held) = (truth.modes(false, 5e-4), truth.modes(true, 5e-4));
    for measurement in [Measurement::Chirp, Measurement::EngineChirp] {
        for noise in [
            PositionNoise::Absolute(2e-6),
            PositionNoise::Absolute(20e-6),
            PositionNoise::Share(0.01),
        ] {
            let case = Case {
                measurement,
                noise: Some(noise),
                ..Case::clean(Axis::TwoMass)
            };
            let fit = fit_of(&case);
            let what = case.name();
            assert_eq!(fit.modes, 1, "{what}: {}", fit.order_note);
            assert!(
                !fit.misfit && fit.warnings.iter().all(|w| !w.contains("does not fit")),
                "{what}: {:?}",
                fit.warnings
            );
            assert!(
                relative(fit.resonance_hz.value, free[0].0) < 0.01
                    && relative(fit.anti_resonance_hz.value, held[0].0) < 0.01,
                "{what}: {} and {} Hz against {} and {} Hz",
                fit.resonance_hz.value,
                fit.anti_resonance_hz.value,
                free[0].0,
                held[0].0
            );
            assert!(
                fit.undetermined().is_empty(),
                "{what}: {:?}",
                fit.undetermined()
            );
        }
    }
}

/// Reversals are the axis's, not its noise's: 20 µm of noise on the engine's chirp (dry friction,
/// a 1 µm encoder) counts about the clean record's reversals, not thousands.
#[test]
fn reversals_are_counted_on_the_motion_not_on_the_noise() {
    let clean = Case {
        measurement: Measurement::EngineChirp,
        ..Case::clean(Axis::TwoMass)
    };
    let base = fit_of(&clean).reversals;
    assert!(base > 10, "the default experiment reverses: {base}");
    for noise in [
        PositionNoise::Absolute(2e-6),
        PositionNoise::Absolute(20e-6),
    ] {
        let noisy = fit_of(&Case {
            noise: Some(noise),
            ..clean
        });
        assert!(
            noisy.reversals <= 2 * base,
            "{noise:?}: {} reversals against {base} without noise",
            noisy.reversals
        );
    }
}

/// A mode below the main one keeps the chain's two modes under 2 µm of noise, its masses within
/// 5 %.
#[test]
fn a_three_mass_axis_keeps_its_two_modes_under_noise() {
    let case = Case {
        noise: Some(PositionNoise::Absolute(2e-6)),
        ..Case::clean(Axis::ThreeMass)
    };
    let fit = fit_of(&case);
    let chain = fit
        .chosen_chain()
        .unwrap_or_else(|| panic!("{}: {}", case.name(), fit.order_note));
    assert_eq!(chain.modes(), 2, "{}", fit.order_note);
    for (got, want) in chain
        .masses_kg
        .iter()
        .zip(&Axis::ThreeMass.chain().masses_kg)
    {
        assert!(
            relative(got.value, *want) < 0.05,
            "{} kg against {want} kg",
            got.value
        );
    }
    assert!(!fit.misfit, "{:?}", fit.warnings);
}

/// The stiff tool (4 kg at 66 Hz behind the load), seen by an accelerometer on it: either the fit
/// determines every mass within its bound, or what it does not determine is said, with the total
/// mass and the modes' frequencies it does determine, and an Apply waits for confirmation. No
/// figure is shown off the truth by more than its bound without being said not determined.
#[test]
fn a_stiff_tool_modes_mass_split_is_said_undetermined_or_holds_its_bound() {
    let truth = Axis::ToolAt66Hz.chain();
    for load in [Load::None, Load::Acceleration] {
        let case = Case {
            load,
            ..Case::clean(Axis::ToolAt66Hz)
        };
        let fit = fit_of(&case);
        let what = case.name();
        if fit.chosen_chain().is_none() {
            // The two-mass model: the tool rides in m2, the total mass holds.
            let total: f64 = truth.masses_kg.iter().sum();
            assert!(
                relative(fit.total_mass_kg.value, total) < 0.03,
                "{what}: {} kg against {total} kg",
                fit.total_mass_kg.value
            );
            continue;
        }
        let undetermined = fit.undetermined();
        assert_masses_hold_or_are_undetermined(&fit, &truth.masses_kg, &what);
        if !undetermined.is_empty() {
            let note = fit.undetermined_note().expect("a note");
            assert!(note.contains("total mass"), "{what}: {note}");
            let concerns = fit.apply_concerns(&truth.plant());
            assert!(
                concerns.iter().any(|c| c.contains("does not determine")),
                "{what}: {concerns:?}"
            );
        }
    }
}

/// The five-mass chain (modes at 8.3, 17.8, 30.0 and 60.1 Hz). Its load sensor on the end mass
/// sees all four modes, the two upper ones hardly standing out of the position's steep roll-off
/// (the count of its extremes finds two): the fit goes up in order while the model misses the
/// record beyond its noise and gives the four modes, each within 3 % of the axis's; each mass
/// within its bound or said not determined, the total mass within 3 %. The motor alone hardly
/// sees the upper two (each nearly cancelled by its anti-resonance, 30.03 against 30.02 Hz): it
/// gets the two modes it shows, the masses behind lumped, clean and under 2 µm of noise.
#[test]
fn a_five_mass_chain_gets_the_modes_its_sensors_see() {
    let truth = Axis::FiveMass.chain();
    let free = truth.modes(false, 5e-4);
    let total: f64 = truth.masses_kg.iter().sum();
    for (load, noise, modes) in [
        (Load::Position, None, 4),
        (Load::None, None, 2),
        (Load::None, Some(PositionNoise::Absolute(2e-6)), 2),
    ] {
        let case = Case {
            load,
            noise,
            ..Case::clean(Axis::FiveMass)
        };
        let fit = fit_of(&case);
        let what = case.name();
        let chain = fit
            .chosen_chain()
            .unwrap_or_else(|| panic!("{what}: {}", fit.order_note));
        assert_eq!(chain.modes(), modes, "{what}: {}", fit.order_note);
        for (got, want) in chain.resonances_hz.iter().zip(&free) {
            assert!(
                relative(got.value, want.0) < 0.03,
                "{what}: {} Hz against {} Hz",
                got.value,
                want.0
            );
        }
        assert!(
            relative(chain.total_mass_kg.value, total) < 0.03,
            "{what}: {} kg against {total} kg",
            chain.total_mass_kg.value
        );
        if modes == 4 {
            assert_masses_hold_or_are_undetermined(&fit, &truth.masses_kg, &what);
        }
        assert!(!fit.misfit, "{what}: {:?}", fit.warnings);
    }
}
