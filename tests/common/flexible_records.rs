//! Simulated records of flexible axes with the defects real records have, for the tests of the
//! flexible fit (`tests/flexible_records.rs` proves them, `tests/flexible_fuzz.rs` feeds them to
//! the fit): white position noise, reversed sensors, a drive's delay and current-loop lag, an
//! open-loop white-noise measurement, stiff tool modes, a five-mass chain, a load sensor on a
//! middle mass, a clipped current, and degenerate records. Every record is owned
//! ([`OwnedRecord`]) and lends itself to the engine as its `Record`. What the engine's simulator
//! cannot do (a delay, an open loop) is simulated here by [`ChainAxis`], an exact zero-order hold
//! of an N-mass chain, proved against the engine where both can run. No fit and no assertion
//! about one: only records, each with its physics and units.

#[path = "flexible_chain.rs"]
mod flexible_chain;

pub(crate) use flexible_chain::{ChainAxis, Drive, Load, OwnedRecord, Spring};
use pfc_workbench::engine::identification::{
    DriveSetup, Excitation, ExcitationKind, Experiment, simulate_experiment,
};
use pfc_workbench::engine::model::plant::PlantConfig;
use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, Normal};

/// 2 kHz \[s].
pub(crate) const TE_2_KHZ: f64 = 5e-4;
/// 4 kHz \[s].
pub(crate) const TE_4_KHZ: f64 = 2.5e-4;

/// The default axis of the scenario (30 kg motor, 20 kg load on 1.27e5 N/m, ζ 0.03, fv 50 N·s/m,
/// kf 20 N/A, 30 A) with a 1 µm encoder and no dry friction, as a chain.
pub(crate) fn two_mass_axis() -> ChainAxis {
    ChainAxis {
        encoder_resolution_m: Some(1e-6),
        ..ChainAxis::of(&PlantConfig::default())
    }
}

/// The default axis with `mass_kg` behind its load on a spring that holds it at `mode_hz` with
/// the load held (ζ 0.02): a three-mass chain, the load sensor on the last mass.
pub(crate) fn three_mass_axis(mass_kg: f64, mode_hz: f64) -> ChainAxis {
    let mut axis = two_mass_axis();
    axis.masses_kg.push(mass_kg);
    axis.springs.push(Spring::holding(mass_kg, mode_hz, 0.02));
    axis.load_mass = 2;
    axis
}

/// A five-mass chain (four modes): the default motor and load, then 10 kg at 12 Hz, 8 kg at
/// 25 Hz and 5 kg at 45 Hz, each held by the mass before it (ζ 0.02); its free modes from about
/// 7 Hz to 60 Hz, inside a chirp's band from a fifth of the lowest to 2.5× the highest.
pub(crate) fn five_mass_axis() -> ChainAxis {
    let mut axis = two_mass_axis();
    for (mass_kg, mode_hz) in [(10.0, 12.0), (8.0, 25.0), (5.0, 45.0)] {
        axis.masses_kg.push(mass_kg);
        axis.springs.push(Spring::holding(mass_kg, mode_hz, 0.02));
    }
    axis.load_mass = 4;
    axis
}

/// The chirp an engineer runs on `axis`: logarithmic, from a fifth of its lowest free mode to
/// 2.5× its highest (at most 0.4× the sampling frequency), 10 s (or ten periods of the lowest
/// frequency), at `amplitude_a`, under a PD loop at a tenth of the lowest frequency.
pub(crate) fn chirp_drive(axis: &ChainAxis, sample_time_s: f64, amplitude_a: f64) -> Drive {
    Drive::of(&chirp_experiment(axis, sample_time_s, amplitude_a))
}

