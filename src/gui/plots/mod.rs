//! The three time plots side by side (motor, load, current), sharing one time axis and cursor,
//! under one legend.
//!
//! The plots borrow the engine's traces: each series is decimated to the plot's pixel width
//! (min/max per pixel column over the visible time range, coarser outside it) and cached until
//! the runs, the view or the visible range change; drawing passes the cached points borrowed.
//! Besides that decimation, nothing is computed here: the error views (ref − x1, x2 − target,
//! x2 − x1) are the engine's [`Traces`] methods, in mm. A measured trace, when imported, is drawn as a
//! dashed line in the text colour, labelled "measured", in each plot whose signal it holds.
//!
//! Hovering a plot reads each shown trace at the pointer's time, interpolated between its two
//! samples around it (never the pointer's height). The legend stands above the plots, outside
//! them, in one order for all three. Pinned runs are
//! drawn only for the strategies whose run has changed since they were pinned. The "settling"
//! window shows the end of the move and what follows it, each y axis fitted to the traces there.

use std::hash::{DefaultHasher, Hash as _, Hasher as _};

use egui::{Color32, Id, RichText, Sense, Shape, Stroke, Ui, Vec2};
use egui_plot::{
    GridMark, HLine, Line, LineStyle, Plot, PlotBounds, PlotPoint, PlotPoints, Span, VLine,
};

use super::measured::Measured;
use super::persisted::{LoadView, MotorView, TimeWindow, ViewState};
use super::simulator::RunSet;
use super::widgets::{decimals_for, nice_grid, strategy_color, tick};
use crate::engine::control::strategy::Strategy;
use crate::engine::identification::measured::MeasuredTrace;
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
    /// Cycle-time markers: (name, colour, t \[s]).
    markers: Vec<(String, Color32, f64)>,
    /// End of the planned move \[s].
    move_end_s: Option<f64>,
    /// The run's time span \[s], included by every plot so that their time axes stay equal.
    span_s: [f64; 2],
    /// A tolerance band ±value in the plot's unit.
    band: Option<f64>,
    /// Horizontal limits ±value in the plot's unit.
    limit: Option<f64>,
    /// The bounds of the settling window, when it is chosen.
    settling: Option<PlotBounds>,
}

/// The strategies whose pinned run differs from the current one, for one pair of run sets.
#[derive(Debug, Default)]
struct Changed {
    ids: Option<(u64, u64)>,
    strategies: Vec<Strategy>,
}

/// Plot state kept between frames: the visible time range and the decimated series.
#[derive(Debug, Default)]
pub struct PlotsState {
    x_range: Option<[f64; 2]>,
    prepared: [Prepared; 3],
    /// Each plot's bounds as last drawn.
    bounds: [Option<PlotBounds>; 3],
    /// Each plot's area on the screen as last drawn (inside its axes).
    frames: [Option<egui::Rect>; 3],
    /// Each plot's settling bounds last applied (their hash; 0: none).
    fitted: [u64; 3],
    /// Clicks on "settling", so that a click fits the axes again.
    refits: u64,
    changed: Changed,
}

/// The narrowest plot drawn beside the others \[points]; below three of these the plots stack.
pub const MIN_PLOT_WIDTH: f32 = 300.0;

/// The lowest plot drawn when the plots stack \[points]; below it the stack scrolls.
const MIN_PLOT_HEIGHT: f32 = 180.0;

/// What the three plots draw from, this frame.
struct Inputs<'a> {
    runs: &'a RunSet,
    pinned: Pinned<'a>,
    measured: Option<&'a Measured>,
    /// The number of the mass the load traces follow (2, or a chain's end effector).
    load: usize,
    planner: Trajectory,
    link: Id,
}

/// Extra samples kept outside the visible range so that resetting the view still sees all data.
const OUTSIDE_BUCKETS: usize = 100;

/// The share of the after-move time shown before the end of the move in the settling window.
const SETTLING_LEAD: f64 = 0.1;

