//! One simulation of a discretised plant under a controller's law, deterministic.
//!
//! Each sample `n`: the encoder reads the motor, the controller's law computes the current (its
//! speed from the last two readings, its clip to the drive's limit and its anti-windup rules
//! included), and the plant is integrated exactly over `Te` with that current held. A run that
//! keeps its traces (`run_traced`) is scored from them at once when it ends; a run too long to
//! keep (`run_streamed`) is scored as its samples come (`Scorer`, the same scores either way). A
//! disturbed run steps the undisturbed one alongside (`Disturbed`).
//! A run that leaves its `DivergenceBounds`, or whose controller's command
//! is no longer a finite number, is stopped and reported as diverged, with its time; no NaN
//! reaches a trace.

use super::metrics::{Metrics, Scorer, Scoring};
use super::traces::Traces;
use crate::engine::control::law::{ControlLaw, Feedforward, LawState, Planned, WithPlanned};
use crate::engine::control::strategy::{Controller, Designs, Strategy};
use crate::engine::model::disturbance::{Disturbance, EncoderNoise};
use crate::engine::model::plant::{CURRENT, Plant, PlantState, V1, V2, X1, X2};
use crate::engine::model::trajectory::{SampledReference, Setpoints, sample_times};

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
    /// The planned move's target \[m].
    pub target_m: f64,
}

/// Where a run counts as diverged and is stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct DivergenceBounds {
    /// Largest distance of the motor or the load from the target \[m].
    pub distance_m: f64,
    /// Largest motor speed [m/s].
    pub speed_m_per_s: f64,
}

/// The plant's signals of one sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Sample {
    /// Motor position `x1` \[m].
    pub motor_pos_m: f64,
    /// Motor speed `v1` [m/s].
    pub motor_vel_m_s: f64,
    /// Load position `x2` \[m].
    pub load_pos_m: f64,
    /// Load speed `v2` [m/s].
    pub load_vel_m_s: f64,
    /// Current applied from this sample to the next \[A].
    pub current_a: f64,
}

/// Where the samples of a run go: kept, to be scored from the traces they make
/// ([`run_traced`]), or scored as they come and dropped ([`run_streamed`]).
trait Recorder {
    /// Takes the plant's signals of sample `n` at `t_s` \[s], whose set-point is `reference_m`
    /// \[m]: keeps them, or has `scorer` score them.
    fn record(
        &mut self,
        n: usize,
        sample: &Sample,
        t_s: f64,
        reference_m: f64,
        scorer: &mut Scorer,
    );
}

/// Keeps every sample in its signals, and makes them [`Traces`] with their times and the
/// reference when the traces are taken ([`Keep::into_traces`]).
#[derive(Clone, Debug, Default)]
struct Keep {
    /// The signals of every sample a run can have, written in place: motor position and
    /// speed, load position and speed, current.
    signals: [Vec<f64>; 5],
    /// How many samples were kept.
    kept: usize,
}

impl Keep {
    /// Zeroed signals for a run of `samples` samples.
    #[must_use]
    fn for_samples(samples: usize) -> Self {
        Self {
            signals: std::array::from_fn(|_| vec![0.0; samples]),
            kept: 0,
        }
    }

    /// The traces of the run, sampled every `te_s` \[s], with the planner's position and speed
    /// from the `reference` it ran on (moved, not copied: cut to the run's length; a reference
    /// shorter than the run is read beyond its end as [`Setpoints`] reads it).
    #[must_use]
    fn into_traces(self, reference: SampledReference, te_s: f64) -> Traces {
        let len = self.kept;
        let beyond = |series: &[f64], value: fn(&SampledReference, usize) -> f64| -> Vec<f64> {
            (series.len().min(len)..len)
                .map(|n| value(&reference, n))
                .collect()
        };
        let position_beyond = beyond(&reference.position_m, SampledReference::position_m);
        let velocity_beyond = beyond(
            &reference.velocity_m_per_s,
            SampledReference::velocity_m_per_s,
        );
        let along = |mut series: Vec<f64>, beyond: Vec<f64>| {
            series.truncate(len);
            series.extend(beyond);
            series
        };
        let [
            motor_pos_m,
            motor_vel_m_s,
            load_pos_m,
            load_vel_m_s,
            current_a,
        ] = self.signals.map(|mut signal| {
            signal.truncate(len);
            signal
        });
        Traces {
            t_s: sample_times(len, te_s).collect(),
            ref_pos_m: along(reference.position_m, position_beyond),
            ref_vel_m_s: along(reference.velocity_m_per_s, velocity_beyond),
            motor_pos_m,
            motor_vel_m_s,
            load_pos_m,
            load_vel_m_s,
            current_a,
        }
    }
}

