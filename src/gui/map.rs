//! The "Move maps" tab: the engine's move map (every strategy and profile over strokes ×
//! payloads) as a heat map of one quantity, for one strategy or as the difference of two.
//!
//! "Run map" returns [`Command::RunMap`]; the workbench then runs [`map_work`]
//! ([`run_map`]) on a worker, and the tab shows a progress bar of the cells done and a Cancel
//! button ([`Command::CancelStudy`]; the cells not yet started are skipped and the map shows the
//! others). The heat map draws `log10(stroke)` across and the payload up, a colour scale with the
//! quantity's unit beside it, the cell under the pointer with its stroke, payload and value, and
//! a click on a cell opens its scenario ([`map_cell_scenario`], one undoable edit, confirmed in
//! the status line; the map does not turn stale for a scenario that is one of its cells). Cells
//! without a value (not settled, not run) and, in a difference, cells where either strategy
//! misses the overshoot specification are grey; the colour scales are the report's
//! (`report::map`). Nothing here simulates.

use std::time::{Duration, Instant};

use egui::{Color32, ComboBox, DragValue, RichText, Ui};
use egui_plot::{Heatmap, Plot, PlotPoint};

use super::command::{Command, Study};
use super::job::{Progress, Worker, fmt_elapsed};
use super::widgets::{BAD, strategy_color, tick};
use crate::engine::control::strategy::Strategy;
use crate::engine::scenario::{CheckedScenario, Scenario};
use crate::engine::studies::{
    MapCell, MapConfig, MapLayer, MapQuantity, Suppressor, linear_steps, logarithmic_steps,
    map_cell_scenario, run_map, second_shaper_note,
};
use crate::report::map::{MASKED_RGB, Tiles, diverging_rgb, sequential_rgb};

/// Most strokes or payloads the tab maps along an axis.
pub const MAX_PER_AXIS: usize = 100;

/// One finished map.
#[derive(Debug)]
pub struct MapOutcome {
    /// The scenario it ran on.
    pub scenario: Scenario,
    /// Its grid.
    pub config: MapConfig,
    /// Its cells, or why it could not run.
    pub cells: Result<Vec<MapCell>, String>,
    /// Whether it was cancelled (some cells missing).
    pub cancelled: bool,
    /// Wall time.
    pub elapsed: Duration,
}

/// What the heat map shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MapView {
    /// One strategy's quantity.
    Strategy(Strategy),
    /// The first strategy's quantity minus the second's (negative: the first is better).
    Difference(Strategy, Strategy),
}

/// The tab's settings.
#[derive(Debug)]
pub struct MapTab {
    /// Strokes along the map, from 1 mm to the scenario's stroke (logarithmic).
    pub strokes: usize,
    /// Payloads, from 0 to +100 % of m2.
    pub payloads: usize,
    /// The quantity shown.
    pub quantity: MapQuantity,
    /// The profile shown.
    pub suppressor: Suppressor,
    /// One strategy or a difference.
    pub view: MapView,
    /// Each cell on its nominal plant alone instead of the worst case over the uncertainty set.
    pub nominal: bool,
}

impl Default for MapTab {
    fn default() -> Self {
        Self {
            strokes: 40,
            payloads: 20,
            quantity: MapQuantity::ReadyTime,
            suppressor: Suppressor::JerkTime,
            view: MapView::Difference(Strategy::CascadedPfc, Strategy::Industrial),
            nominal: false,
        }
    }
}

/// The engine call of one map of `scenario`, to run on a worker.
pub fn map_work(
    scenario: CheckedScenario,
    config: MapConfig,
) -> impl FnOnce(&Progress) -> MapOutcome + Send + 'static {
    move |progress| {
        let start = Instant::now();
        let total = config.cells();
        let cells = run_map(
            &scenario,
            &config,
            &|done| progress.set_of(done, total),
            &progress.cancel,
        )
        .map_err(|e| e.to_string());
        MapOutcome {
            scenario: scenario.get().clone(),
            cancelled: progress.cancel.load(std::sync::atomic::Ordering::Relaxed),
            config,
            cells,
            elapsed: start.elapsed(),
        }
    }
}

/// Cells without a value.
const MASKED: Color32 = rgb(MASKED_RGB);

const fn rgb((r, g, b): (u8, u8, u8)) -> Color32 {
    Color32::from_rgb(r, g, b)
}

