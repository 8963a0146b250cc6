//! The rigid fit on records like a real axis's: a rigid axis simulated by the test itself (fine
//! RK4 integration between 1 kHz samples) in closed loop under a PD position loop tracking a sum
//! of sines, with viscous and Coulomb friction, a constant force, encoder quantisation and noise
//! on the recorded force. Each parameter is known, so each test says how close the fit comes:
//! a constant force of 5 % of the peak force, an inclined axis's gravity, a reversed encoder, a
//! record like a ball-screw axis's (1 kHz, 25 s), its defects named by warnings, a coarse
//! encoder, noise and a late force each and together, the method the rule takes and why, and
//! the 95 % bounds holding the true values on noisy records.

#[path = "common/rigid_axis.rs"]
mod rigid_axis;

use pfc_workbench::engine::identification::{
    AxisUnits, MethodReason, Omitted, RigidFit, RigidMethod, RigidOptions, RigidWarning,
    fit_rigid_model,
};
use rigid_axis::{Axis, ball_screw};

/// The fit's options for `axis`'s record: its encoder count, the rest by default.
fn options(axis: &Axis) -> RigidOptions {
    RigidOptions {
        count: axis.count_m,
        ..RigidOptions::default()
    }
}

/// Asserts `value` within `share` of `truth`.
fn within(name: &str, value: f64, truth: f64, share: f64, fit: &RigidFit) {
    assert!(
        (value / truth - 1.0).abs() <= share,
        "{name} = {value}, true {truth}: beyond {} %; fit {:?} {:?} warnings {:?}",
        100.0 * share,
        fit.method,
        fit.method_reason,
        fit.warnings
    );
}

/// M within 3 %, fv, fc and f0 within 10 %.
fn recovers(fit: &RigidFit, axis: &Axis) {
    within("m", fit.mass_kg, axis.mass_kg, 0.03, fit);
    within(
        "fv",
        fit.viscous_friction_n_s_per_m,
        axis.viscous_n_s_per_m,
        0.10,
        fit,
    );
    within(
        "fc",
        fit.dry_friction_n.expect("fitted"),
        axis.dry_n,
        0.10,
        fit,
    );
    within(
        "f0",
        fit.constant_force_n.expect("fitted"),
        axis.constant_n,
        0.10,
        fit,
    );
}

fn peak_force(force: &[f64]) -> f64 {
    force.iter().fold(0.0_f64, |m, f| m.max(f.abs()))
}

#[test]
fn a_constant_force_of_5_pct_of_the_peak_is_fitted_with_the_rest() {
    let mut axis = Axis::new(10.0, 30.0, 5.0, 0.0);
    axis.force_noise_n = 0.2;
    let (_, _, force) = axis.record();
    axis.constant_n = 0.05 * peak_force(&force);
    let (t, x, f) = axis.record();
    let fit = fit_rigid_model(&t, &x, &f, &options(&axis)).expect("fits");
    assert_eq!(
        fit.method,
        RigidMethod::InverseDynamics,
        "a closed-loop record"
    );
    recovers(&fit, &axis);
    assert!(fit.warnings.is_empty(), "no warning: {:?}", fit.warnings);
}

#[test]
fn a_constant_force_the_record_does_not_show_is_left_out_said_and_the_fit_made_without_it() {
    // The same axis with no constant force: fitted, f0's 95 % interval holds 0.
    let mut axis = Axis::new(10.0, 30.0, 5.0, 0.0);
    axis.force_noise_n = 0.2;
    let (t, x, f) = axis.record();
    let fit = fit_rigid_model(&t, &x, &f, &options(&axis)).expect("fits");
    assert!(
        matches!(
            fit.constant_force_omitted,
            Some(Omitted::NotSignificant { force, bound }) if force.abs() <= bound
        ),
        "f0 left out as not significant: {:?}",
        fit.constant_force_omitted
    );
    assert_eq!(fit.constant_force_n, None, "f0 is not reported as fitted");
    let without = RigidOptions {
        constant_force: false,
        ..options(&axis)
    };
    let refit = fit_rigid_model(&t, &x, &f, &without).expect("fits");
    assert_eq!(
        (
            fit.mass_kg,
            fit.viscous_friction_n_s_per_m,
            fit.dry_friction_n
        ),
        (
            refit.mass_kg,
            refit.viscous_friction_n_s_per_m,
            refit.dry_friction_n
        ),
        "the fit is the one without f0"
    );
    assert!(fit.warnings.is_empty(), "no warning: {:?}", fit.warnings);
    within("m", fit.mass_kg, axis.mass_kg, 0.03, &fit);
    let (fv, fc) = (fit.viscous_friction_n_s_per_m, fit.dry_friction_n);
    within("fv", fv, axis.viscous_n_s_per_m, 0.1, &fit);
    within("fc", fc.expect("fc fitted"), axis.dry_n, 0.1, &fit);
}

