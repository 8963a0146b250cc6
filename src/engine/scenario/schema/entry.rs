//! A row of the schema's table with its place in the scenario ([`Entry`]): a field of the
//! scenario itself, a field of one PFC tuning ([`PfcLoop`]), or one strategy's drive filters;
//! and the runs of rows the table is made of ([`Group`]). What each kind of field allows is
//! `field`'s; the rows themselves are the schema's table.

use super::field::{Context, Field, Number, Range, Slider, join};
use super::filters::{self, filters_path};
use crate::engine::control::pfc::PfcTuning;
use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::scenario::Scenario;

/// Where one PFC tuning sits in the scenario; its fields are [`PFC_FIELDS`](super::PFC_FIELDS).
pub struct PfcLoop {
    /// The tuning's path, e.g. `tuning.cascaded.speed`.
    pub path: &'static str,
    /// The tuning.
    pub get: fn(&Scenario) -> &PfcTuning,
    /// The tuning, to edit it.
    pub get_mut: fn(&mut Scenario) -> &mut PfcTuning,
    /// Whether its model integrates: a position loop's (a speed loop's model is first order).
    pub integrating: bool,
}

/// A run of rows of the table.
pub enum Group {
    /// Fields of the scenario.
    Fields(&'static [Field<Scenario>]),
    /// The fields of one PFC tuning.
    Pfc(&'static PfcLoop),
    /// Every strategy's drive filters, one row each in [`Strategy::ALL`]'s order.
    Filters,
}

/// One row of the table: a field with its place.
#[derive(Clone, Copy)]
pub enum Entry {
    /// A field of the scenario.
    Scenario(Field<Scenario>),
    /// A field of one PFC tuning.
    Pfc(&'static PfcLoop, Field<PfcTuning>),
    /// A strategy's drive filters, `tuning.filters.<key>`.
    Filters(Strategy),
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
            Self::Filters(s) => filters_path(*s),
        }
    }

    /// The unit column: the SI unit, `-`, `bool` or `text`.
    #[must_use]
    pub fn unit(&self) -> &'static str {
        match self {
            Self::Scenario(f) => f.unit(),
            Self::Pfc(_, f) => f.unit(),
            Self::Filters(_) => "list",
        }
    }

    /// The one-line doc.
    #[must_use]
    pub fn doc(&self) -> String {
        match self {
            Self::Scenario(f) => f.doc().to_owned(),
            Self::Pfc(_, f) => f.doc().to_owned(),
            Self::Filters(s) => filters::doc(*s),
        }
    }

    /// The values allowed, in words (the table's column).
    #[must_use]
    pub fn allowed(&self) -> String {
        match self {
            Self::Scenario(f) => f.allowed_text(),
            Self::Pfc(_, f) => f.allowed_text(),
            Self::Filters(_) => filters::allowed(),
        }
    }

    /// The default value, in words: the one of [`Scenario::default`].
    #[must_use]
    pub fn default_text(&self) -> String {
        let defaults = Scenario::default();
        match self {
            Self::Scenario(f) => f.default_text(&defaults),
            Self::Pfc(l, f) => f.default_text((l.get)(&defaults)),
            Self::Filters(s) => format!("`{}`", filters::text(&defaults, *s)),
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
            Self::Filters(_) => None,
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
            Self::Filters(_) => None,
        }
    }

    /// The value of a switch in `scenario`; `None` for the other fields.
    #[must_use]
    pub fn flag(&self, scenario: &Scenario) -> Option<bool> {
        match self {
            Self::Scenario(f) => flag_of(*f, scenario),
            Self::Pfc(l, f) => flag_of(*f, (l.get)(scenario)),
            Self::Filters(_) => None,
        }
    }

    /// Sets a numeric field (switching an optional one on); `false` for the other fields.
    pub fn set_number(&self, scenario: &mut Scenario, value: f64) -> bool {
        match self {
            Self::Scenario(f) => set_number(*f, scenario, value),
            Self::Pfc(l, f) => set_number(*f, (l.get_mut)(scenario), value),
            Self::Filters(_) => false,
        }
    }

    /// Sets a switch; `false` for the other fields.
    pub fn set_flag(&self, scenario: &mut Scenario, on: bool) -> bool {
        match self {
            Self::Scenario(f) => set_flag(*f, scenario, on),
            Self::Pfc(l, f) => set_flag(*f, (l.get_mut)(scenario), on),
            Self::Filters(_) => false,
        }
    }

    /// Switches an optional field off; `false` for the other fields.
    pub fn switch_off(&self, scenario: &mut Scenario) -> bool {
        match self {
            Self::Scenario(f) => switch_off(*f, scenario),
            Self::Pfc(l, f) => switch_off(*f, (l.get_mut)(scenario)),
            Self::Filters(_) => false,
        }
    }

    /// Checks the field's value in `scenario`.
    ///
    /// # Errors
    /// The field's error, naming its path, the value and what is allowed.
    pub fn check(&self, scenario: &Scenario) -> Result<(), ScenarioError> {
        let te_s = scenario.simulation.sample_time_s;
        match self {
            Self::Scenario(f) => f.check(
                scenario,
                &Context {
                    te_s,
                    points: None,
                    integrating: None,
                },
                f.path(),
            ),
            Self::Pfc(l, f) => {
                let tuning = (l.get)(scenario);
                let ctx = Context {
                    te_s,
                    points: Some(tuning.points(te_s).len()),
                    integrating: Some(l.integrating),
                };
                f.check(tuning, &ctx, f.path())
                    .map_err(|e| e.rename_field(|name| join(l.path, name)))
            }
            Self::Filters(s) => filters::check(scenario, *s, &filters_path(*s)),
        }
    }

    /// The field's value in `scenario` as the table writes it (`2`, `1e-3`, `true`, `None`,
    /// RON text for the other fields), in its SI unit.
    #[must_use]
    pub fn text(&self, scenario: &Scenario) -> String {
        match self {
            Self::Scenario(f) => f.text(scenario),
            Self::Pfc(l, f) => f.text((l.get)(scenario)),
            Self::Filters(s) => filters::text(scenario, *s),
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
            Self::Filters(s) => filters::assign(scenario, *s, text),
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

fn flag_of<S>(field: Field<S>, section: &S) -> Option<bool> {
    match field {
        Field::Flag(f) => Some((f.get)(section)),
        Field::Real(_) | Field::Optional(_) | Field::Count(_) | Field::Value(_) => None,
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
