//! The schema's rows of the drive filters: one per strategy of [`Strategy::ALL`],
//! `tuning.filters.<key>` ([`filters_path`], [`Entry::Filters`](super::Entry::Filters)), whose
//! doc and speed check are what the strategy's descriptor says of them ([`FiltersRow`]); the notch
//! placement's phase budget ([`PHASE_BUDGET_DEG`]); and what
//! a filter's numbers are and allow ([`filter_numbers`]), which the check and the window's filter
//! editor share. Rows and checks only; the filters themselves are `engine::control::filter`'s,
//! their file form `engine::scenario::filters`'.

use super::{Range, Real, Slider, join, parse_into, ron_text};
use crate::engine::control::filter::{DriveFilter, FilterConfig, FilterPlace, MAX_SECTIONS};
use crate::engine::control::strategy::{
    FILTERS_SECTION, MAX_PHASE_BUDGET_DEG, Strategy, UNREAD_SPEED,
};
use crate::engine::error::{ScenarioError, check_count, check_range};
use crate::engine::scenario::Scenario;

/// What the row of a strategy's drive filters (`tuning.filters.<key>`, one row per strategy of
/// [`Strategy::ALL`]) says of it: its descriptor's `filters`.
pub struct FiltersRow {
    /// Whose filters they are, in the row's doc: `the industrial cascade's speed loop`.
    pub whose: &'static str,
    /// Whether its law reads a measured speed in the scenario; where it does not, the check
    /// refuses a filter on the speed feedback.
    pub reads_speed: fn(&Scenario) -> bool,
}

/// `tuning.filters.phase_budget_deg`: the most phase a placed notch may cost at the loop's
/// crossover ([`FiltersConfig::phase_budget_deg`](crate::engine::control::strategy::FiltersConfig::phase_budget_deg)).
pub const PHASE_BUDGET_DEG: Real<Scenario> = Real {
    path: "tuning.filters.phase_budget_deg",
    unit: "deg",
    doc: "the most phase a notch placed by Place notches (`stability --place-notches`) may cost at the loop's crossover; a mode whose notch would cost more gets none, and the placement says what it would cost",
    range: Range::new(0.0, MAX_PHASE_BUDGET_DEG),
    slider: Slider::linear(0.0, 60.0),
    get: |s| s.tuning.filters.phase_budget_deg,
    get_mut: |s| &mut s.tuning.filters.phase_budget_deg,
};

/// The path of `strategy`'s drive filters, `tuning.filters.<key>` (its descriptor's key).
#[must_use]
pub fn filters_path(strategy: Strategy) -> String {
    join(FILTERS_SECTION, strategy.key())
}

/// The doc of `strategy`'s filters' row, naming whose they are ([`FiltersRow::whose`]).
pub(super) fn doc(strategy: Strategy) -> String {
    format!(
        "the drive filters of {}, in the order the signal passes them: `[(place: CurrentSetpoint, \
         filter: Notch(frequency_hz: 40, depth: 0.1, width_hz: 20))]`; `place` SpeedFeedback or \
         CurrentSetpoint, `filter` Notch, LowPass(frequency_hz, damping_ratio) or \
         Biquad(numerator_hz, numerator_damping, denominator_hz, denominator_damping), \
         discretised by the bilinear transform pre-warped at its frequency",
        strategy.descriptor().filters.whose
    )
}

/// `strategy`'s filters in `scenario`, as RON text.
pub(super) fn text(scenario: &Scenario, strategy: Strategy) -> String {
    ron_text(&scenario.tuning.filters.of(strategy))
}

/// Sets `strategy`'s filters in `scenario` from `text` (JSON or RON), unchecked.
pub(super) fn assign(
    scenario: &mut Scenario,
    strategy: Strategy,
    text: &str,
) -> Result<(), String> {
    parse_into(scenario.tuning.filters.of_mut(strategy), text)
}

/// Judges `strategy`'s filters in `scenario` (at its sample time, a speed filter only where its
/// law reads a speed: [`FiltersRow::reads_speed`]), naming `path[i].field` for a wrong one.
pub(super) fn check(
    scenario: &Scenario,
    strategy: Strategy,
    path: &str,
) -> Result<(), ScenarioError> {
    let FiltersRow { reads_speed, .. } = strategy.descriptor().filters;
    check_filters(
        scenario.tuning.filters.of(strategy),
        scenario.simulation.sample_time_s,
        reads_speed(scenario),
        path,
    )
}

/// The highest filter frequency as a fraction of the sampling frequency `1/Te` (0.9 of the
/// Nyquist frequency, where the pre-warping's tangent stays finite).
pub const FILTER_MAX_FREQUENCY_PER_SAMPLING: f64 = 0.45;