#[test]
fn an_inclined_axis_gravity_is_the_constant_force() {
    let mass = 12.0;
    let axis = Axis::new(mass, 40.0, 6.0, mass * 9.81 * 20_f64.to_radians().sin());
    let (t, x, f) = axis.record();
    let fit = fit_rigid_model(&t, &x, &f, &options(&axis)).expect("fits");
    recovers(&fit, &axis);
    assert!(fit.warnings.is_empty(), "no warning: {:?}", fit.warnings);
}

#[test]
fn a_reversed_encoder_is_found_said_and_fitted_on_the_corrected_sign() {
    let axis = Axis::new(10.0, 30.0, 5.0, 4.0);
    let (t, x, f) = axis.record();
    let reversed: Vec<f64> = x.iter().map(|x| -x).collect();
    let fit = fit_rigid_model(&t, &reversed, &f, &options(&axis)).expect("fits");
    assert!(fit.position_reversed, "found reversed");
    assert_eq!(
        fit.warnings,
        vec![RigidWarning::ReversedPosition],
        "said, and nothing else"
    );
    assert_eq!(
        RigidWarning::ReversedPosition.text(fit.units),
        "the position counts against the command: fitted with its sign reversed"
    );
    recovers(&fit, &axis);
}

/// The axis with a constant force, changed by `defect`, fitted within the tolerances.
fn recovers_with(defect: impl FnOnce(&mut Axis)) {
    let mut axis = Axis::new(10.0, 30.0, 5.0, 3.0);
    defect(&mut axis);
    let (t, x, f) = axis.record();
    let fit = fit_rigid_model(&t, &x, &f, &options(&axis)).expect("fits");
    recovers(&fit, &axis);
}

#[test]
fn a_coarse_encoder_of_5_um_keeps_the_tolerances() {
    recovers_with(|a| a.count_m = 5e-6);
}

#[test]
fn noise_of_1_n_on_the_force_keeps_the_tolerances() {
    recovers_with(|a| a.force_noise_n = 1.0);
}

#[test]
fn a_force_two_samples_late_keeps_the_tolerances() {
    recovers_with(|a| a.delay_samples = 2);
}

#[test]
fn all_three_at_once_keep_the_tolerances() {
    recovers_with(|a| {
        a.count_m = 5e-6;
        a.force_noise_n = 1.0;
        a.delay_samples = 2;
    });
}

#[test]
fn a_ball_screw_like_record_is_recovered_with_no_warning() {
    let axis = ball_screw();
    let (t, x, f) = axis.record();
    let fit = fit_rigid_model(&t, &x, &f, &options(&axis)).expect("fits");
    recovers(&fit, &axis);
    assert!(fit.warnings.is_empty(), "no warning: {:?}", fit.warnings);
    assert!(fit.applicable(), "applicable without confirmation");
}

