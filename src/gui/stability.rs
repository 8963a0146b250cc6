//! The "Stability" tab: the engine's linear loop analysis of each visible strategy on the
//! flexible plant: open-loop Bode magnitude and phase against frequency on a logarithmic axis,
//! gain and phase margins with their frequencies, the sensitivity peak `Ms`, and a red marker
//! when the closed loop is unstable; or, switched to "Sensitivities", the sensitivity `S`, the
//! complementary sensitivity `T`, the controller effort `KS` (current per unit of encoder noise)
//! and the load-force to motor and load position responses, with their peaks.
//!
//! The analyses are the simulator's ([`LoopAnalyses`], made with every re-simulation of the
//! strategies), so the tab follows the CLRT and coincidence-point sliders as they move
//! without a computation of its own. The plots draw `log10(f)` and label the ticks in Hz.
//! Nothing here computes a response.

use egui::{Color32, Grid, RichText, Ui};
use egui_plot::{
    Corner, HLine, Legend, Line, LineStyle, MarkerShape, Plot, PlotPoint, PlotPoints, Points, Text,
};

use super::command::Command;
use super::filters::{FiltersPanel, filters_response, filters_ui};
use super::job::fmt_elapsed;
use super::persisted::{StabilityView, ViewState};
use super::simulator::{LoopAnalyses, RunSet};
use super::widgets::{
    BAD, GOOD, decade_label, hz, log_spacer, nice_grid, strategy_color, tick, unstable_ui,
};
use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::linear::{BodePoint, LoopAnalysis, Peak};
use crate::engine::scenario::Scenario;

/// One strategy's analysis, as the tab lists it.
type Row<'a> = (Strategy, &'a Result<LoopAnalysis, ScenarioError>);

/// Draws the tab: the analyses of the `visible` strategies in the last runs; `pending` while
/// newer runs are being computed; the drive filters of the `scenario` in their `panel`. The
/// filters' edit, if one was made.
pub(super) fn stability_ui(
    ui: &mut Ui,
    runs: Option<&RunSet>,
    view: &mut ViewState,
    pending: bool,
    (scenario, panel): (&Scenario, &mut FiltersPanel),
) -> Option<Command> {
    let visible = &view.visible;
    let Some(runs) = runs else {
        ui.centered_and_justified(|ui| ui.label("Analysing the loops…"));
        return None;
    };
    let analyses: &LoopAnalyses = &runs.stability;
    let rows: Vec<Row<'_>> = visible
        .iter()
        .filter_map(|&s| analyses.of(s).map(|a| (s, a)))
        .collect();
    if rows.is_empty() {
        ui.label("No strategy is shown: switch one on in the toolbar.");
        return None;
    }
    ui.horizontal(|ui| {
        ui.selectable_value(&mut view.stability, StabilityView::OpenLoop, "Open loop");
        ui.selectable_value(
            &mut view.stability,
            StabilityView::Sensitivities,
            "Sensitivities",
        );
        ui.separator();
        ui.label(
            RichText::new(match view.stability {
                StabilityView::OpenLoop => "Open loop L = −K·P broken at the plant input, flexible plant (no dry friction, no limits)",
                StabilityView::Sensitivities => "Closed loop on the flexible plant (no dry friction, no limits): S = 1/(1+L), T = L/(1+L), KS, load force F to positions",
            })
            .strong(),
        );
        ui.weak(format!(
            "{} loops analysed in {}",
            analyses.len(),
            fmt_elapsed(analyses.elapsed)
        ));
        if pending {
            ui.spinner();
        }
    });
    match view.stability {
        StabilityView::OpenLoop => {
            margins_ui(ui, &rows);
            let choices: Vec<Strategy> = rows.iter().map(|(s, _)| *s).collect();
            let edit = egui::CollapsingHeader::new("Drive filters")
                .default_open(true)
                .show(ui, |ui| filters_ui(ui, scenario, &choices, panel))
                .body_returned
                .flatten();
            let edited = panel.strategy(scenario);
            bode_ui(ui, &rows, (scenario, edited));
            edit
        }
        StabilityView::Sensitivities => {
            peaks_ui(ui, &rows);
            sensitivities_ui(ui, &rows);
            None
        }
    }
}

/// A peak as `value unit @ f`.
fn peak_text(peak: Peak, scale: f64, unit: &str, decimals: usize) -> String {
    format!(
        "{:.*} {unit} @ {}",
        decimals,
        peak.value * scale,
        hz(peak.frequency_hz)
    )
}

