//! Property tests: no scenario in the allowed ranges panics or yields NaN, in the simulation or
//! in the stability view.

use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::linear;
use pfc_workbench::engine::model::trajectory::Profile;
use pfc_workbench::engine::scenario::presets;
use pfc_workbench::engine::scenario::simulate_strategy;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn any_allowed_scenario_runs_without_panic_or_nan(
        m1 in 1.0..200.0_f64,
        m2 in 0.5..200.0_f64,
        stiffness in 1e3..1e7_f64,
        zeta in 0.0..0.5_f64,
        fv in 0.0..500.0_f64,
        fc in 0.0..50.0_f64,
        kf in 1.0..100.0_f64,
        limit in 1.0..200.0_f64,
        stroke in prop_oneof![-1.0..-0.001_f64, 0.001..1.0_f64],
        vmax in 0.2..5.0_f64,
        amax in 0.5..40.0_f64,
        tj in 0.0..0.2_f64,
        profile in prop_oneof![Just(Profile::BangBangAcceleration), Just(Profile::BangBangJerk), Just(Profile::Step)],
        clrt_samples in 2.0..400.0_f64,
        kp in 0.5..100.0_f64,
        kv in 1.0..1000.0_f64,
        model_mass_factor in 0.5..2.0_f64,
        resolution in prop::option::of(1e-8..1e-4_f64),
        bandwidth in prop::option::of(50.0..5000.0_f64),
        strategy in prop_oneof![Just(Strategy::Industrial), Just(Strategy::Pfc), Just(Strategy::CascadedPfc), Just(Strategy::CompositePfc)],
    ) {
        let mut s = presets::default_scenario();
        s.plant.m1_kg = m1;
        s.plant.m2_kg = m2;
        s.plant.stiffness_n_per_m = stiffness;
        s.plant.damping_ratio = zeta;
        s.plant.viscous_friction_n_s_per_m = fv;
        s.plant.dry_friction_n = fc;
        s.plant.force_constant_n_per_a = kf;
        s.plant.current_limit_a = limit;
        s.plant.encoder_resolution_m = resolution;
        s.plant.current_loop_bandwidth_hz = bandwidth;
        s.model.mass_kg = (m1 + m2) * model_mass_factor;
        s.trajectory.stroke_m = stroke;
        s.trajectory.max_velocity_m_per_s = vmax;
        s.trajectory.max_acceleration_m_per_s2 = amax;
        s.trajectory.jerk_time_s = tj;
        s.trajectory.profile = profile;
        s.simulation.settling_window_s = 0.3;
        let clrt = clrt_samples * s.simulation.sample_time_s;
        s.tuning.pfc.clrt_s = clrt;
        s.tuning.cascaded.position.clrt_s = clrt;
        s.tuning.cascaded.speed.clrt_s = clrt;
        s.tuning.composite.speed.clrt_s = clrt;
        s.tuning.industrial.kp_per_s = kp;
        s.tuning.composite.kp_per_s = kp;
        s.tuning.industrial.kv_a_per_m_per_s = kv;
        let checked = s.check().expect("values drawn inside the allowed ranges");
        let r = simulate_strategy(&checked, strategy).expect("designs");
        let t = &r.traces;
        for trace in [&t.motor_pos_m, &t.motor_vel_m_s, &t.load_pos_m, &t.load_vel_m_s, &t.current_a, &t.ref_pos_m] {
            prop_assert!(trace.iter().all(|v| v.is_finite()), "non-finite trace value");
        }
        prop_assert!(t.current_a.iter().all(|i| i.abs() <= limit * (1.0 + 1e-12)), "current limit held");
        let m = &r.metrics;
        for v in [m.motor_overshoot_m, m.static_error_m, m.max_tracking_error_m, m.load_residual_vibration_m, m.peak_current_a, m.rms_current_a] {
            prop_assert!(v.is_finite(), "non-finite metric");
        }
        prop_assert!(m.cycle_time_s.is_none_or(f64::is_finite), "cycle time finite or not settled");

        // The stability view of the same scenario: a verdict, finite margins, never a panic.
        let a = linear::analyse(&checked, strategy).expect("loop analysis");
        prop_assert!(a.spectral_radius.is_finite(), "finite spectral radius");
        prop_assert_eq!(a.stable, a.spectral_radius < 1.0, "verdict from the poles");
        for g in &a.margins.gain_margins {
            prop_assert!(g.margin_db.is_finite() && g.frequency_hz > 0.0, "finite gain margin");
        }
        for p in &a.margins.phase_margins {
            prop_assert!(p.margin_deg.is_finite() && p.frequency_hz > 0.0, "finite phase margin");
        }
        prop_assert!(a.open_loop.iter().all(|b| b.frequency_hz.is_finite()), "finite grid");
    }
}