/// [`chirp_drive`] as the engine's experiment, 0.05 A RMS of current noise.
pub(crate) fn chirp_experiment(
    axis: &ChainAxis,
    sample_time_s: f64,
    amplitude_a: f64,
) -> Experiment {
    let modes = axis.modes(false, sample_time_s);
    let lowest_hz = modes.first().map_or(10.0, |m| m.0);
    let highest_hz = modes.last().map_or(10.0, |m| m.0);
    let f_min_hz = 0.2 * lowest_hz;
    let excitation = Excitation {
        kind: ExcitationKind::Chirp,
        f_min_hz,
        f_max_hz: (2.5 * highest_hz).min(0.4 / sample_time_s),
        duration_s: 10.0_f64.max(10.0 / f_min_hz),
        amplitude_a,
        sample_time_s,
        speed_offset_m_per_s: 0.0,
        seed: 1,
    };
    Experiment {
        excitation,
        loop_bandwidth_hz: 0.1 * f_min_hz,
        current_noise_a_rms: 0.05,
    }
}

/// The default chirp on `axis` run by the engine's own simulator on the axis's plant with 1 N of
/// dry friction (the motor sticks and slips at each reversal), the drive's current loop, and
/// without the delay, which the engine does not simulate.
pub(crate) fn engine_chirp_record(axis: &ChainAxis, sample_time_s: f64) -> OwnedRecord {
    let plant = PlantConfig {
        dry_friction_n: 1.0,
        ..axis.plant()
    };
    let experiment = chirp_experiment(axis, sample_time_s, 6.0);
    let record = simulate_experiment(&plant, &experiment).expect("the engine's experiment");
    OwnedRecord::of_experiment(record, sample_time_s)
}

/// The default chirp (0.2 × the 30 A limit, 6 A) on `axis`, 0.05 A RMS of current noise.
pub(crate) fn chirp_record(axis: &ChainAxis, sample_time_s: f64) -> OwnedRecord {
    axis.simulate(&chirp_drive(axis, sample_time_s, 6.0), sample_time_s)
}

/// The default chirp on `axis` sent through the position loop's set-point instead of added to
/// its command, under a loop of `loop_bandwidth_hz`: a closed-loop record whose excitation column
/// is the position set-point \[m], the reference of an indirect estimate.
pub(crate) fn set_point_record(
    axis: &ChainAxis,
    sample_time_s: f64,
    loop_bandwidth_hz: f64,
) -> OwnedRecord {
    let drive = Drive {
        loop_bandwidth_hz,
        through_set_point: true,
        ..chirp_drive(axis, sample_time_s, 6.0)
    };
    axis.simulate(&drive, sample_time_s)
}

/// A drive's "open-loop" frequency-response measurement: 10 s of white noise of `rms_a` on the
/// current command, and only the current recorded (no excitation column). Truly open, the axis
/// would drift without bound (a white force on the free axis: viscous friction bounds its speed,
/// but its position is a random walk); it is kept bounded as a real drive keeps it, by a weak
/// position loop of 0.05 Hz, a twentieth of the lowest frequency the fit uses from a 10 s record
/// (1 Hz), which barely acts in the band.
pub(crate) fn open_loop_record(
    axis: &ChainAxis,
    sample_time_s: f64,
    rms_a: f64,
    seed: u64,
) -> OwnedRecord {
    let samples = (10.0 / sample_time_s).round() as usize;
    let white = Normal::new(0.0, rms_a).expect("a noise RMS ≥ 0");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let drive = Drive {
        excitation_a: (0..samples).map(|_| white.sample(&mut rng)).collect(),
        loop_bandwidth_hz: 0.05,
        speed_offset_m_per_s: 0.0,
        current_noise_a_rms: 0.0,
        seed,
        records_excitation: false,
        through_set_point: false,
    };
    axis.simulate(&drive, sample_time_s)
}

/// The chirp on `axis` at `share` of its current limit: from about 0.9 the loop's command on top
/// of the excitation reaches the limit and the drive clips it.
pub(crate) fn clipped_record(axis: &ChainAxis, sample_time_s: f64, share: f64) -> OwnedRecord {
    let drive = chirp_drive(axis, sample_time_s, share * axis.current_limit_a);
    axis.simulate(&drive, sample_time_s)
}

