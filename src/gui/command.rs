//! What the panels ask the workbench to do, run in one place at the end of the frame.
//!
//! Panels and tabs never act in the middle of layout: they return a [`Command`], and
//! `WorkbenchApp::run` executes it after every panel has been drawn. File dialogs are opened and
//! background studies started there only, so tests can send the path-carrying commands with
//! temporary files instead, and a study's settings travel with its command.

use std::path::PathBuf;

use crate::engine::control::law::Precision;
use crate::engine::control::strategy::Strategy;
use crate::engine::identification::{ColumnMapping, ResponseUnit};
use crate::engine::scenario::Scenario;
use crate::engine::studies::{AutoTuneConfig, MapConfig, Sampling, StaleExpectations};

/// A background study that a tab runs when asked (the jerk sweep follows the scenario by
/// itself).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Study {
    /// The robustness envelope.
    Envelope,
    /// The auto-tuner.
    AutoTune,
    /// The move map.
    Map,
}

/// Something that needs a file name, asked for by a dialog or a typed path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileAction {
    /// Open a scenario (RON).
    Open,
    /// Save the scenario under a new name (RON).
    SaveAs,
    /// Write the visible strategies' traces as CSV.
    ExportCsv,
    /// Save a PNG screenshot of the window.
    Screenshot,
    /// Write the headless report (figures, scorecard, tables, scenario) into a folder.
    ExportReport,
    /// Write the tuned parameters in drive terms (`.md`, `.csv` or `.h` by extension).
    ExportDrive,
    /// Write the visible strategies' control laws as generated C, in this arithmetic, into a
    /// folder.
    ExportController(Precision),
    /// Read a measured trace from a drive scope (CSV).
    ImportMeasured,
    /// Read a measured frequency response from a drive tool (CSV).
    ImportResponse,
}

impl FileAction {
    /// A verb for titles and buttons.
    #[must_use]
    pub fn title(self) -> &'static str {
        match self {
            Self::Open => "Open scenario",
            Self::SaveAs => "Save scenario as",
            Self::ExportCsv => "Export traces as CSV",
            Self::Screenshot => "Save screenshot as PNG",
            Self::ExportReport => "Export report into a folder",
            Self::ExportDrive => "Export drive parameters",
            Self::ExportController(Precision::Double) => "Export controller code into a folder",
            Self::ExportController(Precision::Single) => {
                "Export single-precision controller code into a folder"
            }
            Self::ImportMeasured => "Import measured trace",
            Self::ImportResponse => "Import measured frequency response",
        }
    }

    /// The file extension it reads or writes (the first of [`Self::extensions`]; empty for a
    /// folder).
    #[must_use]
    pub fn extension(self) -> &'static str {
        self.extensions().first().copied().unwrap_or_default()
    }

    /// Every file extension it accepts; none for a folder.
    #[must_use]
    pub fn extensions(self) -> &'static [&'static str] {
        match self {
            Self::Open | Self::SaveAs => &["ron"],
            Self::ExportCsv | Self::ImportMeasured | Self::ImportResponse => &["csv"],
            Self::Screenshot => &["png"],
            Self::ExportReport | Self::ExportController(_) => &[],
            Self::ExportDrive => &["md", "csv", "h"],
        }
    }

    /// Whether it asks for a folder rather than a file.
    #[must_use]
    pub fn is_folder(self) -> bool {
        matches!(self, Self::ExportReport | Self::ExportController(_))
    }

    /// The command that performs the action on `path`.
    pub fn with_path(self, path: PathBuf) -> Command {
        match self {
            Self::Open => Command::Open(path),
            Self::SaveAs => Command::SaveAs(path),
            Self::ExportCsv => Command::ExportCsv(path),
            Self::Screenshot => Command::Screenshot(path),
            Self::ExportReport => Command::ExportReport(path),
            Self::ExportDrive => Command::ExportDrive(path),
            Self::ExportController(precision) => Command::ExportController {
                dir: path,
                precision,
            },
            Self::ImportMeasured => Command::ImportMeasured(path),
            Self::ImportResponse => Command::ImportResponse(path),
        }
    }
}

/// A scenario to load in place of the one edited.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Load {
    /// A built-in preset, by key (e.g. `pfc`).
    Builtin(String),
    /// A scenario file.
    File(PathBuf),
}

/// Where the scenario is written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Target {
    /// A scenario file (Save, Save as).
    Scenario(PathBuf),
    /// A report folder, whose `scenario.ron` holds the scenario.
    Report(PathBuf),
}

