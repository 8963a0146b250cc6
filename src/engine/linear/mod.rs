//! The strategies as linear systems: equivalent discrete controllers, the loop against the
//! flexible axis, its frequency response, stability margins and closed-loop poles.
//!
//! Without constraints (no current limit, no dry friction, no encoder rounding) every strategy is
//! a linear, time-invariant discrete controller: the linear part of its control law
//! ([`crate::engine::control::law::ControlLaw`], the one definition the simulation also steps).
//! [`LinearController`] reads its matrices (the speed-from-position difference, the PFC models,
//! the integrals):
//! `xc(n+1) = Ac xc + Bc [y(n); w(n)]`, `u(n) = Cc xc + Dc [y(n); w(n)]`, with `y` the measured
//! motor position, `w` the reference signals the controller reads ([`ReferenceSignal`]) and `u`
//! the current. Its first input column is the feedback `K(z) = u/y`, the others the
//! feed-forward. Integral actions are linear too and are kept (their anti-windup acts only on a
//! clipped current).
//!
//! Against the flexible two-mass plant ([`plant_model`], zero-order hold from current to motor
//! position, `fc = 0`), the loop broken at the plant input is `L(z) = −K(z)·P(z)`.
//! [`analyse`] returns its Bode data on a logarithmic grid up to Nyquist, the gain and phase
//! margins with their crossover frequencies, the sensitivity peak `Ms = max |1/(1+L)|`, and the
//! stability verdict from the eigenvalues of the closed-loop state matrix, and the sensitivity
//! functions: `T`, the controller effort `KS` and the load-force responses of the loop closed
//! with its disturbances as inputs ([`DisturbanceLoop`]).
//!
//! This module is not the simulation: limits, friction and quantisation are ignored here, and the
//! time-domain truth stays [`crate::engine::run`]. The tests prove that, with those inactive, the
//! two agree to rounding.

mod analysis;
mod closed_loop;
mod controller;
mod disturbance;
mod margins;
mod minimal;
mod notch;
mod notch_search;
mod notch_verdict;
mod system;

pub use crate::engine::control::law::ReferenceSignal;
pub use analysis::{LoopAnalysis, analyse, analyse_with};
pub use closed_loop::{
    ClosedLoop, LinearRun, plant_export, plant_model, plant_rest_state, simulate_linear,
};
pub use controller::{HiddenState, LinearController, MinimalController, per_setpoint};
pub use disturbance::{
    CURRENT_OUT, DisturbanceLoop, DisturbanceResponse, ENCODER_NOISE, LOAD_FORCE, LOAD_POSITION,
    LoopResponses, MOTOR_FORCE, MOTOR_POSITION, Peak, Sensitivities, SensitivityPeaks,
    plant_model_with_forces,
};
pub use margins::{BodePoint, FrequencyGrid, GainMargin, Margins, PhaseMargin, bode, loop_margins};
pub use minimal::{Hidden, MINIMAL_TOLERANCE, Reduction};
pub use notch::{
    AxisResponse, DEFAULT_TARGET_DB, JUDGED_ABOVE_CROSSOVER, MAX_PHASE_COST_DEG, ModeMargin,
    ModeNotch, NotchPlacement, place_notches, place_notches_on, worst_mode_margin,
};
pub use notch_verdict::{MIN_MODE_PHASE_MARGIN_DEG, ModeVerdict};
pub use system::{
    DiscreteSystem, NamedSignal, StateSpaceExport, TransferFunction, unit_circle_point,
};

#[cfg(test)]
mod tests {
    use std::f64::consts::TAU;

    use nalgebra::{Complex, DMatrix};

    use super::*;
    use crate::engine::control::strategy::{Controller, Strategy};
    use crate::engine::scenario::CheckedScenario;
    use crate::engine::scenario::presets::default_scenario;
    use approx::assert_relative_eq;

    fn linear_scenario() -> CheckedScenario {
        let mut s = default_scenario();
        s.plant.dry_friction_n = 0.0;
        s.plant.current_limit_a = 1e5;
        s.plant.encoder_resolution_m = None;
        s.check().expect("valid scenario")
    }

    const TEST_FREQUENCIES_HZ: [f64; 5] = [0.3, 2.0, 13.0, 170.0, 999.0];

    #[test]
    fn industrial_feedback_is_the_p_pi_cascade_in_closed_form() {
        // K(z) = −kv·(kp + (1 − z⁻¹)/Te)·(1 + (Te/τv)/(z − 1)).
        let scenario = linear_scenario();
        let s = scenario.get();
        let t = &s.tuning.industrial;
        let te = s.simulation.sample_time_s;
        let k = LinearController::new(&scenario, Strategy::Industrial).expect("controller");
        for f in TEST_FREQUENCIES_HZ {
            let z = unit_circle_point(f, te);
            let one = Complex::new(1.0, 0.0);
            let expected = -(Complex::new(t.kp_per_s, 0.0) + (one - one / z) / te)
                * t.kv_a_per_m_per_s
                * (one + (te / t.integral_time_s) / (z - one));
            let got = k.feedback().response_at(z).expect("regular")[(0, 0)];
            assert_relative_eq!(got.re, expected.re, max_relative = 1e-9);
            assert_relative_eq!(got.im, expected.im, max_relative = 1e-9);
        }
    }

