//! The strategies as linear systems: the equivalent discrete controllers reproduce the time-domain
//! simulation when friction, saturation and quantisation are inactive, the margins of textbook
//! loops match their closed forms, and the stability verdict agrees with the simulation.

use std::f64::consts::TAU;

use nalgebra::{Complex, DMatrix};
use pfc_workbench::engine::control::pfc::{Coincidence, SetpointHandling};
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::linear::{
    DiscreteSystem, analyse, loop_margins, simulate_linear, unit_circle_point,
};
use pfc_workbench::engine::model::trajectory::Profile;
use pfc_workbench::engine::scenario::presets::default_scenario;
use pfc_workbench::engine::scenario::simulate_strategy;
use pfc_workbench::engine::scenario::{CheckedScenario, Scenario};

/// The default scenario with every nonlinearity switched off: no dry friction, a current limit
/// that is never reached, no encoder rounding.
fn linear_scenario() -> Scenario {
    let mut s = default_scenario();
    s.plant.dry_friction_n = 0.0;
    s.plant.current_limit_a = 1e5;
    s.plant.encoder_resolution_m = None;
    s
}

fn check(s: &Scenario) -> CheckedScenario {
    s.clone().check().expect("valid scenario")
}

/// Largest sample-by-sample difference of motor position [m] and current [A] between the
/// engine's simulation and the linear closed loop.
fn discrepancy(scenario: &CheckedScenario, strategy: Strategy) -> (f64, f64, usize) {
    let sim = simulate_strategy(scenario, strategy).expect("simulation");
    assert!(
        sim.metrics.diverged_at_s.is_none(),
        "{strategy:?} must not diverge for this comparison"
    );
    let lin = simulate_linear(scenario, strategy).expect("linear run");
    assert_eq!(
        sim.traces.t_s.len(),
        lin.t_s.len(),
        "{strategy:?}: same samples"
    );
    let max_diff = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    (
        max_diff(&sim.traces.motor_pos_m, &lin.motor_pos_m),
        max_diff(&sim.traces.current_a, &lin.current_a),
        lin.t_s.len(),
    )
}

fn assert_reproduces(scenario: &Scenario, what: &str) {
    let checked = check(scenario);
    for &strategy in Strategy::ALL {
        let (position_m, current_a, samples) = discrepancy(&checked, strategy);
        assert!(samples > 1000, "a whole move is compared");
        assert!(
            position_m <= 1e-9,
            "{what}, {strategy:?}: motor position differs by {position_m:e} m"
        );
        assert!(
            current_a <= 1e-9,
            "{what}, {strategy:?}: current differs by {current_a:e} A"
        );
    }
}

#[test]
fn linear_closed_loop_reproduces_the_simulation_on_the_default_tunings() {
    assert_reproduces(&linear_scenario(), "default, bang-bang jerk");
    let mut accel = linear_scenario();
    accel.trajectory.profile = Profile::BangBangAcceleration;
    assert_reproduces(&accel, "default, bang-bang acceleration");
}

#[test]
fn linear_closed_loop_reproduces_the_simulation_with_every_option_on() {
    let mut s = linear_scenario();
    s.plant.extra_load_on = true;
    s.plant.current_loop_bandwidth_hz = Some(400.0);
    s.trajectory.profile = Profile::BangBangAcceleration;
    let industrial = &mut s.tuning.industrial;
    industrial.velocity_feedforward = true;
    industrial.acceleration_feedforward = true;
    industrial.kp_per_s = 20.0;
    let pfc = &mut s.tuning.pfc;
    pfc.clrt_s = 0.04;
    pfc.coincidence = Coincidence::Samples(vec![10, 30, 60]);
    pfc.base_functions = 2;
    pfc.setpoint = SetpointHandling::Polynomial(2);
    pfc.integral_gain = 5.0;
    s.tuning.cascaded.speed.clrt_s = 0.03;
    s.tuning.cascaded.speed.integral_gain = 20.0;
    s.tuning.cascaded.position.clrt_s = 0.06;
    s.tuning.cascaded.position.setpoint = SetpointHandling::Polynomial(1);
    s.tuning.composite.speed.clrt_s = 0.06;
    assert_reproduces(
        &s,
        "loaded, current loop, feed-forward, integral, polynomial",
    );
}

