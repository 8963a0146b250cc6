//! Measured traces from a drive scope: the column-mapping window and the trace overlaid on the
//! plots (as the paper's Fig. 7 compares simulation and experiment).
//!
//! The window only chooses columns and units; reading the file is the engine's one reader
//! ([`RecordFile`], whose errors name the line and the column). A mapping is remembered per
//! file header in the persisted state ([`header_key`]); a header never seen before is
//! pre-filled by the engine's guess ([`Header::column`]), and the reader's notes (a unit read as
//! SI for want of one, metadata lines skipped, decimal commas, a guess refused) are shown. The
//! units offered are the engine's for each signal that need no axis set-up (the window has no
//! transmission or drive constants: rotary, counts, voltage and rated-share records are read by
//! `identify`). Nothing here converts or computes the signals.

use std::path::PathBuf;

use egui::{Align2, ComboBox, Grid, RichText, Ui};

use super::command::Command;
use super::widgets::BAD;
use crate::engine::identification::{Column, ColumnMapping, Header, MeasuredTrace, Signal, Unit};

/// A measured trace as overlaid on the plots.
#[derive(Debug)]
pub struct Measured {
    /// Increases with every import, so the plots know to redraw.
    pub id: u64,
    /// The file it came from.
    pub path: PathBuf,
    /// The trace in SI units, as the engine read it.
    pub trace: MeasuredTrace,
}

impl Measured {
    /// The file's name, for labels (the whole path when it has none).
    #[must_use]
    pub fn file_name(&self) -> String {
        self.path.file_name().map_or_else(
            || self.path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        )
    }
}

/// The key under which a mapping is remembered: the header's column names.
#[must_use]
pub(super) fn header_key(header: &[String]) -> String {
    header.join(",")
}

/// One signal's choice: a column of the header (or none) and its unit.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Choice {
    column: Option<usize>,
    unit: Unit,
}

/// The column-mapping window of one file.
#[derive(Debug)]
pub(super) struct MappingWindow {
    path: PathBuf,
    header: Vec<String>,
    choices: [Choice; 6],
    /// The reader's notes on the header and its guess.
    notes: Vec<String>,
    /// Why the last attempt failed (the engine's message).
    pub error: Option<String>,
}

impl MappingWindow {
    /// A window for `path` with `header`, pre-filled from `remembered` or the engine's guess.
    #[must_use]
    pub(super) fn new(path: PathBuf, header: &Header, remembered: Option<&ColumnMapping>) -> Self {
        let names = header.names();
        let mut notes = header.notes.clone();
        let find = |c: Option<&Column>, signal: Signal| {
            c.map_or(
                Choice {
                    column: None,
                    unit: signal.si(),
                },
                |c| Choice {
                    column: names.iter().position(|h| *h == c.name),
                    unit: c.unit,
                },
            )
        };
        let choices = Signal::ALL.map(|signal| match remembered {
            Some(m) => find(m.column(signal), signal),
            None => match header.column(signal, None) {
                Ok(Some((column, note))) => {
                    notes.extend(note);
                    find(Some(&column), signal)
                }
                Ok(None) => find(None, signal),
                Err(e) => {
                    notes.push(e.to_string());
                    find(None, signal)
                }
            },
        });
        Self {
            path,
            header: names,
            choices,
            notes,
            error: None,
        }
    }

    /// The file being mapped.
    #[must_use]
    pub(super) fn path(&self) -> &std::path::Path {
        &self.path
    }

    /// The mapping chosen, if time and motor position have a column.
    #[must_use]
    pub(super) fn mapping(&self) -> Option<ColumnMapping> {
        let column = |c: &Choice| {
            c.column
                .and_then(|i| self.header.get(i))
                .map(|name| Column {
                    name: name.clone(),
                    unit: c.unit,
                })
        };
        let [time, motor, current, load, acc, excitation] = &self.choices;
        Some(ColumnMapping {
            time: column(time)?,
            motor_position: column(motor)?,
            current: column(current),
            load_position: column(load),
            load_acceleration: column(acc),
            excitation: column(excitation),
        })
    }

    /// Draws the window; returns the load command on OK. `close` is set on Cancel or Escape.
    pub(super) fn ui(&mut self, ui: &Ui, close: &mut bool) -> Option<Command> {
        if ui.input(|i| i.key_pressed(egui::Key::Escape)) {
            *close = true;
            return None;
        }
        let mut command = None;
        let file = self.path.file_name().map_or_else(
            || self.path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        egui::Window::new("Measured trace columns")
            .collapsible(false)
            .resizable(false)
            .anchor(Align2::CENTER_TOP, [0.0, 60.0])
            .show(ui.ctx(), |ui| {
                ui.label(format!(
                    "{file}: which column holds which signal, in which unit?"
                ));
                Grid::new("measured-mapping")
                    .num_columns(3)
                    .spacing([12.0, 4.0])
                    .show(ui, |ui| {
                        for (signal, choice) in Signal::ALL.into_iter().zip(&mut self.choices) {
                            let label = ui.label(if signal.required() {
                                signal.label().to_owned()
                            } else {
                                format!("{} (optional)", signal.label())
                            });
                            let shown = choice
                                .column
                                .and_then(|i| self.header.get(i))
                                .map_or("none", String::as_str);
                            ComboBox::from_id_salt(("measured-column", signal.label()))
                                .selected_text(shown)
                                .show_ui(ui, |ui| {
                                    if !signal.required() {
                                        ui.selectable_value(&mut choice.column, None, "none");
                                    }
                                    for (i, name) in self.header.iter().enumerate() {
                                        ui.selectable_value(&mut choice.column, Some(i), name);
                                    }
                                })
                                .response
                                .labelled_by(label.id);
                            ComboBox::from_id_salt(("measured-unit", signal.label()))
                                .selected_text(choice.unit.name())
                                .show_ui(ui, |ui| {
                                    for unit in signal.linear_units() {
                                        ui.selectable_value(&mut choice.unit, unit, unit.name());
                                    }
                                })
                                .response
                                .labelled_by(label.id)
                                .on_hover_text(format!("unit of the {} column", signal.label()));
                            ui.end_row();
                        }
                    });
                for note in &self.notes {
                    ui.label(RichText::new(note).weak());
                }
                if let Some(e) = &self.error {
                    ui.label(RichText::new(e).color(BAD));
                }
                let mapping = self.mapping();
                ui.horizontal(|ui| {
                    let ok = ui.add_enabled(
                        mapping.is_some(),
                        egui::Button::new("Overlay measured trace"),
                    );
                    if ok.clicked()
                        && let Some(mapping) = mapping
                    {
                        command = Some(Command::LoadMeasured {
                            path: self.path.clone(),
                            mapping,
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
