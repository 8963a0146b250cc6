//! The three time plots side by side (motor, load, current), sharing one time axis and cursor.
//!
//! The plots borrow the engine's traces: each series is decimated to the plot's pixel width
//! (min/max per pixel column over the visible time range, coarser outside it) and cached until
//! the runs, the view or the visible range change; drawing passes the cached points borrowed.
//! Besides that decimation, nothing is computed here: the error views (ref − x1, x2 − target,
//! x2 − x1) are the engine's [`Traces`] methods, in mm. A measured trace, when imported, is drawn as a
//! dashed line in the text colour, labelled "measured", in each plot whose signal it holds.

use std::hash::{DefaultHasher, Hash as _, Hasher as _};

use egui::{Color32, Id, RichText, Ui};
use egui_plot::{
    Corner, GridMark, HLine, Legend, Line, LineStyle, Plot, PlotPoint, PlotPoints, Span, VLine,
};

use super::measured::Measured;
use super::persisted::{LoadView, MotorView, ViewState};
use super::simulator::RunSet;
use super::widgets::strategy_color;
use crate::engine::data::measured::MeasuredTrace;
use crate::engine::model::trajectory::Trajectory;
use crate::engine::run::sim::SimResult;
use crate::engine::run::traces::Traces;

/// The three plots.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Kind {
    Motor,
    Load,
    Current,
}

/// One decimated line.
#[derive(Debug)]
struct Series {
    name: String,
    color: Color32,
    width: f32,
    dashed: bool,
    /// Drawn in the theme's strongest text colour (the measured trace) instead of `color`.
    ink: bool,
    points: Vec<PlotPoint>,
}

/// What a plot draws besides its lines.
#[derive(Debug, Default)]
struct Prepared {
    key: u64,
    series: Vec<Series>,
    /// Cycle-time markers: (name, colour, t [s]).
    markers: Vec<(String, Color32, f64)>,
    /// End of the planned move [s].
    move_end_s: Option<f64>,
    /// A tolerance band ±value in the plot's unit.
    band: Option<f64>,
    /// Horizontal limits ±value in the plot's unit.
    limit: Option<f64>,
}

/// Plot state kept between frames: the visible time range and the decimated series.
#[derive(Debug, Default)]
pub struct PlotsState {
    x_range: Option<[f64; 2]>,
    prepared: [Prepared; 3],
}

/// Extra samples kept outside the visible range so that resetting the view still sees all data.
const OUTSIDE_BUCKETS: usize = 100;

impl PlotsState {
    /// Draws the three plots filling `ui`, with their view switches above them.
    pub fn ui(
        &mut self,
        ui: &mut Ui,
        runs: Option<&RunSet>,
        pinned: Option<&RunSet>,
        measured: Option<&Measured>,
        view: &mut ViewState,
    ) {
        let Some(runs) = runs else {
            ui.centered_and_justified(|ui| ui.label("Simulating…"));
            return;
        };
        let link = Id::unique("time-axis");
        let mut new_range = None;
        ui.columns(3, |columns| {
            for (i, (kind, ui)) in [Kind::Motor, Kind::Load, Kind::Current]
                .into_iter()
                .zip(columns.iter_mut())
                .enumerate()
            {
                header_ui(ui, kind, view);
                let width = ui.available_width().max(50.0);
                let key = cache_key(kind, runs, pinned, measured, view, self.x_range, width);
                let prepared = &mut self.prepared[i];
                if prepared.key != key {
                    *prepared = prepare(
                        kind,
                        runs,
                        pinned,
                        measured,
                        view,
                        self.x_range,
                        width as usize,
                    );
                    prepared.key = key;
                }
                let bounds = plot_ui(ui, kind, view, prepared, link);
                if i == 0 {
                    new_range = Some(bounds);
                }
            }
        });
        if let Some(range) = new_range {
            self.x_range = Some(range);
        }
    }
}

fn header_ui(ui: &mut Ui, kind: Kind, view: &mut ViewState) {
    ui.horizontal(|ui| match kind {
        Kind::Motor => {
            ui.label(RichText::new("Motor").strong());
            ui.selectable_value(&mut view.motor, MotorView::Position, "position x1");
            ui.selectable_value(&mut view.motor, MotorView::Error, "error ref − x1");
        }
        Kind::Load => {
            ui.label(RichText::new("Load").strong());
            ui.selectable_value(&mut view.load, LoadView::Position, "position x2");
            ui.selectable_value(&mut view.load, LoadView::ToTarget, "x2 − target");
            ui.selectable_value(&mut view.load, LoadView::Deflection, "x2 − x1");
        }
        Kind::Current => {
            ui.label(RichText::new("Current").strong());
            ui.weak("motor current after the drive's limit");
        }
    });
}

