//! The report's identification: the measured and fitted frequency responses of a flexible-model
//! fit ([`FlexibleFit`]) as a figure (magnitude, phase, coherence on a logarithmic frequency
//! axis, the resonance and the anti-resonance marked) and its figures as a Markdown table.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{DrawResult, FAMILY, write_svg_and_png};
use crate::engine::error::ScenarioError;
use crate::engine::identification::{FlexibleFit, unwrapped_phase_deg};
use crate::engine::scenario::write_atomically;

/// The identification figure's size in pixels: three panels side by side.
pub const SIZE: (u32, u32) = (1800, 620);

/// The colours of the measured responses (motor, load) and of the model.
const MEASURED: [RGBColor; 2] = [RGBColor(40, 110, 200), RGBColor(30, 150, 80)];
const MODEL: RGBColor = RGBColor(220, 100, 20);

/// Writes `identification.svg`, `identification.png` and `identification.md` of `fit` into
/// `dir`, under `caption`. Returns the files written.
///
/// # Errors
/// [`ScenarioError::Io`] when a file cannot be drawn or written.
pub fn write(dir: &Path, caption: &str, fit: &FlexibleFit) -> Result<Vec<PathBuf>, ScenarioError> {
    let mut files = write_svg_and_png(
        &dir.join("identification"),
        SIZE,
        |root| draw(root, caption, fit),
        |root| draw(root, caption, fit),
    )?;
    let path = dir.join("identification.md");
    write_atomically(&path, markdown(caption, fit).as_bytes())?;
    files.push(path);
    Ok(files)
}

/// The fitted figures as a Markdown table, with the record's band, coherence and residual.
#[must_use]
pub fn markdown(caption: &str, fit: &FlexibleFit) -> String {
    let mut out = format!(
        "# Flexible model identified from a frequency-response record\n\n{caption}\n\n\
         The {}: band {:.3} to {:.3} Hz, {}, fit residual {:.4} (RMS of ln \
         model/measured), {} response(s). Model order: {}.\n\n\
         | figure | fitted ± 95 % bound |\n|---|---|\n",
        fit.model_name(),
        fit.band_hz.0,
        fit.band_hz.1,
        fit.coherence_text(),
        fit.model_residual_rms(),
        fit.responses.len(),
        fit.order_note
    );
    for (name, value) in fit.model_rows() {
        out.push_str(&format!("| {name} | {value} |\n"));
    }
    if let Some(note) = fit.undetermined_note() {
        out.push_str(&format!("\nNot determined: {note}.\n"));
    }
    for warning in &fit.warnings {
        out.push_str(&format!("\nNote: {warning}.\n"));
    }
    out
}

/// One panel's value of a response line: magnitude in dB, phase in degrees or coherence.
#[derive(Clone, Copy)]
enum Quantity {
    Magnitude,
    Phase,
    Coherence,
}

impl Quantity {
    fn title(self) -> &'static str {
        match self {
            Self::Magnitude => "Magnitude",
            Self::Phase => "Phase (motor)",
            Self::Coherence => "Coherence",
        }
    }

    fn y_label(self) -> &'static str {
        match self {
            Self::Magnitude => "|X/I| [dB re 1 m/A or 1 m/s²/A]",
            Self::Phase => "phase [deg]",
            Self::Coherence => "coherence γ² [-]",
        }
    }
}

/// The band shown: the fitted band, a tenth wider on each side \[Hz].
fn shown_band(fit: &FlexibleFit) -> (f64, f64) {
    (fit.band_hz.0 / 1.1, fit.band_hz.1 * 1.1)
}

/// The points of one curve in the shown band: `(f, value)` of the measurement or the model.
fn curve(fit: &FlexibleFit, i: usize, quantity: Quantity, model: bool) -> Vec<(f64, f64)> {
    let r = &fit.responses[i];
    let (lo, hi) = shown_band(fit);
    let lines: Vec<usize> = (0..r.frf.frequency_hz.len())
        .filter(|&k| (lo..=hi).contains(&r.frf.frequency_hz[k]))
        .collect();
    let response: Vec<_> = lines
        .iter()
        .map(|&k| if model { r.model[k] } else { r.frf.response[k] })
        .collect();
    let values: Vec<f64> = match quantity {
        Quantity::Magnitude => response.iter().map(|h| 20.0 * h.norm().log10()).collect(),
        Quantity::Phase => unwrapped_phase_deg(&response),
        Quantity::Coherence => lines.iter().map(|&k| r.frf.coherence[k]).collect(),
    };
    lines
        .iter()
        .zip(values)
        .filter(|(_, v)| v.is_finite())
        .map(|(&k, v)| (r.frf.frequency_hz[k], v))
        .collect()
}

