//! The scenario schema: one table of every scenario field, read by the checks, by `--set`, by
//! the GUI's sliders and tooltips and by the README's scenario table.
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

use std::fmt::Write as _;

use serde::Serialize;
use serde::de::DeserializeOwned;

use super::{FORMAT_VERSION, Scenario, expected};
use crate::engine::control::pfc::{MAX_BASE_FUNCTIONS, MAX_POINTS, PfcTuning, SetpointHandling};
use crate::engine::control::strategy::{SpeedLoopTimeConstant, Strategy};
use crate::engine::error::{ScenarioError, check_count, check_range};
use crate::engine::model::trajectory::Profile;
use crate::engine::run::metrics::METRIC_KEYS;

/// The largest coincidence point, in samples.
pub const MAX_POINT_SAMPLES: u32 = 100_000;
/// The highest degree of the polynomial set-point handling.
pub const MAX_SETPOINT_DEGREE: u8 = 3;

/// One end of an allowed range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// A fixed value, in the field's unit.
    Value(f64),
    /// A multiple of the sample time `simulation.sample_time_s` [s].
    SampleTimes(f64),
}

impl Bound {
    /// The bound's value at the sample time `te_s`.
    #[must_use]
    pub fn at(self, te_s: f64) -> f64 {
        match self {
            Self::Value(v) => v,
            Self::SampleTimes(k) => k * te_s,
        }
    }

    fn text(self) -> String {
        match self {
            Self::Value(v) => number(v),
            Self::SampleTimes(k) => format!("{}·Te", number(k)),
        }
    }
}

/// The values a number may take: finite, from `min` to `max`, and not within `away_from_zero`
/// of 0 when that is set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// The smallest value allowed.
    pub min: Bound,
    /// The largest value allowed.
    pub max: Bound,
    /// Values closer to 0 than this are refused too (a move of no length), in the field's unit.
    pub away_from_zero: Option<f64>,
}

impl Range {
    /// From `min` to `max`.
    #[must_use]
    pub const fn new(min: f64, max: f64) -> Self {
        Self {
            min: Bound::Value(min),
            max: Bound::Value(max),
            away_from_zero: None,
        }
    }

    /// From `min_sample_times`·Te to `max`.
    #[must_use]
    pub const fn from_sample_times(min_sample_times: f64, max: f64) -> Self {
        Self {
            min: Bound::SampleTimes(min_sample_times),
            max: Bound::Value(max),
            away_from_zero: None,
        }
    }

    /// The same range without the values closer than `gap` to 0.
    #[must_use]
    pub const fn away_from_zero(self, gap: f64) -> Self {
        Self {
            away_from_zero: Some(gap),
            ..self
        }
    }

    /// The smallest and largest values allowed at the sample time `te_s`.
    #[must_use]
    pub fn limits(&self, te_s: f64) -> (f64, f64) {
        (self.min.at(te_s), self.max.at(te_s))
    }

    /// Checks `value` of the field `path`, whose unit is `unit`, at the sample time `te_s`.
    ///
    /// # Errors
    /// [`ScenarioError::OutOfRange`] naming `path`, the value and the range.
    pub fn check(
        &self,
        path: &str,
        value: f64,
        unit: &str,
        te_s: f64,
    ) -> Result<(), ScenarioError> {
        let (min, max) = self.limits(te_s);
        check_range(path, value, min, max, unit)?;
        match self.away_from_zero {
            Some(gap) if value.abs() < gap => Err(ScenarioError::OutOfRange {
                field: path.to_owned(),
                value: format!("{value}"),
                allowed: format!(
                    "{min} to {max} {unit}, at least {} {unit} away from 0",
                    number(gap)
                ),
            }),
            _ => Ok(()),
        }
    }

    /// The range in words, as the table shows it: `0.1 to 1e4`, `2·Te to 10`.
    #[must_use]
    pub fn describe(&self) -> String {
        let span = format!("{} to {}", self.min.text(), self.max.text());
        match self.away_from_zero {
            Some(gap) => format!("{span}, at least {} from 0", number(gap)),
            None => span,
        }
    }
}

/// How a slider moves over its range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// Evenly over the range.
    Linear,
    /// Evenly over the decades of the range.
    Log,
}

/// The GUI slider of a number: its scale and its typical range in SI, usually narrower than the
/// allowed range (a typed value may leave it and is then judged by the check).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slider {
    /// Linear or logarithmic.
    pub scale: Scale,
    /// The slider's low end, in the field's SI unit.
    pub min_si: f64,
    /// The slider's high end, in the field's SI unit.
    pub max_si: f64,
}

impl Slider {
    /// A linear slider from `min_si` to `max_si`.
    #[must_use]
    pub const fn linear(min_si: f64, max_si: f64) -> Self {
        Self {
            scale: Scale::Linear,
            min_si,
            max_si,
        }
    }

    /// A logarithmic slider from `min_si` to `max_si`.
    #[must_use]
    pub const fn log(min_si: f64, max_si: f64) -> Self {
        Self {
            scale: Scale::Log,
            min_si,
            max_si,
        }
    }
}

/// What a field's bounds may depend on besides the field itself.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Context {
    /// The scenario's sample time `Te` [s].
    pub te_s: f64,
    /// The number of coincidence points of the PFC tuning the field belongs to, if it does.
    pub points: Option<usize>,
}

/// A real number, always present.
pub struct Real<S: 'static> {
    /// The path under its section (the whole path for a field of the scenario).
    pub path: &'static str,
    /// The SI unit, empty for a pure number.
    pub unit: &'static str,
    /// What the value is, in one line.
    pub doc: &'static str,
    /// The values allowed.
    pub range: Range,
    /// The GUI's slider.
    pub slider: Slider,
    /// Reads the value.
    pub get: fn(&S) -> f64,
    /// The value, to edit it.
    pub get_mut: fn(&mut S) -> &mut f64,
}

/// A real number that may be switched off (`None`).
pub struct Optional<S: 'static> {
    /// The path under its section.
    pub path: &'static str,
    /// The SI unit.
    pub unit: &'static str,
    /// What the value is, in one line.
    pub doc: &'static str,
    /// What `None` means, e.g. `ideal current loop`.
    pub off: &'static str,
    /// The value the field takes when it is switched on, in its SI unit.
    pub when_on: f64,
    /// The values allowed when it is on.
    pub range: Range,
    /// The GUI's slider.
    pub slider: Slider,
    /// Reads the value.
    pub get: fn(&S) -> Option<f64>,
    /// The value, to edit it.
    pub get_mut: fn(&mut S) -> &mut Option<f64>,
}