fn cache_key(
    kind: Kind,
    runs: &RunSet,
    pinned: Option<&RunSet>,
    measured: Option<&Measured>,
    view: &ViewState,
    range: Option<[f64; 2]>,
    width: f32,
) -> u64 {
    let mut h = DefaultHasher::new();
    kind.hash(&mut h);
    runs.id.hash(&mut h);
    pinned.map(|p| p.id).hash(&mut h);
    measured.map(|m| m.id).hash(&mut h);
    view.visible.hash(&mut h);
    view.motor.hash(&mut h);
    view.load.hash(&mut h);
    range.map(|r| (r[0].to_bits(), r[1].to_bits())).hash(&mut h);
    (width as u32).hash(&mut h);
    // 0 is the "nothing prepared" key.
    h.finish().max(1)
}

/// The axis label and unit of a plot's y.
fn y_axis(kind: Kind, view: &ViewState) -> (&'static str, &'static str) {
    match (kind, view.motor, view.load) {
        (Kind::Motor, MotorView::Position, _) => ("motor position x1", "mm"),
        (Kind::Motor, MotorView::Error, _) => ("tracking error ref − x1", "mm"),
        (Kind::Load, _, LoadView::Position) => ("load position x2", "mm"),
        (Kind::Load, _, LoadView::ToTarget) => ("load x2 − target", "mm"),
        (Kind::Load, _, LoadView::Deflection) => ("deflection x2 − x1", "mm"),
        (Kind::Current, _, _) => ("current", "A"),
    }
}

/// The value plotted at sample `n` of a run, in the plot's unit.
fn value(kind: Kind, view: &ViewState, t: &Traces, target_m: f64, n: usize) -> f64 {
    match (kind, view.motor, view.load) {
        (Kind::Motor, MotorView::Position, _) => t.motor_pos_m[n] * 1e3,
        (Kind::Motor, MotorView::Error, _) => t.tracking_error_m(n) * 1e3,
        (Kind::Load, _, LoadView::Position) => t.load_pos_m[n] * 1e3,
        (Kind::Load, _, LoadView::ToTarget) => t.load_to_target_m(n, target_m) * 1e3,
        (Kind::Load, _, LoadView::Deflection) => t.deflection_m(n) * 1e3,
        (Kind::Current, _, _) => t.current_a[n],
    }
}

