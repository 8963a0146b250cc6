//! The report's move-map pages: the engine's map of the scenario (every strategy over strokes ×
//! payloads) as heat maps of the end-effector ready time for each strategy on bang-bang jerk,
//! the difference cascaded PFC − industrial (grey where either misses the overshoot
//! specification), a Markdown page of where each strategy wins, and the cells as CSV. The colour
//! scales are defined here, and the window's map tab draws with them.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{DrawResult, FAMILY, write_svg_and_png};
use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::scenario::{CheckedScenario, write_atomically};
use crate::engine::studies::{
    MapCell, MapConfig, MapLayer, MapQuantity, Suppressor, map_csv, run_map,
};

/// Viridis-like scale from dark blue (low, better) to yellow (high).
const SEQUENTIAL: [(u8, u8, u8); 5] = [
    (68, 1, 84),
    (59, 82, 139),
    (33, 145, 140),
    (94, 201, 98),
    (253, 231, 37),
];

/// Blue (negative: the first strategy better) through white to red.
const DIVERGING: [(u8, u8, u8); 3] = [(33, 102, 172), (247, 247, 247), (178, 24, 43)];

/// The colour of a cell without a value.
pub const MASKED_RGB: (u8, u8, u8) = (150, 150, 150);

fn interpolate(scale: &[(u8, u8, u8)], t: f64) -> (u8, u8, u8) {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    } * (scale.len() - 1) as f64;
    let i = (t.floor() as usize).min(scale.len() - 2);
    let f = t - i as f64;
    let (a, b) = (scale[i], scale[i + 1]);
    let mix = |x: u8, y: u8| (f64::from(x) + (f64::from(y) - f64::from(x)) * f).round() as u8;
    (mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The sequential scale's colour at `t` in `[0, 1]` (clamped).
#[must_use]
pub fn sequential_rgb(t: f64) -> (u8, u8, u8) {
    interpolate(&SEQUENTIAL, t)
}

/// The diverging scale's colour at `t` in `[0, 1]` (clamped; white at 0.5).
#[must_use]
pub fn diverging_rgb(t: f64) -> (u8, u8, u8) {
    interpolate(&DIVERGING, t)
}

/// The geometry of a layer on a heat map: `x = log10(stroke [mm])`, `y = payload [kg]`, each cell
/// centred on its grid point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tiles {
    /// The lower left corner of the first cell.
    pub origin: [f64; 2],
    /// A cell's width (decades) and height (kg).
    pub size: [f64; 2],
    /// Columns (strokes) and rows (payloads).
    pub count: [usize; 2],
}

impl Tiles {
    /// The tiles of `layer`'s grid (equal ratios of strokes, equal steps of payloads, as
    /// [`MapConfig::of`] makes them).
    #[must_use]
    pub fn of(layer: &MapLayer) -> Self {
        let x: Vec<f64> = layer.strokes_m.iter().map(|s| (s * 1e3).log10()).collect();
        let y = &layer.payloads_kg;
        let step = |v: &[f64], fallback: f64| {
            if v.len() >= 2 {
                (v[v.len() - 1] - v[0]) / (v.len() - 1) as f64
            } else {
                fallback
            }
        };
        let (dx, dy) = (step(&x, 0.1), step(y, 1.0).max(1e-9));
        Self {
            origin: [
                x.first().copied().unwrap_or(0.0) - dx / 2.0,
                y.first().copied().unwrap_or(0.0) - dy / 2.0,
            ],
            size: [dx, dy],
            count: [x.len(), y.len()],
        }
    }

    /// The cell (column, row) under the point (`x`, `y`) of the plot, if any.
    #[must_use]
    pub fn cell_at(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let column = ((x - self.origin[0]) / self.size[0]).floor();
        let row = ((y - self.origin[1]) / self.size[1]).floor();
        let inside = |v: f64, n: usize| v >= 0.0 && v < n as f64;
        (inside(column, self.count[0]) && inside(row, self.count[1]))
            .then_some((column as usize, row as usize))
    }
}

/// The figure's size: three heat maps a row, two rows.
const SIZE: (u32, u32) = (1800, 1100);

