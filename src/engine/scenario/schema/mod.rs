//! The scenario schema: one table of every scenario field, read by the checks, by `--set`, by
//! the GUI's sliders and tooltips and by the manual's scenario table (docs/scenario-format.md).
//!
//! An entry names a field by its path as `--set` takes it (`plant.m1_kg`) and gives its unit, its
//! allowed range (a bound may depend on another field: a PFC rise time starts at 2·Te, the base
//! functions are at most the coincidence points), for numbers the GUI slider's scale and typical
//! range in SI, for optional numbers the value they take when switched on, a one-line doc, and
//! typed access to the value (function pointers, no lookup by name). The defaults are the
//! configuration types' own `Default`, read through that access, so each exists once. The four PFC
//! tunings share one list of fields ([`PFC_FIELDS`]), placed under each tuning's path by a
//! [`PfcLoop`]. Adding a field is one entry in [`TABLE`] (or in [`PFC_FIELDS`]); the test
//! `every_scenario_field_is_in_the_schema` fails for a field that has none. This module judges
//! values; it runs nothing.
//!
//! The rows live in one file per section of the scenario (`settings`: the scenario's own fields,
//! `simulation`, `spec` and `uncertainty`; `plant` with the `model`; `trajectory`;
//! `disturbance`; `tuning`; `pfc`, the fields every PFC tuning shares; `filters`, one row per
//! strategy's drive filters, made from the strategies' descriptors), the kinds of field in
//! `field`, a row with its place ([`Entry`]) in `entry`; this file holds the [`TABLE`] that
//! orders them and what reads it. Every row is re-exported here, so a row's path is
//! `schema::M1_KG` whatever its file.

use std::fmt::Write as _;

use serde::Serialize;
use serde::de::DeserializeOwned;

use super::Scenario;
use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;

mod disturbance;
mod entry;
mod field;
mod filters;
mod pfc;
mod plant;
mod settings;
#[cfg(test)]
mod tests;
mod trajectory;
mod tuning;

pub use disturbance::{
    DISTURBANCE_ACTS_ON, DISTURBANCE_DELAY_AFTER_MOVE_S, DISTURBANCE_FORCE_N, DISTURBANCE_KIND,
    DISTURBANCE_PULSE_DURATION_S, ENCODER_NOISE_M, NOISE_SEED,
};
pub use entry::{Entry, Group, PfcLoop};
pub use field::{
    Bound, Context, Count, Field, Flag, Number, Optional, Range, Real, Scale, Slider, Value, join,
    number,
};
pub use filters::{
    FILTER_MAX_FREQUENCY_PER_SAMPLING, FilterNumber, FiltersRow, PHASE_BUDGET_DEG, filter_numbers,
    filters_path,
};
pub use pfc::{
    BASE_FUNCTIONS, CASCADED_POSITION, CASCADED_SPEED, CLRT_S, COINCIDENCE, COMPOSITE_SPEED,
    INTEGRAL_GAIN, MAX_POINT_SAMPLES, MAX_SETPOINT_DEGREE, MODEL, PFC_FIELDS, SETPOINT, TUNING_PFC,
};
pub use plant::{
    CHAIN, CHAIN_DAMPING, CHAIN_FIELDS, CHAIN_MASS_KG, CHAIN_STIFFNESS, CURRENT_LIMIT_A,
    CURRENT_LOOP_BANDWIDTH_HZ, DAMPING_RATIO, DRY_FRICTION_N, ENCODER_RESOLUTION_M,
    END_EFFECTOR_MASS, EXTRA_LOAD_KG, EXTRA_LOAD_ON, FORCE_CONSTANT_N_PER_A, M1_KG, M2_KG,
    MODEL_MASS_KG, MODEL_VISCOUS_FRICTION_N_S_PER_M, STIFFNESS_N_PER_M, VISCOUS_FRICTION_N_S_PER_M,
};
pub use settings::{
    DAMPING_FACTOR_MAX, DAMPING_FACTOR_MIN, DWELL_S, LOAD_MASS_FRACTION_MAX,
    LOAD_MASS_FRACTION_MIN, LOAD_WINDOW_M, MOTOR_WINDOW_M, NAME, OVERSHOOT_LIMIT_M,
    PEAK_CURRENT_HEADROOM, RINGING_BOUND_M, SAMPLE_TIME_S, SETTLING_WINDOW_S, STIFFNESS_FACTOR_MAX,
    STIFFNESS_FACTOR_MIN, STRATEGY, UNCERTAINTY_SAMPLES, UNCERTAINTY_SEED, VERSION,
};
pub use trajectory::{
    JERK_TIME_S, MAX_ACCELERATION_M_PER_S2, MAX_VELOCITY_M_PER_S, PROFILE, SECOND_SHAPER, SHAPER,
    SHAPER_DAMPING_RATIO, SHAPER_FOLLOWS_LOAD_MODE, SHAPER_FREQUENCY_HZ,
    SHAPER_VIBRATION_TOLERANCE, START_M, STROKE_M,
};
pub use tuning::{
    CASCADED_SPEED_LOOP, COMPOSITE_KP_PER_S, COMPOSITE_SPEED_LOOP, COMPOSITE_VELOCITY_FEEDFORWARD,
    EXPECTED, INDUSTRIAL_ACCELERATION_FEEDFORWARD, INDUSTRIAL_INTEGRAL_TIME_S, INDUSTRIAL_KP_PER_S,
    INDUSTRIAL_KV_A_PER_M_PER_S, INDUSTRIAL_VELOCITY_FEEDFORWARD, SPEED_LOOP_TIME_CONSTANT,
};

