//! What disturbs the axis during a run besides its own move: a force step or pulse on the load
//! or on the motor (a gripper closing, a part dropping, a cable pulling), the scenario's dry
//! friction taken as the disturbance, and white noise on the encoder.
//!
//! A force acts on the plant as the current does: held over each sample, at its mean over the
//! sample's interval `[n·Te, (n+1)·Te)` (so that a pulse's impulse is exact whatever its
//! alignment with the samples). The disturbance's effect is scored against the same run without
//! it ([`crate::engine::run`] runs both in lockstep): the deviation of the disturbed motor and
//! load from the undisturbed ones isolates the disturbance from the move's own tracking error.
//! For [`DisturbanceKind::DryFriction`] the undisturbed run is the same axis without dry friction:
//! the deviation is what the friction, which no strategy models, costs.

use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, Normal};
use serde::{Deserialize, Serialize};

/// The kind of disturbance a scenario carries.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum DisturbanceKind {
    /// No force disturbance (encoder noise may still be on).
    #[default]
    Off,
    /// A constant force from its start to the end of the run.
    ForceStep,
    /// A constant force over `pulse_duration_s` from its start.
    ForcePulse,
    /// The scenario's own dry friction, scored against the same run without it.
    DryFriction,
}

impl DisturbanceKind {
    /// Every kind, in the order menus list them.
    pub const ALL: [Self; 4] = [
        Self::Off,
        Self::ForceStep,
        Self::ForcePulse,
        Self::DryFriction,
    ];

    /// A short human name.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::Off => "none",
            Self::ForceStep => "force step",
            Self::ForcePulse => "force pulse",
            Self::DryFriction => "dry friction",
        }
    }
}

/// Where a disturbing force acts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ForcePoint {
    /// On the load mass `m2` (the end effector: a gripper, a part, a cable).
    #[default]
    Load,
    /// On the motor-side mass `m1`.
    Motor,
}

impl ForcePoint {
    /// Both points.
    pub const ALL: [Self; 2] = [Self::Load, Self::Motor];

    /// A short human name.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::Load => "load",
            Self::Motor => "motor",
        }
    }
}

/// The disturbances of a scenario (SI units). The allowed ranges are the scenario schema's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DisturbanceConfig {
    /// The kind of disturbance. Default [`DisturbanceKind::Off`].
    pub kind: DisturbanceKind,
    /// Where a force step or pulse acts. Default [`ForcePoint::Load`].
    pub acts_on: ForcePoint,
    /// The force of a step or pulse, positive along the axis \[N]. Default 50 (its static stretch
    /// of the default spring, 0.39 mm, inside the default band), range −1e5 to 1e5.
    pub force_n: f64,
    /// When the step or pulse starts, from the planned move's end \[s] (negative: during the
    /// move; it starts at the run's start at the earliest). Default 0.2, range −100 to 100.
    pub delay_after_move_s: f64,
    /// How long a pulse lasts \[s]. Default 0.02, range 1e-6 to 100.
    pub pulse_duration_s: f64,
    /// Standard deviation of white Gaussian noise added to the measured motor position, before
    /// the encoder's rounding \[m]; `None` is no noise. Default `None`, range 1e-12 to 1e-2.
    pub encoder_noise_m: Option<f64>,
    /// Seed of the noise [-]. Default 1, range 0 to 255.
    pub noise_seed: u8,
}

impl Default for DisturbanceConfig {
    fn default() -> Self {
        Self {
            kind: DisturbanceKind::Off,
            acts_on: ForcePoint::Load,
            force_n: 50.0,
            delay_after_move_s: 0.2,
            pulse_duration_s: 0.02,
            encoder_noise_m: None,
            noise_seed: 1,
        }
    }
}

impl DisturbanceConfig {
    /// Whether anything disturbs the run (a force, the friction case or noise).
    #[must_use]
    pub fn is_active(&self) -> bool {
        self.kind != DisturbanceKind::Off || self.encoder_noise_m.is_some()
    }
}

/// Forces on the two masses over one sample \[N], positive along the axis.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Forces {
    /// On the motor-side mass `m1` \[N].
    pub motor_n: f64,
    /// On the load `m2` \[N].
    pub load_n: f64,
}

/// A scenario's disturbances placed on a run's time axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Disturbance {
    kind: DisturbanceKind,
    acts_on: ForcePoint,
    force_n: f64,
    /// The force's interval \[s] (the end infinite for a step).
    start_s: f64,
    end_s: f64,
    noise: Option<(f64, u8)>,
    te_s: f64,
}

impl Disturbance {
    /// `config` on the time axis of a run sampled every `te_s` whose move ends at `move_end_s`;
    /// `None` when nothing disturbs it.
    #[must_use]
    pub fn new(config: &DisturbanceConfig, move_end_s: f64, te_s: f64) -> Option<Self> {
        if !config.is_active() {
            return None;
        }
        let start_s = (move_end_s + config.delay_after_move_s).max(0.0);
        let end_s = match config.kind {
            DisturbanceKind::ForcePulse => start_s + config.pulse_duration_s,
            DisturbanceKind::ForceStep => f64::INFINITY,
            DisturbanceKind::Off | DisturbanceKind::DryFriction => start_s,
        };
        Some(Self {
            kind: config.kind,
            acts_on: config.acts_on,
            force_n: config.force_n,
            start_s,
            end_s,
            noise: config.encoder_noise_m.map(|sd| (sd, config.noise_seed)),
            te_s,
        })
    }

    /// From when its effect is scored \[s]: the force's start; the run's start for the friction
    /// case and for noise alone.
    #[must_use]
    pub fn scored_from_s(&self) -> f64 {
        match self.kind {
            DisturbanceKind::ForceStep | DisturbanceKind::ForcePulse => self.start_s,
            DisturbanceKind::Off | DisturbanceKind::DryFriction => 0.0,
        }
    }