/// A small whole number.
pub struct Count<S: 'static> {
    /// The path under its section.
    pub path: &'static str,
    /// What the value is, in one line.
    pub doc: &'static str,
    /// The smallest value allowed.
    pub min: u8,
    /// The largest value allowed.
    pub max: u8,
    /// Also at most the number of coincidence points of the same PFC tuning.
    pub at_most_points: bool,
    /// Reads the value.
    pub get: fn(&S) -> u8,
    /// The value, to edit it.
    pub get_mut: fn(&mut S) -> &mut u8,
}

/// A switch.
pub struct Flag<S: 'static> {
    /// The path under its section.
    pub path: &'static str,
    /// What it switches, in one line.
    pub doc: &'static str,
    /// Reads the value.
    pub get: fn(&S) -> bool,
    /// The value, to edit it.
    pub get_mut: fn(&mut S) -> &mut bool,
}

/// Any other field (a text, a choice, a list of points): read as serde reads it, then judged by
/// its own `check`.
pub struct Value<S: 'static> {
    /// The path under its section.
    pub path: &'static str,
    /// What kind of value it is, `-` for a choice.
    pub unit: &'static str,
    /// What the value is, in one line.
    pub doc: &'static str,
    /// The values allowed, in words.
    pub allowed: fn() -> String,
    /// The value as RON text.
    pub text: fn(&S) -> String,
    /// Sets the value from text (JSON, RON, or a bare word), as `--set` gives it.
    pub assign: fn(&mut S, &str) -> Result<(), String>,
    /// Judges the value beyond its type; the `&str` is the field's whole path.
    pub check: fn(&S, &Context, &str) -> Result<(), ScenarioError>,
}

/// One field of a section `S` (the scenario, or a PFC tuning).
pub enum Field<S: 'static> {
    /// A real number.
    Real(&'static Real<S>),
    /// A real number that may be off.
    Optional(&'static Optional<S>),
    /// A whole number.
    Count(&'static Count<S>),
    /// A switch.
    Flag(&'static Flag<S>),
    /// Anything else.
    Value(&'static Value<S>),
}

impl<S> Clone for Field<S> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<S> Copy for Field<S> {}

/// A numeric field, present or optional: what a slider edits.
pub enum Number<S: 'static> {
    /// Always present.
    Real(&'static Real<S>),
    /// May be off.
    Optional(&'static Optional<S>),
}

impl<S> Clone for Number<S> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<S> Copy for Number<S> {}

impl<S> Number<S> {
    /// The path under its section.
    #[must_use]
    pub const fn path(&self) -> &'static str {
        match self {
            Self::Real(f) => f.path,
            Self::Optional(f) => f.path,
        }
    }

    /// The SI unit.
    #[must_use]
    pub const fn unit(&self) -> &'static str {
        match self {
            Self::Real(f) => f.unit,
            Self::Optional(f) => f.unit,
        }
    }

    /// The one-line doc.
    #[must_use]
    pub const fn doc(&self) -> &'static str {
        match self {
            Self::Real(f) => f.doc,
            Self::Optional(f) => f.doc,
        }
    }

    /// The values allowed.
    #[must_use]
    pub const fn range(&self) -> Range {
        match self {
            Self::Real(f) => f.range,
            Self::Optional(f) => f.range,
        }
    }

    /// The GUI's slider.
    #[must_use]
    pub const fn slider(&self) -> Slider {
        match self {
            Self::Real(f) => f.slider,
            Self::Optional(f) => f.slider,
        }
    }

    /// The value, to edit it; `None` for an optional field that is off.
    pub fn value_mut<'a>(&self, section: &'a mut S) -> Option<&'a mut f64> {
        match self {
            Self::Real(f) => Some((f.get_mut)(section)),
            Self::Optional(f) => (f.get_mut)(section).as_mut(),
        }
    }
}

impl<S> Field<S> {
    /// The path under its section.
    #[must_use]
    pub const fn path(&self) -> &'static str {
        match self {
            Self::Real(f) => f.path,
            Self::Optional(f) => f.path,
            Self::Count(f) => f.path,
            Self::Flag(f) => f.path,
            Self::Value(f) => f.path,
        }
    }

    /// The one-line doc.
    #[must_use]
    pub const fn doc(&self) -> &'static str {
        match self {
            Self::Real(f) => f.doc,
            Self::Optional(f) => f.doc,
            Self::Count(f) => f.doc,
            Self::Flag(f) => f.doc,
            Self::Value(f) => f.doc,
        }
    }

    /// The unit column of the table: the SI unit, `-` for a pure number or a choice, `bool`.
    #[must_use]
    pub fn unit(&self) -> &'static str {
        let unit = match self {
            Self::Real(f) => f.unit,
            Self::Optional(f) => f.unit,
            Self::Value(f) => f.unit,
            Self::Count(_) => "-",
            Self::Flag(_) => "bool",
        };
        if unit.is_empty() { "-" } else { unit }
    }

    /// The field as a number, if it is one.
    #[must_use]
    pub const fn number(&self) -> Option<Number<S>> {
        match *self {
            Self::Real(f) => Some(Number::Real(f)),
            Self::Optional(f) => Some(Number::Optional(f)),
            Self::Count(_) | Self::Flag(_) | Self::Value(_) => None,
        }
    }

    fn check(&self, section: &S, ctx: &Context, path: &str) -> Result<(), ScenarioError> {
        match self {
            Self::Real(f) => f.range.check(path, (f.get)(section), f.unit, ctx.te_s),
            Self::Optional(f) => match (f.get)(section) {
                Some(v) => f.range.check(path, v, f.unit, ctx.te_s),
                None => Ok(()),
            },
            Self::Count(f) => {
                let max = match ctx.points {
                    Some(points) if f.at_most_points => usize::from(f.max).min(points),
                    _ => usize::from(f.max),
                };
                check_count(path, usize::from((f.get)(section)), usize::from(f.min), max)
                    .map(|_| ())
            }
            Self::Flag(_) => Ok(()),
            Self::Value(f) => (f.check)(section, ctx, path),
        }
    }

    fn assign(&self, section: &mut S, text: &str) -> Result<(), String> {
        match self {
            Self::Real(f) => *(f.get_mut)(section) = parse_number(text, f.unit)?,
            Self::Optional(f) => {
                *(f.get_mut)(section) = match text.trim() {
                    "null" | "None" | "none" | "off" => None,
                    t => Some(parse_number(t, f.unit)?),
                }
            }
            Self::Count(f) => {
                *(f.get_mut)(section) = text.trim().parse().map_err(|_| {
                    format!(
                        "value `{text}` does not fit: expected a whole number from {} to {}",
                        f.min, f.max
                    )
                })?;
            }
            Self::Flag(f) => {
                *(f.get_mut)(section) = text.trim().parse().map_err(|_| {
                    format!("value `{text}` does not fit: expected `true` or `false`")
                })?;
            }
            Self::Value(f) => (f.assign)(section, text)?,
        }
        Ok(())
    }

    fn default_text(&self, section: &S) -> String {
        match self {
            Self::Real(f) => number((f.get)(section)),
            Self::Optional(f) => match (f.get)(section) {
                Some(v) => number(v),
                None => format!("`None` ({}); switched on: {}", f.off, number(f.when_on)),
            },
            Self::Count(f) => (f.get)(section).to_string(),
            Self::Flag(f) => format!("`{}`", (f.get)(section)),
            Self::Value(f) => format!("`{}`", (f.text)(section)),
        }
    }

    fn allowed_text(&self) -> String {
        match self {
            Self::Real(f) => f.range.describe(),
            Self::Optional(f) => format!("{}, or `None`", f.range.describe()),
            Self::Count(f) if f.at_most_points => format!(
                "{} to {}, at most the number of coincidence points",
                f.min, f.max
            ),
            Self::Count(f) => format!("{} to {}", f.min, f.max),
            Self::Flag(_) => "`true`, `false`".to_owned(),
            Self::Value(f) => (f.allowed)(),
        }
    }
}