impl PlotsState {
    /// Draws the three plots filling `ui`, with their view switches and legend above them.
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
        let changed = pinned.map(|p| self.changed_strategies(runs, p));
        let pinned = pinned.zip(changed.as_deref());
        self.window_ui(ui, view);
        legend_ui(ui, &legend(runs, pinned, measured, view));
        if view.visible.is_empty() {
            ui.label("No strategy is shown: switch one on in the toolbar.");
        }
        let inputs = Inputs {
            runs,
            pinned,
            measured,
            // The load the traces follow: m2, or the chain's end effector.
            load: runs.scenario.get().plant.end_effector() + 1,
            planner: Trajectory::new(&runs.scenario.get().trajectory),
            link: Id::unique("time-axis"),
        };
        let kinds = [Kind::Motor, Kind::Load, Kind::Current];
        let mut new_range = None;
        if ui.available_width() >= 3.0 * MIN_PLOT_WIDTH {
            ui.columns(3, |columns| {
                for (i, (kind, ui)) in kinds.into_iter().zip(columns.iter_mut()).enumerate() {
                    let bounds = self.one_plot_ui(ui, i, kind, &inputs, view, None);
                    new_range = new_range.or(Some(bounds));
                }
            });
        } else {
            // Too narrow for three columns: one above the other, scrolled when too short.
            let gaps = 3.0 * ui.spacing().item_spacing.y;
            let header = ui.spacing().interact_size.y;
            let height = ((ui.available_height() - gaps) / 3.0 - header).max(MIN_PLOT_HEIGHT);
            egui::ScrollArea::vertical()
                .auto_shrink([false, false])
                .show(ui, |ui| {
                    for (i, kind) in kinds.into_iter().enumerate() {
                        let bounds = self.one_plot_ui(ui, i, kind, &inputs, view, Some(height));
                        new_range = new_range.or(Some(bounds));
                    }
                });
        }
        let new_range = new_range.map(|b| [b.min()[0], b.max()[0]]);
        if let Some(range) = new_range {
            self.x_range = Some(range);
        }
    }

    /// Draws plot `i` (of `kind`) with its header, the plot `height` high (or as high as the
    /// space under the header); returns its bounds.
    fn one_plot_ui(
        &mut self,
        ui: &mut Ui,
        i: usize,
        kind: Kind,
        inputs: &Inputs<'_>,
        view: &mut ViewState,
        height: Option<f32>,
    ) -> PlotBounds {
        let Inputs {
            runs,
            pinned,
            measured,
            load,
            ref planner,
            link,
        } = *inputs;
        header_ui(ui, kind, view, load);
        let height = height.unwrap_or_else(|| ui.available_height());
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
        let fit = prepared.settling.map(|b| {
            let mut h = DefaultHasher::new();
            (key, self.refits).hash(&mut h);
            bounds_bits(&b).hash(&mut h);
            (b, h.finish().max(1))
        });
        let fit = match fit {
            Some((b, hash)) if self.fitted[i] != hash => {
                self.fitted[i] = hash;
                Fit::To(b)
            }
            Some(_) => Fit::Keep,
            None if self.fitted[i] != 0 => {
                self.fitted[i] = 0;
                Fit::Auto
            }
            None => Fit::Keep,
        };
        let shown = readings(kind, runs, pinned, measured, view, planner);
        let (bounds, frame) = plot_ui(
            ui,
            (kind, load, height),
            view,
            (prepared, &shown),
            link,
            self.bounds[i],
            fit,
        );
        self.bounds[i] = Some(bounds);
        self.frames[i] = Some(frame);
        bounds
    }

    /// Each plot's time range as last drawn \[s] (motor, load, current).
    #[must_use]
    pub fn time_ranges(&self) -> [Option<[f64; 2]>; 3] {
        self.bounds.map(|b| b.map(|b| [b.min()[0], b.max()[0]]))
    }

    /// Each plot's area on the screen as last drawn, inside its axes (motor, load, current).
    #[must_use]
    pub fn frames(&self) -> [Option<egui::Rect>; 3] {
        self.frames
    }

    /// Each plot's value range as last drawn, in its unit (motor, load, current).
    #[must_use]
    pub fn value_ranges(&self) -> [Option<[f64; 2]>; 3] {
        self.bounds.map(|b| b.map(|b| [b.min()[1], b.max()[1]]))
    }

    /// The whole run or the settling window; a click on "settling" fits the axes again.
    fn window_ui(&mut self, ui: &mut Ui, view: &mut ViewState) {
        ui.horizontal(|ui| {
            ui.label("time window:");
            ui.selectable_value(&mut view.window, TimeWindow::WholeRun, "whole run")
                .on_hover_text("every axis fitted to the whole run");
            let settling = ui
                .selectable_value(&mut view.window, TimeWindow::Settling, "settling")
                .on_hover_text(
                    "from just before the end of the move to the end of the run, each value \
                     axis fitted to the traces after the move and to the tolerance band; click \
                     again to fit after zooming",
                );
            if settling.clicked() {
                self.refits += 1;
            }
        });
    }

    /// The strategies drawn from `pinned`: those whose run differs from the current one.
    fn changed_strategies(&mut self, runs: &RunSet, pinned: &RunSet) -> Vec<Strategy> {
        let ids = Some((runs.id, pinned.id));
        if self.changed.ids != ids {
            self.changed = Changed {
                ids,
                strategies: Strategy::ALL
                    .iter()
                    .copied()
                    .filter(|&s| match (pinned.result(s), runs.result(s)) {
                        (Some(p), Some(r)) => p.traces != r.traces,
                        (Some(_), None) => true,
                        (None, _) => false,
                    })
                    .collect(),
            };
        }
        self.changed.strategies.clone()
    }
}

