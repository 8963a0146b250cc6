//! The schema's rows of what acts on the axis besides the controller (`disturbance`): a force
//! step or pulse, and the encoder's noise. Rows only; the table that orders them is the
//! [schema](super)'s.

use super::{
    Count, Optional, Range, Real, Scenario, Slider, Value, names, no_check, parse_into, ron_text,
};
use crate::engine::model::disturbance::{DisturbanceKind, ForcePoint};

/// `disturbance.kind`.
pub const DISTURBANCE_KIND: Value<Scenario> = Value {
    path: "disturbance.kind",
    unit: "-",
    doc: "what disturbs the run: a force step or pulse, or the dry friction scored against the \
          axis without it",
    allowed: || names(&DisturbanceKind::ALL),
    text: |s| ron_text(&s.disturbance.kind),
    assign: |s, v| parse_into(&mut s.disturbance.kind, v),
    check: no_check,
};
/// `disturbance.acts_on`.
pub const DISTURBANCE_ACTS_ON: Value<Scenario> = Value {
    path: "disturbance.acts_on",
    unit: "-",
    doc: "the mass a force step or pulse acts on",
    allowed: || names(&ForcePoint::ALL),
    text: |s| ron_text(&s.disturbance.acts_on),
    assign: |s, v| parse_into(&mut s.disturbance.acts_on, v),
    check: no_check,
};
/// `disturbance.force_n`.
pub const DISTURBANCE_FORCE_N: Real<Scenario> = Real {
    path: "disturbance.force_n",
    unit: "N",
    doc: "force of the step or pulse, positive along the axis",
    range: Range::new(-1e5, 1e5),
    slider: Slider::linear(-500.0, 500.0),
    get: |s| s.disturbance.force_n,
    get_mut: |s| &mut s.disturbance.force_n,
};
/// `disturbance.delay_after_move_s`.
pub const DISTURBANCE_DELAY_AFTER_MOVE_S: Real<Scenario> = Real {
    path: "disturbance.delay_after_move_s",
    unit: "s",
    doc: "when the step or pulse starts, from the planned move's end (negative: during the move)",
    range: Range::new(-100.0, 100.0),
    slider: Slider::linear(-1.0, 1.0),
    get: |s| s.disturbance.delay_after_move_s,
    get_mut: |s| &mut s.disturbance.delay_after_move_s,
};
/// `disturbance.pulse_duration_s`.
pub const DISTURBANCE_PULSE_DURATION_S: Real<Scenario> = Real {
    path: "disturbance.pulse_duration_s",
    unit: "s",
    doc: "how long a pulse lasts (its force is held at its mean over each sample it covers)",
    range: Range::new(1e-6, 100.0),
    slider: Slider::log(1e-4, 1.0),
    get: |s| s.disturbance.pulse_duration_s,
    get_mut: |s| &mut s.disturbance.pulse_duration_s,
};
/// `disturbance.encoder_noise_m`.
pub const ENCODER_NOISE_M: Optional<Scenario> = Optional {
    path: "disturbance.encoder_noise_m",
    unit: "m",
    doc: "standard deviation of white Gaussian noise on the measured motor position, before the \
          encoder's rounding",
    off: "no noise",
    when_on: 1e-6,
    range: Range::new(1e-12, 1e-2),
    slider: Slider::log(1e-8, 1e-4),
    get: |s| s.disturbance.encoder_noise_m,
    get_mut: |s| &mut s.disturbance.encoder_noise_m,
};
/// `disturbance.noise_seed`.
pub const NOISE_SEED: Count<Scenario> = Count {
    path: "disturbance.noise_seed",
    doc: "seed of the encoder noise (ChaCha8): the same seed, the same noise",
    min: 0,
    max: u8::MAX,
    at_most_points: false,
    get: |s| s.disturbance.noise_seed,
    get_mut: |s| &mut s.disturbance.noise_seed,
};
