//! The headless report: figures (SVG and PNG), scorecard, the paper's tables and the scenario,
//! written to a folder without a window. The command line and the GUI's export call [`write()`].
//!
//! The figures put the motor, the load and the current side by side for the chosen strategies,
//! each axis with its unit, a legend, and a caption naming the scenario, sized to stay legible at
//! the width of a printed page. Text is rendered with the DejaVu Sans font shipped in `assets/`.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

pub mod identification;
pub mod map;

use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::export::codegen::{self, CodeOptions};
use crate::engine::identification::FlexibleFit;
use crate::engine::run::SimResult;
use crate::engine::scenario::caption::caption;
use crate::engine::scenario::simulate_all;
use crate::engine::scenario::{CheckedScenario, write_atomically};
use crate::engine::studies::{Comparison, scorecard, scorecard_csv, scorecard_markdown};

/// The font every figure uses (DejaVu Sans, free licence, see `assets/fonts/LICENSE`).
const FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
/// The family name the figures ask plotters for.
const FAMILY: &str = "sans-serif";

/// Figure size in pixels: three panels side by side, for a page-wide figure.
pub const FIGURE_SIZE: (u32, u32) = (1800, 620);

/// The colour of each strategy, the same in the GUI and the report.
#[must_use]
pub fn strategy_rgb(strategy: Strategy) -> (u8, u8, u8) {
    strategy.descriptor().rgb
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is compiled in; a failure here would be a build defect the tests catch.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// One panel: a title, a y label with unit, and a signal per run.
struct Panel {
    title: &'static str,
    y_label: &'static str,
    signal: fn(&SimResult, usize) -> f64,
    band: Option<f64>,
}

fn panels(tolerance_mm: f64) -> [Panel; 3] {
    [
        Panel {
            title: "Motor: tracking error",
            y_label: "reference − x1 [mm]",
            signal: |r, n| r.traces.tracking_error_m(n) * 1e3,
            band: Some(tolerance_mm),
        },
        Panel {
            title: "Load: deflection",
            y_label: "x2 − x1 [mm]",
            signal: |r, n| r.traces.deflection_m(n) * 1e3,
            band: None,
        },
        Panel {
            title: "Current",
            y_label: "current [A]",
            signal: |r, n| r.traces.current_a[n],
            band: None,
        },
    ]
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    caption: &str,
    results: &[SimResult],
    tolerance_m: f64,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let lines = i32::try_from(caption.lines().count()).unwrap_or(1);
    let (top, body) = root.split_vertically(14 + 28 * lines);
    for (row, line) in caption.lines().enumerate() {
        let y = 10 + 28 * i32::try_from(row).unwrap_or(0);
        top.draw(&Text::new(
            line.to_owned(),
            (20, y),
            (FAMILY, 21).into_font().color(&BLACK),
        ))?;
    }
    let t_end = results
        .iter()
        .filter_map(|r| r.traces.t_s.last().copied())
        .fold(0.0_f64, f64::max)
        .max(1e-3);
    for (area, panel) in body
        .split_evenly((1, 3))
        .iter()
        .zip(panels(tolerance_m * 1e3))
    {
        let values = results
            .iter()
            .flat_map(|r| (0..r.traces.len()).map(move |n| (panel.signal)(r, n)));
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        let (lo, hi) = if lo.is_finite() {
            (lo, hi)
        } else {
            (-1.0, 1.0)
        };
        let pad = ((hi - lo) * 0.08).max(1e-6);
        let mut chart = ChartBuilder::on(area)
            .margin(14)
            .caption(panel.title, (FAMILY, 26))
            .x_label_area_size(56)
            .y_label_area_size(86)
            .build_cartesian_2d(0.0..t_end, (lo - pad)..(hi + pad))?;
        // As many decimals as a tenth of the span needs, and no "−0.0" for a tick at zero.
        let decimals = (-((hi - lo + 2.0 * pad) / 10.0).log10().floor()).max(0.0) as usize;
        chart
            .configure_mesh()
            .x_desc("time [s]")
            .y_desc(panel.y_label)
            .y_label_formatter(&|v| tick_label(*v, decimals))
            .label_style((FAMILY, 19))
            .axis_desc_style((FAMILY, 21))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        if let Some(band) = panel.band {
            for level in [band, -band] {
                chart.draw_series(DashedLineSeries::new(
                    [(0.0, level), (t_end, level)],
                    8,
                    6,
                    RGBColor(120, 120, 120).stroke_width(1),
                ))?;
            }
        }
        for r in results {
            let (red, green, blue) = strategy_rgb(r.strategy);
            let color = RGBColor(red, green, blue);
            chart
                .draw_series(LineSeries::new(
                    (0..r.traces.len()).map(|n| (r.traces.t_s[n], (panel.signal)(r, n))),
                    color.stroke_width(2),
                ))?
                .label(r.strategy.label())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(3))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FAMILY, 19))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()?;
    }
    root.present()
}

/// Draws the figure of `results` to an SVG and a PNG file (`stem.svg`, `stem.png`).
///
/// # Errors
/// [`ScenarioError::Io`] when a file cannot be drawn or written.
pub fn write_figures(
    stem: &Path,
    caption: &str,
    results: &[SimResult],
    tolerance_m: f64,
) -> Result<Vec<PathBuf>, ScenarioError> {
    write_svg_and_png(
        stem,
        FIGURE_SIZE,
        |root| draw(root, caption, results, tolerance_m),
        |root| draw(root, caption, results, tolerance_m),
    )
}