/// The pinned runs and the strategies of theirs that are drawn.
type Pinned<'a> = Option<(&'a RunSet, &'a [Strategy])>;

/// What a plot does with its bounds this frame.
#[derive(Clone, Copy, Debug)]
enum Fit {
    /// Leave them to the user (and to the automatic bounds).
    Keep,
    /// Set them to the settling window.
    To(PlotBounds),
    /// Back to the automatic bounds of the whole run.
    Auto,
}

fn bounds_bits(b: &PlotBounds) -> [u64; 4] {
    let (min, max) = (b.min(), b.max());
    [min[0], min[1], max[0], max[1]].map(f64::to_bits)
}

/// How a legend entry's sample is drawn.
#[derive(Clone, Copy, Debug)]
enum Swatch {
    Line {
        width: f32,
    },
    Dashed,
    Dotted,
    /// A vertical dashed line (a time marker).
    Marker,
    Band,
}

/// One legend entry.
struct Entry {
    text: String,
    color: Color32,
    swatch: Swatch,
    hover: &'static str,
}

/// The legend's entries, in one fixed order: the strategies, their pinned runs, the reference,
/// the measured trace, then the marks.
fn legend(
    runs: &RunSet,
    pinned: Pinned<'_>,
    measured: Option<&Measured>,
    view: &ViewState,
) -> Vec<Entry> {
    let scenario = runs.scenario.get();
    let mut entries: Vec<Entry> = view
        .visible
        .iter()
        .filter(|&&s| runs.result(s).is_some())
        .map(|&s| Entry {
            text: s.label().to_owned(),
            color: strategy_color(s),
            swatch: Swatch::Line {
                width: if s == scenario.strategy { 2.2 } else { 1.6 },
            },
            hover: "the strategy's run (thicker: the tuned strategy)",
        })
        .collect();
    if let Some((_, changed)) = pinned {
        entries.extend(
            view.visible
                .iter()
                .filter(|s| changed.contains(s))
                .map(|&s| Entry {
                    text: format!("{} (pinned)", s.label()),
                    color: strategy_color(s).gamma_multiply(0.35),
                    swatch: Swatch::Line { width: 1.0 },
                    hover: "the run pinned before it changed",
                }),
        );
    }
    let shows_reference = view.motor == MotorView::Position || view.load == LoadView::Position;
    if shows_reference {
        entries.push(Entry {
            text: "reference".to_owned(),
            color: Color32::from_gray(110),
            swatch: Swatch::Dashed,
            hover: "the planned move, in the position views",
        });
    }
    if measured.is_some() {
        entries.push(Entry {
            text: "measured".to_owned(),
            color: Color32::PLACEHOLDER,
            swatch: Swatch::Dashed,
            hover: "the imported trace, in the plots whose signal it holds",
        });
    }
    entries.extend(marks(runs, view));
    entries
}

/// The legend entries of the marks: end of move, cycle times, tolerance band, current limit.
fn marks(runs: &RunSet, view: &ViewState) -> Vec<Entry> {
    let spec = &runs.scenario.get().spec;
    let mut entries = vec![Entry {
        text: "end of move".to_owned(),
        color: Color32::from_gray(140),
        swatch: Swatch::Dotted,
        hover: "the end of the planned move",
    }];
    if view.visible.iter().any(|&s| {
        runs.result(s)
            .is_some_and(|r| r.metrics.cycle_time_s.is_some())
    }) {
        entries.push(Entry {
            text: "cycle time (in the strategy's colour)".to_owned(),
            color: Color32::from_gray(90),
            swatch: Swatch::Marker,
            hover: "when the motor stays within the tolerance of the target",
        });
    }
    if view.motor == MotorView::Error || view.load == LoadView::ToTarget {
        entries.push(Entry {
            text: format!("±{} mm motor window", trim(spec.motor_window_m * 1e3)),
            color: Color32::from_rgba_unmultiplied(120, 120, 120, 60),
            swatch: Swatch::Band,
            hover: "the motor's in-position window (spec.motor_window_m), in the error views",
        });
    }
    entries.push(Entry {
        text: "current limit".to_owned(),
        color: Color32::from_rgb(200, 80, 80),
        swatch: Swatch::Dashed,
        hover: "the drive's current limit, in the current plot",
    });
    entries
}