/// The colour of `t` in `[0, 1]` on the report's diverging or sequential scale.
fn colour(diverging: bool, t: f64) -> Color32 {
    rgb(if diverging {
        diverging_rgb(t)
    } else {
        sequential_rgb(t)
    })
}

impl MapTab {
    /// The grid the settings ask for on `scenario`.
    #[must_use]
    pub fn config(&self, scenario: &Scenario) -> MapConfig {
        let full = scenario.trajectory.stroke_m.abs().max(2e-3);
        MapConfig {
            strokes_m: logarithmic_steps(1e-3, full, self.strokes.clamp(1, MAX_PER_AXIS)),
            payloads_kg: linear_steps(
                0.0,
                scenario.plant.m2_kg,
                self.payloads.clamp(1, MAX_PER_AXIS),
            ),
            nominal: self.nominal,
            ..MapConfig::of(scenario)
        }
    }

    /// The layer the settings show from `outcome`'s cells.
    #[must_use]
    pub fn layer(&self, outcome: &MapOutcome, cells: &[MapCell]) -> MapLayer {
        let of = |s| MapLayer::of(cells, &outcome.config, s, self.suppressor, self.quantity);
        match self.view {
            MapView::Strategy(s) => of(s),
            MapView::Difference(a, b) => of(a).minus(&of(b)),
        }
    }

    /// Draws the tab from the map `worker`; returns Run, Cancel or the scenario of a clicked
    /// cell.
    pub fn ui(
        &mut self,
        ui: &mut Ui,
        scenario: &Scenario,
        worker: &Worker<MapOutcome>,
    ) -> Option<Command> {
        let mut command = self.settings_ui(ui, scenario, worker);
        if let Some(e) = &worker.error {
            ui.label(RichText::new(format!("Map: {e}")).color(BAD));
        }
        let Some(outcome) = &worker.result else {
            ui.centered_and_justified(|ui| {
                ui.label("Press “Run map” to simulate every strategy over strokes × payloads.");
            });
            return command;
        };
        let cells = match &outcome.cells {
            Ok(c) => c,
            Err(e) => {
                ui.label(RichText::new(format!("The map failed: {e}")).color(BAD));
                return command;
            }
        };
        self.view_ui(ui, outcome);
        let layer = self.layer(outcome, cells);
        self.summary_ui(ui, outcome, cells.len(), &layer);
        if outcome.scenario != *scenario && self.cell_of(outcome, &layer, scenario).is_none() {
            ui.label(
                RichText::new("The scenario has changed since this map ran: run it again.")
                    .color(Color32::from_rgb(200, 120, 0)),
            );
        }
        if let Some(clicked) = self.heat_map_ui(ui, &layer) {
            command = Some(self.open_cell(outcome, &layer, clicked));
        }
        command
    }

    /// The scenario of the cell (column, row) of `layer`, with the shown strategy (a
    /// difference's first) tuned.
    fn cell_scenario(
        &self,
        outcome: &MapOutcome,
        layer: &MapLayer,
        (column, row): (usize, usize),
    ) -> Scenario {
        let mut s = map_cell_scenario(
            &outcome.scenario,
            layer.strokes_m[column],
            layer.payloads_kg[row],
            self.suppressor,
        );
        s.strategy = match self.view {
            MapView::Strategy(st) | MapView::Difference(st, _) => st,
        };
        s
    }

    /// Opening the cell (column, row) of `layer`: its scenario as one undoable edit, confirmed
    /// with what it set.
    pub fn open_cell(
        &self,
        outcome: &MapOutcome,
        layer: &MapLayer,
        (column, row): (usize, usize),
    ) -> Command {
        let s = self.cell_scenario(outcome, layer, (column, row));
        let cell = format!(
            "stroke {:.1} mm, payload {:.2} kg, {} tuned, {}",
            layer.strokes_m[column] * 1e3,
            layer.payloads_kg[row],
            s.strategy.label(),
            self.suppressor.label()
        );
        Command::Apply {
            scenario: Box::new(s),
            what: format!("opening the map's cell ({cell})"),
            done: format!("Opened the map's cell: {cell} (Edit > Undo goes back)."),
        }
    }