/// White position noise: of an absolute RMS \[m], or of a share of each signal's own RMS (about
/// its mean) [-].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum PositionNoise {
    /// RMS \[m], ≥ 0.
    Absolute(f64),
    /// Share of the signal's RMS [-], ≥ 0.
    Share(f64),
}

/// The RMS of `x` about its mean.
pub(crate) fn rms_about_mean(x: &[f64]) -> f64 {
    let n = x.len().max(1) as f64;
    let mean = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt()
}

/// `record` with white Gaussian `noise` added to its motor and load positions (each its own,
/// from a ChaCha8 generator seeded with `seed`): an encoder's and a load sensor's electrical
/// noise and vibration.
pub(crate) fn with_position_noise(
    mut record: OwnedRecord,
    noise: PositionNoise,
    seed: u64,
) -> OwnedRecord {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for column in [&mut record.motor_pos_m, &mut record.load_pos_m] {
        let rms = match noise {
            PositionNoise::Absolute(rms_m) => rms_m,
            PositionNoise::Share(share) => share * rms_about_mean(column),
        };
        let normal = Normal::new(0.0, rms).expect("a noise RMS ≥ 0");
        for x in column.iter_mut() {
            *x += normal.sample(&mut rng);
        }
    }
    record
}

/// `record` read by a motor encoder counting the other way: its position negated.
pub(crate) fn reversed_motor(mut record: OwnedRecord) -> OwnedRecord {
    record.motor_pos_m.iter_mut().for_each(|x| *x = -*x);
    record
}

/// `record` read by a load sensor (position and accelerometer) mounted the other way round.
pub(crate) fn reversed_load(mut record: OwnedRecord) -> OwnedRecord {
    for column in [&mut record.load_pos_m, &mut record.load_acc_m_per_s2] {
        column.iter_mut().for_each(|x| *x = -*x);
    }
    record
}

/// `record` with its positions (and the load's acceleration) multiplied by `scale`: a unit
/// mistaken by a factor (`1e12`: finite but absurd, pm read as m squared).
pub(crate) fn scaled(mut record: OwnedRecord, scale: f64) -> OwnedRecord {
    for column in [
        &mut record.motor_pos_m,
        &mut record.load_pos_m,
        &mut record.load_acc_m_per_s2,
    ] {
        column.iter_mut().for_each(|x| *x *= scale);
    }
    record
}

/// A record of `samples` at `sample_time_s` from its columns: the current and every position.
fn columns(sample_time_s: f64, current_a: Vec<f64>, position_m: Vec<f64>) -> OwnedRecord {
    let n = current_a.len();
    OwnedRecord {
        t_s: (0..n).map(|k| k as f64 * sample_time_s).collect(),
        excitation_a: Some(current_a.clone()),
        current_a,
        load_pos_m: position_m.clone(),
        load_acc_m_per_s2: vec![0.0; n],
        motor_pos_m: position_m,
        sample_time_s,
        saturated_samples: 0,
    }
}

/// The default chirp's excitation over `samples` at 2 kHz \[A]: a current that excites.
fn default_chirp(samples: usize) -> Vec<f64> {
    let mut chirp = chirp_drive(&two_mass_axis(), TE_2_KHZ, 6.0).excitation_a;
    chirp.resize(samples, 0.0);
    chirp
}

/// The degenerate records a scope can export, each 10 s at 2 kHz unless said otherwise.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Degenerate {
    /// Every column 0 (the drive was off).
    Zeros,
    /// A current that excites, a position that never changes (the encoder unplugged).
    ConstantPosition,
    /// A current that excites, a position that steps by 1 mm at one sample and stays (a counter
    /// that jumped).
    SingleStep,
    /// Three samples of the default chirp record.
    ThreeSamples,
    /// Every column independent white noise (1 A, 1 mm RMS): nothing to do with each other.
    PureNoise,
}

