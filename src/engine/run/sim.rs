//! One simulation of a discretised plant under a controller, deterministic.
//!
//! Each sample `n`: the encoder reads the motor, the controller's law computes the current (its
//! speed from the last two readings, its clip to the drive's limit and its anti-windup rules
//! included), and the plant is integrated exactly over `Te` with that current held. A run that leaves its [`DivergenceBounds`] is stopped and
//! reported as diverged, with its time; no NaN reaches a trace.

use super::metrics::{Metrics, Scoring};
use super::traces::Traces;
use crate::engine::control::strategy::{Controller, Designs, Strategy};
use crate::engine::model::plant::{Plant, V1, V2, X1, X2};
use crate::engine::model::trajectory::SampledReference;

/// The outcome of one run.
#[derive(Clone, Debug)]
pub struct SimResult {
    /// The strategy that ran.
    pub strategy: Strategy,
    /// The signals.
    pub traces: Traces,
    /// The scores.
    pub metrics: Metrics,
    /// The PFC designs the strategy used (gains for display).
    pub designs: Designs,
    /// The planned move's target [m].
    pub target_m: f64,
}

/// Where a run counts as diverged and is stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DivergenceBounds {
    /// Largest distance of the motor or the load from the target [m].
    pub distance_m: f64,
    /// Largest motor speed [m/s].
    pub speed_m_per_s: f64,
}

/// Runs `controller` on `plant` from rest at `start_m` for `samples` samples, reading the
/// planner's `reference` (which must hold `samples` plus the controller's horizon plus one
/// samples), and scores the traces with `scoring`.
#[must_use]
pub fn run(
    plant: &Plant,
    controller: &Controller,
    reference: &SampledReference,
    samples: usize,
    start_m: f64,
    scoring: &Scoring,
    bounds: DivergenceBounds,
) -> SimResult {
    let te = scoring.sample_time_s;
    let law = &controller.law;
    let mut traces = Traces::with_capacity(samples);
    let mut state = plant.rest_state(start_m);
    let mut law_state = law.rest_state(plant.measure(&state));
    let target = scoring.target_m;
    let mut diverged_at_s = None;
    for n in 0..samples {
        let t = n as f64 * te;
        let x = state.x;
        let bounded = (x[X1] - target).abs() < bounds.distance_m
            && (x[X2] - target).abs() < bounds.distance_m
            && x[V1].abs() < bounds.speed_m_per_s;
        if !(x.iter().all(|v| v.is_finite()) && bounded) {
            diverged_at_s = Some(t);
            break;
        }
        let current = law.step(&mut law_state, plant.measure(&state), reference, n);
        traces.t_s.push(t);
        traces.ref_pos_m.push(reference.position_m[n]);
        traces.ref_vel_m_s.push(reference.velocity_m_per_s[n]);
        traces.motor_pos_m.push(x[X1]);
        traces.motor_vel_m_s.push(x[V1]);
        traces.load_pos_m.push(x[X2]);
        traces.load_vel_m_s.push(x[V2]);
        traces.current_a.push(current);
        plant.step(&mut state, current);
    }
    let metrics = Metrics::compute(&traces, scoring, diverged_at_s);
    SimResult {
        strategy: controller.strategy,
        traces,
        metrics,
        designs: controller.designs.clone(),
        target_m: target,
    }
}