/// The evidence for the rule: on a closed-loop record both methods hold the true values, but the
/// inverse-dynamics bounds are several times narrower, so `auto` takes it.
#[test]
fn on_a_closed_loop_record_auto_takes_inverse_dynamics_whose_bounds_are_narrower() {
    let axis = ball_screw();
    let (t, x, f) = axis.record();
    let auto = fit_rigid_model(&t, &x, &f, &options(&axis)).expect("fits");
    assert_eq!(
        auto.method,
        RigidMethod::InverseDynamics,
        "{:?}",
        auto.method_reason
    );
    let integrated = fit_rigid_model(
        &t,
        &x,
        &f,
        &RigidOptions {
            method: RigidMethod::DoubleIntegration,
            ..options(&axis)
        },
    )
    .expect("fits");
    within("m", integrated.mass_kg, axis.mass_kg, 0.03, &integrated);
    let half = |b: Option<f64>| b.expect("a bound");
    for (name, narrow, wide) in [
        (
            "fv",
            auto.bounds.viscous_friction_n_s_per_m.half_width(),
            integrated.bounds.viscous_friction_n_s_per_m.half_width(),
        ),
        (
            "fc",
            auto.bounds.dry_friction_n.and_then(|b| b.half_width()),
            integrated
                .bounds
                .dry_friction_n
                .and_then(|b| b.half_width()),
        ),
    ] {
        assert!(
            3.0 * half(narrow) < half(wide),
            "{name}: inverse dynamics ± {narrow:?}, double integration ± {wide:?}"
        );
    }
}

#[test]
fn the_ball_screw_record_without_f0_warns_that_a_constant_force_is_missing() {
    let axis = ball_screw();
    let (t, x, f) = axis.record();
    let options = RigidOptions {
        constant_force: false,
        ..options(&axis)
    };
    let fit = fit_rigid_model(&t, &x, &f, &options).expect("fits");
    let missing = fit
        .warnings
        .iter()
        .find_map(|w| match w {
            RigidWarning::MissingConstantForce { force, .. } => Some((*w, *force)),
            _ => None,
        })
        .unwrap_or_else(|| panic!("warns of the missing f0: {:?}", fit.warnings));
    assert!(
        (missing.1 / axis.constant_n - 1.0).abs() < 0.1,
        "and says how large it is: {}",
        missing.1
    );
    assert!(missing.0.cause().contains("offset"), "names the cause");
    assert!(!fit.applicable(), "not applicable unconfirmed");
}

#[test]
fn the_ball_screw_record_with_its_sign_flipped_says_so() {
    let axis = ball_screw();
    let (t, x, f) = axis.record();
    let flipped: Vec<f64> = f.iter().map(|f| -f).collect();
    let fit = fit_rigid_model(&t, &x, &flipped, &options(&axis)).expect("fits");
    assert!(
        fit.warnings.contains(&RigidWarning::ReversedPosition),
        "the sign: {:?}",
        fit.warnings
    );
    assert!(
        RigidWarning::ReversedPosition
            .cause()
            .contains("against the command"),
        "names the cause"
    );
    within("m", fit.mass_kg, axis.mass_kg, 0.03, &fit);
}

#[test]
fn the_ball_screw_record_in_mm_read_as_m_says_it_is_a_unit() {
    let axis = ball_screw();
    let (t, x, f) = axis.record();
    let millimetres: Vec<f64> = x.iter().map(|x| 1e3 * x).collect();
    let options = RigidOptions {
        count: 1e-3,
        ..options(&axis)
    };
    let fit = fit_rigid_model(&t, &millimetres, &f, &options).expect("fits");
    let unit = fit
        .warnings
        .iter()
        .find(|w| matches!(w, RigidWarning::ImplausibleMotion { .. }))
        .unwrap_or_else(|| panic!("warns of the unit: {:?}", fit.warnings));
    assert!(
        unit.cause().contains("mm"),
        "names the cause: {}",
        unit.cause()
    );
}

#[test]
fn the_95_pct_bounds_hold_the_true_values_on_noisy_records() {
    bounds_hold(RigidMethod::Auto);
}

#[test]
fn the_double_integration_bounds_hold_the_true_values_on_noisy_records() {
    bounds_hold(RigidMethod::DoubleIntegration);
}