/// The legend in one wrapped row; each entry is one item for screen readers.
fn legend_ui(ui: &mut Ui, entries: &[Entry]) {
    let ink = ui.visuals().strong_text_color();
    let text_color = ui.visuals().text_color();
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 14.0;
        for e in entries {
            let color = if e.color == Color32::PLACEHOLDER {
                ink
            } else {
                e.color
            };
            let font = egui::TextStyle::Small.resolve(ui.style());
            let galley = ui
                .painter()
                .layout_no_wrap(e.text.clone(), font, text_color);
            let sample = Vec2::new(26.0, galley.size().y.max(12.0));
            let size = Vec2::new(sample.x + 4.0 + galley.size().x, sample.y);
            let (rect, response) = ui.allocate_exact_size(size, Sense::hover());
            let swatch = egui::Rect::from_min_size(rect.min, sample);
            let (l, r, c) = (swatch.left_center(), swatch.right_center(), swatch.center());
            let painter = ui.painter();
            match e.swatch {
                Swatch::Line { width } => {
                    painter.line_segment([l, r], Stroke::new(width, color));
                }
                Swatch::Dashed => {
                    painter.extend(Shape::dashed_line(
                        &[l, r],
                        Stroke::new(1.5, color),
                        5.0,
                        3.0,
                    ));
                }
                Swatch::Dotted => {
                    painter.extend(Shape::dashed_line(
                        &[l, r],
                        Stroke::new(1.5, color),
                        1.5,
                        2.0,
                    ));
                }
                Swatch::Marker => {
                    let (top, bottom) = (swatch.center_top(), swatch.center_bottom());
                    painter.extend(Shape::dashed_line(
                        &[top, bottom],
                        Stroke::new(1.5, color),
                        3.0,
                        2.0,
                    ));
                }
                Swatch::Band => {
                    painter.rect_filled(
                        egui::Rect::from_center_size(c, Vec2::new(sample.x, sample.y * 0.6)),
                        0.0,
                        color,
                    );
                }
            }
            let text_pos = egui::pos2(
                swatch.right() + 4.0,
                rect.center().y - galley.size().y / 2.0,
            );
            painter.galley(text_pos, galley, text_color);
            response.widget_info(|| {
                egui::WidgetInfo::labeled(egui::accesskit::Role::ListItem, true, &e.text)
            });
            response.on_hover_text(e.hover);
        }
    });
}