/// Where one PFC tuning sits in the scenario; its fields are [`PFC_FIELDS`].
pub struct PfcLoop {
    /// The tuning's path, e.g. `tuning.cascaded.speed`.
    pub path: &'static str,
    /// The tuning.
    pub get: fn(&Scenario) -> &PfcTuning,
    /// The tuning, to edit it.
    pub get_mut: fn(&mut Scenario) -> &mut PfcTuning,
}

/// A run of rows of the table.
pub enum Group {
    /// Fields of the scenario.
    Fields(&'static [Field<Scenario>]),
    /// The fields of one PFC tuning.
    Pfc(&'static PfcLoop),
}

/// One row of the table: a field with its place.
#[derive(Clone, Copy)]
pub enum Entry {
    /// A field of the scenario.
    Scenario(Field<Scenario>),
    /// A field of one PFC tuning.
    Pfc(&'static PfcLoop, Field<PfcTuning>),
}

impl std::fmt::Debug for Entry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Entry({})", self.path())
    }
}

impl Entry {
    /// The whole path, as `--set` takes it.
    #[must_use]
    pub fn path(&self) -> String {
        match self {
            Self::Scenario(f) => f.path().to_owned(),
            Self::Pfc(l, f) => join(l.path, f.path()),
        }
    }

    /// The unit column: the SI unit, `-`, `bool` or `text`.
    #[must_use]
    pub fn unit(&self) -> &'static str {
        match self {
            Self::Scenario(f) => f.unit(),
            Self::Pfc(_, f) => f.unit(),
        }
    }

    /// The one-line doc.
    #[must_use]
    pub fn doc(&self) -> &'static str {
        match self {
            Self::Scenario(f) => f.doc(),
            Self::Pfc(_, f) => f.doc(),
        }
    }

    /// The values allowed, in words (the table's column).
    #[must_use]
    pub fn allowed(&self) -> String {
        match self {
            Self::Scenario(f) => f.allowed_text(),
            Self::Pfc(_, f) => f.allowed_text(),
        }
    }

    /// The default value, in words: the one of [`Scenario::default`].
    #[must_use]
    pub fn default_text(&self) -> String {
        let defaults = Scenario::default();
        match self {
            Self::Scenario(f) => f.default_text(&defaults),
            Self::Pfc(l, f) => f.default_text((l.get)(&defaults)),
        }
    }

    /// The allowed range of a numeric field (`None` for the others).
    #[must_use]
    pub fn range(&self) -> Option<Range> {
        self.number_parts().map(|(range, _, _)| range)
    }

    /// The GUI slider of a numeric field.
    #[must_use]
    pub fn slider(&self) -> Option<Slider> {
        self.number_parts().map(|(_, slider, _)| slider)
    }

    /// The value an optional field takes when it is switched on.
    #[must_use]
    pub fn when_on(&self) -> Option<f64> {
        self.number_parts().and_then(|(_, _, on)| on)
    }

    fn number_parts(&self) -> Option<(Range, Slider, Option<f64>)> {
        match self {
            Self::Scenario(f) => f.number().map(number_parts),
            Self::Pfc(_, f) => f.number().map(number_parts),
        }
    }

    /// The smallest and largest values a numeric field may take in `scenario` (bounds that
    /// depend on the sample time resolved); `None` for the other fields.
    #[must_use]
    pub fn limits(&self, scenario: &Scenario) -> Option<(f64, f64)> {
        self.range()
            .map(|r| r.limits(scenario.simulation.sample_time_s))
    }

    /// The value of a numeric field in `scenario`; `None` for an optional field that is off and
    /// for the other fields.
    #[must_use]
    pub fn number(&self, scenario: &Scenario) -> Option<f64> {
        match self {
            Self::Scenario(f) => number_of(*f, scenario),
            Self::Pfc(l, f) => number_of(*f, (l.get)(scenario)),
        }
    }

    /// Sets a numeric field (switching an optional one on); `false` for the other fields.
    pub fn set_number(&self, scenario: &mut Scenario, value: f64) -> bool {
        match self {
            Self::Scenario(f) => set_number(*f, scenario, value),
            Self::Pfc(l, f) => set_number(*f, (l.get_mut)(scenario), value),
        }
    }

    /// Sets a switch; `false` for the other fields.
    pub fn set_flag(&self, scenario: &mut Scenario, on: bool) -> bool {
        match self {
            Self::Scenario(f) => set_flag(*f, scenario, on),
            Self::Pfc(l, f) => set_flag(*f, (l.get_mut)(scenario), on),
        }
    }

    /// Switches an optional field off; `false` for the other fields.
    pub fn switch_off(&self, scenario: &mut Scenario) -> bool {
        match self {
            Self::Scenario(f) => switch_off(*f, scenario),
            Self::Pfc(l, f) => switch_off(*f, (l.get_mut)(scenario)),
        }
    }

    /// Checks the field's value in `scenario`.
    ///
    /// # Errors
    /// The field's error, naming its path, the value and what is allowed.
    pub fn check(&self, scenario: &Scenario) -> Result<(), ScenarioError> {
        let te_s = scenario.simulation.sample_time_s;
        match self {
            Self::Scenario(f) => f.check(scenario, &Context { te_s, points: None }, f.path()),
            Self::Pfc(l, f) => {
                let tuning = (l.get)(scenario);
                let ctx = Context {
                    te_s,
                    points: Some(tuning.points(te_s).len()),
                };
                f.check(tuning, &ctx, &join(l.path, f.path()))
            }
        }
    }

    /// Sets the field from `text` as `--set` gives it; the result is not checked.
    ///
    /// # Errors
    /// Why the text does not fit the field's type.
    pub fn assign(&self, scenario: &mut Scenario, text: &str) -> Result<(), String> {
        match self {
            Self::Scenario(f) => f.assign(scenario, text),
            Self::Pfc(l, f) => f.assign((l.get_mut)(scenario), text),
        }
    }
}