/// The bounds of `method`'s fit on twenty noisy records.
fn bounds_hold(method: RigidMethod) {
    // Twenty records with their own noise: each bound holds the true value in most of them
    // (a 95 % bound misses about one in twenty; at most three misses of twenty for each). The
    // simulated force acts over the step after its sample, half a sample ahead of the position,
    // as a drive's held command does: the bound's timing part covers it.
    let runs = 20;
    let mut misses = [0; 4];
    let mut ratios = [0.0; 4];
    for seed in 0..runs {
        let mut axis = Axis::new(10.0, 30.0, 5.0, 3.0);
        axis.force_noise_n = 3.0;
        axis.count_m = 2e-6;
        axis.seed = seed;
        let (t, x, f) = axis.record();
        let asked = RigidOptions {
            method,
            ..options(&axis)
        };
        let fit = fit_rigid_model(&t, &x, &f, &asked).expect("fits");
        let b = &fit.bounds;
        let pairs = [
            (fit.mass_kg, b.mass_kg, axis.mass_kg),
            (
                fit.viscous_friction_n_s_per_m,
                b.viscous_friction_n_s_per_m,
                axis.viscous_n_s_per_m,
            ),
            (
                fit.dry_friction_n.expect("fitted"),
                b.dry_friction_n.expect("bounded"),
                axis.dry_n,
            ),
            (
                fit.constant_force_n.expect("fitted"),
                b.constant_force_n.expect("bounded"),
                axis.constant_n,
            ),
        ];
        for ((miss, ratio), (value, bound, truth)) in misses.iter_mut().zip(&mut ratios).zip(pairs)
        {
            let half = bound.half_width().expect("a bound");
            *miss += usize::from((value - truth).abs() > half);
            *ratio += (value - truth).abs() / half / runs as f64;
        }
    }
    assert!(
        misses.iter().all(|m| *m <= 3),
        "{method:?}: misses of m, fv, fc, f0 in {runs}: {misses:?}"
    );
    // And, for the inverse-dynamics method, no wider than it needs: for a normal error the mean
    // of |error|/bound is 0.41. The double integration's bound is conservative (about 0.1 here:
    // its errors reach the parameters through the record twice integrated, and Newey–West's
    // window on those scores errs wide); it only has to hold.
    let tightest = if method == RigidMethod::DoubleIntegration {
        0.03
    } else {
        0.2
    };
    assert!(
        ratios.iter().all(|r| *r > tightest),
        "{method:?}: mean |error|/bound of m, fv, fc, f0: {ratios:?}"
    );
}

#[test]
fn an_unevenly_sampled_record_is_integrated_and_its_bounds_say_why_they_are_undetermined() {
    let axis = Axis::new(10.0, 30.0, 5.0, 3.0);
    let (t, x, f) = axis.record();
    // Every seventh sample lost, as a scope that drops samples does.
    let keep = |v: &[f64]| -> Vec<f64> {
        v.iter()
            .enumerate()
            .filter(|(k, _)| k % 7 != 3)
            .map(|(_, x)| *x)
            .collect()
    };
    let fit = fit_rigid_model(&keep(&t), &keep(&x), &keep(&f), &options(&axis)).expect("fits");
    assert_eq!(fit.method, RigidMethod::DoubleIntegration);
    assert_eq!(fit.method_reason, MethodReason::Uneven);
    within("m", fit.mass_kg, axis.mass_kg, 0.03, &fit);
    let mass = &fit.rows()[0];
    assert_eq!(
        mass.bound, "undetermined (the record's time steps are uneven)",
        "said, never NaN"
    );
    assert!(
        fit.rows()
            .iter()
            .all(|r| !r.value.contains("NaN") && !r.bound.contains("NaN")),
        "no NaN: {:?}",
        fit.rows()
    );
}

#[test]
fn a_rotary_record_is_the_same_fit_in_its_own_units() {
    // The linear record read as rad and N·m: the same numbers, labelled kg·m², N·m·s/rad, N·m.
    let axis = Axis::new(10.0, 30.0, 5.0, 3.0);
    let (t, x, f) = axis.record();
    let linear = fit_rigid_model(&t, &x, &f, &options(&axis)).expect("fits");
    let rotary = fit_rigid_model(
        &t,
        &x,
        &f,
        &RigidOptions {
            units: AxisUnits::Rotary,
            ..options(&axis)
        },
    )
    .expect("fits");
    assert!(
        (rotary.mass_kg - linear.mass_kg).abs() < 1e-12,
        "the same fit"
    );
    let rows = rotary.rows();
    assert!(rows[0].value.ends_with(" kg·m²"), "{:?}", rows[0]);
    assert!(rows[1].value.ends_with(" N·m·s/rad"), "{:?}", rows[1]);
    assert!(rows[3].value.ends_with(" N·m"), "{:?}", rows[3]);
}
