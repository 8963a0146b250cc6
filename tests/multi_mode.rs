//! An axis with more than one mode: a chain of masses behind the load. Its modes against the
//! closed form of a three-mass chain, its exact integration against mode shapes released from
//! rest (every mass at `φ·cos ωt`), its linear model's poles, the end effector a field, the
//! ideal-tracking residual of two modes, and the ringing and in-position metrics read on two modes
//! ringing at once.

use std::f64::consts::{PI, TAU};

use nalgebra::{Complex, DMatrix, SVector};

type Complex64 = Complex<f64>;
use pfc_workbench::engine::linear::plant_model;
use pfc_workbench::engine::model::ideal;
use pfc_workbench::engine::model::plant::{ChainMass, Plant, PlantConfig, X1, X2};
use pfc_workbench::engine::model::trajectory::{Profile, Trajectory, TrajectoryConfig};
use pfc_workbench::engine::run::{Metrics, Scoring, Traces};
use pfc_workbench::engine::scenario::presets::builtin;
use pfc_workbench::engine::scenario::{Scenario, SpecConfig};

const TE_S: f64 = 5e-4;

/// The default axis with `chain` behind its load, no friction and no damping.
fn undamped(chain: &[(f64, f64)]) -> PlantConfig {
    PlantConfig {
        damping_ratio: 0.0,
        viscous_friction_n_s_per_m: 0.0,
        dry_friction_n: 0.0,
        chain: chain
            .iter()
            .map(|&(mass_kg, stiffness_n_per_m)| ChainMass {
                mass_kg,
                stiffness_n_per_m,
                damping_ratio: 0.0,
            })
            .collect(),
        ..PlantConfig::default()
    }
}

/// The roots `ω²` of `a·x² − b·x + c`, smaller first.
fn quadratic(a: f64, b: f64, c: f64) -> [f64; 2] {
    let root = (b * b - 4.0 * a * c).sqrt();
    [(b - root) / (2.0 * a), (b + root) / (2.0 * a)]
}

#[test]
fn a_three_mass_chain_has_the_closed_form_modes() {
    let (m3, k2) = (5.0, 2.5e5);
    let p = PlantConfig {
        chain: vec![ChainMass {
            mass_kg: m3,
            stiffness_n_per_m: k2,
            damping_ratio: 0.0,
        }],
        damping_ratio: 0.0,
        ..PlantConfig::default()
    };
    let (m1, m2, k1) = (p.m1_kg, p.m2_kg, p.stiffness_n_per_m);
    // Free: ω⁴ − ω²(k1/m1 + k1/m2 + k2/m2 + k2/m3) + k1·k2·(m1 + m2 + m3)/(m1·m2·m3) = 0.
    let free = quadratic(
        1.0,
        k1 / m1 + k1 / m2 + k2 / m2 + k2 / m3,
        k1 * k2 * (m1 + m2 + m3) / (m1 * m2 * m3),
    );
    // Motor held: m2·m3·ω⁴ − (k1·m3 + k2·m3 + k2·m2)·ω² + k1·k2 = 0.
    let held = quadratic(m2 * m3, k1 * m3 + k2 * m3 + k2 * m2, k1 * k2);
    for (modes, closed, what) in [
        (p.free_modes(), free, "free"),
        (p.clamped_modes(true), held, "motor held"),
    ] {
        assert_eq!(modes.len(), 2, "{what}: two modes");
        for (mode, w2) in modes.iter().zip(closed) {
            let hz = w2.sqrt() / TAU;
            assert!(
                (mode.frequency_hz / hz - 1.0).abs() < 1e-9,
                "{what}: {} Hz against {hz} Hz",
                mode.frequency_hz
            );
            assert!(mode.damping_ratio.abs() < 1e-9, "{what}: undamped");
        }
    }
    // The gantry preset: 11.2 Hz and 40.2 Hz with the motor held.
    let gantry = builtin("gantry_two_modes").expect("the preset checks");
    let modes = gantry.get().plant.clamped_modes(true);
    let hz: Vec<f64> = modes.iter().map(|m| m.frequency_hz).collect();
    assert!(
        (hz[0] - 11.22).abs() < 0.01 && (hz[1] - 40.23).abs() < 0.01,
        "{hz:?}"
    );
    // The first mode is the one the jerk time and the figures follow.
    let figures = p.figures();
    assert!((figures.load_mode_rad_per_s / held[0].sqrt() - 1.0).abs() < 1e-9);
    assert!((figures.resonance_rad_per_s / free[0].sqrt() - 1.0).abs() < 1e-9);
    assert!((figures.total_mass_kg - (m1 + m2 + m3)).abs() < 1e-12);
}

