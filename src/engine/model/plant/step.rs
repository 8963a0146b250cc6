//! The checked, discretised axis ([`Plant`]) and its state during a run ([`PlantState`]): built
//! from its configuration and sample time, read out (the propagator the linear analysis reads,
//! the end effector's force, the encoder), and stepped a sample at a time. Without dry friction
//! a step is one propagation; with it the axis is a hybrid, slipping or stuck, and a sample in
//! which the mode changes is bisected down to the instant the motor stops or breaks away.

use std::f64::consts::TAU;

use nalgebra::{DMatrix, SVector};

use super::config::PlantConfig;
use super::propagators::{Body, Input, MAX_LEVEL, Modes, State};
use super::structure::{CURRENT, STATES, V1, V2, X1, X2, mechanical_matrix};
use crate::engine::model::disturbance::Forces;

/// The state of the axis during a simulation. Never stored in a scenario; reset by rebuilding it.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantState {
    /// `[x1, v1, x2, v2, i]`, see [`X1`] and the other indices.
    pub x: SVector<f64, STATES>,
    /// The motor is held by dry friction.
    pub stuck: bool,
    /// Direction of motion while slipping (+1 or -1); the dry friction opposes it.
    direction: f64,
}

/// A checked, discretised axis, ready to be stepped at its sample time.
#[derive(Clone, Debug)]
pub struct Plant {
    body: Body,
    /// The index in the state of `m2`'s position, the far end of the motor's spring.
    m2: usize,
    /// The indices of every mass's position in the state.
    positions: Vec<usize>,
    /// The number of states of this axis (the first ones of [`PlantState::x`]).
    states: usize,
    /// The springs on the end effector: the position index of the mass at the other end, the
    /// stiffness [N/m] and the damper [N·s/m].
    end_effector_springs: Vec<(usize, f64, f64)>,
    /// The end effector's mass, as carried \[kg].
    end_effector_kg: f64,
    k: f64,
    c: f64,
    fv: f64,
    fc: f64,
    kf: f64,
    ideal_current: bool,
    encoder_resolution_m: Option<f64>,
}

impl Plant {
    /// Discretises the axis at `sample_time_s`. The configuration must have been validated.
    #[must_use]
    pub fn new(config: &PlantConfig, sample_time_s: f64) -> Self {
        let m1 = config.m1_kg;
        let k = config.stiffness_n_per_m;
        let c = config.damping_n_s_per_m();
        let fv = config.viscous_friction_n_s_per_m;
        let kf = config.force_constant_n_per_a;
        let structure = config.structure(true);
        let states = structure.states();
        let mut a = mechanical_matrix(&structure, fv, &|j| Some(structure.slot(j)), states);
        let mut b = DMatrix::<f64>::zeros(states, 3);
        let ee = structure.slot(structure.end_effector);
        b[(V1, 1)] = 1.0 / m1;
        b[(ee + 1, 2)] = 1.0 / structure.masses[structure.end_effector];
        match config.current_loop_bandwidth_hz {
            None => b[(V1, 0)] = kf / m1,
            Some(bw) => {
                let wc = TAU * bw;
                a[(V1, CURRENT)] = kf / m1;
                a[(CURRENT, CURRENT)] = -wc;
                b[(CURRENT, 0)] = wc;
            }
        }
        let ideal_current = config.current_loop_bandwidth_hz.is_none();
        // Stuck: the motor neither moves nor accelerates; the load (and a force on it) and the
        // current loop go on.
        let mut a_stuck = a.clone();
        let mut b_stuck = b.clone();
        for row in [X1, V1] {
            a_stuck.row_mut(row).fill(0.0);
            b_stuck.row_mut(row).fill(0.0);
        }
        let body = Body::new([&a, &b, &a_stuck, &b_stuck], sample_time_s, ideal_current);
        let e = structure.end_effector;
        let end_effector_springs = (e.saturating_sub(1)..=e + 1)
            .filter(|&j| j != e && j < structure.masses.len())
            .map(|j| {
                let (k, c) = structure.springs[j.min(e)];
                (structure.slot(j), k, c)
            })
            .collect();
        Self {
            body,
            end_effector_springs,
            end_effector_kg: structure.masses[e],
            m2: structure.slot(1),
            positions: (0..structure.masses.len())
                .map(|j| structure.slot(j))
                .collect(),
            states,
            k,
            c,
            fv,
            fc: config.dry_friction_n,
            kf,
            ideal_current,
            encoder_resolution_m: config.encoder_resolution_m,
        }
    }