/// Every row of the table, in order (the order of the checks: the first error found is the
/// first in this order).
#[must_use]
pub fn entries() -> Vec<Entry> {
    each_entry().collect()
}

/// The rows of [`entries`], one after the other.
fn each_entry() -> impl Iterator<Item = Entry> {
    TABLE
        .iter()
        .flat_map(|group| -> Box<dyn Iterator<Item = Entry>> {
            match group {
                Group::Fields(fields) => Box::new(fields.iter().map(|&f| Entry::Scenario(f))),
                Group::Pfc(l) => Box::new(PFC_FIELDS.iter().map(move |&f| Entry::Pfc(l, f))),
                Group::Filters => Box::new(Strategy::ALL.iter().map(|&s| Entry::Filters(s))),
            }
        })
}

/// The row of `path`, if the schema has one.
#[must_use]
pub fn find(path: &str) -> Option<Entry> {
    entries().into_iter().find(|e| e.path() == path)
}

/// The paths of the fields whose values differ between `a` and `b`, in the table's order (the
/// expected metrics are not fields of the table).
#[must_use]
pub fn changed(a: &Scenario, b: &Scenario) -> Vec<String> {
    entries()
        .into_iter()
        .filter(|e| e.text(a) != e.text(b))
        .map(|e| e.path())
        .collect()
}

/// The three known paths nearest to `path` (by edit distance), nearest first.
#[must_use]
pub fn nearest(path: &str) -> Vec<String> {
    nearest_of(path, entries())
}

/// [`nearest`] among the fields that hold a number (those a sweep can vary).
#[must_use]
pub fn nearest_number(path: &str) -> Vec<String> {
    nearest_of(path, entries().into_iter().filter(|e| e.range().is_some()))
}

/// The three paths of `among` nearest to `path`.
fn nearest_of(path: &str, among: impl IntoIterator<Item = Entry>) -> Vec<String> {
    let mut paths: Vec<(usize, String)> = among
        .into_iter()
        .map(|e| {
            let p = e.path();
            (strsim::levenshtein(path, &p), p)
        })
        .collect();
    paths.sort();
    paths.into_iter().take(3).map(|(_, p)| p).collect()
}

/// Checks every field of `scenario`, in the table's order.
///
/// # Errors
/// The first field that is wrong, naming its path, the value and what is allowed.
pub fn check(scenario: &Scenario) -> Result<(), ScenarioError> {
    each_entry().try_for_each(|e| e.check(scenario))
}

/// The manual's scenario table, in Markdown: one row per field.
#[must_use]
pub fn markdown() -> String {
    let mut out =
        String::from("| field | unit | default | allowed | what it is |\n|---|---|---|---|---|\n");
    for e in entries() {
        let cell = |s: &str| s.replace('|', "\\|");
        // Writing to a String cannot fail.
        let _ = writeln!(
            out,
            "| `{}` | {} | {} | {} | {} |",
            e.path(),
            cell(e.unit()),
            cell(&e.default_text()),
            cell(&e.allowed()),
            cell(&e.doc())
        );
    }
    out
}

/// Reads `text` as JSON, else as RON, else as a bare word (a JSON string), into `slot`.
fn parse_into<T: DeserializeOwned>(slot: &mut T, text: &str) -> Result<(), String> {
    let parsed = serde_json::from_str::<T>(text)
        .ok()
        .or_else(|| ron::from_str::<T>(text).ok())
        .map_or_else(
            || serde_json::from_value::<T>(serde_json::Value::String(text.to_owned())),
            Ok,
        );
    match parsed {
        Ok(value) => {
            *slot = value;
            Ok(())
        }
        Err(e) => Err(format!("value `{text}` does not fit: {e}")),
    }
}

fn ron_text<T: Serialize>(value: &T) -> String {
    // Serialising plain data cannot fail; an empty text would show it.
    ron::to_string(value).unwrap_or_default()
}

fn names<T: Serialize>(values: &[T]) -> String {
    values
        .iter()
        .map(|v| format!("`{}`", ron_text(v)))
        .collect::<Vec<_>>()
        .join(", ")
}