impl Degenerate {
    /// Every degenerate record.
    pub(crate) const ALL: [Self; 5] = [
        Self::Zeros,
        Self::ConstantPosition,
        Self::SingleStep,
        Self::ThreeSamples,
        Self::PureNoise,
    ];

    /// The record.
    pub(crate) fn record(self) -> OwnedRecord {
        let samples = 20_000;
        match self {
            Self::Zeros => columns(TE_2_KHZ, vec![0.0; samples], vec![0.0; samples]),
            Self::ConstantPosition => columns(TE_2_KHZ, default_chirp(samples), vec![0.1; samples]),
            Self::SingleStep => {
                let step = (0..samples)
                    .map(|k| if k < samples / 2 { 0.0 } else { 1e-3 })
                    .collect();
                columns(TE_2_KHZ, default_chirp(samples), step)
            }
            Self::ThreeSamples => {
                let mut record = chirp_record(&two_mass_axis(), TE_2_KHZ);
                for column in [
                    &mut record.t_s,
                    &mut record.current_a,
                    &mut record.motor_pos_m,
                    &mut record.load_pos_m,
                    &mut record.load_acc_m_per_s2,
                ] {
                    column.truncate(3);
                }
                if let Some(e) = &mut record.excitation_a {
                    e.truncate(3);
                }
                record
            }
            Self::PureNoise => {
                let mut rng = ChaCha8Rng::seed_from_u64(7);
                let normal = Normal::new(0.0, 1.0).expect("unit noise");
                let mut white = |scale: f64| -> Vec<f64> {
                    (0..samples)
                        .map(|_| scale * normal.sample(&mut rng))
                        .collect()
                };
                let mut record = columns(TE_2_KHZ, white(1.0), white(1e-3));
                record.excitation_a = Some(white(1.0));
                record.load_pos_m = white(1e-3);
                record.load_acc_m_per_s2 = white(1.0);
                record
            }
        }
    }
}

/// The physical axes of the zoo, each a [`ChainAxis`] with a 1 µm encoder.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Axis {
    /// The default two-mass axis ([`two_mass_axis`]): resonance 16.4 Hz, load mode 12.7 Hz.
    TwoMass,
    /// 3 kg behind the load on an 8 Hz spring: a mode below the main one.
    ThreeMass,
    /// The stiff tool: 4 kg at 66 Hz behind the load, which hardly moves the motor.
    ToolAt66Hz,
    /// The other tool: 5 kg at 45 Hz behind the load.
    ToolAt45Hz,
    /// [`five_mass_axis`]: four modes.
    FiveMass,
    /// The three-mass axis with its load sensor on `m2`, the mass in the middle.
    SensorOnM2,
}

impl Axis {
    /// Every axis.
    pub(crate) const ALL: [Self; 6] = [
        Self::TwoMass,
        Self::ThreeMass,
        Self::ToolAt66Hz,
        Self::ToolAt45Hz,
        Self::FiveMass,
        Self::SensorOnM2,
    ];

    /// The chain.
    pub(crate) fn chain(self) -> ChainAxis {
        match self {
            Self::TwoMass => two_mass_axis(),
            Self::ThreeMass => three_mass_axis(3.0, 8.0),
            Self::ToolAt66Hz => three_mass_axis(4.0, 66.0),
            Self::ToolAt45Hz => three_mass_axis(5.0, 45.0),
            Self::FiveMass => five_mass_axis(),
            Self::SensorOnM2 => ChainAxis {
                load_mass: 1,
                ..three_mass_axis(3.0, 8.0)
            },
        }
    }
}