/// One heat map of the figure: a title, a layer, its colour range and scale.
struct Panel {
    title: String,
    layer: MapLayer,
    range: (f64, f64),
    diverging: bool,
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel) -> DrawResult<DB> {
    let (bar, body) = {
        let (w, _) = area.dim_in_pixel();
        let (left, right) = area.split_horizontally(w.saturating_sub(120));
        (right, left)
    };
    let l = &panel.layer;
    let tiles = Tiles::of(l);
    let ([x0, y0], [dx, dy], [ns, np]) = (tiles.origin, tiles.size, tiles.count);
    let mut chart = ChartBuilder::on(&body)
        .margin(12)
        .caption(&panel.title, (FAMILY, 22))
        .x_label_area_size(50)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x0 + dx * ns as f64, y0..y0 + dy * np as f64)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("stroke [mm] (logarithmic)")
        .y_desc("payload on the load [kg]")
        .x_label_formatter(&|v| stroke_label(10f64.powf(*v)))
        .label_style((FAMILY, 16))
        .axis_desc_style((FAMILY, 18))
        .draw()?;
    let (lo, hi) = panel.range;
    let rgb = |v: Option<f64>| {
        let (r, g, b) = v.map_or(MASKED_RGB, |v| {
            let t = (v - lo) / (hi - lo);
            if panel.diverging {
                diverging_rgb(t)
            } else {
                sequential_rgb(t)
            }
        });
        RGBColor(r, g, b)
    };
    chart.draw_series((0..np).flat_map(|row| {
        (0..ns).map(move |column| {
            let (cx, cy) = (x0 + dx * column as f64, y0 + dy * row as f64);
            Rectangle::new(
                [(cx, cy), (cx + dx, cy + dy)],
                rgb(l.at(column, row)).filled(),
            )
        })
    }))?;
    // The colour scale, in the metric's shown unit.
    let unit_scale = MapQuantity::ReadyTime.metric().descriptor().unit.per_si();
    let (slo, shi) = (lo * unit_scale, hi * unit_scale);
    let mut scale = ChartBuilder::on(&bar)
        .margin_top(44)
        .margin_bottom(62)
        .margin_right(8)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, slo..shi)?;
    scale
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc("[s]")
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 16))
        .draw()?;
    const STEPS: usize = 48;
    let h = (shi - slo) / STEPS as f64;
    scale.draw_series((0..STEPS).map(|k| {
        let v = slo + h * k as f64;
        Rectangle::new(
            [(0.0, v), (1.0, v + h)],
            rgb(Some((v + 0.5 * h) / unit_scale)).filled(),
        )
    }))?;
    Ok(())
}

/// A stroke in millimetres with two or three significant figures, e.g. `3.2`, `32`, `316`.
fn stroke_label(mm: f64) -> String {
    if mm >= 10.0 {
        format!("{mm:.0}")
    } else if mm >= 1.0 {
        format!("{mm:.1}")
    } else {
        format!("{mm:.2}")
    }
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    caption: &str,
    panels: &[Panel],
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let lines = i32::try_from(caption.lines().count()).unwrap_or(1);
    let (top, body) = root.split_vertically(14 + 26 * lines);
    for (row, line) in caption.lines().enumerate() {
        top.draw(&Text::new(
            line.to_owned(),
            (20, 10 + 26 * i32::try_from(row).unwrap_or(0)),
            (FAMILY, 19).into_font().color(&BLACK),
        ))?;
    }
    for (area, panel) in body.split_evenly((2, 3)).iter().zip(panels) {
        draw_panel(area, panel)?;
    }
    root.present()
}

/// Where each strategy is fastest (the shortest ready time among those within the overshoot
/// specification), per profile, as a Markdown table.
fn wins_markdown(cells: &[MapCell], config: &MapConfig) -> String {
    let mut out = String::from("| profile |");
    for s in &config.strategies {
        let _ = write!(out, " {} |", s.label());
    }
    out.push_str(" no strategy within spec |\n|---|");
    out.push_str(&"---:|".repeat(config.strategies.len() + 1));
    out.push('\n');
    for &suppressor in &config.suppressors {
        let layers: Vec<MapLayer> = config
            .strategies
            .iter()
            .map(|&s| MapLayer::of(cells, config, s, suppressor, MapQuantity::ReadyTime))
            .collect();
        let mut wins = vec![0_usize; layers.len() + 1];
        for k in 0..layers.first().map_or(0, |l| l.values.len()) {
            let best = layers
                .iter()
                .enumerate()
                .filter_map(|(i, l)| l.values[k].filter(|_| l.within_spec[k]).map(|v| (i, v)))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            wins[best.map_or(layers.len(), |(i, _)| i)] += 1;
        }
        let _ = write!(out, "| {} |", suppressor.label());
        for w in wins {
            let _ = write!(out, " {w} |");
        }
        out.push('\n');
    }
    out
}