#[test]
fn default_tunings_are_stable_on_the_flexible_plant_with_margins() {
    let s = check(&linear_scenario());
    for &strategy in Strategy::ALL {
        let a = analyse(&s, strategy).expect("analysis");
        assert!(
            a.stable,
            "{strategy:?} is stable (radius {})",
            a.spectral_radius
        );
        let pm = a.margins.phase_margin.expect("a gain crossover");
        assert!(
            pm.margin_deg > 20.0 && pm.margin_deg < 90.0,
            "{strategy:?}: phase margin {} deg",
            pm.margin_deg
        );
        assert!(
            a.margins.sensitivity_peak > 1.0 && a.margins.sensitivity_peak < 4.0,
            "{strategy:?}: Ms {}",
            a.margins.sensitivity_peak
        );
    }
}

/// The industrial feedback is proportional to kv, so scaling kv by the gain margin puts the loop
/// on the stability boundary: just below it is stable, just above it unstable, both in the pole
/// verdict and in the time-domain simulation.
#[test]
fn the_gain_margin_is_where_the_closed_loop_loses_stability() {
    let base = linear_scenario();
    let a = analyse(&check(&base), Strategy::Industrial).expect("analysis");
    let upward = a
        .margins
        .upward_gain_margin
        .expect("the flexible plant limits the gain")
        .margin_db;
    let smallest = a.margins.gain_margin.expect("phase crossovers").margin_db;
    assert!(
        smallest < 0.0,
        "P/PI on a double integrator is conditionally stable: {smallest} dB"
    );
    let factor = 10f64.powf(upward / 20.0);
    let with_gain = |scale: f64| {
        let mut s = base.clone();
        s.tuning.industrial.kv_a_per_m_per_s *= scale;
        check(&s)
    };
    let below = with_gain(factor * 0.98);
    let above = with_gain(factor * 1.02);
    let verdict = |s: &CheckedScenario| analyse(s, Strategy::Industrial).expect("analysis");
    let (b, u) = (verdict(&below), verdict(&above));
    assert!(
        b.stable,
        "2 % below the margin is stable ({})",
        b.spectral_radius
    );
    assert!(
        !u.stable,
        "2 % above the margin is unstable ({})",
        u.spectral_radius
    );
    assert!((b.spectral_radius - 1.0).abs() < 0.01, "near the boundary");
    let mut long = above.get().clone();
    long.simulation.settling_window_s = 5.0;
    let sim = simulate_strategy(&check(&long), Strategy::Industrial).expect("simulation");
    assert!(
        sim.metrics.diverged_at_s.is_some(),
        "the simulation diverges where the poles say unstable"
    );
}

fn discrete_integrator(gain: f64, te_s: f64) -> DiscreteSystem {
    DiscreteSystem {
        a: DMatrix::from_element(1, 1, 1.0),
        b: DMatrix::from_element(1, 1, 1.0),
        c: DMatrix::from_element(1, 1, gain),
        d: DMatrix::zeros(1, 1),
        sample_time_s: te_s,
    }
}

