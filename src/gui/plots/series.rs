//! What a plot draws, prepared once and cached: the decimated lines of the visible strategies'
//! runs, their pinned runs, the reference and the measured trace in the plot's view and unit, the
//! marks (cycle times, end of move, tolerance band, current limit) and the settling window's
//! bounds; and the min/max decimation to the plot's pixel width. Not the drawing.

use std::hash::{DefaultHasher, Hash as _, Hasher as _};

use egui::Color32;
use egui_plot::{PlotBounds, PlotPoint};

use super::{Inputs, Kind, Prepared, Series};
use crate::engine::identification::MeasuredTrace;
use crate::engine::model::trajectory::Trajectory;
use crate::engine::run::{SimResult, Traces};
use crate::gui::persisted::{LoadView, MotorView, TimeWindow, ViewState};
use crate::gui::simulator::RunSet;
use crate::gui::widgets::strategy_color;

/// Extra samples kept outside the visible range so that resetting the view still sees all data.
const OUTSIDE_BUCKETS: usize = 100;

/// The share of the after-move time shown before the end of the move in the settling window.
const SETTLING_LEAD: f64 = 0.1;

/// What plot `kind`'s prepared series depend on, hashed: the runs, the pinned ones drawn, the
/// measured trace, the view, the visible range and the plot's width.
pub(super) fn cache_key(
    kind: Kind,
    inputs: &Inputs<'_>,
    view: &ViewState,
    range: Option<[f64; 2]>,
    width: f32,
) -> u64 {
    let Inputs {
        runs,
        pinned,
        measured,
        ..
    } = *inputs;
    let mut h = DefaultHasher::new();
    kind.hash(&mut h);
    runs.id.hash(&mut h);
    pinned.map(|(p, changed)| (p.id, changed)).hash(&mut h);
    measured.map(|m| m.id).hash(&mut h);
    view.visible.hash(&mut h);
    view.motor.hash(&mut h);
    view.load.hash(&mut h);
    view.window.hash(&mut h);
    range.map(|r| (r[0].to_bits(), r[1].to_bits())).hash(&mut h);
    (width as u32).hash(&mut h);
    // 0 is the "nothing prepared" key.
    h.finish().max(1)
}

/// Whether plot `kind` shows the planned move: in the position views.
pub(super) fn shows_reference(kind: Kind, view: &ViewState) -> bool {
    matches!(
        (kind, view.motor, view.load),
        (Kind::Motor, MotorView::Position, _) | (Kind::Load, _, LoadView::Position)
    )
}

/// The value plotted at sample `n` of a run, in the plot's unit.
pub(super) fn value(kind: Kind, view: &ViewState, t: &Traces, target_m: f64, n: usize) -> f64 {
    match (kind, view.motor, view.load) {
        (Kind::Motor, MotorView::Position, _) => t.motor_pos_m[n] * 1e3,
        (Kind::Motor, MotorView::Error, _) => t.tracking_error_m(n) * 1e3,
        (Kind::Load, _, LoadView::Position) => t.load_pos_m[n] * 1e3,
        (Kind::Load, _, LoadView::ToTarget) => t.load_to_target_m(n, target_m) * 1e3,
        (Kind::Load, _, LoadView::Deflection) => t.deflection_m(n) * 1e3,
        (Kind::Current, _, _) => t.current_a[n],
    }
}