    /// The cell of `layer` whose scenario `scenario` is (as a click on it sets), if any: the map
    /// still holds for it.
    fn cell_of(
        &self,
        outcome: &MapOutcome,
        layer: &MapLayer,
        scenario: &Scenario,
    ) -> Option<(usize, usize)> {
        let stroke = scenario.trajectory.stroke_m.abs();
        let column = layer.strokes_m.iter().position(|&s| s == stroke)?;
        (0..layer.payloads_kg.len())
            .map(|row| (column, row))
            .find(|&cell| self.cell_scenario(outcome, layer, cell) == *scenario)
    }

    /// The grid's size, and Run (or the progress and Cancel).
    fn settings_ui(
        &mut self,
        ui: &mut Ui,
        scenario: &Scenario,
        worker: &Worker<MapOutcome>,
    ) -> Option<Command> {
        let mut command = None;
        ui.horizontal_wrapped(|ui| {
            let label = ui.label("strokes");
            ui.add(DragValue::new(&mut self.strokes).range(1..=MAX_PER_AXIS))
                .labelled_by(label.id)
                .on_hover_text("strokes from 1 mm to the scenario's stroke, equal ratios");
            let label = ui.label("payloads");
            ui.add(DragValue::new(&mut self.payloads).range(1..=MAX_PER_AXIS))
                .labelled_by(label.id)
                .on_hover_text(
                    "payloads added to the load in the plant, 0 to +100 % of m2 (the controllers \
                     keep their model)",
                );
            ui.checkbox(&mut self.nominal, "nominal plant only")
                .on_hover_text(format!(
                    "off: each cell is its worst case over the uncertainty set around it ({})",
                    scenario.uncertainty.describe()
                ));
            let config = self.config(scenario);
            let cases = config.plants_per_cell(scenario);
            ui.weak(format!("= {}", runs_words(&config, cases)));
            ui.separator();
            if worker.job.is_running() {
                ui.spinner();
                let (done, elapsed) = worker.job.progress().unwrap_or_default();
                let fraction = worker.job.fraction().unwrap_or(0.0);
                ui.add(
                    egui::ProgressBar::new(fraction)
                        .desired_width(200.0)
                        .text(format!(
                            "{done} of {} runs, {}",
                            config.cells(),
                            fmt_elapsed(elapsed)
                        )),
                );
                if ui
                    .add_enabled(!worker.job.is_cancelling(), egui::Button::new("Cancel"))
                    .on_hover_text("stop: the cells not yet run are left grey")
                    .clicked()
                {
                    command = Some(Command::CancelStudy(Study::Map));
                }
            } else if ui.button("Run map").clicked() {
                command = Some(Command::RunMap(config));
            }
        });
        command
    }

    /// What is shown: quantity, profile, strategy or difference.
    fn view_ui(&mut self, ui: &mut Ui, outcome: &MapOutcome) {
        ui.horizontal_wrapped(|ui| {
            ComboBox::from_label("quantity")
                .selected_text(self.quantity.metric().descriptor().heading())
                .show_ui(ui, |ui| {
                    for q in MapQuantity::ALL {
                        ui.selectable_value(
                            &mut self.quantity,
                            q,
                            q.metric().descriptor().heading(),
                        );
                    }
                });
            ComboBox::from_label("profile")
                .selected_text(self.suppressor.label())
                .show_ui(ui, |ui| {
                    for &s in &outcome.config.suppressors {
                        ui.selectable_value(&mut self.suppressor, s, s.label());
                    }
                });
            ui.separator();
            let (mut first, mut second, mut difference) = match self.view {
                MapView::Strategy(s) => (s, Strategy::Industrial, false),
                MapView::Difference(a, b) => (a, b, true),
            };
            strategy_combo(ui, "strategy", &mut first);
            ui.checkbox(&mut difference, "minus");
            if difference {
                strategy_combo(ui, "as the baseline (blue: the strategy wins)", &mut second);
            }
            self.view = if difference {
                MapView::Difference(first, second)
            } else {
                MapView::Strategy(first)
            };
        });
    }

