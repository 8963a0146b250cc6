//! Measured frequency responses from a drive tool (File › Import measured frequency
//! response…): the response read by the engine, kept for the flexible identification window,
//! and the small window that asks for what the file does not say.
//!
//! Reading is the engine's ([`RecordFile`], [`read_response`], [`axis_response`]): the sample
//! rate defaults to the scenario's, the response's unit to the header's. When the engine refuses
//! (no unit in the header, a rate too low for the last line, a unit the window cannot take), its
//! message is shown beside a unit field (checked by [`ResponseUnit::parse`]) and a sample rate,
//! and "Read again" asks once more. The window offers no transmission and no rated current: a
//! linear response per ampere needs none, and rotary, per-volt and per-share files go through
//! `identify --frf`. Nothing here converts or fits.

use std::path::{Path, PathBuf};

use egui::{Align2, DragValue, Grid, RichText, Ui};

use super::command::Command;
use super::widgets::BAD;
use crate::engine::identification::{
    AxisFrf, AxisSetup, ReadOptions, ResponseError, ResponseUnit, read_response_file,
};

/// A measured frequency response as the flexible identification window fits it.
#[derive(Debug)]
pub struct MeasuredFrf {
    /// Increases with every import, so the window knows to refit.
    pub id: u64,
    /// The file it came from.
    pub path: PathBuf,
    /// The response in the axis's linear terms, as the engine read it.
    pub frf: AxisFrf,
}

impl MeasuredFrf {
    /// The file's name, for labels (the whole path when it has none).
    #[must_use]
    pub fn file_name(&self) -> String {
        file_name(&self.path)
    }
}

/// `path`'s file name (the whole path when it has none).
fn file_name(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// Reads the response in `path` with the engine: in `unit` when given (else the header's),
/// sampled at `sample_rate_hz` \[Hz], on a linear axis with no transmission.
///
/// # Errors
/// The engine's refusal: the file, a column or a cell, the unit, the rate.
pub(super) fn read(
    path: &Path,
    unit: Option<ResponseUnit>,
    sample_rate_hz: f64,
) -> Result<AxisFrf, ResponseError> {
    read_response_file(
        path,
        &[],
        unit,
        ReadOptions::default(),
        &AxisSetup {
            sample_rate_hz: Some(sample_rate_hz),
            ..AxisSetup::default()
        },
    )
}

/// The window asking what a refused response file does not say.
#[derive(Debug)]
pub(super) struct ResponseWindow {
    path: PathBuf,
    /// The response's unit as typed (empty: the header's).
    unit_text: String,
    /// The drive's sample rate \[Hz], above 0.
    sample_rate_hz: f64,
    /// The engine's refusal of the last reading.
    pub(super) error: String,
}

impl ResponseWindow {
    /// A window on `path`, refused with `error` when read in the header's unit at
    /// `sample_rate_hz` \[Hz].
    #[must_use]
    pub(super) fn new(path: PathBuf, sample_rate_hz: f64, error: String) -> Self {
        Self {
            path,
            unit_text: String::new(),
            sample_rate_hz,
            error,
        }
    }

    /// The file being read.
    #[must_use]
    pub(super) fn path(&self) -> &Path {
        &self.path
    }

    /// Draws the window; returns the reading asked for by "Read again". `close` is set on Cancel
    /// or Escape.
    pub(super) fn ui(&mut self, ui: &Ui, close: &mut bool) -> Option<Command> {
        if ui.input(|i| i.key_pressed(egui::Key::Escape)) {
            *close = true;
            return None;
        }
        let mut command = None;
        egui::Window::new("Measured frequency response")
            .collapsible(false)
            .resizable(false)
            .anchor(Align2::CENTER_TOP, [0.0, 60.0])
            .show(ui.ctx(), |ui| {
                ui.label(format!("{} could not be read:", file_name(&self.path)));
                ui.label(RichText::new(&self.error).color(BAD));
                let unit = self.unit_text.trim();
                let parsed = (!unit.is_empty()).then(|| ResponseUnit::parse(unit));
                Grid::new("response-fields")
                    .num_columns(2)
                    .spacing([12.0, 4.0])
                    .show(ui, |ui| {
                        let label = ui.label("response unit");
                        ui.text_edit_singleline(&mut self.unit_text)
                            .labelled_by(label.id)
                            .on_hover_text(
                                "the response's unit, e.g. mm/A, um/A, m/s/A, m/s2/A (empty: the \
                                 header's)",
                            );
                        ui.end_row();
                        let label = ui.label("sample rate");
                        ui.add(
                            DragValue::new(&mut self.sample_rate_hz)
                                .speed(10.0)
                                .range(1.0..=1e7)
                                .suffix(" Hz"),
                        )
                        .labelled_by(label.id)
                        .on_hover_text("the drive's sample rate the response was measured at");
                        ui.end_row();
                    });
                if let Some(Err(reason)) = &parsed {
                    ui.label(RichText::new(reason).color(BAD));
                }
                ui.label(
                    RichText::new(
                        "A linear response per ampere is read here; rotary, per-volt and \
                         per-share (% or ‰) files go through identify --frf, which takes the \
                         transmission, the drive constants and the rated current.",
                    )
                    .weak(),
                );
                ui.horizontal(|ui| {
                    let unit = match &parsed {
                        None => Some(None),
                        Some(Ok(u)) => Some(Some(*u)),
                        Some(Err(_)) => None,
                    };
                    let again = ui.add_enabled(unit.is_some(), egui::Button::new("Read again"));
                    if again.clicked()
                        && let Some(unit) = unit
                    {
                        command = Some(Command::LoadResponse {
                            path: self.path.clone(),
                            unit,
                            sample_rate_hz: self.sample_rate_hz,
                        });
                    }
                    if ui.button("Cancel").clicked() {
                        *close = true;
                    }
                });
            });
        command
    }
}
