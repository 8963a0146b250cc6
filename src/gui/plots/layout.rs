//! How the plots are laid out and drawn: [`PlotsState::ui`] with the time window's switch, three
//! columns or (in a narrow area) a scrolled stack, each plot's header and view switches, its axes
//! with units, the settling window's fit of its bounds, and its items (tolerance band, current
//! limit, end of move, lines, cycle-time markers). Not the series' preparation or the legend.

use std::hash::{DefaultHasher, Hash as _, Hasher as _};

use egui::{Color32, Id, RichText, Ui};
use egui_plot::{GridMark, HLine, Line, LineStyle, Plot, PlotBounds, PlotPoints, Span, VLine};

use super::legend::{legend, legend_ui, trim};
use super::readout::{Reading, readings, readout};
use super::series::{cache_key, prepare};
use super::{Changed, Inputs, Kind, MIN_PLOT_HEIGHT, MIN_PLOT_WIDTH, PlotsState, Prepared};
use crate::engine::control::strategy::Strategy;
use crate::engine::model::trajectory::Trajectory;
use crate::gui::measured::Measured;
use crate::gui::persisted::{LoadView, MotorView, TimeWindow, ViewState};
use crate::gui::simulator::RunSet;
use crate::gui::widgets::{nice_grid, tick};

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
        let (load, link) = (inputs.load, inputs.link);
        header_ui(ui, kind, view, load);
        let height = height.unwrap_or_else(|| ui.available_height());
        let width = ui.available_width().max(50.0);
        let key = cache_key(kind, inputs, view, self.x_range, width);
        let prepared = &mut self.prepared[i];
        if prepared.key != key {
            *prepared = prepare(kind, inputs, view, self.x_range, width as usize);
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
        let shown = readings(kind, inputs, view);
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