    /// The cells and runs made, and for a difference how many cells each strategy wins, of
    /// `layer` (drawn).
    fn summary_ui(&self, ui: &mut Ui, outcome: &MapOutcome, run: usize, layer: &MapLayer) {
        let config = &outcome.config;
        let ran = config.cells();
        let cases = config.plants_per_cell(&outcome.scenario);
        let mut summary = format!(
            "{} in {}{}",
            runs_words(config, cases),
            fmt_elapsed(outcome.elapsed),
            if outcome.cancelled || run < ran {
                format!(" (cancelled: {run} of {ran} runs made)")
            } else {
                String::new()
            }
        );
        if let Some(note) = second_shaper_note(&outcome.scenario.trajectory) {
            summary.push_str(&format!(" · {note}"));
        }
        if let MapView::Difference(a, b) = self.view {
            let (wins_a, wins_b, ties) = layer.wins();
            let masked = layer.values.iter().filter(|v| v.is_none()).count();
            summary.push_str(&format!(
                " · {} better in {wins_a} cells, {} in {wins_b}, {ties} ties, {masked} grey \
                 (no value, or a strategy out of the overshoot spec)",
                a.label(),
                b.label()
            ));
        }
        ui.label(RichText::new(summary).strong());
    }

    /// The read-out of the cell of `layer` under `p`: its stroke, payload and value.
    fn cell_readout(&self, layer: &MapLayer, tiles: &Tiles, p: &PlotPoint) -> String {
        let descriptor = self.quantity.metric().descriptor();
        let (per_si, unit) = (descriptor.unit.per_si(), descriptor.unit.symbol());
        tiles.cell_at(p.x, p.y).map_or_else(String::new, |(c, r)| {
            let value = layer.at(c, r).map_or_else(
                || "no value".to_owned(),
                |v| format!("{:.4} {unit}", v * per_si),
            );
            let quantity = match self.view {
                MapView::Strategy(s) => format!("{} of {}", descriptor.label, s.label()),
                MapView::Difference(a, b) => {
                    format!("{} of {} minus {}", descriptor.label, a.label(), b.label())
                }
            };
            format!(
                "stroke {:.1} mm, payload {:.2} kg\n{quantity}: {value}\nclick to open this cell",
                layer.strokes_m[c] * 1e3,
                layer.payloads_kg[r],
            )
        })
    }

    /// The heat map and its colour scale; the cell clicked, if any.
    fn heat_map_ui(&self, ui: &mut Ui, layer: &MapLayer) -> Option<(usize, usize)> {
        let tiles = Tiles::of(layer);
        let descriptor = self.quantity.metric().descriptor();
        let per_si = descriptor.unit.per_si();
        let unit = descriptor.unit.symbol();
        let difference = matches!(self.view, MapView::Difference(..));
        let (lo, hi) = layer.range().unwrap_or((0.0, 1.0));
        let (lo, hi) = if difference {
            let m = lo.abs().max(hi.abs()).max(1e-12);
            (-m, m)
        } else if hi > lo {
            (lo, hi)
        } else {
            (
                lo - 0.5 * lo.abs().max(1e-12),
                hi + 0.5 * hi.abs().max(1e-12),
            )
        };
        let values: Vec<f64> = layer.values.iter().map(|v| v.unwrap_or(f64::NAN)).collect();
        let mapping = move |v: f64| {
            if v.is_finite() {
                colour(difference, (v - lo) / (hi - lo))
            } else {
                MASKED
            }
        };
        let title = if difference {
            format!("difference of {} [{unit}]", descriptor.label)
        } else {
            descriptor.heading()
        };
        let height = (ui.available_height() - 30.0).max(200.0);
        let bar_width = 150.0;
        let mut clicked = None;
        ui.horizontal(|ui| {
            let readout = |p: &PlotPoint| self.cell_readout(layer, &tiles, p);
            let response = Plot::new("move-map")
                .width((ui.available_width() - bar_width - 10.0).max(200.0))
                .height(height)
                .x_axis_label("stroke [mm] (logarithmic)")
                .y_axis_label("payload on the load [kg]")
                .x_axis_formatter(|mark, _| {
                    format!("{:.3}", 10f64.powf(mark.value))
                        .trim_end_matches('0')
                        .trim_end_matches('.')
                        .to_owned()
                })
                .y_axis_formatter(|mark, _| tick(mark))
                .allow_drag(false)
                .allow_scroll(false)
                .show(ui, |plot| {
                    plot.heatmap(
                        Heatmap::new(values.clone(), tiles.count[0].max(1))
                            .at(PlotPoint::new(tiles.origin[0], tiles.origin[1]))
                            .tile_size(tiles.size[0] as f32, tiles.size[1] as f32)
                            .custom_mapping(Box::new(mapping))
                            .show_labels(false)
                            .name(title.clone()),
                    );
                    plot.pointer_coordinate()
                });
            let map = response.response.clone();
            map.widget_info(|| {
                egui::WidgetInfo::labeled(egui::accesskit::Role::Image, true, "move map")
            });
            // The heat map's own hover shows no label: the cell's read-out, as a tooltip.
            let pointed = response.inner.filter(|_| map.hovered());
            if let Some(p) = pointed.filter(|p| tiles.cell_at(p.x, p.y).is_some()) {
                egui::Tooltip::always_open(
                    ui.ctx().clone(),
                    map.layer_id,
                    map.id,
                    egui::PopupAnchor::Pointer,
                )
                .gap(12.0)
                .show(|ui| ui.label(readout(&p)));
            }
            if map.clicked() {
                clicked = response.inner.and_then(|p| tiles.cell_at(p.x, p.y));
            }
            colour_bar_ui(
                ui,
                [bar_width, height],
                difference,
                (lo, hi),
                per_si,
                &title,
            );
        });
        clicked
    }
}