/// What a strategy's filters allow, in words.
pub(super) fn allowed() -> String {
    format!(
        "at most {MAX_SECTIONS} sections; every frequency 0.1 Hz to \
         {FILTER_MAX_FREQUENCY_PER_SAMPLING}/Te (0.9 × Nyquist); a notch's depth 0 to 1 and \
         width 0.01 Hz to 4 × its frequency; damping ratios 0.05 to 5 (a biquad's numerator's 0 to 5)"
    )
}

/// Judges `filters` at sample time `te_s` \[s] of a controller that reads a measured speed or
/// not (`reads_speed`), naming `path[i].field` for a wrong one.
fn check_filters(
    filters: &[DriveFilter],
    te_s: f64,
    reads_speed: bool,
    path: &str,
) -> Result<(), ScenarioError> {
    check_count(path, filters.len(), 0, MAX_SECTIONS)?;
    if let Some(i) = filters
        .iter()
        .position(|f| f.place == FilterPlace::SpeedFeedback)
        .filter(|_| !reads_speed)
    {
        return Err(ScenarioError::Inconsistent {
            field: format!("{path}[{i}].place"),
            message: UNREAD_SPEED.to_owned(),
        });
    }
    for (i, f) in filters.iter().enumerate() {
        let mut filter = f.filter.clone();
        for n in filter_numbers(&mut filter, te_s) {
            let name = format!("{path}[{i}].{}", n.field);
            check_range(&name, *n.value, n.range.0, n.range.1, n.unit)?;
        }
    }
    Ok(())
}

/// One number of a drive filter: its field, a short name and its unit for a front end, its
/// value, and the range the check allows.
pub struct FilterNumber<'a> {
    /// The field's name (`frequency_hz`).
    pub field: &'static str,
    /// A short name (`f`, `depth`).
    pub name: &'static str,
    /// Its unit (`Hz`, or empty).
    pub unit: &'static str,
    /// What it is, in a few words.
    pub doc: &'static str,
    /// The value.
    pub value: &'a mut f64,
    /// The smallest and largest value allowed.
    pub range: (f64, f64),
}

/// What each number of a filter is: its field, short name, unit and a few words.
const FILTER_FIELDS: [(&str, &str, &str, &str); 9] = [
    ("frequency_hz", "f", "Hz", "the filter's frequency"),
    (
        "depth",
        "depth",
        "",
        "the notch's gain at its frequency (0.1: −20 dB)",
    ),
    (
        "width_hz",
        "width",
        "Hz",
        "the notch poles' half-power width",
    ),
    (
        "damping_ratio",
        "ζ",
        "",
        "damping ratio (0.707: Butterworth)",
    ),
    (
        "numerator_hz",
        "fn",
        "Hz",
        "the numerator's natural frequency",
    ),
    (
        "numerator_damping",
        "ζn",
        "",
        "the numerator's damping ratio",
    ),
    (
        "denominator_hz",
        "fd",
        "Hz",
        "the denominator's natural frequency",
    ),
    (
        "denominator_damping",
        "ζd",
        "",
        "the denominator's damping ratio",
    ),
    ("", "", "", ""),
];

/// The numbers of `filter` with the ranges allowed at sample time `te_s` \[s], in their order.
pub fn filter_numbers(filter: &mut FilterConfig, te_s: f64) -> Vec<FilterNumber<'_>> {
    let top_hz = FILTER_MAX_FREQUENCY_PER_SAMPLING / te_s;
    let number = |field: &str, value, range| {
        let (field, name, unit, doc) = FILTER_FIELDS
            .into_iter()
            .find(|f| f.0 == field)
            .unwrap_or(FILTER_FIELDS[8]);
        FilterNumber {
            field,
            name,
            unit,
            doc,
            value,
            range,
        }
    };
    let damping = (0.05, 5.0);
    match filter {
        FilterConfig::Notch {
            frequency_hz,
            depth,
            width_hz,
        } => {
            let widest = 4.0 * *frequency_hz;
            vec![
                number("frequency_hz", frequency_hz, (0.1, top_hz)),
                number("depth", depth, (0.0, 1.0)),
                number("width_hz", width_hz, (0.01, widest)),
            ]
        }
        FilterConfig::LowPass {
            frequency_hz,
            damping_ratio,
        } => vec![
            number("frequency_hz", frequency_hz, (0.1, top_hz)),
            number("damping_ratio", damping_ratio, damping),
        ],
        FilterConfig::Biquad {
            numerator_hz,
            numerator_damping,
            denominator_hz,
            denominator_damping,
        } => vec![
            number("numerator_hz", numerator_hz, (0.1, top_hz)),
            number("numerator_damping", numerator_damping, (0.0, 5.0)),
            number("denominator_hz", denominator_hz, (0.1, top_hz)),
            number("denominator_damping", denominator_damping, damping),
        ],
    }
}