    /// The one-sample zero-order-hold propagator of the slipping axis, `x(n+1) = F x(n) + G u(n)`
    /// over its states, the first ones of [`PlantState::x`] (`[x1, v1, x2, v2, i]` for two masses,
    /// then the other masses' positions and speeds), the inputs `u` the commanded current \[A], a
    /// force on the motor and a force on the end effector \[N]: the very matrices
    /// [`Self::step_forced`] applies when there is no dry friction, for the linear analysis to
    /// reproduce the simulation to rounding.
    #[must_use]
    pub fn slip_propagator(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let (f, g) = match &self.body {
            Body::Two(m) => m.slip.one_sample(),
            Body::Three(m) => m.slip.one_sample(),
            Body::Five(m) => m.slip.one_sample(),
        };
        let n = self.states;
        (
            f.view((0, 0), (n, n)).into_owned(),
            g.view((0, 0), (n, 3)).into_owned(),
        )
    }

    /// The states the linear analysis keeps, as indices of [`PlantState::x`]: every state of the
    /// axis but the current when the current loop is ideal (its state is then the command, and
    /// feeds nothing through the propagator).
    #[must_use]
    pub fn analysed_states(&self) -> Vec<usize> {
        (0..self.states)
            .filter(|&i| i != CURRENT || !self.ideal_current)
            .collect()
    }

    /// The force of its springs and dampers on the end effector \[N].
    #[must_use]
    fn end_effector_force_n(&self, state: &PlantState) -> f64 {
        let x = &state.x;
        self.end_effector_springs
            .iter()
            .fold(0.0, |sum, &(other, k, c)| {
                sum + (k * (x[other] - x[X2]) + c * (x[other + 1] - x[V2]))
            })
    }

    /// The end effector's acceleration from its springs and dampers, no force applied to it
    /// [m/s²].
    #[must_use]
    pub fn end_effector_acceleration_m_per_s2(&self, state: &PlantState) -> f64 {
        self.end_effector_force_n(state) / self.end_effector_kg
    }

    /// The indices in [`PlantState::x`] of every mass's position, from the motor along the chain.
    #[must_use]
    pub fn positions(&self) -> &[usize] {
        &self.positions
    }

    /// An axis at rest with motor and load at `position_m`, held by dry friction if there is any.
    #[must_use]
    pub fn rest_state(&self, position_m: f64) -> PlantState {
        let mut x = SVector::<f64, STATES>::zeros();
        for &p in &self.positions {
            x[p] = position_m;
        }
        PlantState {
            x,
            stuck: self.fc > 0.0,
            direction: 1.0,
        }
    }

    /// A state with the given `[x1, v1, x2, v2, i]`; the motor counts as stuck when it stands still
    /// and the forces on it do not overcome the dry friction.
    #[must_use]
    pub fn state_from(&self, x: SVector<f64, STATES>, current_a: f64) -> PlantState {
        let moving = x[V1] != 0.0;
        let force = self.motor_force(&x, &Drive::current(current_a));
        let direction = if moving {
            x[V1].signum()
        } else {
            force.signum()
        };
        PlantState {
            x,
            stuck: self.fc > 0.0 && !moving && force.abs() <= self.fc,
            direction,
        }
    }

    /// The motor position as the encoder reports it \[m].
    #[must_use]
    pub fn measure(&self, state: &PlantState) -> f64 {
        self.measure_with_noise(state, 0.0)
    }

    /// The motor position as the encoder reports it with `noise_m` \[m] added before its
    /// rounding \[m].
    #[must_use]
    pub fn measure_with_noise(&self, state: &PlantState, noise_m: f64) -> f64 {
        let x1 = state.x[X1] + noise_m;
        match self.encoder_resolution_m {
            Some(res) => (x1 / res).round() * res,
            None => x1,
        }
    }