/// The masses of `p` from the motor along the chain (the motor's left out when `held`) and the
/// stiffness matrix over them (the motor's spring to a fixed base when `held`).
fn masses_and_stiffness(p: &PlantConfig, held: bool) -> (Vec<f64>, DMatrix<f64>) {
    let masses: Vec<f64> = [p.m1_kg, p.load_mass_kg()]
        .into_iter()
        .chain(p.chain.iter().map(|c| c.mass_kg))
        .skip(usize::from(held))
        .collect();
    let springs =
        std::iter::once(p.stiffness_n_per_m).chain(p.chain.iter().map(|c| c.stiffness_n_per_m));
    let n = masses.len();
    let mut k = DMatrix::zeros(n, n);
    for (j, s) in springs.enumerate() {
        // Spring j joins mass j and mass j + 1, from the motor; held, the motor is no mass.
        let (a, b) = if held {
            (j.checked_sub(1), j)
        } else {
            (Some(j), j + 1)
        };
        k[(b, b)] += s;
        if let Some(a) = a {
            k[(a, a)] += s;
            k[(a, b)] -= s;
            k[(b, a)] -= s;
        }
    }
    (masses, k)
}

/// The undamped modes of `masses` on the stiffness `k`: `ω²` and the mass-normalised mode shapes
/// (one column each, `φᵀ·M·φ = 1`), lowest first.
fn modes(masses: &[f64], k: DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>) {
    // M^-1/2 K M^-1/2 is symmetric: its eigenvectors, scaled back by M^-1/2, are the shapes.
    let n = masses.len();
    let scale = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        n,
        masses.iter().map(|m| 1.0 / m.sqrt()),
    ));
    let eigen = (&scale * k * &scale).symmetric_eigen();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]));
    let shapes = &scale * &eigen.eigenvectors;
    (
        order
            .iter()
            .map(|&i| eigen.eigenvalues[i].max(0.0))
            .collect(),
        DMatrix::from_fn(n, n, |r, c| shapes[(r, order[c])]),
    )
}

/// The undamped modes of `p`'s free axis: `ω²` and the mode shapes (every mass from the motor
/// along the chain), the rigid-body mode first.
fn mode_shapes(p: &PlantConfig) -> (Vec<f64>, DMatrix<f64>) {
    let (masses, k) = masses_and_stiffness(p, false);
    modes(&masses, k)
}

#[test]
fn a_chain_released_in_a_mode_shape_oscillates_at_that_mode_alone() {
    // Three, four and five masses (each of the run's propagator sizes), the end effector last or
    // in the middle of the chain.
    let chains: [&[(f64, f64)]; 3] = [
        &[(5.0, 2.5e5)],
        &[(5.0, 2.5e5), (2.0, 4e5)],
        &[(5.0, 2.5e5), (2.0, 4e5), (1.0, 6e5)],
    ];
    for chain in chains {
        for end_effector in [None, Some(2)] {
            let mut p = undamped(chain);
            p.end_effector_mass = end_effector;
            let (w2, shapes) = mode_shapes(&p);
            let plant = Plant::new(&p, TE_S);
            for mode in 1..w2.len() {
                let w = w2[mode].sqrt();
                let amplitude = 1e-3 / shapes.column(mode).amax();
                let mut x = SVector::zeros();
                for (j, &slot) in plant.positions().iter().enumerate() {
                    x[slot] = amplitude * shapes[(j, mode)];
                }
                let mut state = plant.state_from(x, 0.0);
                let mut worst: f64 = 0.0;
                for n in 1..=4000 {
                    plant.step(&mut state, 0.0);
                    let c = (w * f64::from(n) * TE_S).cos();
                    for (j, &slot) in plant.positions().iter().enumerate() {
                        let expected = amplitude * shapes[(j, mode)] * c;
                        worst = worst.max((state.x[slot] - expected).abs());
                    }
                }
                // Exact up to the rounding of the propagator, which accumulates over the steps.
                assert!(
                    worst < 1e-7 * 1e-3,
                    "{} masses, end effector {end_effector:?}, mode {mode} ({:.2} Hz): off by {worst:e} m",
                    p.masses(),
                    w / TAU
                );
            }
            // The end effector is where the run reads the load.
            let ee = p.end_effector();
            assert_eq!(plant.positions()[ee], X2, "the end effector sits at X2");
            assert_eq!(plant.positions()[0], X1);
        }
    }
}