/// Draws one figure of `size` pixels twice, by `svg` to `stem.svg` and by `png` to `stem.png`
/// (the same drawing function on each backend), each written atomically.
fn write_svg_and_png(
    stem: &Path,
    size: (u32, u32),
    svg: impl for<'a> FnOnce(&DrawingArea<SVGBackend<'a>, Shift>) -> DrawResult<SVGBackend<'a>>,
    png: impl for<'a> FnOnce(&DrawingArea<BitMapBackend<'a>, Shift>) -> DrawResult<BitMapBackend<'a>>,
) -> Result<Vec<PathBuf>, ScenarioError> {
    register_font();
    let svg_path = stem.with_extension("svg");
    let png_path = stem.with_extension("png");
    let err = |path: &Path, e: String| ScenarioError::Io {
        path: path.display().to_string(),
        message: e,
    };
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        svg(&root).map_err(|e| err(&svg_path, e.to_string()))?;
    }
    write_atomically(&svg_path, text.as_bytes())?;
    let mut pixels = vec![0_u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        png(&root).map_err(|e| err(&png_path, e.to_string()))?;
    }
    let image = image::RgbImage::from_raw(size.0, size.1, pixels)
        .ok_or_else(|| err(&png_path, "the bitmap has the wrong size".to_owned()))?;
    let mut encoded = std::io::Cursor::new(Vec::new());
    image
        .write_to(&mut encoded, image::ImageFormat::Png)
        .map_err(|e| err(&png_path, e.to_string()))?;
    write_atomically(&png_path, &encoded.into_inner())?;
    Ok(vec![svg_path, png_path])
}

/// Writes the whole report of `scenario` for `strategies` into `dir` (created if needed):
/// `figures.svg`, `figures.png`, `scorecard.md`, `scorecard.csv`, `tables.md`, `tables.csv` and
/// `scenario.ron`, the strategies' generated C controllers in `controller/` with their list
/// `controller/controller.md` ([`codegen::write_controllers`]: double precision, the planner,
/// the benchmark), with `identified` the flexible model's `identification.svg`, `.png` and
/// `.md` ([`identification::write`]), and `with_map` the move map's `map.svg`, `.png`, `.md` and
/// `.csv` ([`map::write`]). Returns the files written.
///
/// # Errors
/// A tuning that cannot be designed, or a file that cannot be written.
pub fn write(
    scenario: &CheckedScenario,
    strategies: &[Strategy],
    identified: Option<&FlexibleFit>,
    with_map: bool,
    dir: &Path,
) -> Result<Vec<PathBuf>, ScenarioError> {
    std::fs::create_dir_all(dir).map_err(|e| ScenarioError::Io {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let results: Vec<SimResult> = simulate_all(scenario, strategies)
        .into_iter()
        .collect::<Result<_, _>>()?;
    let s = scenario.get();
    let caption = caption(s, strategies);
    let mut files = write_figures(
        &dir.join("figures"),
        &caption.to_string(),
        &results,
        s.spec.motor_window_m,
    )?;
    let rows = scorecard(&results);
    let comparison = Comparison::run(scenario)?;
    let outputs = [
        (
            "scorecard.md",
            format!(
                "# Scorecard\n\n{}\n\n{}",
                caption.one_line(),
                scorecard_markdown(&rows, s.spec.overshoot_limit_m)
            ),
        ),
        ("scorecard.csv", scorecard_csv(&rows)),
        (
            "tables.md",
            format!(
                "# The paper's Tables 1 and 2 for this scenario\n\n{}",
                comparison.to_markdown()
            ),
        ),
        ("tables.csv", comparison.to_csv()),
        ("scenario.ron", s.to_ron()),
    ];
    for (name, text) in outputs {
        let path = dir.join(name);
        write_atomically(&path, text.as_bytes())?;
        files.push(path);
    }
    let code = CodeOptions {
        benchmark: true,
        ..CodeOptions::default()
    };
    files.extend(codegen::write_controllers(
        scenario,
        strategies,
        code,
        &dir.join("controller"),
    )?);
    if let Some(fit) = identified {
        files.extend(identification::write(dir, &caption.to_string(), fit)?);
    }
    if with_map {
        files.extend(map::write(dir, &caption.to_string(), scenario)?);
    }
    Ok(files)
}

/// A tick's value with `decimals` decimals, without the sign of a value that rounds to zero.
fn tick_label(value: f64, decimals: usize) -> String {
    let text = format!("{value:.decimals$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_owned(),
        _ => text,
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_tick_at_zero_has_no_sign() {
        assert_eq!(super::tick_label(-1e-17, 1), "0.0");
        assert_eq!(super::tick_label(-0.04, 1), "0.0");
        assert_eq!(super::tick_label(-0.25, 1), "-0.2");
        assert_eq!(super::tick_label(3.0, 0), "3");
    }

    use super::*;
    use crate::engine::scenario::presets;

    #[test]
    fn the_figure_and_the_scorecard_carry_the_engines_caption() {
        let scenario = presets::default_scenario().check().expect("checks");
        let shown = [Strategy::Industrial, Strategy::CascadedPfc];
        let dir = tempfile::tempdir().expect("a temporary directory");
        write(&scenario, &shown, None, false, dir.path()).expect("the report is written");
        let svg = std::fs::read_to_string(dir.path().join("figures.svg")).expect("the figure");
        let expected = caption(scenario.get(), &shown);
        for line in expected.lines() {
            assert!(svg.contains(line), "the figure shows `{line}`");
        }
        let scorecard =
            std::fs::read_to_string(dir.path().join("scorecard.md")).expect("the scorecard");
        assert!(
            scorecard.contains(&expected.one_line()),
            "the scorecard names the scenario"
        );
    }
}
