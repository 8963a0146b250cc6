//! The flexible window's plots: the measured and fitted magnitude of each response (the motor's,
//! and the end effector's when recorded), the motor's phase and the coherence against frequency
//! on a logarithmic axis, with the fitted model's resonances and anti-resonances marked. It
//! draws the engine's responses and computes nothing of them.

use egui::{Color32, Ui};
use egui_plot::{Corner, Legend, Line, LineStyle, Plot, PlotPoints, VLine};
use realfft::num_complex::Complex64;

use super::super::widgets::{hz, log_125_label, log_spacer, nice_grid, tick};
use crate::engine::identification::{
    FlexibleFit, MeasuredResponse as Response, OutputSignal, unwrapped_phase_deg,
};

/// The masses of the model the fit gives: two, or the chosen chain's.
pub(super) fn model_masses(fit: &FlexibleFit) -> usize {
    fit.chosen_chain().map_or(2, |c| c.model.masses_kg.len())
}

/// A response's symbol on an axis and its name in a legend, the load's named for the mass the
/// model takes it on (the last: `X3/I` on a three-mass chain).
pub(super) fn output_names(fit: &FlexibleFit, output: OutputSignal) -> (String, String) {
    let last = model_masses(fit);
    match output {
        OutputSignal::MotorPosition => (output.symbol().to_owned(), output.label().to_owned()),
        OutputSignal::LoadPosition if last == 2 => {
            (output.symbol().to_owned(), output.label().to_owned())
        }
        OutputSignal::LoadPosition => (
            format!("X{last}/I"),
            format!("end effector m{last} position / current"),
        ),
        OutputSignal::LoadAcceleration => (
            format!("A{last}/I"),
            if last == 2 {
                output.label().to_owned()
            } else {
                format!("end effector m{last} acceleration / current")
            },
        ),
    }
}

/// The colours of the measured responses and of the model.
const MEASURED: [Color32; 2] = [
    Color32::from_rgb(40, 110, 200),
    Color32::from_rgb(30, 150, 80),
];
const MODEL: Color32 = Color32::from_rgb(220, 100, 20);

/// The lines of a response within a quarter past the fitted band (the lines below it carry no
/// excitation).
fn shown_lines(r: &Response, band: (f64, f64)) -> Vec<usize> {
    let shown = band.0 / 1.25..=band.1 * 1.25;
    (0..r.frf.frequency_hz.len())
        .filter(|&k| shown.contains(&r.frf.frequency_hz[k]))
        .collect()
}

/// `[log10(f), value]` over the shown lines of a response.
fn series(r: &Response, band: (f64, f64), value: impl Fn(usize) -> f64) -> Vec<[f64; 2]> {
    shown_lines(r, band)
        .into_iter()
        .map(|k| [r.frf.frequency_hz[k].log10(), value(k)])
        .collect()
}

/// The resonances and the anti-resonances of the fitted model as named vertical lines.
fn mode_marks(plot: &mut egui_plot::PlotUi<'_>, fit: &FlexibleFit) {
    const RESONANCE: Color32 = Color32::from_rgb(200, 60, 60);
    const ANTI_RESONANCE: Color32 = Color32::from_rgb(140, 60, 200);
    let mark = |name: String, f_hz: f64, color: Color32| {
        VLine::new(name, f_hz.log10())
            .color(color)
            .style(LineStyle::dashed_dense())
            .width(1.0)
    };
    if let Some(chain) = fit.chosen_chain() {
        let marks = [
            ("resonance", &chain.resonances_hz, RESONANCE),
            ("anti-resonance", &chain.anti_resonances_hz, ANTI_RESONANCE),
        ];
        for (name, modes, color) in marks {
            for (j, f) in modes.iter().enumerate() {
                let label = format!("{name} {} {} {}", j + 1, hz(f.value), f.bound_text());
                plot.vline(mark(label, f.value, color));
            }
        }
        return;
    }
    for (name, f_hz, color) in [
        ("resonance", fit.resonance_hz.value, RESONANCE),
        (
            "anti-resonance",
            fit.anti_resonance_hz.value,
            ANTI_RESONANCE,
        ),
    ] {
        plot.vline(mark(format!("{name} {}", hz(f_hz)), f_hz, color));
    }
}

