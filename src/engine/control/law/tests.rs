//! The law's unit tests: the planned step and the planner parts computed beforehand against the
//! per-sample step bit for bit, both anti-windup rules, the clip of a command that overflows, the
//! matrices against the equations written.

use nalgebra::DMatrix;

use super::*;
use crate::engine::model::trajectory::SampledReference;

/// A law whose command is `10·(c(n) − y(n)) + I(n)`, clipped to ±1 A, with an integral
/// `I(n+1) = I(n) + v(n)` of the planner's speed `v` under `rule`.
fn integrating_law(rule: Windup) -> ControlLaw {
    let mut law = LawBuilder::new(1e-3);
    let c = law.reference(ReferenceSignal::Position { ahead_samples: 0 });
    let v = law.reference(ReferenceSignal::Velocity);
    let integral = law.add_state("integral", 0.0);
    law.set_next(integral, Expr::state(integral) + v);
    law.integrate(integral, rule);
    let u = (c - Expr::measured()) * 10.0 + Expr::state(integral);
    law.finish(u, 1.0).expect("a small law")
}

/// Set-point `c`, planner speed `v`.
fn reference(c: f64, v: f64) -> SampledReference {
    SampledReference {
        position_m: vec![c; 2],
        velocity_m_per_s: vec![v; 2],
        acceleration_m_per_s2: vec![0.0; 2],
        jerk_m_per_s3: vec![0.0; 2],
    }
}

/// The integral after one step from rest with set-point `c` (measurement 0) and increment
/// `v`, and the current applied.
fn one_step(rule: Windup, c: f64, v: f64) -> (f64, f64) {
    let law = integrating_law(rule);
    let mut state = law.rest_state(0.0);
    let applied = law.step(&mut state, 0.0, &reference(c, v), 0);
    (state.states()[0], applied)
}

/// Steps a law `samples` times through its [`Planned`] step: the currents and states.
struct PlannedSteps {
    samples: usize,
}

impl WithPlanned for PlannedSteps {
    type Output = Vec<(f64, Vec<f64>)>;

    fn run<const N: usize>(self, step: Planned<'_, N>) -> Self::Output {
        let mut state = step.law.rest_state(0.0);
        (0..self.samples)
            .map(|n| {
                let u = step.step(&mut state, 0.02 * n as f64, n);
                (u, state.states().to_vec())
            })
            .collect()
    }
}

#[test]
fn the_planned_step_compiled_for_the_states_is_the_step_with_its_planner_part() {
    // Three states, two of them integrals (one rule each), a planner part on the command
    // and on the last update, and a limit the command reaches: the clip and both rules act.
    let mut law = LawBuilder::new(1e-3);
    let c = law.reference(ReferenceSignal::Position { ahead_samples: 2 });
    let v = law.reference(ReferenceSignal::Velocity);
    let p = law.add_state("previous", 0.0);
    let i1 = law.add_state("integral 1", 0.0);
    let i2 = law.add_state("integral 2", 0.0);
    law.set_next(p, Expr::measured());
    law.set_next(i1, Expr::state(i1) + (c.clone() - Expr::measured()) * 0.3);
    law.set_next(
        i2,
        Expr::state(i2) + v.clone() * 0.2 - Expr::applied_current() * 1e-3,
    );
    law.integrate(i1, Windup::SameSignAsCommand);
    law.integrate(i2, Windup::WhileClipped);
    let u = (c - Expr::measured()) * 40.0 + Expr::state(i1) + Expr::state(i2) * 0.5
        - (Expr::measured() - Expr::state(p)) * 3.0
        + v * 0.8;
    let law = law.finish(u, 2.0).expect("a small law");
    let samples = 60;
    let wave =
        |f: fn(f64) -> f64| -> Vec<f64> { (0..samples + 2).map(|n| f(0.21 * n as f64)).collect() };
    let reference = SampledReference {
        position_m: wave(|t| t.sin()),
        velocity_m_per_s: wave(|t| 0.21 * t.cos()),
        acceleration_m_per_s2: Vec::new(),
        jerk_m_per_s3: Vec::new(),
    };
    let feedforward = law.feedforward(&reference, samples);
    let planned = law
        .with_planned(&feedforward, PlannedSteps { samples })
        .unwrap_or_else(|_| panic!("three states are compiled for"));
    let mut state = law.rest_state(0.0);
    let mut clipped = 0;
    for (n, (u, states)) in planned.iter().enumerate() {
        let expected = law.step_with(&mut state, 0.02 * n as f64, &feedforward, n);
        assert_eq!(
            u.to_bits(),
            expected.to_bits(),
            "sample {n}: {u} vs {expected}"
        );
        assert_eq!(states.as_slice(), state.states(), "sample {n}: states");
        clipped += usize::from(u.abs() == 2.0);
    }
    assert!(
        clipped > 0 && clipped < samples,
        "{clipped} clipped samples"
    );
}