impl Recorder for Keep {
    // Inlined into the run's loop, whose five stores it is.
    #[inline(always)]
    fn record(&mut self, n: usize, s: &Sample, _: f64, _: f64, _: &mut Scorer) {
        let values = [
            s.motor_pos_m,
            s.motor_vel_m_s,
            s.load_pos_m,
            s.load_vel_m_s,
            s.current_a,
        ];
        for (signal, value) in self.signals.iter_mut().zip(values) {
            if let Some(slot) = signal.get_mut(n) {
                *slot = value;
            }
        }
        self.kept = n + 1;
    }
}

/// Keeps no sample: each is scored as it comes.
#[derive(Clone, Copy, Debug, Default)]
struct Discard;

impl Recorder for Discard {
    #[inline(always)]
    fn record(&mut self, _: usize, s: &Sample, t_s: f64, reference_m: f64, scorer: &mut Scorer) {
        scorer.add(t_s, reference_m, s.motor_pos_m, s.load_pos_m, s.current_a);
    }
}

/// What disturbs a run, and the axis of the undisturbed run it is scored against.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Disturbed<'a> {
    /// The disturbances on the run's time axis.
    pub disturbance: &'a Disturbance,
    /// The axis of the undisturbed run: the same axis, or without its dry friction
    /// ([`Disturbance::without_friction_as_reference`]).
    pub reference_plant: &'a Plant,
}

/// Everything a run needs besides the planner's set-points.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RunSetup<'a> {
    /// The discretised axis.
    pub plant: &'a Plant,
    /// The strategy's controller.
    pub controller: &'a Controller,
    /// How many samples to run.
    pub samples: usize,
    /// Where the axis rests at the start \[m].
    pub start_m: f64,
    /// What the run is scored against.
    pub scoring: Scoring,
    /// Where it counts as diverged.
    pub bounds: DivergenceBounds,
    /// The law's planner part over the run, computed beforehand from the set-points
    /// ([`crate::engine::control::law::ControlLaw::feedforward`]); `None` reads the set-points at
    /// each sample.
    pub(crate) feedforward: Option<&'a Feedforward>,
    /// What disturbs the run, if anything: the undisturbed run is stepped alongside.
    pub disturbed: Option<Disturbed<'a>>,
}

/// One axis under the law: its state and the law's.
struct PlantAxis<'a> {
    plant: &'a Plant,
    state: PlantState,
    law_state: LawState,
}

impl<'a> PlantAxis<'a> {
    fn at_rest(plant: &'a Plant, law: &ControlLaw, start_m: f64) -> Self {
        let state = plant.rest_state(start_m);
        let law_state = law.rest_state(plant.measure(&state));
        Self {
            plant,
            state,
            law_state,
        }
    }
}

/// Which of a run's loops a law steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Loop {
    /// The run's own axis.
    Run,
    /// The undisturbed axis stepped beside a disturbed run (`Disturbed`).
    Undisturbed,
}

/// A control law stepped in place of the setup's own, sample by sample: a controller outside the
/// engine (the tests drive the generated C module this way, against the engine's plant), or the
/// engine's own law watched from outside (what it was given at each sample).
pub trait ExternalLaw {
    /// Loop `which` starts from rest, its encoder reading `measured_m` \[m].
    fn rest(&mut self, which: Loop, measured_m: f64);

    /// The current \[A] of loop `which` at sample `n` for the encoder's reading `measured_m` \[m].
    fn current(&mut self, which: Loop, measured_m: f64, n: usize) -> f64;
}

/// How a run's loops compute their current.
trait Control {
    /// The current \[A] of loop `which` (whose law state is `law_state`) at sample `n` for the
    /// encoder's reading `measured_m` \[m].
    fn current(&mut self, law_state: &mut LawState, which: Loop, measured_m: f64, n: usize) -> f64;
}

/// The setup's own law, reading the planner's set-points at each sample.
struct Own<'a, S: ?Sized> {
    law: &'a ControlLaw,
    setpoints: &'a S,
}

impl<S: Setpoints + ?Sized> Control for Own<'_, S> {
    // Inlined into the run's loop: the law's step is most of a run's time.
    #[inline(always)]
    fn current(&mut self, law_state: &mut LawState, _: Loop, measured_m: f64, n: usize) -> f64 {
        self.law.step(law_state, measured_m, self.setpoints, n)
    }
}

/// The setup's own law with its planner part computed beforehand, compiled for its number of
/// states, and with it the run's loop.
impl<const N: usize> Control for Planned<'_, N> {
    #[inline(always)]
    fn current(&mut self, law_state: &mut LawState, _: Loop, measured_m: f64, n: usize) -> f64 {
        self.step(law_state, measured_m, n)
    }
}