    /// The force on the motor mass from everything but dry friction \[N].
    #[inline(always)]
    fn motor_force(&self, x: &SVector<f64, STATES>, drive: &Drive) -> f64 {
        self.motor_force_at(self.m2, x, drive)
    }

    /// [`Self::motor_force`] with `m2`'s position at index `m2` of the state (a constant in a
    /// two-mass axis's loop).
    #[inline(always)]
    fn motor_force_at(&self, m2: usize, x: &SVector<f64, STATES>, drive: &Drive) -> f64 {
        let i = if self.ideal_current {
            drive.current_a
        } else {
            x[CURRENT]
        };
        self.kf * i - self.k * (x[X1] - x[m2]) - self.c * (x[V1] - x[m2 + 1]) - self.fv * x[V1]
            + drive.forces.motor_n
    }

    /// Advances the axis by one sample with the applied current `current_a` held constant.
    #[inline(always)]
    pub fn step(&self, state: &mut PlantState, current_a: f64) {
        self.step_forced(state, current_a, Forces::default());
    }

    /// Advances the axis by one sample with the applied current `current_a` and the disturbing
    /// `forces` held constant.
    // Inlined into the run's loop with the sample's step below: 1.6 % fewer instructions a run
    // than a call (callgrind), now that the law's step is compiled into the loop as well.
    #[inline(always)]
    pub fn step_forced(&self, state: &mut PlantState, current_a: f64, forces: Forces) {
        let drive = Drive { current_a, forces };
        if self.fc == 0.0 {
            state.stuck = false;
            let input = drive.input(0.0);
            match &self.body {
                Body::Two(m) => m.slip.apply_in_place(0, &mut state.x, input),
                Body::Three(m) => m.slip.apply_in_place(0, &mut state.x, input),
                Body::Five(m) => m.slip.apply_in_place(0, &mut state.x, input),
            }
        } else {
            let _ = self.advance_sample(state, &drive);
        }
        if self.ideal_current {
            state.x[CURRENT] = current_a;
        }
    }

    /// One sample of the hybrid axis: the exact solution of the mode it is in, bisected where the
    /// mode changes.
    ///
    /// The bisection first runs on the state as it is, in absolute positions, and its result is
    /// kept wherever it is consistent. It is not always: the axis is translation-invariant (its
    /// forces depend on `x1 − x2`, never on where it stands), but a load creeping by 1e-16 m per
    /// finest interval near 1 m moves by less than the rounding of its absolute position
    /// (1.1e-16 m), so the finer levels see it stand still where the coarser ones see it move and
    /// the halves of an interval contradict it ([`Bisection`]). Left to that, a motor that integral
    /// action holds at the dry-friction threshold stuck and broke away, or bisected down to the
    /// finest level without either, at nearly every one of the 2^16 finest intervals of a sample.
    /// Such a sample is run again on positions relative to the motor's position at its start,
    /// where the creep is resolved at every level: the motor creeps or sticks as the forces say.
    ///
    /// Returns the number of propagations it took.
    #[inline(always)]
    fn advance_sample(&self, state: &mut PlantState, drive: &Drive) -> usize {
        match &self.body {
            Body::Two(m) => self.advance_in(m, state, drive),
            _ => self.advance_chain(state, drive),
        }
    }

    /// [`Self::advance_sample`] of an axis with a chain, kept out of the two-mass axis's loop.
    #[inline(never)]
    fn advance_chain(&self, state: &mut PlantState, drive: &Drive) -> usize {
        match &self.body {
            Body::Three(m) => self.advance_in(m, state, drive),
            Body::Five(m) => self.advance_in(m, state, drive),
            Body::Two(m) => self.advance_in(m, state, drive),
        }
    }