#[test]
fn the_planner_parts_computed_beforehand_are_the_sums_of_every_sample() {
    // Six planner terms on one equation (the first written, then more than a pass of four),
    // two on the command, and a sampled move too short for the samples read ahead of it.
    let mut law = LawBuilder::new(1e-3);
    let signals = [
        ReferenceSignal::Position { ahead_samples: 0 },
        ReferenceSignal::Position { ahead_samples: 3 },
        ReferenceSignal::Velocity,
        ReferenceSignal::Acceleration,
        ReferenceSignal::Jerk,
        ReferenceSignal::Position { ahead_samples: 1 },
    ];
    let refs: Vec<Expr> = signals.iter().map(|&s| law.reference(s)).collect();
    let x = law.add_state("x", 0.0);
    let next = refs
        .iter()
        .zip([0.3, -1.7, 2.9, 1e-3, -4e-6, 0.11])
        .fold(Expr::state(x) * 0.5, |sum, (r, k)| sum + r.clone() * k);
    law.set_next(x, next);
    let u = refs[0].clone() * 2.0 - Expr::measured() + Expr::state(x) * 0.1 + refs[1].clone() * 0.7;
    let law = law.finish(u, 1e3).expect("a small law");
    let samples = 40;
    let wave = |len: usize, f: fn(f64) -> f64| -> Vec<f64> {
        (0..len).map(|n| f(0.37 * n as f64)).collect()
    };
    let reference = SampledReference {
        position_m: wave(samples - 2, f64::sin),
        velocity_m_per_s: wave(samples, f64::cos),
        acceleration_m_per_s2: wave(samples, |t| (2.0 * t).sin()),
        jerk_m_per_s3: wave(samples, |t| (3.0 * t).cos()),
    };
    let feedforward = law.feedforward(&reference, samples);
    let (mut each, mut beforehand) = (law.rest_state(0.0), law.rest_state(0.0));
    for n in 0..samples {
        let y = 0.01 * n as f64;
        let a = law.step(&mut each, y, &reference, n);
        let b = law.step_with(&mut beforehand, y, &feedforward, n);
        assert_eq!(a.to_bits(), b.to_bits(), "sample {n}: current {a} vs {b}");
        assert_eq!(each.states(), beforehand.states(), "sample {n}: states");
    }
}

#[test]
fn conditional_integration_holds_only_when_it_would_deepen_the_saturation() {
    assert_eq!(
        one_step(Windup::SameSignAsCommand, 1.0, 0.5),
        (0.0, 1.0),
        "command +10 clipped to +1, increment +0.5: held"
    );
    assert_eq!(
        one_step(Windup::SameSignAsCommand, 1.0, -0.5),
        (-0.5, 1.0),
        "clipped, but the increment unwinds it: integrates"
    );
    assert_eq!(
        one_step(Windup::SameSignAsCommand, -1.0, -0.5),
        (0.0, -1.0),
        "command −10 clipped to −1, increment −0.5: held"
    );
    assert_eq!(
        one_step(Windup::SameSignAsCommand, 0.01, 0.5),
        (0.5, 0.1),
        "not clipped: integrates"
    );
}

#[test]
fn a_pfc_integral_holds_whenever_the_current_is_clipped() {
    assert_eq!(
        one_step(Windup::WhileClipped, 1.0, -0.5),
        (0.0, 1.0),
        "clipped: held, whatever the increment's sign"
    );
    assert_eq!(
        one_step(Windup::WhileClipped, 0.01, -0.5),
        (-0.5, 0.1),
        "not clipped: integrates"
    );
}

#[test]
fn a_command_that_overflows_is_not_clipped_to_a_current() {
    // x(n+1) = 2·x(n) + y, u = x: with y = 1 the state is infinite after about a thousand
    // samples.
    let mut law = LawBuilder::new(1e-3);
    let x = law.add_state("x", 0.0);
    law.set_next(x, Expr::state(x) * 2.0 + Expr::measured());
    let law = law.finish(Expr::state(x), 5.0).expect("a small law");
    let mut state = law.rest_state(1.0);
    let currents: Vec<f64> = (0..1100)
        .map(|_| law.step(&mut state, 1.0, &reference(0.0, 0.0), 0))
        .collect();
    assert_eq!(currents[10], 5.0, "clipped while finite");
    assert!(
        currents[1099].is_nan(),
        "not a current once the state is infinite"
    );
}

#[test]
fn the_matrices_are_the_equations_written() {
    let mut law = LawBuilder::new(0.5);
    let w = law.reference(ReferenceSignal::Velocity);
    let speed = law.speed_estimate();
    let x = law.add_state("x", 3.0);
    law.set_next(x, Expr::state(x) * 0.5 + w.clone() * 2.0);
    let u = speed * 4.0 + Expr::state(x) - w;
    let law = law.finish(u, 10.0).expect("a small law");
    // States: previous position, x. Inputs: y, planner speed.
    assert_eq!(law.a, DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 0.5]));
    assert_eq!(law.b, DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 2.0]));
    assert_eq!(law.c, DMatrix::from_row_slice(1, 2, &[-8.0, 1.0]));
    assert_eq!(law.d, DMatrix::from_row_slice(1, 2, &[8.0, -1.0]));
    assert_eq!(
        law.rest_state(0.7).states(),
        &[0.7, 3.0],
        "previous position is y(0)"
    );
    assert_eq!(law.horizon(), 0, "no future set-point read");
}