/// A law outside the engine.
struct Outside<'a>(&'a mut dyn ExternalLaw);

impl Control for Outside<'_> {
    fn current(&mut self, _: &mut LawState, which: Loop, measured_m: f64, n: usize) -> f64 {
        self.0.current(which, measured_m, n)
    }
}

/// What a run does beside its own axis each sample: nothing ([`Calm`]), or the disturbance and
/// the undisturbed run in lockstep ([`Lockstep`]). The run's loop is compiled for each, so that
/// an undisturbed run pays nothing for disturbances.
trait Companion {
    /// The encoder's reading of `axis` at this sample.
    fn measure(&mut self, axis: &PlantAxis<'_>) -> f64;

    /// Steps `axis` over sample `n` at `t_s` (`sample = (n, t_s)`) with `current`, and
    /// whatever runs beside it; `false` when that diverged.
    fn advance<K: Control>(
        &mut self,
        axis: &mut PlantAxis<'_>,
        current: f64,
        sample: (usize, f64),
        scorer: &mut Scorer,
        control: &mut K,
    ) -> bool;
}

/// An undisturbed run.
struct Calm;

impl Companion for Calm {
    #[inline]
    fn measure(&mut self, axis: &PlantAxis<'_>) -> f64 {
        axis.plant.measure(&axis.state)
    }

    #[inline]
    fn advance<K: Control>(
        &mut self,
        axis: &mut PlantAxis<'_>,
        current: f64,
        _: (usize, f64),
        _: &mut Scorer,
        _: &mut K,
    ) -> bool {
        axis.plant.step(&mut axis.state, current);
        true
    }
}

/// A disturbed run: its forces and noise, and the undisturbed run stepped alongside.
struct Lockstep<'a> {
    disturbance: &'a Disturbance,
    noise: Option<EncoderNoise>,
    reference: PlantAxis<'a>,
}

impl Companion for Lockstep<'_> {
    fn measure(&mut self, axis: &PlantAxis<'_>) -> f64 {
        match &mut self.noise {
            Some(noise) => axis.plant.measure_with_noise(&axis.state, noise.next_m()),
            None => axis.plant.measure(&axis.state),
        }
    }

    fn advance<K: Control>(
        &mut self,
        axis: &mut PlantAxis<'_>,
        current: f64,
        (n, t_s): (usize, f64),
        scorer: &mut Scorer,
        control: &mut K,
    ) -> bool {
        let reference = &mut self.reference;
        let (x, xr) = (axis.state.x, reference.state.x);
        let measured = reference.plant.measure(&reference.state);
        let current_r = control.current(&mut reference.law_state, Loop::Undisturbed, measured, n);
        if !(current_r.is_finite() && xr.iter().all(|v| v.is_finite())) {
            return false;
        }
        scorer.add_deviation(t_s, x[X1] - xr[X1], x[X2] - xr[X2], current);
        reference.plant.step(&mut reference.state, current_r);
        axis.plant
            .step_forced(&mut axis.state, current, self.disturbance.forces_at(n));
        true
    }
}

/// Runs `setup` from rest, reading the planner's `setpoints` (at least `samples` plus the
/// controller's horizon of them), scoring every sample as it comes and keeping none; returns the
/// metrics.
///
/// A disturbed run steps the undisturbed one in lockstep (same law, same set-points, its own
/// axis at rest), for the scorer to measure the disturbance's effect alone.
pub(crate) fn run_streamed<S: Setpoints + ?Sized>(setup: &RunSetup<'_>, setpoints: &S) -> Metrics {
    let (scorer, diverged_at_s) = with_own(setup, setpoints, &mut Discard);
    scorer.finish(diverged_at_s)
}

/// [`run_streamed`] of the planner's sampled move `reference`, keeping every sample: the run's
/// traces ([`Keep::into_traces`]) and its metrics, scored from them at once. `external`, if given,
/// computes every current instead of the setup's controller (whose horizon and start still shape
/// the run): the same plant, encoder, disturbances, bounds and scoring; it is told each loop's rest
/// reading before the first sample.
pub(crate) fn run_traced(
    setup: &RunSetup<'_>,
    reference: SampledReference,
    external: Option<&mut dyn ExternalLaw>,
) -> (Traces, Metrics) {
    let mut kept = Keep::for_samples(setup.samples);
    let (mut scorer, diverged_at_s) = match external {
        Some(law) => {
            let rest_reading = |plant: &Plant| plant.measure(&plant.rest_state(setup.start_m));
            law.rest(Loop::Run, rest_reading(setup.plant));
            if let Some(d) = setup.disturbed {
                law.rest(Loop::Undisturbed, rest_reading(d.reference_plant));
            }
            with_companion(setup, &reference, &mut kept, Outside(law))
        }
        None => with_own(setup, &reference, &mut kept),
    };
    let traces = kept.into_traces(reference, setup.scoring.sample_time_s);
    scorer.add_traces(&traces);
    (traces, scorer.finish(diverged_at_s))
}