/// `L(z) = K/(z − 1)`: `|L| = K / (2 sin(θ/2))`, `arg L = −90° − θ/2` with `θ = ωTe`. The phase
/// reaches −180° at Nyquist where `|L| = K/2`, so `GM = 20 log10(2/K)`; the gain crosses 1 at
/// `θ = 2 asin(K/2)`, so `PM = 90° − asin(K/2)`; `|S| = |(z − 1)/(z − 1 + K)|` peaks at Nyquist
/// with `2/(2 − K)`.
#[test]
fn margins_of_a_discrete_integrator_loop_match_the_closed_form() {
    let te = 1e-3;
    let nyquist = 0.5 / te;
    let freqs: Vec<f64> = (0..=400)
        .map(|i| 0.1 * (nyquist / 0.1_f64).powf(f64::from(i) / 400.0))
        .collect();
    for gain in [0.1, 0.5, 1.2] {
        let system = discrete_integrator(gain, te);
        let open_loop = |f: f64| {
            system
                .response_at(unit_circle_point(f, te))
                .expect("regular")[(0, 0)]
        };
        let m = loop_margins(&open_loop, &freqs);
        let gm = m.gain_margin.expect("phase crossover at Nyquist");
        assert_eq!(m.upward_gain_margin, Some(gm), "the only margin is upward");
        assert!((gm.frequency_hz - nyquist).abs() < 1e-9, "GM at Nyquist");
        assert!(
            (gm.margin_db - 20.0 * (2.0 / gain).log10()).abs() < 1e-9,
            "K = {gain}: GM {} dB",
            gm.margin_db
        );
        let pm = m.phase_margin.expect("gain crossover");
        let theta = 2.0 * (gain / 2.0).asin();
        assert!(
            (pm.frequency_hz - theta / (TAU * te)).abs() < 1e-6,
            "K = {gain}: crossover {} Hz",
            pm.frequency_hz
        );
        assert!(
            (pm.margin_deg - (90.0 - (gain / 2.0).asin().to_degrees())).abs() < 1e-6,
            "K = {gain}: PM {} deg",
            pm.margin_deg
        );
        assert!(
            (m.sensitivity_peak - 2.0 / (2.0 - gain)).abs() < 1e-9,
            "K = {gain}: Ms {}",
            m.sensitivity_peak
        );
    }
}

/// Continuous textbook loops evaluated at `s = jω`: `K/(s(1 + Ts))` has
/// `PM = 90° − atan(ωc T)` with `ωc² = (√(1 + 4K²T²) − 1)/(2T²)` and no phase crossover;
/// `K/(1 + Ts)³` crosses −180° at `ωT = √3` with `GM = 20 log10(8/K)`.
#[test]
fn margins_of_continuous_textbook_loops_match_the_closed_form() {
    let freqs: Vec<f64> = (0..=500)
        .map(|i| 0.01 * 1e5_f64.powf(f64::from(i) / 500.0))
        .collect();
    let (k, t) = (20.0, 0.1);
    let integrating = |f: f64| {
        let s = Complex::new(0.0, TAU * f);
        k / (s * (1.0 + t * s))
    };
    let m = loop_margins(&integrating, &freqs);
    let wc = (((1.0 + 4.0 * k * k * t * t).sqrt() - 1.0) / (2.0 * t * t)).sqrt();
    let pm = m.phase_margin.expect("gain crossover");
    assert!((pm.frequency_hz - wc / TAU).abs() < 1e-9 * wc, "ωc");
    assert!(
        (pm.margin_deg - (90.0 - (wc * t).atan().to_degrees())).abs() < 1e-9,
        "PM {}",
        pm.margin_deg
    );
    assert!(m.gain_margin.is_none(), "the phase never reaches −180°");

    let k3 = 2.0;
    let lag3 = |f: f64| {
        let s = Complex::new(0.0, TAU * f);
        let lag = 1.0 + t * s;
        k3 / (lag * lag * lag)
    };
    let m = loop_margins(&lag3, &freqs);
    let gm = m.gain_margin.expect("phase crossover");
    let w180 = 3f64.sqrt() / t;
    assert!((gm.frequency_hz * TAU - w180).abs() < 1e-9 * w180, "ω180");
    assert!(
        (gm.margin_db - 20.0 * (8.0 / k3).log10()).abs() < 1e-9,
        "GM {}",
        gm.margin_db
    );
    let pm = m.phase_margin.expect("gain crossover");
    let wc = (k3.powf(2.0 / 3.0) - 1.0).sqrt() / t;
    assert!(
        (pm.margin_deg - (180.0 - 3.0 * (wc * t).atan().to_degrees())).abs() < 1e-9,
        "PM {}",
        pm.margin_deg
    );
}