    #[test]
    fn pfc_feedback_is_k0_over_one_plus_model_state_feedback() {
        // u = −k0·y − vx·xM, xM(n+1) = F xM + G u  ⇒  K(z) = −k0 / (1 + vx (zI − F)⁻¹ G).
        let scenario = linear_scenario();
        let s = scenario.get();
        let te = s.simulation.sample_time_s;
        let controller = Controller::new(Strategy::Pfc, &s.tuning, &s.model, &s.plant, te, 0.0)
            .expect("controller");
        let d = controller.designs.inner.expect("design");
        let k = LinearController::new(&scenario, Strategy::Pfc).expect("controller");
        for f in TEST_FREQUENCIES_HZ {
            let z = unit_circle_point(f, te);
            let model = DiscreteSystem {
                a: DMatrix::from_fn(2, 2, |r, c| d.f[(r, c)]),
                b: DMatrix::from_fn(2, 1, |r, _| d.g[r]),
                c: DMatrix::from_fn(1, 2, |_, c| d.vx[c]),
                d: DMatrix::zeros(1, 1),
                sample_time_s: te,
            };
            let loop_gain = model.response_at(z).expect("regular")[(0, 0)];
            let expected = -d.k0 / (Complex::new(1.0, 0.0) + loop_gain);
            let got = k.feedback().response_at(z).expect("regular")[(0, 0)];
            assert_relative_eq!(got.re, expected.re, max_relative = 1e-9);
            assert_relative_eq!(got.im, expected.im, max_relative = 1e-9);
        }
    }

