//! Measured traces from a drive scope: the column-mapping window and the trace overlaid on the
//! plots (as the paper's Fig. 7 compares simulation and experiment).
//!
//! The window only chooses columns and units; reading the file is the engine's
//! [`parse_measured`](crate::engine::identification::parse_measured), whose errors name the line
//! and the column. A mapping is remembered per file header in the persisted state ([`header_key`]);
//! a header never seen before is pre-filled by the engine's [`ColumnMapping::guess`]. Nothing here
//! converts or computes the signals.

use std::path::PathBuf;

use egui::{Align2, ComboBox, Grid, RichText, Ui};

use super::command::Command;
use super::widgets::BAD;
use crate::engine::identification::{Column, ColumnMapping, MeasuredTrace, Unit, measured_header};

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

/// The signals a scope file may hold, in the window's order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Signal {
    Time,
    MotorPosition,
    Current,
    LoadPosition,
    LoadAcceleration,
    Excitation,
}

impl Signal {
    const ALL: [Self; 6] = [
        Self::Time,
        Self::MotorPosition,
        Self::Current,
        Self::LoadPosition,
        Self::LoadAcceleration,
        Self::Excitation,
    ];

    fn label(self) -> &'static str {
        match self {
            Self::Time => "time",
            Self::MotorPosition => "motor position",
            Self::Current => "current",
            Self::LoadPosition => "load position",
            Self::LoadAcceleration => "load acceleration",
            Self::Excitation => "excitation (frequency response)",
        }
    }

    fn required(self) -> bool {
        matches!(self, Self::Time | Self::MotorPosition)
    }

    /// The units offered, with their names for this signal.
    fn units(self) -> &'static [(Unit, &'static str)] {
        match self {
            Self::Time => &[(Unit::Si, "s"), (Unit::Milli, "ms"), (Unit::Micro, "µs")],
            Self::MotorPosition | Self::LoadPosition => {
                &[(Unit::Si, "m"), (Unit::Milli, "mm"), (Unit::Micro, "µm")]
            }
            Self::Current | Self::Excitation => &[(Unit::Si, "A"), (Unit::Milli, "mA")],
            Self::LoadAcceleration => &[
                (Unit::Si, "m/s²"),
                (Unit::Milli, "mm/s²"),
                (Unit::Gravity, "g"),
            ],
        }
    }

    fn unit_name(self, unit: Unit) -> &'static str {
        self.units()
            .iter()
            .find(|(u, _)| *u == unit)
            .map_or("?", |(_, n)| n)
    }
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
    /// Why the last attempt failed (the engine's message).
    pub error: Option<String>,
}

impl MappingWindow {
    /// A window for `path` with `header`, pre-filled from `remembered` or the engine's guess.
    #[must_use]
    pub(super) fn new(
        path: PathBuf,
        header: Vec<String>,
        remembered: Option<&ColumnMapping>,
    ) -> Self {
        let guessed = ColumnMapping::guess(&header);
        let mapping = remembered.or(guessed.as_ref());
        let find = |c: Option<&Column>| {
            c.map_or(
                Choice {
                    column: None,
                    unit: Unit::Si,
                },
                |c| Choice {
                    column: header.iter().position(|h| *h == c.name),
                    unit: c.unit,
                },
            )
        };
        let mut choices = match mapping {
            Some(m) => [
                find(Some(&m.time)),
                find(Some(&m.motor_position)),
                find(m.current.as_ref()),
                find(m.load_position.as_ref()),
                find(m.load_acceleration.as_ref()),
                find(m.excitation.as_ref()),
            ],
            None => [find(None); 6],
        };
        // Nothing known: the first two columns are the usual time and position.
        for (k, c) in choices.iter_mut().take(2).enumerate() {
            if c.column.is_none() && k < header.len() {
                c.column = Some(k);
            }
        }
        Self {
            path,
            header,
            choices,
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
                                .selected_text(signal.unit_name(choice.unit))
                                .show_ui(ui, |ui| {
                                    for (unit, name) in signal.units() {
                                        ui.selectable_value(&mut choice.unit, *unit, *name);
                                    }
                                })
                                .response
                                .labelled_by(label.id)
                                .on_hover_text(format!("unit of the {} column", signal.label()));
                            ui.end_row();
                        }
                    });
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

/// Reads the header of `text` (the engine's [`measured_header`]).
///
/// # Errors
/// The engine's message for an empty file, or a header of fewer than two columns.
pub(super) fn read_header(text: &str) -> Result<Vec<String>, String> {
    let (names, _) = measured_header(text).map_err(|e| e.to_string())?;
    if names.len() < 2 {
        return Err(format!(
            "line 1: the header has {} column, at least time and motor position are needed",
            names.len()
        ));
    }
    Ok(names)
}