/// The run of `setup` with its own law over `setpoints`: the [`Planned`] step, and the loop
/// compiled for the law's number of states, when its planner part was computed beforehand.
fn with_own<S, R>(setup: &RunSetup<'_>, setpoints: &S, recorder: &mut R) -> (Scorer, Option<f64>)
where
    S: Setpoints + ?Sized,
    R: Recorder,
{
    let law = &setup.controller.law;
    let reading =
        |recorder: &mut R| with_companion(setup, setpoints, recorder, Own { law, setpoints });
    match setup.feedforward {
        Some(feedforward) => {
            let run = PlannedRun {
                setup,
                setpoints,
                recorder,
            };
            law.with_planned(feedforward, run)
                .unwrap_or_else(|run| reading(run.recorder))
        }
        None => reading(recorder),
    }
}

/// A run of a law's [`Planned`] step.
struct PlannedRun<'r, 'a, S: ?Sized, R> {
    setup: &'r RunSetup<'a>,
    setpoints: &'r S,
    recorder: &'r mut R,
}

impl<S: Setpoints + ?Sized, R: Recorder> WithPlanned for PlannedRun<'_, '_, S, R> {
    type Output = (Scorer, Option<f64>);

    fn run<const N: usize>(self, step: Planned<'_, N>) -> Self::Output {
        with_companion(self.setup, self.setpoints, self.recorder, step)
    }
}

/// The run of `setup` with `control`, the undisturbed run beside it when it is disturbed: its
/// scorer and when it diverged, if it did.
fn with_companion<S, R, K>(
    setup: &RunSetup<'_>,
    setpoints: &S,
    recorder: &mut R,
    control: K,
) -> (Scorer, Option<f64>)
where
    S: Setpoints + ?Sized,
    R: Recorder,
    K: Control,
{
    match setup.disturbed {
        None => run_with(setup, setpoints, recorder, Calm, control),
        Some(d) => {
            let lockstep = Lockstep {
                disturbance: d.disturbance,
                noise: d.disturbance.noise(),
                reference: PlantAxis::at_rest(
                    d.reference_plant,
                    &setup.controller.law,
                    setup.start_m,
                ),
            };
            run_with(setup, setpoints, recorder, lockstep, control)
        }
    }
}

/// [`run`] with `companion` beside the run's own axis.
fn run_with<S, R, C, K>(
    setup: &RunSetup<'_>,
    setpoints: &S,
    recorder: &mut R,
    mut companion: C,
    mut control: K,
) -> (Scorer, Option<f64>)
where
    S: Setpoints + ?Sized,
    R: Recorder,
    C: Companion,
    K: Control,
{
    let RunSetup {
        plant,
        controller,
        samples,
        start_m,
        scoring,
        bounds,
        feedforward: _,
        disturbed: _,
    } = *setup;
    let te = scoring.sample_time_s;
    let law = &controller.law;
    let mut scorer = Scorer::new(&scoring);
    let mut axis = PlantAxis::at_rest(plant, law, start_m);
    let target = scoring.target_m;
    let mut diverged_at_s = None;
    for (n, t) in sample_times(samples, te).enumerate() {
        let x = &axis.state.x;
        // Inside the bounds is finite too (a comparison with NaN fails), the other two states
        // are checked for a finite magnitude; every comparison made, one branch on them all.
        let bounded = ((x[X1] - target).abs() < bounds.distance_m)
            & ((x[X2] - target).abs() < bounds.distance_m)
            & (x[V1].abs() < bounds.speed_m_per_s)
            & (x[V2].abs() < f64::INFINITY)
            & (x[CURRENT].abs() < f64::INFINITY);
        if !bounded {
            diverged_at_s = Some(t);
            break;
        }
        let measured = companion.measure(&axis);
        let current = control.current(&mut axis.law_state, Loop::Run, measured, n);
        // A controller whose own states have overflowed while the clip held the plant has
        // diverged too: its command is no longer a number.
        if !current.is_finite() {
            diverged_at_s = Some(t);
            break;
        }
        let sample = Sample {
            motor_pos_m: x[X1],
            motor_vel_m_s: x[V1],
            load_pos_m: x[X2],
            load_vel_m_s: x[V2],
            current_a: current,
        };
        recorder.record(n, &sample, t, setpoints.position_m(n), &mut scorer);
        if !companion.advance(&mut axis, current, (n, t), &mut scorer, &mut control) {
            diverged_at_s = Some(t);
            break;
        }
    }
    (scorer, diverged_at_s)
}