fn number_parts<S>(n: Number<S>) -> (Range, Slider, Option<f64>) {
    let on = match n {
        Number::Real(_) => None,
        Number::Optional(f) => Some(f.when_on),
    };
    (n.range(), n.slider(), on)
}

fn number_of<S>(field: Field<S>, section: &S) -> Option<f64> {
    match field {
        Field::Real(f) => Some((f.get)(section)),
        Field::Optional(f) => (f.get)(section),
        Field::Count(_) | Field::Flag(_) | Field::Value(_) => None,
    }
}

fn set_flag<S>(field: Field<S>, section: &mut S, on: bool) -> bool {
    if let Field::Flag(f) = field {
        *(f.get_mut)(section) = on;
        true
    } else {
        false
    }
}

fn switch_off<S>(field: Field<S>, section: &mut S) -> bool {
    if let Field::Optional(f) = field {
        *(f.get_mut)(section) = None;
        true
    } else {
        false
    }
}

fn set_number<S>(field: Field<S>, section: &mut S, value: f64) -> bool {
    match field {
        Field::Real(f) => *(f.get_mut)(section) = value,
        Field::Optional(f) => *(f.get_mut)(section) = Some(value),
        Field::Count(_) | Field::Flag(_) | Field::Value(_) => return false,
    }
    true
}

/// `section.name`, or `name` alone for the scenario itself.
#[must_use]
pub fn join(section: &str, name: &str) -> String {
    if section.is_empty() {
        name.to_owned()
    } else {
        format!("{section}.{name}")
    }
}

/// Every row of the table, in order (the order of the checks: the first error found is the
/// first in this order).
#[must_use]
pub fn entries() -> Vec<Entry> {
    let mut out = Vec::new();
    for group in TABLE {
        match group {
            Group::Fields(fields) => out.extend(fields.iter().map(|&f| Entry::Scenario(f))),
            Group::Pfc(l) => out.extend(PFC_FIELDS.iter().map(|&f| Entry::Pfc(l, f))),
        }
    }
    out
}

/// The row of `path`, if the schema has one.
#[must_use]
pub fn find(path: &str) -> Option<Entry> {
    entries().into_iter().find(|e| e.path() == path)
}

/// The three known paths nearest to `path` (by edit distance), nearest first.
#[must_use]
pub fn nearest(path: &str) -> Vec<String> {
    let mut paths: Vec<(usize, String)> = entries()
        .iter()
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
    entries().iter().try_for_each(|e| e.check(scenario))
}

/// The README's scenario table, in Markdown: one row per field.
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
            cell(e.doc())
        );
    }
    out
}

/// A number as the table shows it: `0.05`, `1e4`, `1.27e5`, `5e-4`.
#[must_use]
pub fn number(value: f64) -> String {
    if value != 0.0 && (value.abs() < 0.01 || value.abs() >= 1e4) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

fn parse_number(text: &str, unit: &str) -> Result<f64, String> {
    text.trim().parse().map_err(|_| {
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" in {unit}")
        };
        format!("value `{text}` does not fit: expected a number{unit}")
    })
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

// ---------------------------------------------------------------------------------------------
// The scenario itself.

/// `version`.
pub const VERSION: Value<Scenario> = Value {
    path: "version",
    unit: "-",
    doc: "format version; a file without it is read as version 1",
    allowed: || FORMAT_VERSION.to_string(),
    text: |s| s.version.to_string(),
    assign: |s, v| parse_into(&mut s.version, v),
    check: |s, _, _| {
        if s.version == FORMAT_VERSION {
            Ok(())
        } else {
            Err(ScenarioError::Version {
                found: s.version,
                supported: FORMAT_VERSION,
            })
        }
    },
};
/// `name`.
pub const NAME: Value<Scenario> = Value {
    path: "name",
    unit: "text",
    doc: "a name for menus and captions",
    allowed: || "any text".to_owned(),
    text: |s| ron_text(&s.name),
    assign: |s, v| parse_into(&mut s.name, v),
    check: no_check,
};
/// `strategy`.
pub const STRATEGY: Value<Scenario> = Value {
    path: "strategy",
    unit: "-",
    doc: "the strategy that runs by default, whose tuning the workbench edits",
    allowed: || names(&Strategy::ALL),
    text: |s| ron_text(&s.strategy),
    assign: |s, v| parse_into(&mut s.strategy, v),
    check: no_check,
};

// ---------------------------------------------------------------------------------------------
// simulation

/// `simulation.sample_time_s`.
pub const SAMPLE_TIME_S: Real<Scenario> = Real {
    path: "simulation.sample_time_s",
    unit: "s",
    doc: "control sample time Te",
    range: Range::new(1e-5, 1e-2),
    slider: Slider::log(5e-5, 5e-3),
    get: |s| s.simulation.sample_time_s,
    get_mut: |s| &mut s.simulation.sample_time_s,
};
/// `simulation.settling_window_s`.
pub const SETTLING_WINDOW_S: Real<Scenario> = Real {
    path: "simulation.settling_window_s",
    unit: "s",
    doc: "time simulated after the move ends",
    range: Range::new(0.0, 60.0),
    slider: Slider::linear(0.0, 5.0),
    get: |s| s.simulation.settling_window_s,
    get_mut: |s| &mut s.simulation.settling_window_s,
};
/// `simulation.position_tolerance_m`.
pub const POSITION_TOLERANCE_M: Real<Scenario> = Real {
    path: "simulation.position_tolerance_m",
    unit: "m",
    doc: "band around the target that ends the cycle (the paper's 0.5 mm)",
    range: Range::new(1e-7, 1.0),
    slider: Slider::log(1e-5, 1e-2),
    get: |s| s.simulation.position_tolerance_m,
    get_mut: |s| &mut s.simulation.position_tolerance_m,
};
/// `simulation.overshoot_spec_m`.
pub const OVERSHOOT_SPEC_M: Real<Scenario> = Real {
    path: "simulation.overshoot_spec_m",
    unit: "m",
    doc: "largest motor overshoot allowed (the paper's 0.2 mm)",
    range: Range::new(0.0, 1.0),
    slider: Slider::linear(0.0, 2e-3),
    get: |s| s.simulation.overshoot_spec_m,
    get_mut: |s| &mut s.simulation.overshoot_spec_m,
};