fn peaks_ui(ui: &mut Ui, rows: &[Row<'_>]) {
    let headers = [
        "strategy",
        "Ms = max|S|",
        "Mt = max|T|",
        "max|KS| (noise to current)",
        "max|x2/F| (load compliance)",
        "max|x1/F| (motor)",
    ];
    analyses_grid(ui, "stability-peaks", &headers, rows, |ui, a| {
        let m = &a.margins;
        let p = &a.sensitivities.peaks;
        ui.label(format!(
            "{:.2} @ {}",
            m.sensitivity_peak,
            hz(m.sensitivity_peak_hz)
        ));
        ui.label(peak_text(p.complementary, 1.0, "", 2));
        ui.label(peak_text(p.control_effort_a_per_m, 1e-3, "A/mm", 1));
        ui.label(peak_text(p.load_compliance_m_per_n, 1e6, "µm/N", 2));
        ui.label(peak_text(p.motor_compliance_m_per_n, 1e6, "µm/N", 2));
    });
}

/// A table of the strategies' loop analyses: `headers` over one row a strategy, its name in its
/// colour and then its cells by `cells`, or the reason its loop could not be analysed and
/// blanks.
fn analyses_grid(
    ui: &mut Ui,
    id: &str,
    headers: &[&str],
    rows: &[Row<'_>],
    cells: impl Fn(&mut Ui, &LoopAnalysis),
) {
    Grid::new(id)
        .num_columns(headers.len())
        .striped(true)
        .spacing([24.0, 2.0])
        .show(ui, |ui| {
            for h in headers {
                ui.strong(*h);
            }
            ui.end_row();
            for (s, analysis) in rows {
                ui.label(RichText::new(s.label()).color(strategy_color(*s)).strong());
                match analysis {
                    Ok(a) => cells(ui, a),
                    Err(e) => {
                        ui.label(RichText::new(format!("cannot analyse: {e}")).color(BAD));
                        for _ in 2..headers.len() {
                            ui.label("");
                        }
                    }
                }
                ui.end_row();
            }
        });
}

/// A plot `height` high against `log10(f)`, its frequency axis and cursor shared through `link`,
/// its hover read-out in Hz and `y_unit`.
fn frequency_plot(
    name: &'static str,
    y_label: &'static str,
    y_unit: &'static str,
    link: egui::Id,
    height: f32,
) -> Plot<'static> {
    Plot::new(name)
        .height(height)
        .link_axis(link, [true, false])
        .link_cursor(link, [true, false])
        .x_axis_label("frequency f [Hz] (logarithmic)")
        .y_axis_label(y_label)
        .x_grid_spacer(log_spacer)
        .x_axis_formatter(|mark, _| decade_label(mark))
        .y_grid_spacer(nice_grid(28.0))
        .y_axis_formatter(|mark, _| tick(mark))
        .y_axis_min_width(40.0)
        .label_formatter(move |pos| {
            let p = match pos {
                egui_plot::HoverPosition::NearDataPoint { position, .. }
                | egui_plot::HoverPosition::Elsewhere { position } => *position,
            };
            Some(format!("f = {}\n{:.2} {y_unit}", hz(10f64.powf(p.x)), p.y))
        })
}

/// One curve of a sensitivity plot: a loop's response, `offset_db` added (a change of unit),
/// solid or dashed.
struct Curve {
    response: fn(&LoopAnalysis) -> &[BodePoint],
    offset_db: f64,
    dashed: bool,
}

/// One sensitivity plot: its id, its value axis's label and read-out unit, the corner of its
/// legend of the strategies, and its curves (each in every strategy's colour).
struct SensitivityPlot {
    name: &'static str,
    y_label: &'static str,
    y_unit: &'static str,
    corner: Corner,
    curves: &'static [Curve],
}

/// The five sensitivity curves on three plots sharing the frequency axis: `|S|` and `|T|`
/// (dashed) in dB, `|KS|` in dB re 1 A/mm, the load-force responses in dB re 1 µm/N (the
/// motor's dashed).
const SENSITIVITY_PLOTS: [SensitivityPlot; 3] = [
    SensitivityPlot {
        name: "sensitivity-s-t",
        y_label: "|S| solid, |T| dashed [dB]",
        y_unit: "dB",
        corner: Corner::RightBottom,
        curves: &[
            Curve {
                response: |a| &a.sensitivity,
                offset_db: 0.0,
                dashed: false,
            },
            Curve {
                response: |a| &a.sensitivities.complementary,
                offset_db: 0.0,
                dashed: true,
            },
        ],
    },
    SensitivityPlot {
        name: "sensitivity-ks",
        y_label: "|KS| noise to current [dB re 1 A/mm]",
        y_unit: "dB re 1 A/mm",
        corner: Corner::RightBottom,
        // dB of A/m to dB of A/mm: −60 dB.
        curves: &[Curve {
            response: |a| &a.sensitivities.control_effort,
            offset_db: -60.0,
            dashed: false,
        }],
    },
    SensitivityPlot {
        name: "sensitivity-load-force",
        y_label: "|x2/F| load, |x1/F| motor dashed [dB re 1 µm/N]",
        y_unit: "dB re 1 µm/N",
        corner: Corner::RightTop,
        // dB of m/N to dB of µm/N: +120 dB.
        curves: &[
            Curve {
                response: |a| &a.sensitivities.load_force_to_load,
                offset_db: 120.0,
                dashed: false,
            },
            Curve {
                response: |a| &a.sensitivities.load_force_to_motor,
                offset_db: 120.0,
                dashed: true,
            },
        ],
    },
];

/// A magnitude curve in its strategy's colour, `offset_db` added (a change of unit).
fn magnitude_curve(
    name: String,
    s: Strategy,
    points: &[BodePoint],
    offset_db: f64,
    dashed: bool,
) -> Line<'static> {
    let line = Line::new(
        name,
        PlotPoints::from(
            bode_series(points, |p| p.magnitude_db)
                .into_iter()
                .map(|[f, db]| [f, db + offset_db])
                .collect::<Vec<_>>(),
        ),
    )
    .color(strategy_color(s))
    .width(1.6);
    if dashed {
        line.style(LineStyle::dashed_loose())
    } else {
        line
    }
}