/// How the record was measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Measurement {
    /// [`chirp_record`]: a closed-loop chirp with its excitation column.
    Chirp,
    /// [`open_loop_record`]: 2 A RMS of white noise, the current column only.
    OpenLoop,
    /// [`clipped_record`] at the full current limit: the drive clips.
    Clipped,
    /// [`engine_chirp_record`]: the chirp on the engine's simulator, with dry friction.
    EngineChirp,
    /// [`set_point_record`] under a position loop at half the axis's lowest anti-resonance.
    SetPoint,
}

/// Which sensor counts the other way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Sign {
    /// Both as the axis moves.
    Right,
    /// [`reversed_motor`].
    MotorReversed,
    /// [`reversed_load`].
    LoadReversed,
}

/// One record of the zoo: an axis, measured one way, with a drive's delay and lag, position
/// noise, a reversed sensor, a unit's scale, and the load column the fit is given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Case {
    /// The axis.
    pub(crate) axis: Axis,
    /// How it was measured.
    pub(crate) measurement: Measurement,
    /// Sample time \[s]: [`TE_2_KHZ`] or [`TE_4_KHZ`].
    pub(crate) sample_time_s: f64,
    /// The drive's delay \[samples] (3 at 4 kHz: 0.75 ms); none on the engine's simulator.
    pub(crate) delay_samples: usize,
    /// The drive's current loop as a first-order lag \[Hz], not told to the fit (`None`: ideal).
    pub(crate) current_loop_hz: Option<f64>,
    /// White noise on the positions.
    pub(crate) noise: Option<PositionNoise>,
    /// A reversed sensor.
    pub(crate) sign: Sign,
    /// The positions' scale (1, or 1e12 for a unit mistaken).
    pub(crate) scale: f64,
    /// The load column given to the fit.
    pub(crate) load: Load,
}

impl Case {
    /// The clean closed-loop chirp at 2 kHz on `axis`, motor only.
    pub(crate) fn clean(axis: Axis) -> Self {
        Self {
            axis,
            measurement: Measurement::Chirp,
            sample_time_s: TE_2_KHZ,
            delay_samples: 0,
            current_loop_hz: None,
            noise: None,
            sign: Sign::Right,
            scale: 1.0,
            load: Load::None,
        }
    }

    /// The record (noise seeded by 11) and the drive's set-up the fit is told: the force
    /// constant and limit, no current loop (a lag is the drive's, unknown), no friction.
    pub(crate) fn build(&self) -> (OwnedRecord, DriveSetup) {
        let axis = ChainAxis {
            delay_samples: self.delay_samples,
            current_loop_bandwidth_hz: self.current_loop_hz,
            ..self.axis.chain()
        };
        let te = self.sample_time_s;
        let mut record = match self.measurement {
            Measurement::Chirp => chirp_record(&axis, te),
            Measurement::OpenLoop => open_loop_record(&axis, te, 2.0, 5),
            Measurement::Clipped => clipped_record(&axis, te, 1.0),
            Measurement::EngineChirp => engine_chirp_record(&axis, te),
            Measurement::SetPoint => {
                let lowest_hz = axis.modes(true, te).first().map_or(10.0, |m| m.0);
                set_point_record(&axis, te, 0.5 * lowest_hz)
            }
        };
        if let Some(noise) = self.noise {
            record = with_position_noise(record, noise, 11);
        }
        record = match self.sign {
            Sign::Right => record,
            Sign::MotorReversed => reversed_motor(record),
            Sign::LoadReversed => reversed_load(record),
        };
        if self.scale != 1.0 {
            record = scaled(record, self.scale);
        }
        let setup = DriveSetup {
            current_loop_bandwidth_hz: None,
            ..axis.setup()
        };
        (record, setup)
    }