// ---------------------------------------------------------------------------------------------
// plant

/// `plant.m1_kg`.
pub const M1_KG: Real<Scenario> = Real {
    path: "plant.m1_kg",
    unit: "kg",
    doc: "motor-side mass m1: carriage plus reflected rotor inertia",
    range: Range::new(0.1, 1e4),
    slider: Slider::log(0.5, 500.0),
    get: |s| s.plant.m1_kg,
    get_mut: |s| &mut s.plant.m1_kg,
};
/// `plant.m2_kg`.
pub const M2_KG: Real<Scenario> = Real {
    path: "plant.m2_kg",
    unit: "kg",
    doc: "load mass m2",
    range: Range::new(0.1, 1e4),
    slider: Slider::log(0.5, 500.0),
    get: |s| s.plant.m2_kg,
    get_mut: |s| &mut s.plant.m2_kg,
};
/// `plant.extra_load_on`.
pub const EXTRA_LOAD_ON: Flag<Scenario> = Flag {
    path: "plant.extra_load_on",
    doc: "whether the extra load rides on m2 (in the plant only: a model mismatch)",
    get: |s| s.plant.extra_load_on,
    get_mut: |s| &mut s.plant.extra_load_on,
};
/// `plant.extra_load_kg`.
pub const EXTRA_LOAD_KG: Real<Scenario> = Real {
    path: "plant.extra_load_kg",
    unit: "kg",
    doc: "the extra load, added to m2 when it is on (the paper's robustness test)",
    range: Range::new(0.0, 1e4),
    slider: Slider::linear(0.0, 100.0),
    get: |s| s.plant.extra_load_kg,
    get_mut: |s| &mut s.plant.extra_load_kg,
};
/// `plant.stiffness_n_per_m`.
pub const STIFFNESS_N_PER_M: Real<Scenario> = Real {
    path: "plant.stiffness_n_per_m",
    unit: "N/m",
    doc: "spring stiffness k between motor and load",
    range: Range::new(1.0, 1e9),
    slider: Slider::log(1e3, 1e7),
    get: |s| s.plant.stiffness_n_per_m,
    get_mut: |s| &mut s.plant.stiffness_n_per_m,
};
/// `plant.damping_ratio`.
pub const DAMPING_RATIO: Real<Scenario> = Real {
    path: "plant.damping_ratio",
    unit: "",
    doc: "damping ratio ζ of the load mode; the damper is c = 2ζ·√(k·m2) with the unloaded m2",
    range: Range::new(0.0, 2.0),
    slider: Slider::linear(0.0, 0.5),
    get: |s| s.plant.damping_ratio,
    get_mut: |s| &mut s.plant.damping_ratio,
};
/// `plant.viscous_friction_n_s_per_m`.
pub const VISCOUS_FRICTION_N_S_PER_M: Real<Scenario> = Real {
    path: "plant.viscous_friction_n_s_per_m",
    unit: "N·s/m",
    doc: "viscous friction fv on the motor side",
    range: Range::new(0.0, 1e5),
    slider: Slider::linear(0.0, 500.0),
    get: |s| s.plant.viscous_friction_n_s_per_m,
    get_mut: |s| &mut s.plant.viscous_friction_n_s_per_m,
};
/// `plant.dry_friction_n`.
pub const DRY_FRICTION_N: Real<Scenario> = Real {
    path: "plant.dry_friction_n",
    unit: "N",
    doc: "Coulomb (dry) friction fc on the motor side",
    range: Range::new(0.0, 1e5),
    slider: Slider::linear(0.0, 100.0),
    get: |s| s.plant.dry_friction_n,
    get_mut: |s| &mut s.plant.dry_friction_n,
};
/// `plant.force_constant_n_per_a`.
pub const FORCE_CONSTANT_N_PER_A: Real<Scenario> = Real {
    path: "plant.force_constant_n_per_a",
    unit: "N/A",
    doc: "motor force constant kf: force = kf·current",
    range: Range::new(0.01, 1e4),
    slider: Slider::log(1.0, 200.0),
    get: |s| s.plant.force_constant_n_per_a,
    get_mut: |s| &mut s.plant.force_constant_n_per_a,
};
/// `plant.current_limit_a`.
pub const CURRENT_LIMIT_A: Real<Scenario> = Real {
    path: "plant.current_limit_a",
    unit: "A",
    doc: "largest current the drive delivers; the drive clips commands beyond it",
    range: Range::new(0.01, 1e5),
    slider: Slider::log(1.0, 300.0),
    get: |s| s.plant.current_limit_a,
    get_mut: |s| &mut s.plant.current_limit_a,
};
/// `plant.current_loop_bandwidth_hz`.
pub const CURRENT_LOOP_BANDWIDTH_HZ: Optional<Scenario> = Optional {
    path: "plant.current_loop_bandwidth_hz",
    unit: "Hz",
    doc: "bandwidth of the current loop as a first-order lag",
    off: "ideal current loop, as in the paper",
    when_on: 1000.0,
    range: Range::new(1.0, 1e6),
    slider: Slider::log(10.0, 1e4),
    get: |s| s.plant.current_loop_bandwidth_hz,
    get_mut: |s| &mut s.plant.current_loop_bandwidth_hz,
};
/// `plant.encoder_resolution_m`.
pub const ENCODER_RESOLUTION_M: Optional<Scenario> = Optional {
    path: "plant.encoder_resolution_m",
    unit: "m",
    doc: "motor encoder resolution: the measured motor position is rounded to it",
    off: "exact measurement",
    when_on: 1e-6,
    range: Range::new(1e-10, 1e-2),
    slider: Slider::log(1e-8, 1e-4),
    get: |s| s.plant.encoder_resolution_m,
    get_mut: |s| &mut s.plant.encoder_resolution_m,
};

// ---------------------------------------------------------------------------------------------
// model