/// What the sensitivity plots mean, beside them.
const SENSITIVITY_NOTE: &str = "S: how much of a disturbance at the plant's output is left (Ms: the robustness). \
     T: how much encoder noise the motor follows. KS: the current one millimetre of encoder noise \
     costs at each frequency (it grows to Nyquist where a loop differences the position). x2/F: \
     how far the load gives under a force on it, closed loop; a curve that keeps rising to the \
     left has no integral action against a force (global PFC's independent model).";

/// The sensitivity plots in a 2 × 2 grid, the note in the fourth place.
fn sensitivities_ui(ui: &mut Ui, rows: &[Row<'_>]) {
    let ok: Vec<(Strategy, &LoopAnalysis)> = rows
        .iter()
        .filter_map(|(s, a)| a.as_ref().ok().map(|a| (*s, a)))
        .collect();
    // A legend in a lower corner lists its entries from the bottom up: the strategies are drawn
    // in reverse there, so that it reads in the paper's order. The curves of a strategy share
    // its name, hence one legend entry.
    let bottom_up: Vec<(Strategy, &LoopAnalysis)> = ok.iter().rev().copied().collect();
    let link = egui::Id::unique("sensitivity-frequency-axis");
    let width = ((ui.available_width() - 12.0) / 2.0).max(200.0);
    let height = ((ui.available_height() - 40.0) / 2.0).max(120.0);
    let plot_ui = |ui: &mut Ui, p: &SensitivityPlot| {
        let order = match p.corner {
            Corner::LeftBottom | Corner::RightBottom => &bottom_up,
            Corner::LeftTop | Corner::RightTop => &ok,
        };
        frequency_plot(p.name, p.y_label, p.y_unit, link, height)
            .width(width)
            .legend(
                Legend::default()
                    .position(p.corner)
                    .follow_insertion_order(true)
                    .background_alpha(0.85)
                    .text_style(egui::TextStyle::Small),
            )
            .show(ui, |plot| {
                for (s, a) in order {
                    for c in p.curves {
                        plot.line(magnitude_curve(
                            s.label().to_owned(),
                            *s,
                            (c.response)(a),
                            c.offset_db,
                            c.dashed,
                        ));
                    }
                }
            });
    };
    let [s_t, ks, load_force] = &SENSITIVITY_PLOTS;
    ui.horizontal(|ui| {
        plot_ui(ui, s_t);
        plot_ui(ui, ks);
    });
    ui.horizontal(|ui| {
        plot_ui(ui, load_force);
        ui.vertical(|ui| {
            ui.set_width(width);
            ui.add(egui::Label::new(RichText::new(SENSITIVITY_NOTE).weak()).wrap());
        });
    });
}

fn margins_ui(ui: &mut Ui, rows: &[Row<'_>]) {
    let headers = [
        "strategy",
        "gain margin (up, down)",
        "phase margin",
        "sensitivity peak Ms",
        "closed loop",
    ];
    analyses_grid(ui, "stability-margins", &headers, rows, |ui, a| {
        let m = &a.margins;
        ui.label(m.gain_margin_summary());
        ui.label(m.phase_margin_summary());
        ui.label(format!(
            "{:.2} ({:+.1} dB) @ {}",
            m.sensitivity_peak,
            20.0 * m.sensitivity_peak.log10(),
            hz(m.sensitivity_peak_hz)
        ));
        if a.stable {
            ui.label(
                RichText::new(format!(
                    "stable (largest pole |z| = {:.4})",
                    a.spectral_radius
                ))
                .color(GOOD),
            );
        } else {
            unstable_ui(ui, a.spectral_radius);
        }
    });
}

fn bode_series(points: &[BodePoint], value: fn(&BodePoint) -> f64) -> Vec<[f64; 2]> {
    points
        .iter()
        .filter(|p| p.frequency_hz > 0.0 && value(p).is_finite())
        .map(|p| [p.frequency_hz.log10(), value(p)])
        .collect()
}

/// One strategy's open-loop curve of `value` against `log10(f)`, in its colour.
fn bode_line(
    strategy: Strategy,
    analysis: &LoopAnalysis,
    value: fn(&BodePoint) -> f64,
) -> Line<'static> {
    Line::new(
        strategy.label(),
        PlotPoints::from(bode_series(&analysis.open_loop, value)),
    )
    .color(strategy_color(strategy))
    .width(1.8)
}

/// Where the −180° line's name goes on the phase plot of `traces` (log10 of the frequency, and
/// whether it hangs under the line or stands on it): the first stretch of the frequency axis from
/// its middle leftwards and then rightwards, a third of it wide, that no trace enters within a
/// label's height (a tenth of the phase range) under the line, or failing that above it; `None`
/// without traces or without a free stretch.
fn minus_180_label_place(traces: &[&[BodePoint]]) -> Option<(f64, egui::Align2)> {
    let points = || {
        traces
            .iter()
            .flat_map(|t| t.iter())
            .filter(|p| p.frequency_hz > 0.0 && p.phase_deg.is_finite())
    };
    let (lo, hi, low, high) = points().fold(
        (f64::INFINITY, f64::NEG_INFINITY, -180.0_f64, -180.0_f64),
        |(lo, hi, low, high), p| {
            let f = p.frequency_hz.log10();
            (
                lo.min(f),
                hi.max(f),
                low.min(p.phase_deg),
                high.max(p.phase_deg),
            )
        },
    );
    if hi <= lo {
        return None;
    }
    let (width, height) = ((hi - lo) / 3.0, 0.1 * (high - low).max(90.0));
    let free = |start: f64, band: (f64, f64)| {
        !points().any(|p| {
            let f = p.frequency_hz.log10();
            (start..=start + width).contains(&f) && (band.0..=band.1).contains(&p.phase_deg)
        })
    };
    let starts = [0.35, 0.25, 0.15, 0.05, 0.45, 0.55, 0.65].map(|k| lo + k * (hi - lo));
    let under = (-180.0 - height, -180.0 + 0.02 * height);
    let over = (-180.0 - 0.02 * height, -180.0 + height);
    starts
        .iter()
        .find(|&&x| free(x, under))
        .map(|&x| (x, egui::Align2::LEFT_TOP))
        .or_else(|| {
            starts
                .iter()
                .find(|&&x| free(x, over))
                .map(|&x| (x, egui::Align2::LEFT_BOTTOM))
        })
}

/// The Bode plots of the loops, and the filters of the strategy `edited` on `scenario` dashed in
/// its colour.
fn bode_ui(ui: &mut Ui, rows: &[Row<'_>], (scenario, edited): (&Scenario, Strategy)) {
    let link = egui::Id::unique("stability-frequency-axis");
    let height = ((ui.available_height() - 40.0) / 2.0).max(120.0);
    let plot = |name, y_label, y_unit| frequency_plot(name, y_label, y_unit, link, height);
    let ok: Vec<(Strategy, &LoopAnalysis)> = rows
        .iter()
        .filter_map(|(s, a)| a.as_ref().ok().map(|a| (*s, a)))
        .collect();
    let marker = Color32::from_gray(90);
    let frequencies: Vec<f64> = ok
        .first()
        .map(|(_, a)| a.open_loop.iter().map(|p| p.frequency_hz).collect())
        .unwrap_or_default();
    let (filter_db, filter_deg) = filters_response(scenario, edited, &frequencies);
    let filter_name = format!("{} filters (dashed)", edited.label());
    let filter_line = |points: Vec<[f64; 2]>| {
        Line::new(filter_name.clone(), PlotPoints::from(points))
            .color(strategy_color(edited))
            .style(LineStyle::dashed_loose())
            .width(1.5)
    };
    // One legend, on the magnitude plot (its upper right is empty: |L| falls with frequency);
    // the phase plot uses the same colours.
    let legend = Legend::default()
        .position(Corner::RightTop)
        .follow_insertion_order(true)
        .background_alpha(0.85)
        .text_style(egui::TextStyle::Small);
    plot("bode-magnitude", "open-loop magnitude |L| [dB]", "dB")
        .legend(legend)
        .show(ui, |plot| {
            plot.hline(
                HLine::new("0 dB (dots: gain crossovers)", 0.0)
                    .color(marker)
                    .style(LineStyle::dashed_dense())
                    .width(1.0),
            );
            if !filter_db.is_empty() {
                plot.line(filter_line(filter_db));
            }
            for (s, a) in &ok {
                plot.line(bode_line(*s, a, |p| p.magnitude_db));
                if let Some(pm) = a.margins.phase_margin {
                    // Named as the strategy's line, so that it shares its legend entry.
                    plot.points(
                        Points::new(s.label(), vec![[pm.frequency_hz.log10(), 0.0]])
                            .shape(MarkerShape::Circle)
                            .radius(4.0)
                            .color(strategy_color(*s)),
                    );
                }
            }
        });
    let traces: Vec<&[BodePoint]> = ok.iter().map(|(_, a)| a.open_loop.as_slice()).collect();
    let label = minus_180_label_place(&traces);
    plot("bode-phase", "open-loop phase arg L [deg]", "deg").show(ui, |plot| {
        plot.hline(
            HLine::new("−180°", -180.0)
                .color(marker)
                .style(LineStyle::dashed_dense())
                .width(1.0),
        );
        if let Some((label_at, anchor)) = label {
            // The line's name on the plot itself (the phase plot has no legend).
            plot.text(
                Text::new(
                    "−180° label",
                    PlotPoint::new(label_at, -180.0),
                    RichText::new("−180° (phase crossovers: gain margin)")
                        .small()
                        .color(marker),
                )
                .anchor(anchor),
            );
        }
        if !filter_deg.is_empty() {
            plot.line(filter_line(filter_deg));
        }
        for (s, a) in &ok {
            plot.line(bode_line(*s, a, |p| p.phase_deg));
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace(phase: impl Fn(f64) -> f64) -> Vec<BodePoint> {
        (0..=400)
            .map(|k| {
                let log_f = -1.0 + 4.0 * f64::from(k) / 400.0;
                BodePoint {
                    frequency_hz: 10f64.powf(log_f),
                    magnitude_db: 0.0,
                    phase_deg: phase(log_f),
                }
            })
            .collect()
    }

    #[test]
    fn the_minus_180_label_stands_where_no_phase_curve_passes() {
        // One curve falls through −180° at log f = 1.2 and keeps falling; another sits just under
        // −180° from the middle of the axis on (as a PFC loop's can).
        let falling = trace(|x| -90.0 - 60.0 * (x + 1.0));
        let hugging = trace(|x| if x > 0.8 { -185.0 } else { -120.0 });
        let (x, anchor) =
            minus_180_label_place(&[&falling, &hugging]).expect("a place for the label");
        let width = 4.0 / 3.0;
        for t in [&falling, &hugging] {
            for p in t.iter() {
                let f = p.frequency_hz.log10();
                if (x..=x + width).contains(&f) {
                    let (below, above) = if anchor == egui::Align2::LEFT_TOP {
                        (-180.0 - 24.0, -180.0)
                    } else {
                        (-180.0, -180.0 + 24.0)
                    };
                    assert!(
                        !(below..=above).contains(&p.phase_deg),
                        "a curve at {} deg under the label at log f {f}",
                        p.phase_deg
                    );
                }
            }
        }
        assert!(minus_180_label_place(&[]).is_none());
    }
}
