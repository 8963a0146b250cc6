//! Each strategy's control law and the scenario's planner as generated C, proved against the
//! engine on every preset (both profiles, the four strategies): the modules compile without a
//! warning under `-std=c99 -Wall -Wextra -pedantic`; the C planner gives the engine's reference
//! signals; driven with the inputs the engine's own law was given in its closed-loop run the C
//! law returns the engine's current at every sample; and the C law closing the loop around the
//! engine's plant gives the run `simulate` gives: the same currents, the same metrics. The same
//! with integral action, a current limit the moves reach, polynomial set-points, a disturbance
//! and drive filters in every loop; single precision within its stated bound.

use std::path::Path;

use pfc_workbench::engine::control::law::Precision;
use pfc_workbench::engine::control::pfc::SetpointHandling;
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::model::disturbance::DisturbanceKind;
use pfc_workbench::engine::model::trajectory::Profile;
use pfc_workbench::engine::scenario::{Scenario, presets};
use rayon::prelude::*;

#[path = "common/c_proof.rs"]
mod c_proof;
#[path = "common/strict_cc.rs"]
mod strict_cc;

use c_proof::{Compiled, all_modules, assert_proven, gap, prove, recorded, replayed};

fn preset_files() -> Vec<Scenario> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("presets");
    let mut out: Vec<Scenario> = std::fs::read_dir(dir)
        .expect("presets/")
        .filter_map(|e| {
            let path = e.ok()?.path();
            (path.extension()? == "ron").then(|| {
                let text = std::fs::read_to_string(&path).expect("readable");
                Scenario::from_ron(&text)
                    .expect("a preset parses")
                    .get()
                    .clone()
            })
        })
        .collect();
    out.sort_by(|a, b| a.name.cmp(&b.name));
    out
}

#[test]
fn every_preset_in_c_replays_the_engines_currents_and_closes_the_loop_to_its_metrics() {
    let cases: Vec<(Scenario, Profile)> = preset_files()
        .into_iter()
        .flat_map(|p| {
            [Profile::BangBangAcceleration, Profile::BangBangJerk].map(|f| (p.clone(), f))
        })
        .collect();
    cases.par_iter().for_each(|(preset, profile)| {
        let mut s = preset.clone();
        s.trajectory.profile = *profile;
        let checked = s.check().expect("a preset checks");
        let compiled = Compiled::new(&checked, &all_modules());
        for &strategy in Strategy::ALL {
            let proof = prove(&compiled, &checked, strategy, true).expect("a preset runs");
            assert_proven(
                &proof,
                &format!("{}, {profile:?}, {strategy:?}", preset.name),
            );
        }
    });
}

#[test]
fn in_single_precision_the_c_law_stays_within_its_stated_bound_of_the_engines_current() {
    let mut worst = (0.0_f64, String::new());
    for preset in preset_files() {
        for profile in [Profile::BangBangAcceleration, Profile::BangBangJerk] {
            let mut s = preset.clone();
            s.trajectory.profile = profile;
            let checked = s.check().expect("a preset checks");
            let modules: Vec<_> = Strategy::ALL
                .iter()
                .map(|&s| (s, Precision::Single))
                .collect();
            let compiled = Compiled::new(&checked, &modules);
            for &strategy in Strategy::ALL {
                let (engine, commands) = recorded(&checked, strategy);
                let m = compiled.module(strategy, Precision::Single);
                let error = gap(&replayed(&compiled, m, &commands), &engine.traces.current_a);
                eprintln!("{}, {profile:?}, {strategy:?}: {error:e}", preset.name);
                if error > worst.0 {
                    worst = (error, format!("{}, {profile:?}, {strategy:?}", preset.name));
                }
            }
        }
    }
    eprintln!("worst: {worst:?}");
    assert!(worst.0 <= SINGLE_PRECISION_BOUND, "{worst:?}");
}