/// `model.mass_kg`.
pub const MODEL_MASS_KG: Real<Scenario> = Real {
    path: "model.mass_kg",
    unit: "kg",
    doc: "the controllers' total moving mass m_tot (eq. 2); by default m1 + m2",
    range: Range::new(0.1, 2e4),
    slider: Slider::log(0.5, 1000.0),
    get: |s| s.model.mass_kg,
    get_mut: |s| &mut s.model.mass_kg,
};
/// `model.viscous_friction_n_s_per_m`.
pub const MODEL_VISCOUS_FRICTION_N_S_PER_M: Real<Scenario> = Real {
    path: "model.viscous_friction_n_s_per_m",
    unit: "N·s/m",
    doc: "the controllers' viscous friction fv",
    range: Range::new(0.0, 1e5),
    slider: Slider::linear(0.0, 500.0),
    get: |s| s.model.viscous_friction_n_s_per_m,
    get_mut: |s| &mut s.model.viscous_friction_n_s_per_m,
};

// ---------------------------------------------------------------------------------------------
// trajectory

/// `trajectory.profile`.
pub const PROFILE: Value<Scenario> = Value {
    path: "trajectory.profile",
    unit: "-",
    doc: "shape of the move",
    allowed: || names(&Profile::ALL),
    text: |s| ron_text(&s.trajectory.profile),
    assign: |s, v| parse_into(&mut s.trajectory.profile, v),
    check: no_check,
};
/// `trajectory.start_m`.
pub const START_M: Real<Scenario> = Real {
    path: "trajectory.start_m",
    unit: "m",
    doc: "start position",
    range: Range::new(-100.0, 100.0),
    slider: Slider::linear(-1.0, 1.0),
    get: |s| s.trajectory.start_m,
    get_mut: |s| &mut s.trajectory.start_m,
};
/// `trajectory.stroke_m`.
pub const STROKE_M: Real<Scenario> = Real {
    path: "trajectory.stroke_m",
    unit: "m",
    doc: "signed length of the move",
    range: Range::new(-100.0, 100.0).away_from_zero(1e-6),
    slider: Slider::log(1e-3, 3.0),
    get: |s| s.trajectory.stroke_m,
    get_mut: |s| &mut s.trajectory.stroke_m,
};
/// `trajectory.max_velocity_m_per_s`.
pub const MAX_VELOCITY_M_PER_S: Real<Scenario> = Real {
    path: "trajectory.max_velocity_m_per_s",
    unit: "m/s",
    doc: "speed limit vmax (the paper's 120 m/min)",
    range: Range::new(1e-3, 100.0),
    slider: Slider::log(0.05, 10.0),
    get: |s| s.trajectory.max_velocity_m_per_s,
    get_mut: |s| &mut s.trajectory.max_velocity_m_per_s,
};
/// `trajectory.max_acceleration_m_per_s2`.
pub const MAX_ACCELERATION_M_PER_S2: Real<Scenario> = Real {
    path: "trajectory.max_acceleration_m_per_s2",
    unit: "m/s²",
    doc: "acceleration limit amax",
    range: Range::new(1e-3, 1000.0),
    slider: Slider::log(0.1, 100.0),
    get: |s| s.trajectory.max_acceleration_m_per_s2,
    get_mut: |s| &mut s.trajectory.max_acceleration_m_per_s2,
};
/// `trajectory.jerk_time_s`.
pub const JERK_TIME_S: Real<Scenario> = Real {
    path: "trajectory.jerk_time_s",
    unit: "s",
    doc: "duration Tj of each jerk pulse of the bang-bang-jerk profile; 2π/√(k/m2) cancels the \
          load mode (eq. 3)",
    range: Range::new(0.0, 10.0),
    slider: Slider::linear(0.0, 0.3),
    get: |s| s.trajectory.jerk_time_s,
    get_mut: |s| &mut s.trajectory.jerk_time_s,
};

// ---------------------------------------------------------------------------------------------
// tuning

/// `tuning.industrial.kp_per_s`.
pub const INDUSTRIAL_KP_PER_S: Real<Scenario> = Real {
    path: "tuning.industrial.kp_per_s",
    unit: "1/s",
    doc: "industrial position-loop gain kp",
    range: Range::new(0.01, 1e4),
    slider: Slider::log(0.1, 1000.0),
    get: |s| s.tuning.industrial.kp_per_s,
    get_mut: |s| &mut s.tuning.industrial.kp_per_s,
};
/// `tuning.industrial.kv_a_per_m_per_s`.
pub const INDUSTRIAL_KV_A_PER_M_PER_S: Real<Scenario> = Real {
    path: "tuning.industrial.kv_a_per_m_per_s",
    unit: "A/(m/s)",
    doc: "industrial speed-loop gain kv",
    range: Range::new(0.01, 1e6),
    slider: Slider::log(1.0, 1e4),
    get: |s| s.tuning.industrial.kv_a_per_m_per_s,
    get_mut: |s| &mut s.tuning.industrial.kv_a_per_m_per_s,
};
/// `tuning.industrial.integral_time_s`.
pub const INDUSTRIAL_INTEGRAL_TIME_S: Real<Scenario> = Real {
    path: "tuning.industrial.integral_time_s",
    unit: "s",
    doc: "industrial speed-loop integral time τv",
    range: Range::new(1e-4, 100.0),
    slider: Slider::log(1e-4, 1.0),
    get: |s| s.tuning.industrial.integral_time_s,
    get_mut: |s| &mut s.tuning.industrial.integral_time_s,
};
/// `tuning.industrial.velocity_feedforward`.
pub const INDUSTRIAL_VELOCITY_FEEDFORWARD: Flag<Scenario> = Flag {
    path: "tuning.industrial.velocity_feedforward",
    doc: "add the planner's speed to the industrial speed reference",
    get: |s| s.tuning.industrial.velocity_feedforward,
    get_mut: |s| &mut s.tuning.industrial.velocity_feedforward,
};
/// `tuning.industrial.acceleration_feedforward`.
pub const INDUSTRIAL_ACCELERATION_FEEDFORWARD: Flag<Scenario> = Flag {
    path: "tuning.industrial.acceleration_feedforward",
    doc: "add the current for the planner's acceleration and speed on the rigid model",
    get: |s| s.tuning.industrial.acceleration_feedforward,
    get_mut: |s| &mut s.tuning.industrial.acceleration_feedforward,
};
/// `tuning.cascaded.speed_loop_time_constant`.
pub const SPEED_LOOP_TIME_CONSTANT: Value<Scenario> = Value {
    path: "tuning.cascaded.speed_loop_time_constant",
    unit: "-",
    doc: "the speed-loop time constant τ the cascade's position PFC assumes (eq. 15)",
    allowed: || {
        names(&[
            SpeedLoopTimeConstant::FromDesign,
            SpeedLoopTimeConstant::ClrtOverThree,
        ])
    },
    text: |s| ron_text(&s.tuning.cascaded.speed_loop_time_constant),
    assign: |s, v| parse_into(&mut s.tuning.cascaded.speed_loop_time_constant, v),
    check: no_check,
};
/// `tuning.composite.kp_per_s`.
pub const COMPOSITE_KP_PER_S: Real<Scenario> = Real {
    path: "tuning.composite.kp_per_s",
    unit: "1/s",
    doc: "composite position-loop gain kp",
    range: Range::new(0.01, 1e4),
    slider: Slider::log(0.1, 1000.0),
    get: |s| s.tuning.composite.kp_per_s,
    get_mut: |s| &mut s.tuning.composite.kp_per_s,
};
/// `tuning.composite.velocity_feedforward`.
pub const COMPOSITE_VELOCITY_FEEDFORWARD: Flag<Scenario> = Flag {
    path: "tuning.composite.velocity_feedforward",
    doc: "add the planner's speed to the composite speed reference",
    get: |s| s.tuning.composite.velocity_feedforward,
    get_mut: |s| &mut s.tuning.composite.velocity_feedforward,
};
/// `expected`.
pub const EXPECTED: Value<Scenario> = Value {
    path: "expected",
    unit: "-",
    doc: "metrics `check` expects, by key: `{\"cycle_time_s\": (value: 0.95, tolerance: 1e-3)}`",
    allowed: || {
        format!(
            "keys {}; values -1e6 to 1e6, tolerances 0 to 1e6",
            METRIC_KEYS.join(", ")
        )
    },
    text: |s| {
        if s.expected.is_empty() {
            "{}".to_owned()
        } else {
            ron_text(&s.expected)
        }
    },
    assign: |s, v| parse_into(&mut s.expected, v),
    check: |s, _, _| expected::validate(&s.expected),
};