/// The simulation steps the same control law whose matrices the linear loop is made of, so its
/// nonlinear elements are the only difference: a current limit just above the run's peak leaves
/// the two equal to rounding; just below the peak the clip and its anti-windup rules act and the
/// runs part.
#[test]
fn the_current_clip_is_the_only_difference_between_the_simulation_and_the_linear_loop() {
    for &strategy in Strategy::ALL {
        let free = linear_scenario();
        let peak = simulate_strategy(&check(&free), strategy)
            .expect("simulation")
            .metrics
            .peak_current_a;
        let with_limit = |factor: f64| {
            let mut s = free.clone();
            s.plant.current_limit_a = peak * factor;
            check(&s)
        };
        let (position_m, current_a, _) = discrepancy(&with_limit(1.001), strategy);
        assert!(
            position_m <= 1e-9 && current_a <= 1e-9,
            "{strategy:?}: a limit that never binds changes nothing ({position_m:e} m, {current_a:e} A)"
        );
        let (position_m, current_a, _) = discrepancy(&with_limit(0.9), strategy);
        assert!(
            position_m > 1e-6 && current_a > 1e-3,
            "{strategy:?}: a binding limit is what differs ({position_m:e} m, {current_a:e} A)"
        );
    }
}

#[test]
fn linear_closed_loop_reproduces_the_simulation_on_axes_with_more_than_one_mode() {
    use pfc_workbench::engine::model::plant::ChainMass;
    let tool = ChainMass {
        mass_kg: 5.0,
        stiffness_n_per_m: 2.5e5,
        damping_ratio: 0.02,
    };
    let wrist = ChainMass {
        mass_kg: 1.0,
        stiffness_n_per_m: 6e5,
        damping_ratio: 0.05,
    };
    let mut three = linear_scenario();
    three.plant.chain = vec![tool.clone()];
    three.model.mass_kg = three.plant.rigid_mass_kg();
    assert_reproduces(&three, "three masses");
    let mut four = three.clone();
    four.plant.chain.push(wrist.clone());
    four.plant.end_effector_mass = Some(3);
    four.plant.current_loop_bandwidth_hz = Some(600.0);
    four.plant.extra_load_on = true;
    assert_reproduces(&four, "four masses, the end effector third, a current loop");
    let mut five = four.clone();
    five.plant.chain.push(wrist);
    five.plant.end_effector_mass = None;
    assert_reproduces(&five, "five masses");
}

#[test]
fn linear_closed_loop_reproduces_the_simulation_with_four_drive_filters_in_every_loop() {
    use pfc_workbench::engine::control::filter::{DriveFilter, FilterConfig, FilterPlace};
    use pfc_workbench::engine::control::pfc::ModelAlignment;
    use pfc_workbench::engine::model::plant::ChainMass;
    let on = |place, filter| DriveFilter { place, filter };
    let notch = FilterConfig::Notch {
        frequency_hz: 40.0,
        depth: 0.1,
        width_hz: 25.0,
    };
    let low_pass = FilterConfig::LowPass {
        frequency_hz: 300.0,
        damping_ratio: 0.6,
    };
    let biquad = FilterConfig::Biquad {
        numerator_hz: 90.0,
        numerator_damping: 0.1,
        denominator_hz: 120.0,
        denominator_damping: 0.5,
    };
    let four = vec![
        on(FilterPlace::SpeedFeedback, low_pass.clone()),
        on(FilterPlace::CurrentSetpoint, notch.clone()),
        on(FilterPlace::SpeedFeedback, biquad.clone()),
        on(FilterPlace::CurrentSetpoint, low_pass.clone()),
    ];
    let mut s = linear_scenario();
    s.plant.chain = vec![ChainMass {
        mass_kg: 5.0,
        stiffness_n_per_m: 2.5e5,
        damping_ratio: 0.02,
    }];
    s.model.mass_kg = s.plant.rigid_mass_kg();
    s.plant.current_loop_bandwidth_hz = Some(800.0);
    *s.tuning.filters.of_mut(Strategy::Industrial) = four.clone();
    *s.tuning.filters.of_mut(Strategy::CascadedPfc) = four.clone();
    *s.tuning.filters.of_mut(Strategy::CompositePfc) = four.clone();
    *s.tuning.filters.of_mut(Strategy::Pfc) = vec![
        on(FilterPlace::CurrentSetpoint, notch),
        on(FilterPlace::CurrentSetpoint, biquad),
    ];
    assert_reproduces(
        &s,
        "four filters in every speed loop, two after the global PFC",
    );
    let mut realigned = s.clone();
    realigned.tuning.pfc.model = ModelAlignment::VelocityRealigned;
    *realigned.tuning.filters.of_mut(Strategy::Pfc) = four;
    assert_reproduces(
        &realigned,
        "the realigned global PFC's measured speed filtered",
    );
}