/// Plot `kind`'s series and marks over `range`, decimated to `width_px` columns.
pub(super) fn prepare(
    kind: Kind,
    inputs: &Inputs<'_>,
    view: &ViewState,
    range: Option<[f64; 2]>,
    width_px: usize,
) -> Prepared {
    let Inputs {
        runs,
        pinned,
        measured,
        ref planner,
        ..
    } = *inputs;
    let mut p = Prepared::default();
    let buckets = width_px.clamp(50, 4000);
    let line = |r: &SimResult, name: String, color: Color32, width: f32| {
        let t = &r.traces;
        let points = decimate(&t.t_s, range, buckets, |n| {
            value(kind, view, t, r.target_m, n)
        });
        Series {
            name,
            color,
            width,
            dashed: false,
            ink: false,
            points,
        }
    };
    if let Some((pinned, changed)) = pinned {
        for s in view.visible.iter().filter(|s| changed.contains(s)) {
            if let Some(r) = pinned.result(*s) {
                p.series.push(line(
                    r,
                    format!("{} (pinned)", s.label()),
                    strategy_color(*s).gamma_multiply(0.35),
                    1.0,
                ));
            }
        }
    }
    let first = runs.results.first();
    if let (Some(r), true) = (first, shows_reference(kind, view)) {
        let t = &r.traces;
        let points = decimate(&t.t_s, range, buckets, |n| t.ref_pos_m[n] * 1e3);
        p.series.push(Series {
            name: "reference".to_owned(),
            color: Color32::from_gray(110),
            width: 1.5,
            dashed: true,
            ink: false,
            points,
        });
    }
    for &s in &view.visible {
        let Some(r) = runs.result(s) else { continue };
        let width = if s == runs.scenario.get().strategy {
            2.2
        } else {
            1.6
        };
        p.series
            .push(line(r, s.label().to_owned(), strategy_color(s), width));
        if let Some(ct) = r.metrics.cycle_time_s {
            p.markers
                .push((s.label().to_owned(), strategy_color(s), ct));
        }
    }
    if let Some(m) = measured
        && let Some(points) = measured_points(kind, view, &m.trace, planner, range, buckets)
    {
        p.series.push(Series {
            name: "measured".to_owned(),
            color: Color32::BLACK,
            width: 1.8,
            dashed: true,
            ink: true,
            points,
        });
    }
    p.move_end_s = first.map(|r| r.metrics.trajectory_duration_s);

    p.band = match (kind, view.motor, view.load) {
        (Kind::Motor, MotorView::Error, _) | (Kind::Load, _, LoadView::ToTarget) => {
            Some(runs.scenario.get().spec.motor_window_m * 1e3)
        }
        _ => None,
    };
    p.limit = (kind == Kind::Current).then(|| runs.scenario.get().plant.current_limit_a);
    if let Some(r) = first {
        let t = &r.traces.t_s;
        p.span_s = [
            t.first().copied().unwrap_or(0.0),
            t.last().copied().unwrap_or(0.0),
        ];
    }
    if view.window == TimeWindow::Settling {
        p.settling = settling_bounds(kind, runs, view, &p);
    }
    p
}

/// The settling window: from a little before the end of the move to the end of the run, the
/// values fitted to every visible run after the move (full resolution) and to the tolerance
/// band.
fn settling_bounds(
    kind: Kind,
    runs: &RunSet,
    view: &ViewState,
    p: &Prepared,
) -> Option<PlotBounds> {
    let end = p.move_end_s?;
    let last = p.span_s[1];
    if last <= end {
        return None;
    }
    let x0 = end - SETTLING_LEAD * (last - end);
    let (mut lo, mut hi) = p
        .band
        .map_or((f64::INFINITY, f64::NEG_INFINITY), |b| (-b, b));
    for r in view.visible.iter().filter_map(|&s| runs.result(s)) {
        let t = &r.traces;
        let from = t.t_s.partition_point(|&x| x < end);
        for n in from..t.len() {
            let v = value(kind, view, t, r.target_m, n);
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return None;
    }
    let margin = ((hi - lo) * 0.08).max(1e-9);
    Some(PlotBounds::from_min_max(
        [x0, lo - margin],
        [last, hi + margin],
    ))
}

/// The measured trace's value at sample `n` in the plot's view and unit, or `None` when it
/// lacks the signal. The error views subtract the planner's reference (evaluated exactly at the
/// measured times) and target, as for the simulated runs.
pub(super) fn measured_value<'a>(
    kind: Kind,
    view: &ViewState,
    m: &'a MeasuredTrace,
    planner: &'a Trajectory,
) -> Option<SampleFn<'a>> {
    let target_m = planner.target_m();
    let motor = &m.motor_pos_m;
    let t = &m.t_s;
    let value: SampleFn<'a> = match (kind, view.motor, view.load) {
        (Kind::Motor, MotorView::Position, _) => Box::new(move |n| motor[n] * 1e3),
        (Kind::Motor, MotorView::Error, _) => {
            Box::new(move |n| (planner.sample(t[n]).position_m - motor[n]) * 1e3)
        }
        (Kind::Load, _, view) => {
            let load = m.load_pos_m.as_ref()?;
            match view {
                LoadView::Position => Box::new(move |n| load[n] * 1e3),
                LoadView::ToTarget => Box::new(move |n| (load[n] - target_m) * 1e3),
                LoadView::Deflection => Box::new(move |n| (load[n] - motor[n]) * 1e3),
            }
        }
        (Kind::Current, _, _) => {
            let current = m.current_a.as_ref()?;
            Box::new(move |n| current[n])
        }
    };
    Some(value)
}