fn no_check<S>(_: &S, _: &Context, _: &str) -> Result<(), ScenarioError> {
    Ok(())
}

/// Every field, in the order of the checks: the version first, then the sample time (the
/// rise times' bound), the spec, the uncertainty set, the plant, the model, the move, the tunings, the expected
/// metrics.
pub const TABLE: &[Group] = &[
    Group::Fields(&[
        Field::Value(&VERSION),
        Field::Value(&NAME),
        Field::Value(&STRATEGY),
        Field::Real(&SAMPLE_TIME_S),
        Field::Real(&SETTLING_WINDOW_S),
        Field::Real(&OVERSHOOT_LIMIT_M),
        Field::Real(&RINGING_BOUND_M),
        Field::Real(&MOTOR_WINDOW_M),
        Field::Real(&LOAD_WINDOW_M),
        Field::Real(&DWELL_S),
        Field::Optional(&PEAK_CURRENT_HEADROOM),
        Field::Real(&STIFFNESS_FACTOR_MIN),
        Field::Real(&STIFFNESS_FACTOR_MAX),
        Field::Real(&LOAD_MASS_FRACTION_MIN),
        Field::Real(&LOAD_MASS_FRACTION_MAX),
        Field::Real(&DAMPING_FACTOR_MIN),
        Field::Real(&DAMPING_FACTOR_MAX),
        Field::Count(&UNCERTAINTY_SAMPLES),
        Field::Count(&UNCERTAINTY_SEED),
        Field::Real(&M1_KG),
        Field::Real(&M2_KG),
        Field::Flag(&EXTRA_LOAD_ON),
        Field::Real(&EXTRA_LOAD_KG),
        Field::Real(&STIFFNESS_N_PER_M),
        Field::Real(&DAMPING_RATIO),
        Field::Real(&VISCOUS_FRICTION_N_S_PER_M),
        Field::Real(&DRY_FRICTION_N),
        Field::Real(&FORCE_CONSTANT_N_PER_A),
        Field::Real(&CURRENT_LIMIT_A),
        Field::Optional(&CURRENT_LOOP_BANDWIDTH_HZ),
        Field::Optional(&ENCODER_RESOLUTION_M),
        Field::Value(&CHAIN),
        Field::Value(&END_EFFECTOR_MASS),
        Field::Real(&MODEL_MASS_KG),
        Field::Real(&MODEL_VISCOUS_FRICTION_N_S_PER_M),
        Field::Value(&PROFILE),
        Field::Real(&START_M),
        Field::Real(&STROKE_M),
        Field::Real(&MAX_VELOCITY_M_PER_S),
        Field::Real(&MAX_ACCELERATION_M_PER_S2),
        Field::Real(&JERK_TIME_S),
        Field::Value(&SHAPER),
        Field::Real(&SHAPER_FREQUENCY_HZ),
        Field::Flag(&SHAPER_FOLLOWS_LOAD_MODE),
        Field::Real(&SHAPER_DAMPING_RATIO),
        Field::Real(&SHAPER_VIBRATION_TOLERANCE),
        Field::Value(&SECOND_SHAPER),
        Field::Real(&INDUSTRIAL_KP_PER_S),
        Field::Real(&INDUSTRIAL_KV_A_PER_M_PER_S),
        Field::Real(&INDUSTRIAL_INTEGRAL_TIME_S),
        Field::Flag(&INDUSTRIAL_VELOCITY_FEEDFORWARD),
        Field::Flag(&INDUSTRIAL_ACCELERATION_FEEDFORWARD),
    ]),
    Group::Pfc(&TUNING_PFC),
    Group::Fields(&[
        Field::Value(&CASCADED_SPEED_LOOP),
        Field::Value(&SPEED_LOOP_TIME_CONSTANT),
    ]),
    Group::Pfc(&CASCADED_POSITION),
    Group::Pfc(&CASCADED_SPEED),
    Group::Fields(&[
        Field::Real(&COMPOSITE_KP_PER_S),
        Field::Flag(&COMPOSITE_VELOCITY_FEEDFORWARD),
        Field::Value(&COMPOSITE_SPEED_LOOP),
    ]),
    Group::Pfc(&COMPOSITE_SPEED),
    Group::Filters,
    Group::Fields(&[
        Field::Real(&PHASE_BUDGET_DEG),
        Field::Value(&DISTURBANCE_KIND),
        Field::Value(&DISTURBANCE_ACTS_ON),
        Field::Real(&DISTURBANCE_FORCE_N),
        Field::Real(&DISTURBANCE_DELAY_AFTER_MOVE_S),
        Field::Real(&DISTURBANCE_PULSE_DURATION_S),
        Field::Optional(&ENCODER_NOISE_M),
        Field::Count(&NOISE_SEED),
        Field::Value(&EXPECTED),
    ]),
];