/// The y range of a panel: the curves of `responses`, padded by 8 %; the coherence 0 to 1.
fn y_range(fit: &FlexibleFit, quantity: Quantity, responses: &[usize]) -> (f64, f64) {
    if matches!(quantity, Quantity::Coherence) {
        return (0.0, 1.05);
    }
    let (lo, hi) = responses
        .iter()
        .flat_map(|&i| [false, true].map(|m| curve(fit, i, quantity, m)))
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, v)| {
            (lo.min(v), hi.max(v))
        });
    let pad = ((hi - lo) * 0.08).max(1e-6);
    (lo - pad, hi + pad)
}

/// The frequencies at 1, 2 and 5 times a power of ten between `lo` and `hi` \[Hz].
fn ticks_125(lo: f64, hi: f64) -> Vec<f64> {
    let first = lo.log10().floor() as i32;
    let last = hi.log10().ceil() as i32;
    (first..=last)
        .flat_map(|decade| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(decade)))
        .filter(|f| (lo..=hi).contains(f))
        .collect()
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    caption: &str,
    fit: &FlexibleFit,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let lines = i32::try_from(caption.lines().count()).unwrap_or(1);
    let (top, body) = root.split_vertically(14 + 28 * lines);
    for (row, line) in caption.lines().enumerate() {
        top.draw(&Text::new(
            line.to_owned(),
            (20, 10 + 28 * i32::try_from(row).unwrap_or(0)),
            (FAMILY, 21).into_font().color(&BLACK),
        ))?;
    }
    let (lo, hi) = shown_band(fit);
    let panels = [Quantity::Magnitude, Quantity::Phase, Quantity::Coherence];
    for (area, quantity) in body.split_evenly((1, 3)).iter().zip(panels) {
        let responses: Vec<usize> = match quantity {
            Quantity::Phase => vec![0],
            _ => (0..fit.responses.len()).collect(),
        };
        let (y_lo, y_hi) = y_range(fit, quantity, &responses);
        let mut chart = ChartBuilder::on(area)
            .margin(14)
            .caption(quantity.title(), (FAMILY, 26))
            .x_label_area_size(56)
            .y_label_area_size(86)
            .build_cartesian_2d(
                (lo..hi).log_scale().with_key_points(ticks_125(lo, hi)),
                y_lo..y_hi,
            )?;
        chart
            .configure_mesh()
            .x_desc("frequency [Hz] (logarithmic)")
            .x_label_formatter(&|f| format!("{f}"))
            .y_desc(quantity.y_label())
            .label_style((FAMILY, 19))
            .axis_desc_style((FAMILY, 21))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        for (name, f, colour) in [
            (
                "anti-resonance",
                fit.anti_resonance_hz.value,
                RGBColor(140, 60, 200),
            ),
            ("resonance", fit.resonance_hz.value, RGBColor(200, 60, 60)),
        ] {
            chart
                .draw_series(DashedLineSeries::new(
                    [(f, y_lo), (f, y_hi)],
                    8,
                    6,
                    colour.stroke_width(1),
                ))?
                .label(format!("{name} {f:.2} Hz"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(2))
                });
        }
        for &i in &responses {
            let colour = MEASURED[i % MEASURED.len()];
            let name = fit.responses[i].output.label();
            chart
                .draw_series(LineSeries::new(
                    curve(fit, i, quantity, false),
                    colour.stroke_width(2),
                ))?
                .label(format!("measured {name}"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
                });
            if !matches!(quantity, Quantity::Coherence) {
                chart
                    .draw_series(DashedLineSeries::new(
                        curve(fit, i, quantity, true),
                        6,
                        4,
                        MODEL.stroke_width(2),
                    ))?
                    .label(if i == 0 {
                        "fitted model"
                    } else {
                        "fitted model (load)"
                    })
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 24, y)], MODEL.stroke_width(3))
                    });
            }
        }
        chart
            .configure_series_labels()
            .position(match quantity {
                // The phase's upper right is empty: it falls to −180° above the resonance.
                Quantity::Phase => SeriesLabelPosition::UpperRight,
                _ => SeriesLabelPosition::LowerLeft,
            })
            .label_font((FAMILY, 17))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()?;
    }
    root.present()
}