/// The measured trace in the plot's view and unit, decimated, or `None` when it lacks the
/// signal.
fn measured_points(
    kind: Kind,
    view: &ViewState,
    m: &MeasuredTrace,
    planner: &Trajectory,
    range: Option<[f64; 2]>,
    buckets: usize,
) -> Option<Vec<PlotPoint>> {
    let value = measured_value(kind, view, m, planner)?;
    Some(decimate(&m.t_s, range, buckets, value))
}

/// A trace's value at a sample index, in the plot's unit.
pub(super) type SampleFn<'a> = Box<dyn Fn(usize) -> f64 + 'a>;

/// Min/max decimation: at most two points per bucket, `buckets` over the visible range and
/// [`OUTSIDE_BUCKETS`] on each side of it. Points keep their time order.
pub(in crate::gui) fn decimate(
    t: &[f64],
    range: Option<[f64; 2]>,
    buckets: usize,
    y: impl Fn(usize) -> f64,
) -> Vec<PlotPoint> {
    let n = t.len();
    let (lo, hi) = match range {
        Some([a, b]) if b > a => {
            let lo = t.partition_point(|&x| x < a).saturating_sub(1);
            let hi = (t.partition_point(|&x| x <= b) + 1).min(n);
            (lo, hi.max(lo))
        }
        _ => (0, n),
    };
    let mut out = Vec::with_capacity(2 * (buckets + 2 * OUTSIDE_BUCKETS) + 4);
    decimate_into(&mut out, t, &y, 0, lo, OUTSIDE_BUCKETS);
    decimate_into(&mut out, t, &y, lo, hi, buckets);
    decimate_into(&mut out, t, &y, hi, n, OUTSIDE_BUCKETS);
    out
}

fn decimate_into(
    out: &mut Vec<PlotPoint>,
    t: &[f64],
    y: &impl Fn(usize) -> f64,
    start: usize,
    end: usize,
    buckets: usize,
) {
    let count = end.saturating_sub(start);
    if count <= 2 * buckets.max(1) {
        out.extend((start..end).map(|i| PlotPoint::new(t[i], y(i))));
        return;
    }
    let per_bucket = count.div_ceil(buckets);
    let mut i = start;
    while i < end {
        let stop = (i + per_bucket).min(end);
        let (mut min_i, mut max_i) = (i, i);
        let (mut min_v, mut max_v) = (y(i), y(i));
        for j in i + 1..stop {
            let v = y(j);
            if v < min_v {
                (min_i, min_v) = (j, v);
            }
            if v > max_v {
                (max_i, max_v) = (j, v);
            }
        }
        let (a, b) = if min_i <= max_i {
            ((min_i, min_v), (max_i, max_v))
        } else {
            ((max_i, max_v), (min_i, min_v))
        };
        out.push(PlotPoint::new(t[a.0], a.1));
        if b.0 != a.0 {
            out.push(PlotPoint::new(t[b.0], b.1));
        }
        i = stop;
    }
}
