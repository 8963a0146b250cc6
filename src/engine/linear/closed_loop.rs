//! The loop closed around the flexible plant, and the linear run of a planned move through it.

use nalgebra::{Complex, DMatrix, DVector};

use super::controller::LinearController;
use super::system::{DiscreteSystem, NamedSignal, StateSpaceExport};
use crate::engine::control::law::ReferenceSignal;
use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::model::plant::{CURRENT, Plant, PlantConfig, X1};
use crate::engine::model::trajectory::SampledReference;
use crate::engine::scenario::CheckedScenario;
use crate::engine::scenario::simulate::MAX_TRACED_SAMPLES;

/// The flexible axis without dry friction, discretised by zero-order hold: input the commanded
/// current \[A], output the motor position `x1` \[m]; states `[x1, v1, x2, v2]` (`x2` the end
/// effector), the actual current `i` as a fifth when the current loop has a bandwidth, then the
/// other masses' positions and speeds. The same equations as
/// [`crate::engine::model::plant::Plant`] in its slipping mode.
#[must_use]
pub fn plant_model(config: &PlantConfig, sample_time_s: f64) -> DiscreteSystem {
    let (f, g) = slipping(config, sample_time_s);
    let n = f.nrows();
    let mut out = DMatrix::zeros(1, n);
    out[(0, X1)] = 1.0;
    DiscreteSystem {
        a: f,
        b: g.columns(0, 1).into_owned(),
        c: out,
        d: DMatrix::zeros(1, 1),
        sample_time_s,
    }
}

/// The slipping axis's one-sample propagator over the states the analysis keeps
/// ([`Plant::analysed_states`]): `F`, and `G`'s columns for the current, the motor force and the
/// end effector's force. Without a current loop the current state is decoupled (its row and
/// column of the continuous matrix are zero), so leaving it out is exact.
pub(super) fn slipping(config: &PlantConfig, sample_time_s: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let plant = Plant::new(config, sample_time_s);
    let (f, g) = plant.slip_propagator();
    let kept = plant.analysed_states();
    (
        f.select_rows(&kept).select_columns(&kept),
        g.select_rows(&kept),
    )
}

/// [`plant_model`] as another tool rebuilds it: input the current \[A], output the motor
/// position \[m], states named with their units.
#[must_use]
pub fn plant_export(config: &PlantConfig, sample_time_s: f64) -> StateSpaceExport {
    let plant = plant_model(config, sample_time_s);
    let names = config.state_names();
    let kept = Plant::new(config, sample_time_s).analysed_states();
    plant.export(
        vec![NamedSignal::new("current command u", "A")],
        vec![NamedSignal::new("motor position x1", "m")],
        kept.iter().map(|&i| names[i].clone()).collect(),
    )
}

/// The state of [`plant_model`] at rest with every mass at `position_m`.
#[must_use]
pub fn plant_rest_state(config: &PlantConfig, position_m: f64) -> DVector<f64> {
    let plant = Plant::new(config, 1e-3);
    let mut rest = plant.rest_state(position_m).x;
    rest[CURRENT] = 0.0;
    DVector::from_iterator(
        plant.analysed_states().len(),
        plant.analysed_states().iter().map(|&i| rest[i]),
    )
}

/// The loop closed around a plant: input the reference signals `w`, outputs the motor position
/// \[m] (0) and the current \[A] (1); states the plant's, then the controller's.
#[derive(Clone, Debug, PartialEq)]
pub struct ClosedLoop {
    /// The closed-loop realisation.
    pub system: DiscreteSystem,
    /// The reference signals, as the controller's.
    pub references: Vec<ReferenceSignal>,
    /// Number of plant states (the first ones).
    pub plant_order: usize,
}

/// What a linear closed loop does with a planned move, one entry per sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LinearRun {
    /// Time \[s].
    pub t_s: Vec<f64>,
    /// Motor position `x1` \[m].
    pub motor_pos_m: Vec<f64>,
    /// Current from this sample to the next \[A].
    pub current_a: Vec<f64>,
}