    /// [`Self::advance_sample`] with the propagators `modes` of the axis's size: propagated in
    /// place, the axis's states kept aside for the sample that changes the mode.
    #[inline(always)]
    fn advance_in<const S: usize, const M: usize>(
        &self,
        modes: &Modes<S, M>,
        state: &mut PlantState,
        drive: &Drive,
    ) -> usize {
        let before: [f64; S] = std::array::from_fn(|i| state.x[i]);
        let (propagators, friction) = if state.stuck {
            (&modes.stick, 0.0)
        } else {
            (&modes.slip, -self.fc * state.direction)
        };
        propagators.apply_in_place(0, &mut state.x, drive.input(friction));
        // m2 is the end effector of a two-mass axis, at X2.
        let m2 = if S == 5 { X2 } else { self.m2 };
        if !self.event_at(m2, state, &state.x, drive) {
            return 1;
        }
        let next = state.x;
        state.x.as_mut_slice()[..S].copy_from_slice(&before);
        self.changing_mode(state, drive, next)
    }

    /// [`Self::advance_sample`] of a sample whose one propagation `next` changed the mode (few
    /// do: kept out of the run's loop).
    #[cold]
    #[inline(never)]
    fn changing_mode(&self, state: &mut PlantState, drive: &Drive, next: State) -> usize {
        let start = state.clone();
        let mut absolute = Bisection::strict();
        self.bisect_from(state, drive, 0, next, &mut absolute);
        if !absolute.contradicted {
            return 1 + absolute.propagations;
        }
        *state = start;
        let origin = state.x[X1];
        for &p in &self.positions {
            state.x[p] -= origin;
        }
        let mut relative = Bisection::lenient();
        self.bisect(state, drive, 0, &mut relative);
        for &p in &self.positions {
            state.x[p] += origin;
        }
        1 + absolute.propagations + relative.propagations
    }

    /// `state` propagated over `Te / 2^level` in its mode, `drive` held.
    // Inlined whole into the sample's step: a call here cost some 30 instructions a sample
    // (-4.9 % of a run's, callgrind), more than the step's inlining into the run's loop saves.
    #[inline(always)]
    fn propagate(&self, state: &PlantState, drive: &Drive, level: usize) -> State {
        match &self.body {
            Body::Two(m) => Self::propagate_in(m, state, drive, level, self.fc),
            Body::Three(m) => Self::propagate_in(m, state, drive, level, self.fc),
            Body::Five(m) => Self::propagate_in(m, state, drive, level, self.fc),
        }
    }

    /// [`Self::propagate`] with the propagators `modes` of the axis's size.
    #[inline(always)]
    fn propagate_in<const S: usize, const M: usize>(
        modes: &Modes<S, M>,
        state: &PlantState,
        drive: &Drive,
        level: usize,
        fc: f64,
    ) -> State {
        if state.stuck {
            modes.stick.apply(level, &state.x, drive.input(0.0))
        } else {
            let friction = -fc * state.direction;
            modes.slip.apply(level, &state.x, drive.input(friction))
        }
    }

    /// Whether a mode change happens within the interval that ends in `next`.
    #[inline]
    fn event(&self, state: &PlantState, next: &State, drive: &Drive) -> bool {
        self.event_at(self.m2, state, next, drive)
    }

    /// [`Self::event`] with `m2`'s position at index `m2`.
    #[inline(always)]
    fn event_at(&self, m2: usize, state: &PlantState, next: &State, drive: &Drive) -> bool {
        if state.stuck {
            self.motor_force_at(m2, next, drive).abs() > self.fc
        } else {
            next[V1] * state.direction <= 0.0
        }
    }

    /// Advances over the interval `Te / 2^level`, halving it where the mode changes.
    fn bisect(&self, state: &mut PlantState, drive: &Drive, level: usize, run: &mut Bisection) {
        if run.gave_up() {
            return;
        }
        run.propagations += 1;
        let next = self.propagate(state, drive, level);
        self.bisect_from(state, drive, level, next, run);
    }

