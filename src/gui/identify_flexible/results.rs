//! The flexible window's results: the model the fit gives and only that one (its heading, what
//! the record does not determine, its figures beside the scenario's, its residual, the order and
//! the engine's notes), and the stages behind it in a collapsed "Stages of the fit". It formats
//! the engine's [`FlexibleFit`]; it fits nothing and chooses no model.

use egui::{CollapsingHeader, Grid, RichText, Ui};

use super::super::widgets::{WARNING, hz};
use crate::engine::identification::{
    AxisFrf, CURRENT_LOOP_ROW, Chain, DELAY_ROW, FlexibleFit, TwoMass, figure_text,
};
use crate::engine::scenario::Scenario;

/// The heading of a measured response's fit, as `identify --frf` prints it: the model, the
/// response's lines, the drive's sample time and the signal it ends at, and the coherence when
/// the file holds one.
pub(super) fn response_heading(fit: &FlexibleFit, frf: &AxisFrf) -> String {
    format!(
        "Flexible {} from {}; {}.",
        fit.model_name(),
        frf.description(),
        fit.coherence_text()
    )
}

/// What the model the fit gives is fitted to, in words for the intro above the options.
pub(super) fn intro_text(fit: Option<&FlexibleFit>) -> String {
    let model = match fit.and_then(FlexibleFit::chosen_chain) {
        Some(chain) => {
            let n = chain.model.masses_kg.len();
            format!(
                "a chain of {n} masses m1 to m{n} on {} springs and dampers, and fv, fitted to it",
                n - 1
            )
        }
        None => "m1, m2, k, c and fv of the two-mass model (eq. 1-2) fitted to it".to_owned(),
    };
    format!(
        "The response from the current to the motor position (and the end effector, when \
         recorded), estimated from the excitation (Welch H1), with {model} (Levenberg–Marquardt)."
    )
}

/// The model the fit gives: its heading, what the record does not determine and its figures
/// beside the scenario's plant. `heading` is the response's heading when the
/// fit is of a measured response, `elapsed` how long the fit took.
pub(super) fn results_ui(
    ui: &mut Ui,
    fit: &FlexibleFit,
    scenario: &Scenario,
    (heading, elapsed): (Option<String>, String),
) {
    ui.label(
        heading.unwrap_or_else(|| format!("Flexible {}, fitted in {elapsed}.", fit.model_name())),
    );
    if let Some(note) = fit.undetermined_note() {
        ui.label(RichText::new(format!("Undetermined: {note}.")).color(WARNING));
    }
    // The drive's rows beside the plant's drive, the others beside the plant's figures in turn.
    let mut figures = scenario_figures(fit, scenario).into_iter();
    let current_loop = scenario
        .plant
        .current_loop_bandwidth_hz
        .map_or_else(|| "ideal".to_owned(), |f| format!("{} bandwidth", hz(f)));
    let rows: Vec<_> = fit
        .model_rows()
        .into_iter()
        .map(|row| {
            let now = match row.0.as_str() {
                DELAY_ROW => "none (the plant has no delay)".to_owned(),
                CURRENT_LOOP_ROW => current_loop.clone(),
                _ => figures.next().unwrap_or_else(|| "—".to_owned()),
            };
            (row, now)
        })
        .collect();
    figures_grid(
        ui,
        "flexible-results",
        rows.into_iter(),
        fit,
        fit.model_residual_rms(),
    );
}

/// The order the fit gives and why, what the measured response shows, and the engine's notes on
/// the record.
pub(super) fn notes_ui(ui: &mut Ui, fit: &FlexibleFit) {
    ui.label(format!("Model order: {}.", fit.order_note));
    let listed = |f: &[f64]| {
        if f.is_empty() {
            "none".to_owned()
        } else {
            f.iter().map(|f| hz(*f)).collect::<Vec<_>>().join(", ")
        }
    };
    ui.label(format!(
        "The measured response shows resonances at {} and anti-resonances at {} (a two-mass \
         axis shows one of each).",
        listed(&fit.measured_resonances_hz),
        listed(&fit.measured_anti_resonances_hz)
    ));
    for warning in &fit.warnings {
        ui.label(RichText::new(format!("Note: {warning}.")).color(WARNING));
    }
}