/// One thing to do, produced by a panel, a shortcut or a test.
#[derive(Clone, Debug, PartialEq)]
#[must_use = "a command does nothing until the workbench executes it"]
pub enum Command {
    /// Replace the scenario by an edited copy, if the engine accepts it. Edits with the same
    /// `group` in a row (one slider drag) make one undo step.
    Edit {
        /// The edited scenario.
        scenario: Box<Scenario>,
        /// The gesture the edit belongs to (the widget being dragged), if any.
        group: Option<egui::Id>,
    },
    /// Load a built-in preset by key (e.g. `pfc`); asks first when there are unsaved edits.
    LoadBuiltin(String),
    /// Load a scenario file (a preset of `presets/` or any RON file); asks first when there are
    /// unsaved edits.
    Open(PathBuf),
    /// Load without asking, replacing the unsaved edits (the answer to that question).
    Discard(Load),
    /// Write the scenario, its expected metrics that the runs no longer meet re-blessed,
    /// dropped or kept (the answer to that question).
    Write {
        /// The file or report folder.
        target: Target,
        /// What becomes of the stale expected metrics.
        stale: StaleExpectations,
    },
    /// Close the question shown, doing nothing.
    DismissQuestion,
    /// Save to the current file, or ask for one if there is none.
    Save,
    /// Save to this file.
    SaveAs(PathBuf),
    /// Write the visible traces as CSV to this file.
    ExportCsv(PathBuf),
    /// Take a screenshot of the window and save it as PNG to this file.
    Screenshot(PathBuf),
    /// Write the report of the visible strategies into this folder (as `pfc-workbench report`).
    ExportReport(PathBuf),
    /// Write the drive-terms table to this file; its extension (`md`, `csv`, `h`) picks the format.
    ExportDrive(PathBuf),
    /// Write the visible strategies' control laws as C (with the planner and a benchmark) and
    /// their list (`controller.md`, `controller_f32.md`) into this folder (as `pfc-workbench codegen`).
    ExportController {
        /// The folder.
        dir: PathBuf,
        /// The modules' arithmetic.
        precision: Precision,
    },
    /// Read the header of this CSV and open the column-mapping window.
    ImportMeasured(PathBuf),
    /// Read this CSV with `mapping` and overlay it on the plots (remembering the mapping).
    LoadMeasured {
        /// The CSV file.
        path: PathBuf,
        /// Which columns hold which signal, with their units.
        mapping: ColumnMapping,
    },
    /// Remove the measured overlay.
    ClearMeasured,
    /// Read this measured frequency response (CSV) in its header's unit at the scenario's
    /// sample rate, for the flexible identification; a refusal opens the window that asks for
    /// the unit and the rate.
    ImportResponse(PathBuf),
    /// Read this measured frequency response in `unit` (the header's when `None`) at
    /// `sample_rate_hz` \[Hz] ("Read again").
    LoadResponse {
        /// The CSV file.
        path: PathBuf,
        /// The response's unit, over the header's.
        unit: Option<ResponseUnit>,
        /// The drive's sample rate \[Hz], above 0.
        sample_rate_hz: f64,
    },
    /// Forget the measured frequency response.
    ClearResponse,
    /// Open the rigid-model identification window.
    ShowIdentify,
    /// Open the flexible-model (frequency-response) identification window.
    ShowIdentifyFlexible,
    /// Ask for a file name (dialog, or a typed path where no dialog can open), then act.
    Ask(FileAction),
    /// Undo the last edit.
    Undo,
    /// Redo the last undone edit.
    Redo,
    /// Keep the current runs as a faint reference.
    Pin,
    /// Apply `scenario` as one undoable edit named `what` ("opening the map's cell …"), then
    /// confirm `done` in the status line; when it changes nothing, say so and add no step.
    Apply {
        /// The scenario to apply.
        scenario: Box<Scenario>,
        /// The step in words, for Undo and Redo.
        what: String,
        /// The confirmation once applied.
        done: String,
    },
    /// Accept a tuned scenario: apply it as one undoable edit and, if the engine accepts it, pin
    /// the runs before it (the "before") and forget the search's result. A refused scenario
    /// changes nothing but shows the refusal.
    AcceptTuning(Box<Scenario>),
    /// Run the robustness envelope of `strategy` on the scenario.
    RunEnvelope {
        /// The strategy run.
        strategy: Strategy,
        /// Random cases or a grid.
        sampling: Sampling,
    },
    /// Run the auto-tuner on the scenario.
    RunAutoTune {
        /// The strategy tuned (whose result Accept applies).
        strategy: Strategy,
        /// With a move search, also find the fastest move of every other strategy (the "fastest
        /// move" table).
        every_strategy: bool,
        /// What to tune and against what.
        config: AutoTuneConfig,
        /// The motor overshoot specification of the search \[m]; `None` keeps the scenario's.
        overshoot_spec_m: Option<f64>,
    },
    /// Run the move map of this grid on the scenario.
    RunMap(MapConfig),
    /// Stop a running study: the envelope is forgotten, the auto-tuner stops and offers its best
    /// tuning so far.
    CancelStudy(Study),
    /// Forget a study's last result (the auto-tuner's Reject).
    DismissStudy(Study),
    /// Drop the pinned runs.
    Unpin,
    /// Dismiss the message shown in the window.
    DismissMessage,
}