#[test]
fn the_linear_model_of_a_chain_has_the_continuous_modes_as_its_poles() {
    let p = PlantConfig {
        chain: vec![
            ChainMass::default(),
            ChainMass {
                mass_kg: 1.0,
                stiffness_n_per_m: 8e5,
                damping_ratio: 0.05,
            },
        ],
        current_loop_bandwidth_hz: Some(800.0),
        ..PlantConfig::default()
    };
    let model = plant_model(&p, TE_S);
    assert_eq!(model.order(), 2 * 4 + 1, "four masses and the current");
    let mut poles: Vec<f64> = model
        .a
        .complex_eigenvalues()
        .iter()
        .filter(|z| z.im > 1e-9)
        .map(|z| z.ln().im / TE_S / TAU)
        .collect();
    poles.sort_by(f64::total_cmp);
    let free: Vec<f64> = p.free_modes().iter().map(|m| m.frequency_hz).collect();
    assert_eq!(poles.len(), free.len(), "one pole pair per mode: {poles:?}");
    for (pole, mode) in poles.iter().zip(&free) {
        // The pole's angle is the damped frequency ω·√(1 − ζ²) (viscous friction and the
        // current loop move it a little).
        assert!(
            (pole / mode - 1.0).abs() < 0.01,
            "{pole} Hz against {mode} Hz"
        );
    }
    // The motor's response is the chain's `kf·[(M s² + C s + K)⁻¹]₁₁` (with the current loop's
    // lag) behind the hold's half sample, to (ωTe)²/10 as the two-mass axis's.
    let masses = [p.m1_kg, p.m2_kg, p.chain[0].mass_kg, p.chain[1].mass_kg];
    let springs = [
        (p.stiffness_n_per_m, p.damping_n_s_per_m()),
        (p.chain[0].stiffness_n_per_m, p.chain[0].damping_n_s_per_m()),
        (p.chain[1].stiffness_n_per_m, p.chain[1].damping_n_s_per_m()),
    ];
    let wc = TAU * 800.0;
    for i in 1..400 {
        let f = 0.25 * f64::from(i);
        let s = Complex64::new(0.0, TAU * f);
        let mut z = DMatrix::<Complex64>::zeros(4, 4);
        for (j, m) in masses.iter().enumerate() {
            z[(j, j)] += s * s * *m;
        }
        z[(0, 0)] += s * p.viscous_friction_n_s_per_m;
        for (j, (k, c)) in springs.iter().enumerate() {
            let spring = s * *c + *k;
            z[(j, j)] += spring;
            z[(j + 1, j + 1)] += spring;
            z[(j, j + 1)] -= spring;
            z[(j + 1, j)] -= spring;
        }
        let inverse = z.try_inverse().expect("regular off the rigid mode");
        let exact = inverse[(0, 0)] * p.force_constant_n_per_a * wc / (s + wc)
            * Complex64::from_polar(1.0, -PI * f * TE_S);
        let h = model.frequency_response(f).expect("regular")[(0, 0)];
        let error = (h - exact).norm() / exact.norm();
        let bound = (TAU * f * TE_S).powi(2) / 10.0;
        assert!(error < bound, "{f} Hz: {error:e}, bound {bound:e}");
    }
}

#[test]
fn a_chain_the_scenario_does_not_allow_is_refused_naming_the_field() {
    let refused = |edit: &dyn Fn(&mut Scenario)| {
        let mut s = Scenario::default();
        edit(&mut s);
        s.check().expect_err("refused").to_string()
    };
    let too_long = refused(&|s| s.plant.chain = vec![ChainMass::default(); 4]);
    assert!(
        too_long.contains("plant.chain") && too_long.contains("0 to 3"),
        "{too_long}"
    );
    let light = refused(&|s| {
        s.plant.chain = vec![
            ChainMass::default(),
            ChainMass {
                mass_kg: 0.0,
                ..ChainMass::default()
            },
        ];
    });
    assert!(light.contains("plant.chain[1].mass_kg"), "{light}");
    let nowhere = refused(&|s| s.plant.end_effector_mass = Some(3));
    assert!(
        nowhere.contains("plant.end_effector_mass") && nowhere.contains("2 to 2"),
        "{nowhere}"
    );
    let mut ok = Scenario::default();
    ok.plant.chain.push(ChainMass::default());
    ok.plant.end_effector_mass = Some(3);
    ok.model.mass_kg = ok.plant.rigid_mass_kg();
    assert!(ok.check().is_ok());
    // Set from the command line's text.
    let mut s = Scenario::default();
    s.set("plant.chain=[(mass_kg: 3, stiffness_n_per_m: 2e5, damping_ratio: 0.01)]")
        .expect("a chain from text");
    assert_eq!(s.plant.chain[0].mass_kg, 3.0);
    s.set("plant.end_effector_mass=Some(2)")
        .expect("an end effector");
    assert_eq!(s.plant.end_effector(), 1);
}