/// The plot's header; `load` is the number of the mass the load traces follow (2, or a chain's
/// end effector).
fn header_ui(ui: &mut Ui, kind: Kind, view: &mut ViewState, load: usize) {
    ui.horizontal_wrapped(|ui| match kind {
        Kind::Motor => {
            ui.label(RichText::new("Motor").strong());
            ui.selectable_value(&mut view.motor, MotorView::Position, "position x1");
            ui.selectable_value(&mut view.motor, MotorView::Error, "error ref − x1");
        }
        Kind::Load => {
            let name = if load == 2 {
                "Load".to_owned()
            } else {
                format!("End effector m{load}")
            };
            ui.label(RichText::new(name).strong());
            ui.selectable_value(
                &mut view.load,
                LoadView::Position,
                format!("position x{load}"),
            );
            ui.selectable_value(
                &mut view.load,
                LoadView::ToTarget,
                format!("x{load} − target"),
            );
            ui.selectable_value(
                &mut view.load,
                LoadView::Deflection,
                format!("x{load} − x1"),
            );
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
    pinned: Pinned<'_>,
    measured: Option<&Measured>,
    view: &ViewState,
    range: Option<[f64; 2]>,
    width: f32,
) -> u64 {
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

/// The axis label and unit of a plot's y; `load` as [`header_ui`]'s.
fn y_axis(kind: Kind, view: &ViewState, load: usize) -> (String, &'static str) {
    match (kind, view.motor, view.load) {
        (Kind::Motor, MotorView::Position, _) => ("motor position x1".to_owned(), "mm"),
        (Kind::Motor, MotorView::Error, _) => ("tracking error ref − x1".to_owned(), "mm"),
        (Kind::Load, _, LoadView::Position) => (format!("load position x{load}"), "mm"),
        (Kind::Load, _, LoadView::ToTarget) => (format!("load x{load} − target"), "mm"),
        (Kind::Load, _, LoadView::Deflection) => (format!("deflection x{load} − x1"), "mm"),
        (Kind::Current, _, _) => ("current".to_owned(), "A"),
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
    pinned: Pinned<'_>,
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
fn measured_value<'a>(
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
type SampleFn<'a> = Box<dyn Fn(usize) -> f64 + 'a>;

/// One shown trace, to read its value at any time of its samples.
struct Reading<'a> {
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
fn readings<'a>(
    kind: Kind,
    runs: &'a RunSet,
    pinned: Pinned<'a>,
    measured: Option<&'a Measured>,
    view: &'a ViewState,
    planner: &'a Trajectory,
) -> Vec<Reading<'a>> {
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
    if let Some((pinned, changed)) = pinned {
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
    let shows_reference = matches!(
        (kind, view.motor, view.load),
        (Kind::Motor, MotorView::Position, _) | (Kind::Load, _, LoadView::Position)
    );
    if let (Some(r), true) = (runs.results.first(), shows_reference) {
        let t = &r.traces;
        out.push(Reading {
            name: "reference".to_owned(),
            t_s: &t.t_s,
            value: Box::new(move |n| t.ref_pos_m[n] * 1e3),
        });
    }
    if let Some(m) = measured
        && let Some(value) = measured_value(kind, view, &m.trace, planner)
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
fn readout(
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

/// A value as precise as a plot showing `span` of it can tell (about 1/500 of it).
fn reading(v: f64, span: f64) -> String {
    let decimals = decimals_for(span / 500.0);
    format!("{v:.decimals$}")
}

/// Draws one plot with the read-out of its `shown` traces; returns its bounds and its area on
/// the screen. `last` is its bounds in the previous frame (the read-out's precision follows
/// them).
fn plot_ui(
    ui: &mut Ui,
    (kind, load, height): (Kind, usize, f32),
    view: &ViewState,
    (p, shown): (&Prepared, &[Reading<'_>]),
    link: Id,
    last: Option<PlotBounds>,
    fit: Fit,
) -> (PlotBounds, egui::Rect) {
    let (y_name, y_unit) = y_axis(kind, view, load);
    let height = height.max(120.0);
    let (x_span, y_span) = last.map_or((1.0, 1.0), |b| (b.width(), b.height()));
    let ink = ui.visuals().strong_text_color();
    let response = Plot::new(("plot", kind as u8))
        .height(height)
        .link_axis(link, [true, false])
        .link_cursor(link, [true, false])
        // The wheel scrolls the window; Ctrl+wheel zooms, a drag pans.
        .allow_scroll(false)
        .include_x(p.span_s[0])
        .include_x(p.span_s[1])
        .x_axis_label("time t [s]")
        .y_axis_label(format!("{y_name} [{y_unit}]"))
        .x_grid_spacer(nice_grid(70.0))
        .y_grid_spacer(nice_grid(28.0))
        .x_axis_formatter(|mark: GridMark, _range| format!("{} s", tick(mark)))
        .y_axis_formatter(|mark: GridMark, _range| tick(mark))
        .y_axis_min_width(36.0)
        // Each trace's value at the pointer's time, never the pointer's height.
        .label_formatter(|pos| {
            let (egui_plot::HoverPosition::NearDataPoint { position, .. }
            | egui_plot::HoverPosition::Elsewhere { position }) = pos;
            readout(shown, position.x, (x_span, y_span), (&y_name, y_unit))
        })
        .show(ui, |plot| {
            match fit {
                Fit::Keep => {}
                Fit::To(bounds) => plot.set_plot_bounds(bounds),
                Fit::Auto => plot.set_auto_bounds(true),
            }
            items_ui(plot, p, y_unit, ink);
        });
    (*response.transform.bounds(), *response.transform.frame())
}

/// The lines and marks of one plot, the faint and wide ones first.
fn items_ui<'a>(plot: &mut egui_plot::PlotUi<'a>, p: &'a Prepared, y_unit: &str, ink: Color32) {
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
            VLine::new(format!("{name} cycle time"), *t)
                .color(*color)
                .style(LineStyle::dashed_dense())
                .width(1.2),
        );
    }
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