    #[test]
    fn minimal_realisation_drops_dead_states_and_keeps_every_response() {
        let scenario = linear_scenario();
        let te = scenario.get().simulation.sample_time_s;
        for (strategy, full_order, minimal_order) in [
            (Strategy::Industrial, 2, 2),
            (Strategy::Pfc, 2, 1),
            (Strategy::CompositePfc, 2, 2),
            (Strategy::CascadedPfc, 4, 3),
        ] {
            let k = LinearController::new(&scenario, strategy).expect("controller");
            let m = k.minimal();
            assert_eq!(k.system.order(), full_order, "{strategy:?} full order");
            assert_eq!(
                m.system.order(),
                minimal_order,
                "{strategy:?} minimal order"
            );
            for f in TEST_FREQUENCIES_HZ {
                let z = unit_circle_point(f, te);
                let a = k.system.response_at(z).expect("regular");
                let b = m.system.response_at(z).expect("regular");
                for (x, y) in a.iter().zip(b.iter()) {
                    assert!(
                        (x - y).norm() <= 1e-9 * x.norm().max(1e-300),
                        "{strategy:?} at {f} Hz: {x} vs {y}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_pfc_models_unread_position_is_left_out_by_name_and_nothing_else_is() {
        let filtered = {
            let mut s = default_scenario();
            s.tuning.filters.of_mut(Strategy::Industrial).push(
                crate::engine::control::filter::DriveFilter {
                    place: crate::engine::control::filter::FilterPlace::SpeedFeedback,
                    filter: crate::engine::control::filter::FilterConfig::LowPass {
                        frequency_hz: 300.0,
                        damping_ratio: 0.7,
                    },
                },
            );
            s.check().expect("valid scenario")
        };
        let gantry = crate::engine::scenario::presets::builtin("gantry_two_modes").expect("preset");
        for scenario in [linear_scenario(), gantry, filtered] {
            for &strategy in Strategy::ALL {
                let k = LinearController::new(&scenario, strategy).expect("controller");
                let m = k.minimal_realisation().expect("minimal");
                let names: Vec<&str> = m.hidden.iter().map(|h| h.state.as_str()).collect();
                let expected: &[&str] = match strategy {
                    Strategy::Pfc => &["PFC model state 0"],
                    Strategy::CascadedPfc => &["position PFC model state 0"],
                    _ => &[],
                };
                assert_eq!(names, expected, "{strategy:?}");
                for h in &m.hidden {
                    assert_eq!(h.hidden, Hidden::NotRead, "{h:?}");
                    assert_eq!(
                        (h.eigenvalue_re, h.eigenvalue_im),
                        (1.0, 0.0),
                        "an integrator: {h:?}"
                    );
                    let index = h.index.expect("a named state");
                    assert_eq!(k.state_names[index], h.state, "its index");
                }
                assert_eq!(
                    m.controller.system.order() + m.hidden.len(),
                    k.system.order(),
                    "{strategy:?}: one state left out per mode"
                );
                // What the names leave is minimal: the staircase finds nothing more.
                assert!(
                    m.controller.system.reduce().is_whole(),
                    "{strategy:?}: minimal"
                );
                assert_eq!(m.controller, k.minimal(), "minimal() is the same");
            }
        }
    }

    #[test]
    fn a_controller_in_mixed_coordinates_is_reduced_by_the_staircase() {
        // The global PFC's states mixed: no state is dead by name, the staircase still finds
        // the model's unread position (its eigenvalue 1) and keeps every response.
        let scenario = linear_scenario();
        let te = scenario.get().simulation.sample_time_s;
        let mut k = LinearController::new(&scenario, Strategy::Pfc).expect("controller");
        k.system = minimal::tests::transformed(&k.system, &minimal::tests::mixing(2));
        let m = k.minimal_realisation().expect("minimal");
        assert_eq!(m.controller.system.order(), 1, "one state left");
        assert_eq!(m.hidden.len(), 1, "one left out: {:?}", m.hidden);
        let h = &m.hidden[0];
        assert!(
            (h.eigenvalue_re - 1.0).abs() < 1e-9 && h.eigenvalue_im == 0.0 && h.index.is_none(),
            "{h:?}"
        );
        assert!(
            m.controller.state_names[0].starts_with("minimal state 0 (a combination of: "),
            "{:?}",
            m.controller.state_names
        );
        for f in TEST_FREQUENCIES_HZ {
            let z = unit_circle_point(f, te);
            let a = k.system.response_at(z).expect("regular");
            let b = m.controller.system.response_at(z).expect("regular");
            for (x, y) in a.iter().zip(b.iter()) {
                assert!(
                    (x - y).norm() <= 1e-9 * x.norm().max(1e-300),
                    "at {f} Hz: {x} vs {y}"
                );
            }
        }
    }

    #[test]
    fn transfer_function_polynomials_match_the_state_space_response() {
        let scenario = linear_scenario();
        let te = scenario.get().simulation.sample_time_s;
        for &strategy in Strategy::ALL {
            let k = LinearController::new(&scenario, strategy).expect("controller");
            let tf = k.feedback_transfer_function().expect("tf");
            let ff = k.feedforward_transfer_functions().expect("tf");
            assert_eq!(ff.len(), k.reference_count(), "one per reference");
            for f in TEST_FREQUENCIES_HZ {
                let z = unit_circle_point(f, te);
                let state_space = k.system.response_at(z).expect("regular");
                let fb = tf.evaluate(z);
                assert!(
                    (fb - state_space[(0, 0)]).norm() <= 1e-6 * state_space[(0, 0)].norm(),
                    "{strategy:?} feedback at {f} Hz: {fb} vs {}",
                    state_space[(0, 0)]
                );
                for (i, tf) in ff.iter().enumerate() {
                    let expected = state_space[(0, i + 1)];
                    let got = tf.evaluate(z);
                    assert!(
                        (got - expected).norm() <= 1e-6 * expected.norm().max(1e-12),
                        "{strategy:?} feed-forward {i} at {f} Hz: {got} vs {expected}"
                    );
                }
            }
        }
    }

    #[test]
    fn plant_is_rigid_at_low_frequency_and_resonates_between_its_modes() {
        let s = linear_scenario();
        let p = &s.get().plant;
        let te = s.get().simulation.sample_time_s;
        let plant = plant_model(p, te);
        // Well below the modes: kf / (m_tot s² + fv s) at s = jω.
        let f = 0.5;
        let jw = Complex::new(0.0, TAU * f);
        let rigid = p.force_constant_n_per_a
            / (jw * jw * p.figures().total_mass_kg + jw * p.viscous_friction_n_s_per_m);
        let got = plant.frequency_response(f).expect("regular")[(0, 0)];
        assert!(
            (got - rigid).norm() < 0.01 * rigid.norm(),
            "rigid at low frequency: {got} vs {rigid}"
        );
        // Anti-resonance √(k/m2) is a notch, resonance √(k(1/m1 + 1/m2)) a peak.
        let fig = p.figures();
        let gain = |f: f64| plant.frequency_response(f).expect("regular")[(0, 0)].norm();
        let (anti, res) = (fig.load_mode_rad_per_s / TAU, fig.resonance_rad_per_s / TAU);
        assert!(
            gain(anti) < 0.2 * gain(anti * 0.8),
            "notch at the load mode"
        );
        // With ζ = 0.03 the closed form gives |P| 3.7 times higher at the resonance than 10 %
        // below or 20 % above it.
        assert!(
            gain(res) > 3.0 * gain(res * 0.9) && gain(res) > 3.0 * gain(res * 1.2),
            "peak at the resonance"
        );
    }
}