/// What a map of `config` runs, in words: its cells (stroke × payload squares), the runs in
/// each (strategies × profiles) and the plants of each run ("60 cells × 4 strategies × 2
/// profiles = 480 runs, each the worst of 9 plants").
fn runs_words(config: &MapConfig, cases: usize) -> String {
    let cells = config.strokes_m.len() * config.payloads_kg.len();
    let (strategies, profiles) = (config.strategies.len(), config.suppressors.len());
    let plants = match cases {
        1 => "each on its nominal plant".to_owned(),
        n => format!("each the worst of {n} plants"),
    };
    format!(
        "{cells} cells × {strategies} strategies × {profiles} profiles = {} runs, {plants}",
        config.cells()
    )
}

/// A strategy combo box labelled `label`, its entries in their colours.
fn strategy_combo(ui: &mut Ui, label: &str, strategy: &mut Strategy) {
    ComboBox::from_label(label)
        .selected_text(RichText::new(strategy.label()).color(strategy_color(*strategy)))
        .show_ui(ui, |ui| {
            for &s in Strategy::ALL {
                ui.selectable_value(
                    strategy,
                    s,
                    RichText::new(s.label()).color(strategy_color(s)),
                );
            }
        });
}

/// The colour scale from `lo` to `hi` \[SI] with its values in the shown unit (`per_si`) and
/// `title` as its axis label.
fn colour_bar_ui(
    ui: &mut Ui,
    [width, height]: [f32; 2],
    diverging: bool,
    (lo, hi): (f64, f64),
    per_si: f64,
    title: &str,
) {
    const STEPS: usize = 64;
    let (lo, hi) = (lo * per_si, hi * per_si);
    let step = (hi - lo) / STEPS as f64;
    let values: Vec<f64> = (0..STEPS).map(|k| lo + (k as f64 + 0.5) * step).collect();
    Plot::new("move-map-scale")
        .width(width)
        .height(height)
        .show_x(false)
        .show_axes([false, true])
        .y_axis_label(title.to_owned())
        .y_axis_formatter(|mark, _| tick(mark))
        .y_axis_min_width(60.0)
        .allow_drag(false)
        .allow_scroll(false)
        .allow_zoom(false)
        .allow_boxed_zoom(false)
        .show_grid(false)
        .include_x(0.0)
        .include_x(1.0)
        .show(ui, |plot| {
            plot.heatmap(
                Heatmap::new(values, 1)
                    .at(PlotPoint::new(0.0, lo))
                    .tile_size(1.0, step as f32)
                    .custom_mapping(Box::new(move |v| colour(diverging, (v - lo) / (hi - lo))))
                    .show_labels(false)
                    .name("colour scale"),
            );
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_put_each_grid_point_at_its_cells_centre() {
        let layer = MapLayer {
            strokes_m: logarithmic_steps(1e-3, 0.9, 40),
            payloads_kg: linear_steps(0.0, 20.0, 20),
            values: vec![None; 800],
            within_spec: vec![false; 800],
        };
        let tiles = Tiles::of(&layer);
        for (c, s) in layer.strokes_m.iter().enumerate() {
            for (r, p) in layer.payloads_kg.iter().enumerate() {
                let centre = PlotPoint::new((s * 1e3).log10(), *p);
                assert_eq!(tiles.cell_at(centre.x, centre.y), Some((c, r)));
            }
        }
        assert_eq!(tiles.cell_at(-1.0, 0.0), None, "left of 1 mm");
        assert_eq!(tiles.cell_at(1.0, 21.0), None, "above the payloads");
    }
}
