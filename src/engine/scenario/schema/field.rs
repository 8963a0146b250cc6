//! The kinds of field a [schema](super) row describes (a real number, an optional one, a count,
//! a switch, any other value) and their allowed ranges and sliders. A row with its place in the
//! scenario is an [`Entry`](super::Entry); the rows themselves are the schema's table.

use crate::engine::error::{ScenarioError, check_count, check_range};

/// One end of an allowed range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// A fixed value, in the field's unit.
    Value(f64),
    /// A multiple of the sample time `simulation.sample_time_s` \[s].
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
    /// The scenario's sample time `Te` \[s].
    pub te_s: f64,
    /// The number of coincidence points of the PFC tuning the field belongs to, if it does.
    pub points: Option<usize>,
    /// Whether that tuning's model integrates (a position loop's), if the field belongs to one.
    pub integrating: Option<bool>,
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

    pub(super) fn check(
        &self,
        section: &S,
        ctx: &Context,
        path: &str,
    ) -> Result<(), ScenarioError> {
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

    pub(super) fn assign(&self, section: &mut S, text: &str) -> Result<(), String> {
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

    pub(super) fn text(&self, section: &S) -> String {
        match self {
            Self::Real(f) => number((f.get)(section)),
            Self::Optional(f) => (f.get)(section).map_or_else(|| "None".to_owned(), number),
            Self::Count(f) => (f.get)(section).to_string(),
            Self::Flag(f) => (f.get)(section).to_string(),
            Self::Value(f) => (f.text)(section),
        }
    }

    pub(super) fn default_text(&self, section: &S) -> String {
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

    pub(super) fn allowed_text(&self) -> String {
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

/// `section.name`, or `name` alone for the scenario itself.
#[must_use]
pub fn join(section: &str, name: &str) -> String {
    if section.is_empty() {
        name.to_owned()
    } else {
        format!("{section}.{name}")
    }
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