// ---------------------------------------------------------------------------------------------
// The fields of every PFC tuning.

/// `clrt_s` of a PFC tuning.
pub const CLRT_S: Real<PfcTuning> = Real {
    path: "clrt_s",
    unit: "s",
    doc: "closed-loop rise time: α = exp(−3·Te/CLRT) (eq. 13)",
    range: Range::from_sample_times(2.0, 10.0),
    slider: Slider::log(1e-3, 1.0),
    get: |t| t.clrt_s,
    get_mut: |t| &mut t.clrt_s,
};
/// `integral_gain` of a PFC tuning.
pub const INTEGRAL_GAIN: Real<PfcTuning> = Real {
    path: "integral_gain",
    unit: "1/s",
    doc: "integral action on the tracking error, 0 for none",
    range: Range::new(0.0, 1e6),
    slider: Slider::linear(0.0, 100.0),
    get: |t| t.integral_gain,
    get_mut: |t| &mut t.integral_gain,
};
/// `coincidence` of a PFC tuning.
pub const COINCIDENCE: Value<PfcTuning> = Value {
    path: "coincidence",
    unit: "-",
    doc: "coincidence points: eq. 14's [CLRT/3, CLRT/2, CLRT]/Te, or explicit sample counts",
    allowed: || {
        format!(
            "`RuleOfThumb`, or `Samples([h1, …])`: 1 to {MAX_POINTS} strictly increasing sample \
             counts from 1 to {MAX_POINT_SAMPLES}"
        )
    },
    text: |t| ron_text(&t.coincidence),
    assign: |t, v| parse_into(&mut t.coincidence, v),
    check: |t, ctx, path| check_points(&t.points(ctx.te_s), path),
};
/// `base_functions` of a PFC tuning.
pub const BASE_FUNCTIONS: Count<PfcTuning> = Count {
    path: "base_functions",
    doc: "number of polynomial base functions nB (eq. 7)",
    min: 1,
    // MAX_BASE_FUNCTIONS is 3, well within a u8.
    max: MAX_BASE_FUNCTIONS as u8,
    at_most_points: true,
    get: |t| t.base_functions,
    get_mut: |t| &mut t.base_functions,
};
/// `setpoint` of a PFC tuning.
pub const SETPOINT: Value<PfcTuning> = Value {
    path: "setpoint",
    unit: "-",
    doc: "future set-point: the planner's exact values, or eq. 10-12's polynomial of degree d",
    allowed: || format!("`Exact`, or `Polynomial(d)` with d from 0 to {MAX_SETPOINT_DEGREE}"),
    text: |t| ron_text(&t.setpoint),
    assign: |t, v| parse_into(&mut t.setpoint, v),
    check: |t, _, path| match t.setpoint {
        SetpointHandling::Exact => Ok(()),
        SetpointHandling::Polynomial(d) => {
            check_count(path, usize::from(d), 0, usize::from(MAX_SETPOINT_DEGREE)).map(|_| ())
        }
    },
};

fn check_points(points: &[u32], path: &str) -> Result<(), ScenarioError> {
    check_count(path, points.len(), 1, MAX_POINTS)?;
    let increasing = points.windows(2).all(|w| w[0] < w[1]);
    if !increasing
        || points.first().is_some_and(|&p| p == 0)
        || points.last().is_some_and(|&p| p > MAX_POINT_SAMPLES)
    {
        return Err(ScenarioError::OutOfRange {
            field: path.to_owned(),
            value: format!("{points:?}"),
            allowed: format!(
                "1 to {MAX_POINTS} strictly increasing sample counts from 1 to {MAX_POINT_SAMPLES}"
            ),
        });
    }
    Ok(())
}

/// The fields of a PFC tuning, in the order they are checked (the base functions after the
/// points they depend on).
pub const PFC_FIELDS: &[Field<PfcTuning>] = &[
    Field::Real(&CLRT_S),
    Field::Real(&INTEGRAL_GAIN),
    Field::Value(&COINCIDENCE),
    Field::Count(&BASE_FUNCTIONS),
    Field::Value(&SETPOINT),
];

/// `tuning.pfc`: the global PFC on the rigid model.
pub const TUNING_PFC: PfcLoop = PfcLoop {
    path: "tuning.pfc",
    get: |s| &s.tuning.pfc,
    get_mut: |s| &mut s.tuning.pfc,
};
/// `tuning.cascaded.position`: the cascade's position PFC on eq. 15.
pub const CASCADED_POSITION: PfcLoop = PfcLoop {
    path: "tuning.cascaded.position",
    get: |s| &s.tuning.cascaded.position,
    get_mut: |s| &mut s.tuning.cascaded.position,
};
/// `tuning.cascaded.speed`: the cascade's speed PFC on the rigid speed model.
pub const CASCADED_SPEED: PfcLoop = PfcLoop {
    path: "tuning.cascaded.speed",
    get: |s| &s.tuning.cascaded.speed,
    get_mut: |s| &mut s.tuning.cascaded.speed,
};
/// `tuning.composite.speed`: the composite strategy's speed PFC.
pub const COMPOSITE_SPEED: PfcLoop = PfcLoop {
    path: "tuning.composite.speed",
    get: |s| &s.tuning.composite.speed,
    get_mut: |s| &mut s.tuning.composite.speed,
};