    /// [`Self::bisect`] with the interval's propagation `next` already done.
    fn bisect_from(
        &self,
        state: &mut PlantState,
        drive: &Drive,
        level: usize,
        next: SVector<f64, STATES>,
        run: &mut Bisection,
    ) {
        if !self.event(state, &next, drive) {
            state.x = next;
        } else if level == MAX_LEVEL {
            state.x = next;
            self.resolve(state, drive);
            run.changes += 1;
        } else {
            let changes = run.changes;
            self.bisect(state, drive, level + 1, run);
            self.bisect(state, drive, level + 1, run);
            // The interval's end is its second half's end: unless a half changed the mode, they
            // must agree that it changes.
            run.contradicted |= run.changes == changes;
        }
    }

    /// Decides the mode at an event: the motor stops and sticks, reverses, or breaks away.
    fn resolve(&self, state: &mut PlantState, drive: &Drive) {
        state.x[V1] = 0.0;
        let force = self.motor_force(&state.x, drive);
        if force.abs() <= self.fc {
            state.stuck = true;
        } else {
            state.stuck = false;
            state.direction = force.signum();
        }
    }
}

/// What drives the axis over one sample: the applied current and the disturbing forces.
#[derive(Clone, Copy, Debug)]
struct Drive {
    current_a: f64,
    forces: Forces,
}

impl Drive {
    const fn current(current_a: f64) -> Self {
        Self {
            current_a,
            forces: Forces {
                motor_n: 0.0,
                load_n: 0.0,
            },
        }
    }

    /// The propagators' inputs with the dry friction `friction_n` \[N] on the motor, and the
    /// load force \[N].
    fn input(&self, friction_n: f64) -> (Input, f64) {
        (
            [self.current_a, friction_n + self.forces.motor_n],
            self.forces.load_n,
        )
    }
}

/// The bookkeeping of one sample's bisection, and what shows that rounding, not the exact
/// solution, decided it: an interval found to change the mode whose two halves both run without a
/// change. Its end is its second half's end, the same state in exact arithmetic.
#[derive(Debug)]
struct Bisection {
    /// Give up at the first contradiction (absolute positions), or go on (relative ones).
    strict: bool,
    /// Propagations done so far.
    propagations: usize,
    /// Mode changes so far in the sample.
    changes: u64,
    /// A contradiction was found.
    contradicted: bool,
}

impl Bisection {
    const fn strict() -> Self {
        Self {
            strict: true,
            propagations: 0,
            changes: 0,
            contradicted: false,
        }
    }

    const fn lenient() -> Self {
        Self {
            strict: false,
            ..Self::strict()
        }
    }

    const fn gave_up(&self) -> bool {
        self.strict && self.contradicted
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cost of a clean mode change: one propagation per half interval at each level.
    const ONE_CHANGE: usize = 2 * MAX_LEVEL + 1;

    /// A motor held at `held_at_m` just short of breaking away: the current leaves it half the
    /// pull of its load's swing of `amplitude_m` from the friction.
    fn at_the_threshold(
        plant_config: &PlantConfig,
        held_at_m: f64,
        amplitude_m: f64,
    ) -> (SVector<f64, STATES>, f64) {
        let k = plant_config.stiffness_n_per_m;
        let mode = (k / plant_config.load_mass_kg()).sqrt();
        let mut x = SVector::zeros();
        x[X1] = held_at_m;
        x[X2] = held_at_m;
        x[V2] = amplitude_m * mode;
        let current = (plant_config.dry_friction_n - 0.5 * k * amplitude_m)
            / plant_config.force_constant_n_per_a;
        (x, current)
    }

    #[test]
    fn a_motor_creeping_at_the_friction_threshold_costs_a_few_mode_changes_a_sample() {
        let config = PlantConfig::default();
        let plant = Plant::new(&config, 5e-4);
        for held_at in [0.0, 0.9] {
            for amplitude in [1e-12, 1e-11, 1e-10] {
                let (x, current) = at_the_threshold(&config, held_at, amplitude);
                let mut state = plant.state_from(x, current);
                let most = (0..2000)
                    .map(|_| plant.advance_sample(&mut state, &Drive::current(current)))
                    .max()
                    .unwrap_or(0);
                assert!(
                    most <= 4 * ONE_CHANGE,
                    "held at {held_at} m, load swinging by {amplitude} m: {most} propagations in a sample"
                );
            }
        }
    }
}