    /// What the case is, in a few words.
    pub(crate) fn name(&self) -> String {
        let mut name = format!(
            "{:?} {:?} {} kHz",
            self.axis,
            self.measurement,
            1e-3 / self.sample_time_s
        );
        if self.delay_samples > 0 && self.measurement != Measurement::EngineChirp {
            name += &format!(", delay {} samples", self.delay_samples);
        }
        if let Some(hz) = self.current_loop_hz {
            name += &format!(", current loop {hz} Hz");
        }
        match self.noise {
            Some(PositionNoise::Absolute(m)) => name += &format!(", noise {} µm", m * 1e6),
            Some(PositionNoise::Share(s)) => name += &format!(", noise {} %", s * 100.0),
            None => {}
        }
        if self.sign != Sign::Right {
            name += &format!(", {:?}", self.sign);
        }
        if self.scale != 1.0 {
            name += &format!(", positions ×{:e}", self.scale);
        }
        if self.load != Load::None {
            name += &format!(", load {:?}", self.load);
        }
        name
    }
}

/// A record the zoo offers the fit: a [`Case`] or a [`Degenerate`] record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Subject {
    /// An axis's record.
    Case(Case),
    /// A degenerate record, the default axis's drive.
    Degenerate(Degenerate),
}

impl Subject {
    /// The record and the set-up the fit is told.
    pub(crate) fn build(&self) -> (OwnedRecord, DriveSetup) {
        match self {
            Self::Case(case) => case.build(),
            Self::Degenerate(d) => (d.record(), two_mass_axis().setup()),
        }
    }

    /// Its name.
    pub(crate) fn name(&self) -> String {
        match self {
            Self::Case(case) => case.name(),
            Self::Degenerate(d) => format!("degenerate {d:?}"),
        }
    }

    /// The load column of the record given to the fit.
    pub(crate) fn load(&self) -> Load {
        match self {
            Self::Case(case) => case.load,
            Self::Degenerate(_) => Load::Position,
        }
    }

    /// The zoo's named records: one of each builder, what the acceptance lists.
    pub(crate) fn zoo() -> Vec<Self> {
        let two = Case::clean(Axis::TwoMass);
        let four = Case {
            sample_time_s: TE_4_KHZ,
            ..two
        };
        let mut cases = vec![
            two,
            Case {
                noise: Some(PositionNoise::Absolute(2e-6)),
                ..two
            },
            Case {
                noise: Some(PositionNoise::Absolute(20e-6)),
                ..two
            },
            Case {
                noise: Some(PositionNoise::Share(0.01)),
                ..two
            },
            Case {
                sign: Sign::MotorReversed,
                ..two
            },
            Case {
                sign: Sign::LoadReversed,
                load: Load::Position,
                ..two
            },
            Case {
                delay_samples: 3,
                ..four
            },
            Case {
                current_loop_hz: Some(212.0),
                ..four
            },
            Case {
                delay_samples: 2,
                current_loop_hz: Some(640.0),
                ..four
            },
            Case {
                measurement: Measurement::OpenLoop,
                ..four
            },
            Case {
                measurement: Measurement::Clipped,
                ..two
            },
            Case { scale: 1e12, ..two },
            Case {
                measurement: Measurement::SetPoint,
                ..two
            },
        ];
        let engine = Case {
            measurement: Measurement::EngineChirp,
            ..two
        };
        cases.extend([
            engine,
            Case {
                noise: Some(PositionNoise::Absolute(2e-6)),
                load: Load::Position,
                ..engine
            },
            Case {
                noise: Some(PositionNoise::Share(0.01)),
                ..engine
            },
            Case {
                sign: Sign::MotorReversed,
                ..engine
            },
        ]);
        for axis in [
            Axis::ThreeMass,
            Axis::ToolAt66Hz,
            Axis::ToolAt45Hz,
            Axis::FiveMass,
        ] {
            cases.push(Case::clean(axis));
        }
        cases.push(Case {
            load: Load::Acceleration,
            ..Case::clean(Axis::ToolAt66Hz)
        });
        cases.push(Case {
            load: Load::Position,
            ..Case::clean(Axis::SensorOnM2)
        });
        cases
            .into_iter()
            .map(Self::Case)
            .chain(Degenerate::ALL.into_iter().map(Self::Degenerate))
            .collect()
    }
}