/// Runs the default map of `scenario` ([`MapConfig::of`]) and writes `map.svg`, `map.png`,
/// `map.md` and `map.csv` into `dir`, under `caption` (its lines drawn one under the other).
/// Returns the files written.
///
/// # Errors
/// A map that cannot run, or a file that cannot be written.
pub fn write(
    dir: &Path,
    caption: &str,
    scenario: &CheckedScenario,
) -> Result<Vec<PathBuf>, ScenarioError> {
    let config = MapConfig::of(scenario.get());
    let cells = run_map(scenario, &config, &|_| {}, &AtomicBool::new(false))?;
    let suppressor = Suppressor::JerkTime;
    let layer = |s| MapLayer::of(&cells, &config, s, suppressor, MapQuantity::ReadyTime);
    let layers: Vec<(Strategy, MapLayer)> =
        config.strategies.iter().map(|&s| (s, layer(s))).collect();
    let range = layers
        .iter()
        .filter_map(|(_, l)| l.range())
        .fold(None, |r: Option<(f64, f64)>, (lo, hi)| {
            Some(r.map_or((lo, hi), |(a, b)| (a.min(lo), b.max(hi))))
        })
        .map_or(
            (0.0, 1.0),
            |(lo, hi)| if hi > lo { (lo, hi) } else { (lo, lo + 1.0) },
        );
    let mut panels: Vec<Panel> = layers
        .iter()
        .map(|(s, l)| Panel {
            title: format!("{}: end-effector ready time [s]", s.label()),
            layer: l.clone(),
            range,
            diverging: false,
        })
        .collect();
    let difference = layer(Strategy::CascadedPfc).minus(&layer(Strategy::Industrial));
    let (a, b, _) = difference.wins();
    let m = difference
        .range()
        .map_or(1.0, |(lo, hi)| lo.abs().max(hi.abs()).max(1e-9));
    panels.push(Panel {
        title: format!("Cascaded PFC − industrial [s] (blue: PFC faster, {a} to {b} cells)"),
        layer: difference,
        range: (-m, m),
        diverging: true,
    });
    let title = format!(
        "Move map, bang-bang jerk: {} strokes × {} payloads on the load (in the plant only)\n{caption}",
        config.strokes_m.len(),
        config.payloads_kg.len()
    );
    let mut files = write_svg_and_png(
        &dir.join("map"),
        SIZE,
        |root| draw(root, &title, &panels),
        |root| draw(root, &title, &panels),
    )?;
    let page = format!(
        "# Move map\n\n{}\n\n{} strokes from {:.1} mm to {:.1} mm (logarithmic) × {} \
         payloads from 0 to {:.1} kg on the load (in the plant only), every strategy, bang-bang \
         acceleration and jerk: {} cells, each the worst case over the uncertainty set around it \
         ({}). Cells where each strategy has the shortest end-effector ready time among the \
         strategies within the overshoot specification in every case:\n\n{}\n\
         Grey cells in `map.svg`: no ready time (never settled) or, in the difference, a strategy \
         out of the overshoot specification. Every cell: `map.csv`.\n",
        caption.replace('\n', " · "),
        config.strokes_m.len(),
        config.strokes_m.first().copied().unwrap_or(0.0) * 1e3,
        config.strokes_m.last().copied().unwrap_or(0.0) * 1e3,
        config.payloads_kg.len(),
        config.payloads_kg.last().copied().unwrap_or(0.0),
        config.cells(),
        scenario.get().uncertainty.describe(),
        wins_markdown(&cells, &config)
    );
    for (name, text) in [("map.md", page), ("map.csv", map_csv(&cells))] {
        let path = dir.join(name);
        write_atomically(&path, text.as_bytes())?;
        files.push(path);
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scales_run_from_end_to_end() {
        assert_eq!(sequential_rgb(0.0), SEQUENTIAL[0]);
        assert_eq!(sequential_rgb(1.0), SEQUENTIAL[4]);
        assert_eq!(diverging_rgb(0.5), DIVERGING[1], "white at zero difference");
        assert_eq!(diverging_rgb(7.0), DIVERGING[2], "clamped");
        assert_eq!(sequential_rgb(f64::NAN), SEQUENTIAL[0], "no NaN colour");
    }
}
