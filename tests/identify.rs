//! Identification of the rigid model from one simulated experiment with known parameters.

use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::identification::{
    IdentifyError, RigidMethod, RigidOptions, fit_rigid_model, force_from_current,
};
use pfc_workbench::engine::scenario::presets;
use pfc_workbench::engine::scenario::simulate_strategy;

/// Runs a move and returns (t, quantised motor position, current, kf).
fn experiment(dry_friction_n: f64, count_m: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>, f64) {
    let mut s = presets::default_scenario();
    s.plant.dry_friction_n = dry_friction_n;
    s.plant.encoder_resolution_m = Some(count_m);
    let checked = s.check().expect("checks");
    let r = simulate_strategy(&checked, Strategy::CascadedPfc).expect("runs");
    let measured = r
        .traces
        .motor_pos_m
        .iter()
        .map(|x| (x / count_m).round() * count_m)
        .collect();
    (
        r.traces.t_s,
        measured,
        r.traces.current_a,
        s.plant.force_constant_n_per_a,
    )
}

#[test]
fn fit_recovers_mass_and_viscous_friction_within_2_pct_with_encoder_quantisation() {
    let count = 1e-6;
    let (t, x, i, kf) = experiment(1.0, count);
    let force = force_from_current(&i, kf).expect("kf > 0");
    let options = RigidOptions {
        count,
        ..RigidOptions::default()
    };
    let fit = fit_rigid_model(&t, &x, &force, &options).expect("fits");
    assert_eq!(
        fit.method,
        RigidMethod::DoubleIntegration,
        "one move from rest: {:?}",
        fit.method_reason
    );
    let (m, fv) = (50.0, 50.0);
    assert!(
        (fit.mass_kg / m - 1.0).abs() < 0.02,
        "mass {} kg vs {m} kg",
        fit.mass_kg
    );
    assert!(
        (fit.viscous_friction_n_s_per_m / fv - 1.0).abs() < 0.02,
        "fv {} vs {fv}",
        fit.viscous_friction_n_s_per_m
    );
    assert!(
        fit.relative_residual < 0.01,
        "residual {}",
        fit.relative_residual
    );
    let n = fit.sides.measured.len() as f64;
    let rms = |v: &mut dyn Iterator<Item = f64>| (v.map(|x| x * x).sum::<f64>() / n).sqrt();
    let misfit = rms(&mut fit
        .sides
        .measured
        .iter()
        .zip(&fit.sides.fitted)
        .map(|(a, b)| a - b));
    let measured = rms(&mut fit.sides.measured.iter().copied());
    assert!(
        (fit.residual_rms - misfit).abs() <= 1e-12 * measured,
        "absolute residual {} vs {misfit} N·s²",
        fit.residual_rms
    );
    assert!(
        (fit.residual_rms / measured - fit.relative_residual).abs() < 1e-12,
        "relative = absolute / RMS of the measured side"
    );
}

#[test]
fn fit_recovers_a_significant_dry_friction() {
    let count = 1e-6;
    let (t, x, i, kf) = experiment(20.0, count);
    let force = force_from_current(&i, kf).expect("kf > 0");
    let options = RigidOptions {
        count,
        ..RigidOptions::default()
    };
    let fit = fit_rigid_model(&t, &x, &force, &options).expect("fits");
    let fc = fit.dry_friction_n.expect("fitted");
    assert!(
        (fc / 20.0 - 1.0).abs() < 0.05,
        "dry friction {fc} N vs 20 N"
    );
    assert!(
        (fit.mass_kg / 50.0 - 1.0).abs() < 0.02,
        "mass {} kg",
        fit.mass_kg
    );
}

#[test]
fn a_record_without_motion_is_refused() {
    let t: Vec<f64> = (0..100).map(|k| f64::from(k) * 1e-3).collect();
    let options = RigidOptions {
        count: 1e-6,
        ..RigidOptions::default()
    };
    let err =
        fit_rigid_model(&t, &vec![0.0; 100], &vec![0.0; 100], &options).expect_err("no motion");
    assert_eq!(err, IdentifyError::NotExcited, "nothing to fit");
}

#[test]
fn a_bad_force_constant_or_encoder_count_is_refused_by_name() {
    let (t, x, i, kf) = experiment(0.0, 1e-6);
    for bad_kf in [0.0, -1.0, f64::NAN] {
        let e = force_from_current(&i, bad_kf)
            .and_then(|f| fit_rigid_model(&t, &x, &f, &RigidOptions::default()))
            .expect_err("refused");
        assert!(
            e.to_string().contains("force constant kf"),
            "names the force constant: {e}"
        );
    }
    let options = RigidOptions {
        count: -1e-6,
        dry_friction: false,
        ..RigidOptions::default()
    };
    let e = force_from_current(&i, kf)
        .and_then(|f| fit_rigid_model(&t, &x, &f, &options))
        .expect_err("refused");
    assert!(
        e.to_string().contains("encoder count"),
        "names the count: {e}"
    );
}