/// The participation of each mode with the motor held in the end effector's deflection under a
/// motor acceleration, undamped: `e_ee = Σ p_i·q_i` with `q̈_i + ω_i²·q_i = −ẍ1`, `Σ p_i = 1`.
fn participations(p: &PlantConfig) -> Vec<(f64, f64)> {
    let (masses, k) = masses_and_stiffness(p, true);
    let (w2, shapes) = modes(&masses, k);
    let ee = p.end_effector() - 1;
    w2.iter()
        .zip(shapes.column_iter())
        .map(|(w2, phi)| {
            // p_i = φ_i[ee]·(φ_iᵀ·M·1).
            let modal_mass: f64 = phi.iter().zip(&masses).map(|(f, m)| f * m).sum();
            (w2.sqrt(), phi[ee] * modal_mass)
        })
        .collect()
}

#[test]
fn a_jerk_time_on_the_first_mode_leaves_the_second_ringing_by_its_share() {
    // Tracked exactly, the end effector's deflection is the sum of each mode's single-mode
    // response weighted by its participation: the jerk time that cancels the first mode leaves
    // the second's residual alone, its share of a single-mode axis's at that frequency.
    let p = undamped(&[(5.0, 2.5e5)]);
    let shares = participations(&p);
    assert!(
        (shares.iter().map(|s| s.1).sum::<f64>() - 1.0).abs() < 1e-9,
        "the shares add up"
    );
    let (w1, w2) = (shares[0].0, shares[1].0);
    assert!((w1 / p.figures().load_mode_rad_per_s - 1.0).abs() < 1e-9);
    let jerk = Trajectory::new(&TrajectoryConfig {
        profile: Profile::BangBangJerk,
        jerk_time_s: TAU / w1,
        ..TrajectoryConfig::default()
    });
    // A two-mass axis whose load mode is the second mode.
    let second = PlantConfig {
        stiffness_n_per_m: w2 * w2 * 20.0,
        m2_kg: 20.0,
        damping_ratio: 0.0,
        ..PlantConfig::default()
    };
    let window = 0.5;
    let chain = ideal::residual_vibration_m(&p, &jerk, window, 1e-5);
    let alone = shares[1].1.abs() * ideal::residual_vibration_m(&second, &jerk, window, 1e-5);
    assert!(
        (chain / alone - 1.0).abs() < 1e-3,
        "chain {chain:e} m, the second mode's share {alone:e} m"
    );
    // With a jerk time on neither mode both ring, and the residual is larger.
    let off = Trajectory::new(&TrajectoryConfig {
        profile: Profile::BangBangAcceleration,
        ..TrajectoryConfig::default()
    });
    assert!(ideal::residual_vibration_m(&p, &off, window, 1e-5) > 10.0 * chain);
}

/// Scoring of a motion that ends at `end_s` at `target_m` on an axis whose modes with the motor
/// held have the periods `periods_s`.
fn scoring(end_s: f64, target_m: f64, periods_s: &[f64]) -> Scoring {
    let spec = SpecConfig::default();
    let mut further = [0.0; 3];
    further[..periods_s.len() - 1].copy_from_slice(&periods_s[1..]);
    Scoring {
        target_m,
        direction: 1.0,
        trajectory_duration_s: end_s,
        motor_window_m: spec.motor_window_m,
        load_window_m: spec.load_window_m,
        dwell_s: spec.dwell_s,
        overshoot_limit_m: spec.overshoot_limit_m,
        current_limit_a: 30.0,
        sample_time_s: TE_S,
        load_mode_period_s: periods_s[0],
        further_mode_periods_s: further,
        disturbance_from_s: None,
    }
}