/// Magnitude, phase and (when measured) coherence against frequency (logarithmic), measured and
/// fitted, with the resonance and anti-resonance marked.
pub(super) fn response_plots_ui(ui: &mut Ui, fit: &FlexibleFit, coherence: bool) {
    let link = egui::Id::unique("flexible-frequency-axis");
    let plot = |name: &'static str, y_label: String, height: f32| {
        Plot::new(name)
            .height(height)
            // The wheel scrolls the window; Ctrl+wheel zooms, a drag pans.
            .allow_scroll(false)
            .link_axis(link, [true, false])
            .link_cursor(link, [true, false])
            .x_axis_label("frequency f [Hz] (logarithmic)")
            .y_axis_label(y_label)
            .x_grid_spacer(log_spacer)
            .x_axis_formatter(|mark, _| log_125_label(mark))
            .y_grid_spacer(nice_grid(24.0))
            .y_axis_formatter(|mark, _| tick(mark))
            .y_axis_min_width(44.0)
            .include_x(fit.band_hz.0.log10())
            .include_x(fit.band_hz.1.log10())
    };
    let legend = Legend::default()
        .position(Corner::RightTop)
        .follow_insertion_order(true)
        .background_alpha(0.85)
        .text_style(egui::TextStyle::Small);
    for (i, r) in fit.responses.iter().enumerate() {
        let (symbol, name) = output_names(fit, r.output);
        let mut shown = plot(
            ["flexible-magnitude-0", "flexible-magnitude-1"][i.min(1)],
            format!("|{symbol}| [dB re 1 {}]", r.output.unit()),
            170.0,
        );
        if i == 0 {
            shown = shown.legend(legend.clone());
        }
        shown.show(ui, |plot| {
            measured_and_model(plot, fit, i, &format!("measured {name}"), Value::Magnitude);
        });
    }
    let motor = &fit.responses[0];
    plot(
        "flexible-phase",
        format!("phase of {} [deg]", motor.output.symbol()),
        150.0,
    )
    .show(ui, |plot| {
        measured_and_model(plot, fit, 0, "measured", Value::Phase);
    });
    if !coherence {
        return;
    }
    plot("flexible-coherence", "coherence γ² [-]".to_owned(), 120.0)
        .include_y(0.0)
        .include_y(1.0)
        .show(ui, |plot| {
            for (i, r) in fit.responses.iter().enumerate() {
                plot.line(
                    Line::new(
                        format!("coherence, {}", output_names(fit, r.output).1),
                        PlotPoints::from(series(r, fit.band_hz, |k| r.frf.coherence[k])),
                    )
                    .color(MEASURED[i % MEASURED.len()])
                    .width(1.4),
                );
            }
            mode_marks(plot, fit);
        });
}

/// What a curve shows of a response.
#[derive(Clone, Copy)]
enum Value {
    /// `20·log10|H|` \[dB].
    Magnitude,
    /// The engine's unwrapped phase \[deg].
    Phase,
}

/// `[log10(f), value]` of `response` (measured or model) at the lines of `r` shown; the phase
/// unwrapped over those lines only, so that the measurement and the model start on the same
/// branch.
fn curve(r: &Response, band: (f64, f64), response: &[Complex64], value: Value) -> Vec<[f64; 2]> {
    let points = series(r, band, |k| k as f64);
    let shown: Vec<Complex64> = points.iter().map(|p| response[p[1] as usize]).collect();
    let values: Vec<f64> = match value {
        Value::Magnitude => shown.iter().map(|h| 20.0 * h.norm().log10()).collect(),
        Value::Phase => unwrapped_phase_deg(&shown),
    };
    points.iter().zip(values).map(|(p, v)| [p[0], v]).collect()
}

/// Response `i`'s measured and fitted `value` and the modes' marks.
fn measured_and_model(
    plot: &mut egui_plot::PlotUi<'_>,
    fit: &FlexibleFit,
    i: usize,
    name: &str,
    value: Value,
) {
    let r = &fit.responses[i];
    plot.line(
        Line::new(
            name,
            PlotPoints::from(curve(r, fit.band_hz, &r.frf.response, value)),
        )
        .color(MEASURED[i % MEASURED.len()])
        .width(1.6),
    );
    plot.line(
        Line::new(
            "fitted model",
            PlotPoints::from(curve(r, fit.band_hz, &r.model, value)),
        )
        .color(MODEL)
        .style(LineStyle::dashed_loose())
        .width(1.4),
    );
    mode_marks(plot, fit);
}
