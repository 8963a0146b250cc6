//! The hover read-out of a plot: each shown trace (the visible runs, the pinned ones drawn, the
//! reference in the position views, the measured trace) read at the pointer's time, interpolated
//! between its two samples around it, as precise as the plot's span can tell. Never the
//! pointer's height.

use super::series::{SampleFn, measured_value, shows_reference, value};
use super::{Inputs, Kind};
use crate::engine::run::SimResult;
use crate::gui::persisted::ViewState;
use crate::gui::widgets::decimals_for;

/// One shown trace, to read its value at any time of its samples.
pub(super) struct Reading<'a> {
    name: String,
    t_s: &'a [f64],
    value: SampleFn<'a>,
}

impl Reading<'_> {
    /// The trace's value at `t` \[s], interpolated linearly between its two samples around `t`;
    /// `None` outside its samples.
    fn at(&self, t: f64) -> Option<f64> {
        let (first, last) = (*self.t_s.first()?, *self.t_s.last()?);
        if !(first..=last).contains(&t) {
            return None;
        }
        let after = self.t_s.partition_point(|&x| x <= t);
        let Some(&t1) = self.t_s.get(after) else {
            return Some((self.value)(self.t_s.len() - 1));
        };
        let before = after.saturating_sub(1);
        let t0 = self.t_s[before];
        let (v0, v1) = ((self.value)(before), (self.value)(after));
        let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
        Some(v0 + w * (v1 - v0))
    }
}

/// The traces a plot shows, as the hover read-out reads them: the visible strategies' runs,
/// their pinned runs that are drawn, the reference in the position views, the measured trace.
pub(super) fn readings<'a>(
    kind: Kind,
    inputs: &'a Inputs<'a>,
    view: &'a ViewState,
) -> Vec<Reading<'a>> {
    let runs = inputs.runs;
    let run = |r: &'a SimResult, name: String| Reading {
        name,
        t_s: &r.traces.t_s,
        value: Box::new(move |n| value(kind, view, &r.traces, r.target_m, n)),
    };
    let mut out: Vec<Reading<'a>> = view
        .visible
        .iter()
        .filter_map(|&s| runs.result(s).map(|r| run(r, s.label().to_owned())))
        .collect();
    if let Some((pinned, changed)) = inputs.pinned {
        out.extend(
            view.visible
                .iter()
                .filter(|s| changed.contains(s))
                .filter_map(|&s| {
                    let r = pinned.result(s)?;
                    Some(run(r, format!("{} (pinned)", s.label())))
                }),
        );
    }
    if let (Some(r), true) = (runs.results.first(), shows_reference(kind, view)) {
        let t = &r.traces;
        out.push(Reading {
            name: "reference".to_owned(),
            t_s: &t.t_s,
            value: Box::new(move |n| t.ref_pos_m[n] * 1e3),
        });
    }
    if let Some(m) = inputs.measured
        && let Some(value) = measured_value(kind, view, &m.trace, &inputs.planner)
    {
        out.push(Reading {
            name: "measured".to_owned(),
            t_s: &m.trace.t_s,
            value,
        });
    }
    out
}

/// The hover read-out at time `t`: each shown trace's value there, or `None` when no trace has
/// samples at `t`.
pub(super) fn readout(
    shown: &[Reading<'_>],
    t: f64,
    (x_span, y_span): (f64, f64),
    (y_name, y_unit): (&str, &str),
) -> Option<String> {
    let lines: Vec<String> = shown
        .iter()
        .filter_map(|r| {
            let v = r.at(t)?;
            Some(format!("{}: {} {y_unit}", r.name, reading(v, y_span)))
        })
        .collect();
    if lines.is_empty() {
        return None;
    }
    Some(format!(
        "{y_name} at t = {} s\n{}",
        reading(t, x_span),
        lines.join("\n")
    ))
}

/// A value as precise as a plot showing `span` of it can tell (about 1/500 of it).
fn reading(v: f64, span: f64) -> String {
    let decimals = decimals_for(span / 500.0);
    format!("{v:.decimals$}")
}