#[test]
fn a_filter_multiplies_the_controllers_feedback_where_it_sits() {
    use pfc_workbench::engine::control::filter::{DriveFilter, FilterConfig, FilterPlace};
    use pfc_workbench::engine::linear::LinearController;
    let notch = FilterConfig::Notch {
        frequency_hz: 40.0,
        depth: 0.1,
        width_hz: 25.0,
    };
    let te = default_scenario().simulation.sample_time_s;
    let n = notch.discretise(te);
    let feedback = |s: &Scenario, strategy, f: f64| -> Complex<f64> {
        let k = LinearController::new(&check(s), strategy).expect("a controller");
        k.feedback()
            .frequency_response(f)
            .expect("no pole on the circle")[(0, 0)]
    };
    for strategy in [Strategy::Industrial, Strategy::CompositePfc] {
        let plain = linear_scenario();
        let (mut on_current, mut on_speed) = (plain.clone(), plain.clone());
        let filter = |place| {
            vec![DriveFilter {
                place,
                filter: notch.clone(),
            }]
        };
        *on_current.tuning.filters.of_mut(strategy) = filter(FilterPlace::CurrentSetpoint);
        *on_speed.tuning.filters.of_mut(strategy) = filter(FilterPlace::SpeedFeedback);
        let kp = match strategy {
            Strategy::Industrial => plain.tuning.industrial.kp_per_s,
            _ => plain.tuning.composite.kp_per_s,
        };
        for f in [3.0, 21.0, 40.0, 77.0, 350.0] {
            let k = feedback(&plain, strategy, f);
            // On the current set-point: u = N·u_raw for the PI loop (a PFC's model reads the
            // current the drive applies, the filtered one, so its loop is not simply N·K).
            if strategy == Strategy::Industrial {
                let expected = k * n.response(f, te);
                let got = feedback(&on_current, strategy, f);
                assert!(
                    (got - expected).norm() <= 1e-9 * expected.norm(),
                    "{strategy:?} at {f} Hz, current set-point: {got} vs {expected}"
                );
            }
            // On the speed feedback: the loop's error kp·(c − y) − D·y becomes kp·(c − y) − N·D·y,
            // D the speed estimate's (1 − z⁻¹)/Te.
            let z = unit_circle_point(f, te);
            let d = (1.0 - 1.0 / z) / te;
            let expected = k * (kp + n.response(f, te) * d) / (kp + d);
            let got = feedback(&on_speed, strategy, f);
            assert!(
                (got - expected).norm() <= 1e-9 * expected.norm(),
                "{strategy:?} at {f} Hz, speed feedback: {got} vs {expected}"
            );
        }
    }
    let at_notch = |s: &Scenario| feedback(s, Strategy::Industrial, 40.0).norm();
    let mut notched = linear_scenario();
    *notched.tuning.filters.of_mut(Strategy::Industrial) = vec![DriveFilter {
        place: FilterPlace::CurrentSetpoint,
        filter: notch,
    }];
    let ratio = at_notch(&notched) / at_notch(&linear_scenario());
    assert!(
        (ratio - 0.1).abs() < 1e-9,
        "the notch's depth at its frequency: {ratio}"
    );
}