/// Every field, in the order of the checks: the version first, then the sample time (the
/// rise times' bound), the plant, the model, the move, the tunings, the expected metrics.
pub const TABLE: &[Group] = &[
    Group::Fields(&[
        Field::Value(&VERSION),
        Field::Value(&NAME),
        Field::Value(&STRATEGY),
        Field::Real(&SAMPLE_TIME_S),
        Field::Real(&SETTLING_WINDOW_S),
        Field::Real(&POSITION_TOLERANCE_M),
        Field::Real(&OVERSHOOT_SPEC_M),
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
        Field::Real(&MODEL_MASS_KG),
        Field::Real(&MODEL_VISCOUS_FRICTION_N_S_PER_M),
        Field::Value(&PROFILE),
        Field::Real(&START_M),
        Field::Real(&STROKE_M),
        Field::Real(&MAX_VELOCITY_M_PER_S),
        Field::Real(&MAX_ACCELERATION_M_PER_S2),
        Field::Real(&JERK_TIME_S),
        Field::Real(&INDUSTRIAL_KP_PER_S),
        Field::Real(&INDUSTRIAL_KV_A_PER_M_PER_S),
        Field::Real(&INDUSTRIAL_INTEGRAL_TIME_S),
        Field::Flag(&INDUSTRIAL_VELOCITY_FEEDFORWARD),
        Field::Flag(&INDUSTRIAL_ACCELERATION_FEEDFORWARD),
    ]),
    Group::Pfc(&TUNING_PFC),
    Group::Fields(&[Field::Value(&SPEED_LOOP_TIME_CONSTANT)]),
    Group::Pfc(&CASCADED_POSITION),
    Group::Pfc(&CASCADED_SPEED),
    Group::Fields(&[
        Field::Real(&COMPOSITE_KP_PER_S),
        Field::Flag(&COMPOSITE_VELOCITY_FEEDFORWARD),
    ]),
    Group::Pfc(&COMPOSITE_SPEED),
    Group::Fields(&[Field::Value(&EXPECTED)]),
];

#[cfg(test)]
mod tests {
    use super::*;

    /// The leaf paths of a JSON tree; an enum with data (a one-key object named by its
    /// variant) and the map of expected metrics count as leaves.
    fn leaves(path: &str, value: &serde_json::Value, out: &mut Vec<String>) {
        let variant = |map: &serde_json::Map<String, serde_json::Value>| {
            map.len() == 1 && map.keys().all(|k| k.starts_with(char::is_uppercase))
        };
        match value {
            serde_json::Value::Object(map) if path != "expected" && !variant(map) => {
                for (k, v) in map {
                    leaves(&join(path, k), v, out);
                }
            }
            _ => out.push(path.to_owned()),
        }
    }

    #[test]
    fn every_scenario_field_is_in_the_schema() {
        let mut s = Scenario::default();
        s.expected.insert(
            "cycle_time_s".to_owned(),
            expected::Expected {
                value: 1.0,
                tolerance: 0.1,
            },
        );
        let tree = serde_json::to_value(&s).expect("a scenario is plain data");
        let mut fields = Vec::new();
        leaves("", &tree, &mut fields);
        fields.sort();
        let mut schema: Vec<String> = entries().iter().map(Entry::path).collect();
        schema.sort();
        assert_eq!(fields, schema, "one schema entry per scenario field");
    }

    #[test]
    fn schema_paths_are_unique() {
        let mut paths: Vec<String> = entries().iter().map(Entry::path).collect();
        let count = paths.len();
        paths.sort();
        paths.dedup();
        assert_eq!(paths.len(), count, "no path twice");
    }

    #[test]
    fn the_defaults_pass_the_checks_and_lie_within_their_sliders() {
        let s = Scenario::default();
        assert_eq!(check(&s), Ok(()), "the default scenario is valid");
        for e in entries() {
            let Some((range, slider)) = e.range().zip(e.slider()) else {
                continue;
            };
            let (min, max) = range.limits(s.simulation.sample_time_s);
            assert!(
                min <= slider.min_si && slider.max_si <= max && slider.min_si < slider.max_si,
                "{}: the slider lies within the allowed range",
                e.path()
            );
            if slider.scale == Scale::Log {
                assert!(
                    slider.min_si > 0.0,
                    "{}: a log slider starts above 0",
                    e.path()
                );
            }
            if let Some(on) = e.when_on() {
                assert!(
                    (min..=max).contains(&on),
                    "{}: the on value is allowed",
                    e.path()
                );
            }
        }
    }

    #[test]
    fn a_rise_time_bound_follows_the_sample_time() {
        let mut s = Scenario::default();
        s.simulation.sample_time_s = 1e-3;
        s.tuning.cascaded.speed.clrt_s = 1.5e-3;
        let err = check(&s).expect_err("CLRT below 2·Te");
        assert_eq!(
            err.to_string(),
            "tuning.cascaded.speed.clrt_s = 0.0015 is out of range (allowed: 0.002 to 10 s)",
            "the bound is 2·Te"
        );
    }

    #[test]
    fn a_stroke_next_to_zero_is_refused_with_the_gap() {
        let mut s = Scenario::default();
        s.trajectory.stroke_m = 1e-7;
        assert_eq!(
            check(&s).expect_err("no length").to_string(),
            "trajectory.stroke_m = 0.0000001 is out of range (allowed: -100 to 100 m, at least \
             1e-6 m away from 0)",
            "same text as before the schema"
        );
    }

    #[test]
    fn nearest_paths_of_a_typo_include_the_field_meant() {
        assert!(
            nearest("plant.m1kg").contains(&"plant.m1_kg".to_owned()),
            "{:?}",
            nearest("plant.m1kg")
        );
        assert!(
            nearest("tuning.pfc.clrt").contains(&"tuning.pfc.clrt_s".to_owned()),
            "{:?}",
            nearest("tuning.pfc.clrt")
        );
    }

    #[test]
    fn table_numbers_are_short() {
        assert_eq!(
            [1e4, 1.27e5, 5e-4, 0.05, 0.07884, -100.0, 0.0, 1e-3, 0.01].map(number),
            [
                "1e4", "1.27e5", "5e-4", "0.05", "0.07884", "-100", "0", "1e-3", "0.01"
            ],
            "short forms"
        );
    }
}