#[test]
fn integral_action_clipping_polynomial_set_points_and_a_disturbance_are_the_engines_too() {
    // A current limit the moves reach (the anti-windup rules act), integral action in every PFC
    // loop, the polynomial set-point handling, an encoder, a lagging current loop and a force
    // step with encoder noise.
    let mut s = presets::default_scenario();
    s.plant.current_limit_a = 9.0;
    s.plant.encoder_resolution_m = Some(1e-6);
    s.plant.current_loop_bandwidth_hz = Some(800.0);
    s.tuning.industrial.kp_per_s = 20.0;
    s.tuning.pfc.integral_gain = 5.0;
    s.tuning.cascaded.speed.integral_gain = 10.0;
    s.tuning.cascaded.position.integral_gain = 2.0;
    s.tuning.composite.speed.integral_gain = 10.0;
    s.tuning.pfc.setpoint = SetpointHandling::Polynomial(2);
    s.disturbance.kind = DisturbanceKind::ForceStep;
    s.disturbance.encoder_noise_m = Some(2e-6);
    let checked = s.check().expect("checks");
    let compiled = Compiled::new(&checked, &all_modules());
    for &strategy in Strategy::ALL {
        let proof = prove(&compiled, &checked, strategy, true).expect("it runs");
        assert!(
            proof.run.metrics.time_at_current_limit_s > 0.0,
            "{strategy:?}: the clip acts"
        );
        assert_proven(&proof, &format!("{strategy:?}"));
    }
}

#[test]
fn drive_filters_in_every_loop_are_the_engines_in_c_clipped_or_not() {
    use pfc_workbench::engine::control::filter::{DriveFilter, FilterConfig, FilterPlace};
    use pfc_workbench::engine::control::pfc::ModelAlignment;
    // Four sections in each speed loop (two on the speed feedback, two on the current
    // set-point), the global PFC's realigned speed filtered too, a limit the moves reach.
    let four = vec![
        DriveFilter {
            place: FilterPlace::SpeedFeedback,
            filter: FilterConfig::LowPass {
                frequency_hz: 250.0,
                damping_ratio: 0.6,
            },
        },
        DriveFilter {
            place: FilterPlace::CurrentSetpoint,
            filter: FilterConfig::Notch {
                frequency_hz: 40.0,
                depth: 0.1,
                width_hz: 25.0,
            },
        },
        DriveFilter {
            place: FilterPlace::SpeedFeedback,
            filter: FilterConfig::Biquad {
                numerator_hz: 90.0,
                numerator_damping: 0.1,
                denominator_hz: 120.0,
                denominator_damping: 0.5,
            },
        },
        DriveFilter {
            place: FilterPlace::CurrentSetpoint,
            filter: FilterConfig::LowPass {
                frequency_hz: 400.0,
                damping_ratio: 0.7,
            },
        },
    ];
    for limit_a in [1e3, 9.0] {
        let mut s = presets::default_scenario();
        s.plant.current_limit_a = limit_a;
        s.plant.encoder_resolution_m = Some(1e-6);
        s.tuning.pfc.model = ModelAlignment::VelocityRealigned;
        for &strategy in Strategy::ALL {
            *s.tuning.filters.of_mut(strategy) = four.clone();
        }
        let checked = s.check().expect("checks");
        let modules: Vec<_> = Strategy::ALL
            .iter()
            .flat_map(|&s| Precision::ALL.map(|p| (s, p)))
            .collect();
        let compiled = Compiled::new(&checked, &modules);
        for &strategy in Strategy::ALL {
            let proof = prove(&compiled, &checked, strategy, true).expect("it runs");
            assert_eq!(
                proof.run.metrics.time_at_current_limit_s > 0.0,
                limit_a < 100.0,
                "{strategy:?}: the clip acts at {limit_a} A only"
            );
            assert_proven(&proof, &format!("{strategy:?}, limit {limit_a} A"));
            let (engine, commands) = recorded(&checked, strategy);
            let m = compiled.module(strategy, Precision::Single);
            let error = gap(&replayed(&compiled, m, &commands), &engine.traces.current_a);
            assert!(
                error <= SINGLE_PRECISION_BOUND,
                "{strategy:?}, limit {limit_a} A: single precision {error:e}"
            );
        }
    }
}

/// The single-precision module's largest current difference from the engine's, relative to the
/// run's peak current, over the presets (`docs/controller-code.md` states it: measured 0.13 % for
/// cascaded PFC, 0.093 % industrial, 0.035 % composite, 0.003 % global PFC; 1.69 % for the
/// industrial cascade with the rows evaluated as written, not relative to the measured position).
const SINGLE_PRECISION_BOUND: f64 = 0.002;