impl ClosedLoop {
    /// Closes `controller` around `plant` (one input, the motor position as first output, no
    /// feed-through).
    #[must_use]
    pub fn new(plant: &DiscreteSystem, controller: &LinearController) -> Self {
        let (np, nc) = (plant.order(), controller.system.order());
        let nw = controller.reference_count();
        let ctrl = &controller.system;
        let (fp, gp) = (&plant.a, plant.b.column(0));
        let cp = plant.c.row(0);
        let dy = ctrl.d[(0, 0)];
        let by = ctrl.b.column(0);
        let bw = ctrl.b.columns(1, nw);
        let dw = ctrl.d.columns(1, nw);
        let mut a = DMatrix::zeros(np + nc, np + nc);
        a.view_mut((0, 0), (np, np)).copy_from(&(fp + gp * cp * dy));
        a.view_mut((0, np), (np, nc)).copy_from(&(gp * &ctrl.c));
        a.view_mut((np, 0), (nc, np)).copy_from(&(by * cp));
        a.view_mut((np, np), (nc, nc)).copy_from(&ctrl.a);
        let mut b = DMatrix::zeros(np + nc, nw);
        b.view_mut((0, 0), (np, nw)).copy_from(&(gp * dw));
        b.view_mut((np, 0), (nc, nw)).copy_from(&bw);
        let mut c = DMatrix::zeros(2, np + nc);
        c.view_mut((0, 0), (1, np)).copy_from(&cp);
        c.view_mut((1, 0), (1, np)).copy_from(&(cp * dy));
        c.view_mut((1, np), (1, nc)).copy_from(&ctrl.c);
        let mut d = DMatrix::zeros(2, nw);
        d.view_mut((1, 0), (1, nw)).copy_from(&dw);
        Self {
            system: DiscreteSystem {
                a,
                b,
                c,
                d,
                sample_time_s: plant.sample_time_s,
            },
            references: controller.references.clone(),
            plant_order: np,
        }
    }

    /// The closed-loop poles.
    ///
    /// # Errors
    /// As [`DiscreteSystem::poles`].
    pub fn poles(&self) -> Result<Vec<Complex<f64>>, ScenarioError> {
        self.system.poles()
    }

    /// Runs `samples` samples from `initial_state` with the reference signals read from
    /// `reference`.
    #[must_use]
    fn run(
        &self,
        initial_state: &DVector<f64>,
        reference: &SampledReference,
        samples: usize,
    ) -> LinearRun {
        let s = &self.system;
        let mut x = initial_state.clone();
        let mut run = LinearRun {
            t_s: Vec::with_capacity(samples),
            motor_pos_m: Vec::with_capacity(samples),
            current_a: Vec::with_capacity(samples),
        };
        for n in 0..samples {
            let w = DVector::from_iterator(
                self.references.len(),
                self.references.iter().map(|r| r.sample(reference, n)),
            );
            let y = &s.c * &x + &s.d * &w;
            run.t_s.push(n as f64 * s.sample_time_s);
            run.motor_pos_m.push(y[0]);
            run.current_a.push(y[1]);
            x = &s.a * &x + &s.b * &w;
        }
        run
    }
}

/// Runs `strategy` on the scenario as a linear closed loop (flexible plant, limits inactive),
/// over the same samples as [`crate::engine::scenario::simulate_strategy`].
///
/// # Errors
/// A PFC tuning that cannot be designed, naming its field; a run too long to keep.
pub fn simulate_linear(
    scenario: &CheckedScenario,
    strategy: Strategy,
) -> Result<LinearRun, ScenarioError> {
    let s = scenario.get();
    let te = s.simulation.sample_time_s;
    let controller = LinearController::new(scenario, strategy)?;
    let plant = plant_model(&s.plant, te);
    let closed = ClosedLoop::new(&plant, &controller);
    let trajectory = scenario.trajectory();
    let samples = scenario.run_length(&trajectory, MAX_TRACED_SAMPLES)?;
    let horizon = controller
        .references
        .iter()
        .map(|r| match r {
            ReferenceSignal::Position { ahead_samples } => *ahead_samples,
            _ => 0,
        })
        .max()
        .unwrap_or(0);
    let reference = trajectory.sampled(te, samples + horizon + 1);
    let mut initial = plant_rest_state(&s.plant, trajectory.start_m());
    initial = DVector::from_iterator(
        initial.len() + controller.initial_state.len(),
        initial
            .iter()
            .chain(controller.initial_state.iter())
            .copied(),
    );
    Ok(closed.run(&initial, &reference, samples))
}