    /// When the disturbance last changes \[s]: a step's start, a pulse's end, 0 otherwise. The
    /// run lasts at least the settling window beyond it.
    #[must_use]
    pub fn last_change_s(&self) -> f64 {
        match self.kind {
            DisturbanceKind::ForceStep => self.start_s,
            DisturbanceKind::ForcePulse => self.end_s,
            DisturbanceKind::Off | DisturbanceKind::DryFriction => 0.0,
        }
    }

    /// Whether the undisturbed run is the axis without its dry friction.
    #[must_use]
    pub fn without_friction_as_reference(&self) -> bool {
        self.kind == DisturbanceKind::DryFriction
    }

    /// The forces held over sample `n`: each force's mean over `[n·Te, (n+1)·Te)`.
    #[must_use]
    pub fn forces_at(&self, n: usize) -> Forces {
        if !matches!(
            self.kind,
            DisturbanceKind::ForceStep | DisturbanceKind::ForcePulse
        ) {
            return Forces::default();
        }
        let t0 = n as f64 * self.te_s;
        let t1 = (n + 1) as f64 * self.te_s;
        let share = if t0 >= self.start_s && t1 <= self.end_s {
            1.0
        } else {
            ((t1.min(self.end_s) - t0.max(self.start_s)) / self.te_s).clamp(0.0, 1.0)
        };
        let force = self.force_n * share;
        match self.acts_on {
            ForcePoint::Load => Forces {
                motor_n: 0.0,
                load_n: force,
            },
            ForcePoint::Motor => Forces {
                motor_n: force,
                load_n: 0.0,
            },
        }
    }

    /// The encoder noise of a run, one value per sample, or nothing.
    #[must_use]
    pub fn noise(&self) -> Option<EncoderNoise> {
        self.noise.and_then(|(sd, seed)| {
            Normal::new(0.0, sd).ok().map(|normal| EncoderNoise {
                normal,
                rng: ChaCha8Rng::seed_from_u64(u64::from(seed)),
            })
        })
    }
}

/// Seeded white Gaussian noise on the measured motor position: the same sequence for the same
/// seed, on every machine.
#[derive(Clone, Debug)]
pub struct EncoderNoise {
    normal: Normal<f64>,
    rng: ChaCha8Rng,
}

impl EncoderNoise {
    /// The next sample's noise \[m].
    pub fn next_m(&mut self) -> f64 {
        self.normal.sample(&mut self.rng)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config(kind: DisturbanceKind) -> DisturbanceConfig {
        DisturbanceConfig {
            kind,
            force_n: 10.0,
            delay_after_move_s: 0.25,
            pulse_duration_s: 0.0015,
            ..DisturbanceConfig::default()
        }
    }

    #[test]
    fn a_pulse_delivers_its_whole_impulse_whatever_its_alignment() {
        // Te = 1 ms, the move ends at 1.0003 s: the pulse covers 1.2503 to 1.2518 s.
        let d =
            Disturbance::new(&config(DisturbanceKind::ForcePulse), 1.0003, 1e-3).expect("active");
        let impulse: f64 = (0..3000).map(|n| d.forces_at(n).load_n * 1e-3).sum();
        assert!((impulse - 10.0 * 0.0015).abs() < 1e-14, "impulse {impulse}");
        assert!(
            (d.forces_at(1250).load_n - 7.0).abs() < 1e-9,
            "0.7 of the first sample"
        );
        assert!(
            (d.forces_at(1251).load_n - 8.0).abs() < 1e-9,
            "0.8 of the last one"
        );
        assert_eq!(d.forces_at(1249).load_n, 0.0);
        assert_eq!(d.forces_at(1252).load_n, 0.0);
        assert_eq!(d.forces_at(1251).motor_n, 0.0, "on the load only");
        assert!((d.last_change_s() - 1.2518).abs() < 1e-12);
    }

    #[test]
    fn a_step_holds_to_the_end_and_acts_where_it_is_told() {
        let mut c = config(DisturbanceKind::ForceStep);
        c.acts_on = ForcePoint::Motor;
        c.delay_after_move_s = -5.0;
        let d = Disturbance::new(&c, 1.0, 1e-3).expect("active");
        assert_eq!(d.scored_from_s(), 0.0, "never before the run's start");
        assert_eq!(d.forces_at(0).motor_n, 10.0);
        assert_eq!(d.forces_at(1_000_000).motor_n, 10.0);
        assert_eq!(d.forces_at(7).load_n, 0.0);
    }

    #[test]
    fn nothing_is_nothing_and_noise_is_seeded() {
        assert!(Disturbance::new(&DisturbanceConfig::default(), 1.0, 1e-3).is_none());
        let mut c = DisturbanceConfig {
            encoder_noise_m: Some(1e-6),
            ..DisturbanceConfig::default()
        };
        let d = Disturbance::new(&c, 1.0, 1e-3).expect("noise alone is a disturbance");
        assert_eq!(d.forces_at(1200), Forces::default());
        let draw = |d: &Disturbance| -> Vec<f64> {
            let mut noise = d.noise().expect("noise");
            (0..20_000).map(|_| noise.next_m()).collect()
        };
        let a = draw(&d);
        assert_eq!(a, draw(&d), "the same seed, the same noise");
        let rms = (a.iter().map(|x| x * x).sum::<f64>() / a.len() as f64).sqrt();
        assert!((rms - 1e-6).abs() < 0.02e-6, "standard deviation {rms}");
        c.noise_seed = 2;
        let other = Disturbance::new(&c, 1.0, 1e-3).expect("active");
        assert_ne!(a, draw(&other), "another seed, other noise");
    }
}