fn prepare(
    kind: Kind,
    runs: &RunSet,
    pinned: Option<&RunSet>,
    measured: Option<&Measured>,
    view: &ViewState,
    range: Option<[f64; 2]>,
    width_px: usize,
) -> Prepared {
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
    if let Some(pinned) = pinned {
        for &s in &view.visible {
            if let Some(r) = pinned.result(s) {
                p.series.push(line(
                    r,
                    format!("{} (pinned)", s.label()),
                    strategy_color(s).gamma_multiply(0.35),
                    1.0,
                ));
            }
        }
    }
    let first = runs.results.first();
    let shows_reference = matches!(
        (kind, view.motor, view.load),
        (Kind::Motor, MotorView::Position, _) | (Kind::Load, _, LoadView::Position)
    );
    if let (Some(r), true) = (first, shows_reference) {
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
    let planner = Trajectory::new(&runs.scenario.get().trajectory);
    if let Some(m) = measured
        && let Some(points) = measured_points(kind, view, &m.trace, &planner, range, buckets)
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
    let sim = &runs.scenario.get().simulation;
    p.band = match (kind, view.motor, view.load) {
        (Kind::Motor, MotorView::Error, _) | (Kind::Load, _, LoadView::ToTarget) => {
            Some(sim.position_tolerance_m * 1e3)
        }
        _ => None,
    };
    p.limit = (kind == Kind::Current).then(|| runs.scenario.get().plant.current_limit_a);
    p
}

/// The measured trace in the plot's view and unit, or `None` when it lacks the signal. The
/// error views subtract the planner's reference (evaluated exactly at the measured times) and
/// target, as for the simulated runs.
fn measured_points(
    kind: Kind,
    view: &ViewState,
    m: &MeasuredTrace,
    planner: &Trajectory,
    range: Option<[f64; 2]>,
    buckets: usize,
) -> Option<Vec<PlotPoint>> {
    let reference = |n: usize| planner.sample(m.t_s[n]).position_m;
    let target_m = planner.target_m();
    let motor = &m.motor_pos_m;
    let points = match (kind, view.motor, view.load) {
        (Kind::Motor, MotorView::Position, _) => {
            decimate(&m.t_s, range, buckets, |n| motor[n] * 1e3)
        }
        (Kind::Motor, MotorView::Error, _) => {
            decimate(&m.t_s, range, buckets, |n| (reference(n) - motor[n]) * 1e3)
        }
        (Kind::Load, _, view) => {
            let load = m.load_pos_m.as_ref()?;
            match view {
                LoadView::Position => decimate(&m.t_s, range, buckets, |n| load[n] * 1e3),
                LoadView::ToTarget => {
                    decimate(&m.t_s, range, buckets, |n| (load[n] - target_m) * 1e3)
                }
                LoadView::Deflection => {
                    decimate(&m.t_s, range, buckets, |n| (load[n] - motor[n]) * 1e3)
                }
            }
        }
        (Kind::Current, _, _) => {
            let current = m.current_a.as_ref()?;
            decimate(&m.t_s, range, buckets, |n| current[n])
        }
    };
    Some(points)
}

/// Min/max decimation: at most two points per bucket, `buckets` over the visible range and
/// [`OUTSIDE_BUCKETS`] on each side of it. Points keep their time order.
pub(super) fn decimate(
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

/// Draws one plot; returns its visible time range.
fn plot_ui(ui: &mut Ui, kind: Kind, view: &ViewState, p: &Prepared, link: Id) -> [f64; 2] {
    let (y_name, y_unit) = y_axis(kind, view);
    let legend_corner = match (kind, view.motor, view.load) {
        (Kind::Motor, MotorView::Position, _) | (Kind::Load, _, LoadView::Position) => {
            Corner::RightBottom
        }
        _ => Corner::RightTop,
    };
    let height = ui.available_height().max(120.0);
    let ink = ui.visuals().strong_text_color();
    let response = Plot::new(("plot", kind as u8))
        .height(height)
        .link_axis(link, [true, false])
        .link_cursor(link, [true, false])
        .legend(
            Legend::default()
                .position(legend_corner)
                .follow_insertion_order(true)
                .background_alpha(0.85)
                .text_style(egui::TextStyle::Small),
        )
        .x_axis_label("time t [s]")
        .y_axis_label(format!("{y_name} [{y_unit}]"))
        .x_axis_formatter(|mark: GridMark, _range| format!("{} s", trim(mark.value)))
        .y_axis_formatter(move |mark: GridMark, _range| trim(mark.value))
        .y_axis_min_width(36.0)
        .label_formatter(move |pos| {
            Some(match pos {
                egui_plot::HoverPosition::NearDataPoint {
                    plot_name,
                    position,
                    ..
                } => {
                    format!(
                        "{plot_name}\nt = {:.4} s\n{y_name} = {:.4} {y_unit}",
                        position.x, position.y
                    )
                }
                egui_plot::HoverPosition::Elsewhere { position } => {
                    format!("t = {:.4} s\n{:.4} {y_unit}", position.x, position.y)
                }
            })
        })
        .show(ui, |plot| {
            if let Some(band) = p.band {
                plot.span(
                    Span::new(format!("±{} {y_unit} tolerance", trim(band)), -band..=band)
                        .axis(egui_plot::Axis::Y)
                        .fill(Color32::from_rgba_unmultiplied(120, 120, 120, 40))
                        .border_width(0.0),
                );
            }
            if let Some(limit) = p.limit {
                for sign in [1.0, -1.0] {
                    plot.hline(
                        HLine::new("current limit", sign * limit)
                            .color(Color32::from_rgb(200, 80, 80))
                            .style(LineStyle::dashed_dense())
                            .width(1.0),
                    );
                }
            }
            if let Some(end) = p.move_end_s {
                plot.vline(
                    VLine::new("end of move", end)
                        .color(Color32::from_gray(140))
                        .style(LineStyle::dotted_dense())
                        .width(1.0),
                );
            }
            for s in &p.series {
                let color = if s.ink { ink } else { s.color };
                let mut line = Line::new(s.name.clone(), PlotPoints::Borrowed(&s.points))
                    .color(color)
                    .width(s.width);
                if s.dashed {
                    line = line.style(LineStyle::dashed_loose());
                }
                plot.line(line);
            }
            for (name, color, t) in &p.markers {
                plot.vline(
                    VLine::new(name.clone(), *t)
                        .color(*color)
                        .style(LineStyle::dashed_dense())
                        .width(1.2),
                );
            }
        });
    let bounds = response.transform.bounds();
    [bounds.min()[0], bounds.max()[0]]
}

/// A tick value without trailing zeros.
fn trim(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_owned()
    } else {
        s.to_owned()
    }
}