/// A motor resting at `target_m` and an end effector at `target_m + deflection(t)`.
fn resting(samples: usize, target_m: f64, deflection: impl Fn(f64) -> f64) -> Traces {
    let t: Vec<f64> = (0..samples).map(|n| n as f64 * TE_S).collect();
    Traces {
        ref_pos_m: vec![target_m; samples],
        ref_vel_m_s: vec![0.0; samples],
        motor_pos_m: vec![target_m; samples],
        motor_vel_m_s: vec![0.0; samples],
        load_pos_m: t.iter().map(|&t| target_m + deflection(t)).collect(),
        load_vel_m_s: vec![0.0; samples],
        current_a: vec![0.0; samples],
        t_s: t,
    }
}

#[test]
fn two_modes_ringing_at_once_read_as_their_sum_not_as_the_first_alone() {
    // The gantry's modes: 11.2 Hz and 40.2 Hz, ringing together after the move ends at 0.3 s,
    // each with its own amplitude and phase, on top of a stretch that relaxes linearly.
    let (f1, f2) = (11.22, 40.23);
    let periods = [1.0 / f1, 1.0 / f2];
    let (end, target) = (0.3, 0.5);
    let (a1, a2) = (20e-6, 20e-6);
    let ring = move |t: f64| {
        let s = t - end;
        if s < 0.0 {
            0.0
        } else {
            a1 * (TAU * f1 * s).cos() + a2 * (TAU * f2 * s + 0.7).sin()
        }
    };
    let stretch = |t: f64| 2e-5 * (1.0 - (t - end).max(0.0));
    let samples = ((end + 1.2) / TE_S) as usize;
    let traces = resting(samples, target, |t| ring(t) + stretch(t));
    // What the metric must read: the oscillation's largest magnitude after both windows fit.
    let wait = 0.5 * (periods[0] + periods[1]);
    let truth = (0..samples)
        .map(|n| n as f64 * TE_S)
        .filter(|&t| t >= end + wait && t <= end + 1.2 - wait)
        .map(|t| ring(t).abs())
        .fold(0.0, f64::max);
    let both = Metrics::compute(&traces, &scoring(end, target, &periods), None)
        .load_ringing_m
        .expect("read");
    assert!(
        (both / truth - 1.0).abs() < 0.01,
        "two modes: read {both:e} m, the oscillation {truth:e} m"
    );
    // Averaged over the first mode's period alone, the second mode's share of the average is
    // read as ringing too (and the stretch's slope is not the issue: it is linear).
    let first = Metrics::compute(&traces, &scoring(end, target, &periods[..1]), None)
        .load_ringing_m
        .expect("read");
    assert!(
        (first / truth - 1.0).abs() > 0.02,
        "one window misreads: {first:e} m against {truth:e} m"
    );
    // A stretch alone relaxing linearly reads no ringing.
    let calm = Metrics::compute(
        &resting(samples, target, stretch),
        &scoring(end, target, &periods),
        None,
    )
    .load_ringing_m
    .expect("read");
    assert!(calm < 1e-3 * truth, "stretch read as ringing: {calm:e} m");
}

#[test]
fn the_end_effector_is_in_position_once_both_modes_have_rung_into_its_window() {
    // Two decaying modes beating on the end effector, from four and three times its window.
    let (f1, f2) = (11.22, 40.23);
    let (end, target) = (0.3, 0.5);
    let window = SpecConfig::default().load_window_m;
    let ring = move |t: f64| {
        let s = (t - end).max(0.0);
        4.0 * window * (-3.0 * s).exp() * (TAU * f1 * s).cos()
            + 3.0 * window * (-1.5 * s).exp() * (TAU * f2 * s).cos()
    };
    let samples = ((end + 3.0) / TE_S) as usize;
    let traces = resting(samples, target, ring);
    let spec = SpecConfig::default();
    let last_out = (0..samples)
        .map(|n| n as f64 * TE_S)
        .filter(|&t| ring(t).abs() > spec.load_window_m)
        .fold(0.0, f64::max);
    let expected = last_out + TE_S + spec.dwell_s;
    let m = Metrics::compute(&traces, &scoring(end, target, &[1.0 / f1, 1.0 / f2]), None);
    let ready = m.end_effector_ready_time_s.expect("in position");
    assert!(
        (ready - expected).abs() < 0.6 * TE_S,
        "ready at {ready} s, the beat last leaves the window at {last_out} s"
    );
    // The slower-decaying second mode decides it: the first alone is inside long before.
    let first_out = (0..samples)
        .map(|n| n as f64 * TE_S)
        .filter(|&t| (4.0 * window * (-3.0 * (t - end).max(0.0)).exp()) > spec.load_window_m)
        .fold(0.0, f64::max);
    assert!(
        last_out > first_out + 0.2,
        "{last_out} s against {first_out} s"
    );
}