/// The scenario's figure beside each of [`FlexibleFit::model_rows`]: the two-mass plant's, or
/// the chain's (a dash where the plant has no such mass or spring), then `fv`.
fn scenario_figures(fit: &FlexibleFit, scenario: &Scenario) -> Vec<String> {
    let plant = &scenario.plant;
    let fv = format!("{} N·s/m", figure_text(plant.viscous_friction_n_s_per_m, 3));
    let Some(chain) = fit.chosen_chain() else {
        let figures = plant.figures();
        let now = TwoMass::of(plant);
        return vec![
            format!("{} kg", figure_text(plant.m1_kg, 3)),
            format!("{} kg", figure_text(figures.load_mass_kg, 3)),
            format!("{} kg", figure_text(figures.total_mass_kg, 3)),
            format!("{} N/m", figure_text(plant.stiffness_n_per_m, 0)),
            format!("{} N·s/m", figure_text(figures.damping_n_s_per_m, 3)),
            fv,
            hz(now.resonance_hz()),
            format!("{:.4}", now.resonance_damping()),
            hz(now.anti_resonance_hz()),
            format!("{:.4}", now.anti_resonance_damping()),
            format!("{:.5} s (jerk time now)", scenario.trajectory.jerk_time_s),
        ];
    };
    let now = Chain::of(plant);
    let (free, held) = now.spectra();
    let dash = || "—".to_owned();
    let mut figures: Vec<String> = (0..chain.masses_kg.len())
        .map(|j| {
            now.masses_kg
                .get(j)
                .map_or_else(dash, |m| format!("{} kg", figure_text(*m, 3)))
        })
        .collect();
    for j in 0..chain.stiffness_n_per_m.len() {
        let spring = now.springs.get(j);
        figures.push(spring.map_or_else(dash, |s| format!("{} N/m", figure_text(s.0, 0))));
        figures.push(spring.map_or_else(dash, |s| format!("{} N·s/m", figure_text(s.1, 3))));
    }
    for j in 0..chain.resonances_hz.len() {
        figures.push(free.get(j).map_or_else(dash, |m| hz(m.frequency_hz)));
    }
    for j in 0..chain.anti_resonances_hz.len() {
        figures.push(held.get(j).map_or_else(dash, |m| {
            format!("{}, ζ {:.4}", hz(m.frequency_hz), m.damping_ratio)
        }));
    }
    figures.push(fv);
    figures
}

/// A grid of `rows` (figure, fitted ± bound, the scenario's now), then the record's band,
/// coherence and the model's `residual_rms`.
fn figures_grid(
    ui: &mut Ui,
    id: &str,
    rows: impl Iterator<Item = ((String, String), String)>,
    fit: &FlexibleFit,
    residual_rms: f64,
) {
    Grid::new(id)
        .num_columns(3)
        .spacing([16.0, 3.0])
        .striped(true)
        .show(ui, |ui| {
            ui.strong("figure");
            ui.strong("fitted ± 95 % bound");
            ui.strong("scenario's plant now");
            ui.end_row();
            let record = (
                (
                    "record".to_owned(),
                    format!(
                        "band {} to {}, {}",
                        hz(fit.band_hz.0),
                        hz(fit.band_hz.1),
                        fit.coherence_text()
                    ),
                ),
                format!("fit residual {residual_rms:.4} (RMS of ln model/measured)"),
            );
            for ((name, fitted), now) in rows.chain(std::iter::once(record)) {
                ui.label(name);
                ui.label(fitted);
                ui.label(now);
                ui.end_row();
            }
        });
}

/// The stages behind the model the fit gives, collapsed: the two-mass fit a chain started from,
/// or the chain fitted beside the two-mass model it did not replace.
pub(super) fn stages_ui(ui: &mut Ui, fit: &FlexibleFit) {
    CollapsingHeader::new("Stages of the fit")
        .id_salt("flexible-stages")
        .default_open(false)
        .show(ui, |ui| {
            let converged = |yes: bool, iterations: usize| {
                if yes {
                    format!("converged in {iterations} iterations")
                } else {
                    format!("did not converge: stopped after {iterations} iterations")
                }
            };
            let two_mass = format!(
                "The two-mass model (eq. 1-2), fitted first: residual {:.4}, {}{}.",
                fit.residual_rms,
                converged(fit.converged, fit.iterations),
                if fit.chosen_chain().is_some() {
                    "; the chain replaced it"
                } else {
                    "; the model shown"
                }
            );
            ui.label(two_mass);
            if fit.chosen_chain().is_some() {
                let rows = fit.rows().into_iter().map(|(n, v)| (n.to_owned(), v));
                stage_grid(ui, "flexible-stage-two-mass", rows);
            }
            match &fit.chain {
                Some(chain) if fit.chosen_chain().is_none() => {
                    ui.label(format!(
                        "The {}-mode chain, fitted beside it and not kept: residual {:.4}, {}.",
                        chain.modes(),
                        chain.residual_rms,
                        converged(chain.converged, chain.iterations)
                    ));
                    stage_grid(ui, "flexible-stage-chain", chain.rows().into_iter());
                }
                Some(chain) => {
                    ui.label(format!(
                        "Then the {}-mode chain, the model shown: residual {:.4}, {}.",
                        chain.modes(),
                        chain.residual_rms,
                        converged(chain.converged, chain.iterations)
                    ));
                }
                None => {
                    ui.label("No chain was fitted: the response asked for none.");
                }
            }
        });
}

/// A stage's figures: name and fitted value with its bound.
fn stage_grid(ui: &mut Ui, id: &str, rows: impl Iterator<Item = (String, String)>) {
    Grid::new(id)
        .num_columns(2)
        .spacing([16.0, 2.0])
        .striped(true)
        .show(ui, |ui| {
            for (name, fitted) in rows {
                ui.label(name);
                ui.label(fitted);
                ui.end_row();
            }
        });
}
