//! What each [`Command`] does: [`WorkbenchApp::execute`] and the actions behind it. Edits the
//! engine checks and records for undo, loads over unsaved edits (asking first), writes that settle
//! stale expected metrics, the exports (traces, report, drive terms, controller code), the
//! measured trace's import, undo and redo, pinning, the identification windows, screenshots and
//! file dialogs; and the status line's messages that say what each did. Nothing here polls a
//! worker or lays anything out.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use egui::{ScreenshotCallback, ViewportCommand};

use super::super::command::{Command, FileAction, Load, Target};
use super::super::files;
use super::super::identify::IdentifyWindow;
use super::super::identify_flexible::FlexibleWindow;
use super::super::measured::{MappingWindow, Measured, header_key};
use super::super::measured_response::{self, MeasuredFrf, ResponseWindow};
use super::super::questions::Question;
use super::super::widgets::Rejection;
use super::{Level, Message, WorkbenchApp};
use crate::engine::control::law::Precision;
use crate::engine::export::codegen::{self, CodeOptions};
use crate::engine::export::drive_terms::{DriveTable, ExportFormat};
use crate::engine::identification::{
    AxisSetup, ColumnMapping, ReadOptions, RecordFile, ResponseUnit, axis_trace,
};
use crate::engine::scenario::presets;
use crate::engine::scenario::{Scenario, schema, write_atomically};
use crate::engine::studies::{StaleExpectations, scenario_to_write, verify_expected};
use crate::report;

impl WorkbenchApp {
    /// Executes one command. A confirmation shown ("Undid …", "Pinned …") speaks of the action
    /// before: any later action but a question's answer retires it, and may say its own.
    pub fn execute(&mut self, command: Command, ctx: &egui::Context) {
        let keeps_message = matches!(
            command,
            Command::DismissQuestion | Command::Ask(_) | Command::Screenshot(_)
        );
        if !keeps_message
            && self
                .window
                .message
                .as_ref()
                .is_some_and(|m| m.level == Level::Info)
        {
            self.window.message = None;
        }
        match command {
            Command::Edit { scenario, group } => {
                self.edit(*scenario, group, None);
            }
            Command::LoadBuiltin(key) => self.load(Load::Builtin(key), false),
            Command::Open(path) => self.load(Load::File(files::absolute(path)), false),
            Command::Discard(load) => {
                self.window.question = None;
                self.load(load, true);
            }
            Command::Save => match self.state.path.clone() {
                Some(path) => self.write(Target::Scenario(path), None),
                None => self.ask(FileAction::SaveAs, ctx),
            },
            Command::SaveAs(path) => self.write(Target::Scenario(files::absolute(path)), None),
            Command::Write { target, stale } => {
                self.window.question = None;
                self.write(target, Some(stale));
            }
            Command::DismissQuestion => self.window.question = None,
            Command::ExportCsv(path) => self.export_csv(&files::absolute(path)),
            Command::ExportReport(dir) => self.write(Target::Report(files::absolute(dir)), None),
            Command::ExportDrive(path) => self.export_drive(&files::absolute(path)),
            Command::ExportController { dir, precision } => {
                self.export_controller(&files::absolute(dir), precision);
            }
            Command::ImportMeasured(path) => self.import_measured(files::absolute(path)),
            Command::LoadMeasured { path, mapping } => self.load_measured(path, &mapping),
            Command::ClearMeasured => self.window.measured.trace = None,
            Command::ImportResponse(path) => {
                let rate_hz = 1.0 / self.state.scenario.simulation.sample_time_s;
                self.load_response(files::absolute(path), None, rate_hz);
            }
            Command::LoadResponse {
                path,
                unit,
                sample_rate_hz,
            } => self.load_response(path, unit, sample_rate_hz),
            Command::ClearResponse => self.window.measured.response = None,
            Command::ShowIdentify => self.show_identify(),
            Command::ShowIdentifyFlexible => {
                if self.window.floating.identify_flexible.is_none() {
                    self.window.floating.identify_flexible = Some(FlexibleWindow::new(
                        self.window.measured.trace.as_deref(),
                        self.window.measured.response.as_deref(),
                    ));
                }
            }
            Command::Screenshot(path) => self.screenshot(files::absolute(path), ctx),
            Command::Ask(action) => self.ask(action, ctx),
            Command::Undo => self.undo(),
            Command::Redo => self.redo(),
            Command::Pin => self.pin(),
            Command::Apply {
                scenario,
                what,
                done,
            } => self.apply(*scenario, what, done),
            Command::AcceptTuning(scenario) => self.accept_tuning(*scenario),
            Command::Unpin => self.window.pinned = None,
            Command::DismissMessage => {
                self.window.message = None;
                self.window.rejection = None;
            }
            Command::RunEnvelope { strategy, sampling } => {
                self.run_envelope(strategy, sampling, ctx);
            }
            Command::RunAutoTune {
                strategy,
                every_strategy,
                config,
                overshoot_spec_m,
            } => self.run_autotune(strategy, every_strategy, config, overshoot_spec_m, ctx),
            Command::RunMap(config) => self.run_map(config, ctx),
            Command::CancelStudy(study) => self.cancel_study(study),
            Command::DismissStudy(study) => self.dismiss_study(study),
        }
    }

    /// Replaces the scenario by `scenario` if the engine accepts it (undoable, as `what` or the
    /// fields it changes); otherwise keeps it and shows the refusal with the value kept. An
    /// accepted edit retires the confirmation shown, which spoke of the scenario before it; an
    /// edit that changes nothing is accepted without an undo step. Whether it was accepted.
    fn edit(&mut self, scenario: Scenario, group: Option<egui::Id>, what: Option<String>) -> bool {
        if scenario == self.state.scenario {
            // Nothing changes: no undo step, and the confirmation shown still holds.
            self.window.rejection = None;
            return true;
        }
        match scenario.check() {
            Ok(_) => {
                let what = what.unwrap_or_else(|| edit_words(&self.state.scenario, &scenario));
                let before = std::mem::replace(&mut self.state.scenario, scenario);
                let after = &self.state.scenario;
                self.window.history.record(before, after, what, group);
                self.window.rejection = None;
                if self
                    .window
                    .message
                    .as_ref()
                    .is_some_and(|m| m.level == Level::Info)
                {
                    self.window.message = None;
                }
                true
            }
            Err(e) => {
                self.window.rejection = Some(Rejection::keeping(&e, &self.state.scenario));
                false
            }
        }
    }

    /// Loads `load`; over unsaved edits, only when `discard` (the user answered) and otherwise
    /// asks first.
    fn load(&mut self, load: Load, discard: bool) {
        if !discard && self.is_unsaved() {
            self.window.question = Some(Question::Discard {
                load,
                name: self.state.scenario.name.clone(),
            });
            return;
        }
        match load {
            Load::Builtin(key) => self.load_builtin(&key),
            Load::File(path) => self.open(path),
        }
    }

    /// Replaces the scenario by a loaded one (undoable, as `what`).
    fn replace(&mut self, scenario: Scenario, path: Option<PathBuf>, what: String) {
        let before = std::mem::replace(&mut self.state.scenario, scenario);
        self.window
            .history
            .record(before, &self.state.scenario, what, None);
        self.state.path = path;
        self.window.saved = Some(self.state.scenario.clone());
        self.window.rejection = None;
        let strategy = self.state.scenario.strategy;
        self.state.view.set_visible(strategy, true);
    }

    fn load_builtin(&mut self, key: &str) {
        match presets::builtin(key) {
            Ok(checked) => {
                let what = format!("loading the built-in preset {key}");
                self.replace(checked.get().clone(), None, what);
                self.info(format!("Loaded the built-in preset {key}."));
            }
            Err(e) => self.error(format!(
                "Could not load the preset {key}: {e}. The scenario was left as it was."
            )),
        }
    }

    fn open(&mut self, path: PathBuf) {
        match Scenario::load(&path) {
            Ok(checked) => {
                let what = format!("opening {}", path.display());
                self.replace(checked.get().clone(), Some(path.clone()), what);
                self.info(format!("Opened {}.", path.display()));
            }
            Err(e) => self.error(format!(
                "Could not open {}: {e}. The scenario was left as it was.",
                path.display()
            )),
        }
    }

    /// Writes the scenario to `target`. With `stale` unknown, first asks the engine whether the
    /// scenario's expected metrics still hold, and asks the user what to do when they do not.
    fn write(&mut self, target: Target, stale: Option<StaleExpectations>) {
        let checked = match self.state.scenario.check() {
            Ok(checked) => checked,
            Err(e) => {
                self.error(format!("Could not write: {e}. Nothing was written."));
                return;
            }
        };
        let stale = match stale {
            Some(stale) => Some(stale),
            None if checked.get().expected.is_empty() => None,
            None => match verify_expected(&checked) {
                Ok(deviations) if deviations.is_empty() => None,
                Ok(deviations) => {
                    self.window.question = Some(Question::Expectations {
                        target,
                        deviations,
                        count: checked.get().expected.len(),
                    });
                    return;
                }
                Err(e) => {
                    let text = format!("Could not check the expected metrics: {e}.");
                    self.error(format!("{text} Nothing was written."));
                    return;
                }
            },
        };
        let written = match scenario_to_write(
            checked.get(),
            None,
            stale.unwrap_or(StaleExpectations::Keep),
        ) {
            Ok(s) => s,
            Err(e) => {
                self.error(format!("Could not re-bless: {e}. Nothing was written."));
                return;
            }
        };
        match target {
            Target::Scenario(path) => self.save_as(path, written, stale),
            Target::Report(dir) => self.export_report(&dir, &written, stale),
        }
    }

    /// Saves `scenario` (the edited one, its expectations settled) to `path`; an edited scenario
    /// saved under a new name takes the file's name. What the save changed (name, expected
    /// metrics) is one undoable step.
    fn save_as(&mut self, path: PathBuf, mut scenario: Scenario, stale: Option<StaleExpectations>) {
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .filter(|s| !s.is_empty());
        let renamed = (self.state.path.as_ref() != Some(&path) && self.is_unsaved())
            .then_some(stem)
            .flatten()
            .filter(|name| *name != scenario.name);
        if let Some(name) = &renamed {
            scenario.name.clone_from(name);
        }
        if let Err(e) = scenario.save(&path) {
            self.error(format!(
                "Could not save: {e}. Any existing file was left intact."
            ));
            return;
        }
        let mut changes = Vec::new();
        if let Some(name) = &renamed {
            changes.push(format!("naming it “{name}”"));
        }
        if scenario.expected != self.state.scenario.expected {
            changes.push(stale_words(stale).to_owned());
        }
        if scenario != self.state.scenario {
            let before = std::mem::replace(&mut self.state.scenario, scenario);
            let what = format!("{} on saving", changes.join(" and "));
            let after = &self.state.scenario;
            self.window.history.record(before, after, what, None);
        }
        let mut text = format!("Saved {}", path.display());
        if let Some(name) = &renamed {
            text.push_str(&format!(" as “{name}”"));
        }
        self.state.path = Some(path);
        self.window.saved = Some(self.state.scenario.clone());
        self.written(text, stale);
    }

    /// The confirmation of a write, with what became of stale expected metrics; kept ones are a
    /// warning.
    fn written(&mut self, mut text: String, stale: Option<StaleExpectations>) {
        match stale {
            None => text.push('.'),
            Some(StaleExpectations::Keep) => {
                text.push_str(
                    ", keeping expected metrics that the current runs no longer meet: \
                     `pfc-workbench check` will fail on it.",
                );
                self.warn(text);
                return;
            }
            Some(stale) => {
                text.push_str(&format!(", {}.", stale_words(Some(stale))));
            }
        }
        self.info(text);
    }

    fn export_csv(&mut self, path: &Path) {
        let Some(runs) = &self.work.runs else {
            self.error("Nothing to export yet: the simulation has not finished.".to_owned());
            return;
        };
        match files::export_csv(path, runs, &self.state.view.visible) {
            Ok(rows) => self.info(format!(
                "Exported {rows} rows of traces to {}.",
                path.display()
            )),
            Err(e) => self.error(format!("Could not export the traces: {e}")),
        }
    }

    /// Writes the headless report of the visible strategies into `dir`, as the command line does,
    /// with `scenario` (the edited one, its expectations settled) as its `scenario.ron`, and the
    /// flexible identification window's fit when it has one.
    fn export_report(&mut self, dir: &Path, scenario: &Scenario, stale: Option<StaleExpectations>) {
        let visible = self.state.view.visible.clone();
        if visible.is_empty() {
            self.error("Nothing to report: no strategy is shown.".to_owned());
            return;
        }
        // The flexible model, when the identification window holds a fit, goes in too.
        let identified = self
            .window
            .floating
            .identify_flexible
            .as_ref()
            .and_then(|w| w.fit());
        let outcome = scenario
            .check()
            .and_then(|checked| report::write(&checked, &visible, identified, false, dir));
        match outcome {
            Ok(files) => {
                let text = format!(
                    "Wrote the report ({} files) to {}",
                    files.len(),
                    dir.display()
                );
                self.written(text, stale);
            }
            Err(e) => self.error(format!("Could not write the report: {e}")),
        }
    }

    /// Writes the visible strategies' control laws as C modules in `precision` (with the move's
    /// planner and a benchmark program) and their list into `dir`, as `codegen` does.
    fn export_controller(&mut self, dir: &Path, precision: Precision) {
        let visible = self.state.view.visible.clone();
        if visible.is_empty() {
            self.error("No controller code to write: no strategy is shown.".to_owned());
            return;
        }
        let options = CodeOptions {
            precision,
            planner: true,
            benchmark: true,
        };
        let outcome = self
            .state
            .scenario
            .check()
            .and_then(|checked| codegen::write_controllers(&checked, &visible, options, dir));
        match outcome {
            Ok(files) => self.info(format!(
                "Wrote the controller code ({}) of {} strategies ({} files, listed in {}) to {}.",
                precision.c_type(),
                visible.len(),
                files.len(),
                codegen::listing_name(precision),
                dir.display()
            )),
            Err(e) => self.error(format!("Could not write the controller code: {e}")),
        }
    }

    /// Writes the engine's drive-terms table; the extension picks Markdown, CSV or a C header.
    fn export_drive(&mut self, path: &Path) {
        let Some(format) = ExportFormat::from_path(path) else {
            let names: Vec<String> = ExportFormat::ALL
                .iter()
                .map(|f| format!(".{}", f.extension()))
                .collect();
            let (last, rest) = names
                .split_last()
                .map_or(("", &[][..]), |(l, r)| (l.as_str(), r));
            self.error(format!(
                "Could not export the drive parameters to {}: the name must end in {} or {last}.",
                path.display(),
                rest.join(", ")
            ));
            return;
        };
        let table = match self
            .state
            .scenario
            .check()
            .and_then(|c| DriveTable::new(&c))
        {
            Ok(table) => table,
            Err(e) => {
                self.error(format!("Could not export the drive parameters: {e}"));
                return;
            }
        };
        let text = table.render(format);
        match write_atomically(path, text.as_bytes()) {
            Ok(()) => self.info(format!(
                "Exported {} drive parameters to {}.",
                table.parameters.len(),
                path.display()
            )),
            Err(e) => self.error(format!("Could not export the drive parameters: {e}")),
        }
    }

    /// Reads the header of a measured CSV and opens the mapping window, pre-filled from the
    /// mapping remembered for that header or the engine's guess.
    fn import_measured(&mut self, path: PathBuf) {
        match RecordFile::open(&path, ReadOptions::default()) {
            Ok(file) => {
                let header = file.header();
                let remembered = self
                    .state
                    .measured_mappings
                    .get(&header_key(&header.names()));
                self.window.floating.mapping = Some(MappingWindow::new(path, header, remembered));
            }
            Err(e) => self.error(format!(
                "Could not import the measured trace {}: {e}. Nothing was changed.",
                path.display()
            )),
        }
    }

    /// Reads a measured CSV with `mapping` (the engine's reader, on a linear axis) and overlays
    /// it.
    fn load_measured(&mut self, path: PathBuf, mapping: &ColumnMapping) {
        let parsed = RecordFile::open(&path, ReadOptions::default())
            .and_then(|file| Ok((file.header().names(), file.read(mapping)?)))
            .map_err(|e| e.to_string())
            .and_then(|(header, record)| {
                let trace = axis_trace(record, &AxisSetup::default()).map_err(|e| e.to_string())?;
                Ok((header, trace))
            });
        match parsed {
            Ok((header, trace)) => {
                self.state
                    .measured_mappings
                    .insert(header_key(&header), mapping.clone());
                self.window.measured.loaded += 1;
                let samples = trace.t_s.len();
                self.window.measured.trace = Some(Arc::new(Measured {
                    id: self.window.measured.loaded,
                    path: path.clone(),
                    trace,
                }));
                self.window.floating.mapping = None;
                self.info(format!(
                    "Overlaid {samples} measured samples from {}.",
                    path.display()
                ));
            }
            Err(e) => {
                let text = format!(
                    "Could not read the measured trace {}: {e}. Nothing was changed.",
                    path.display()
                );
                if let Some(w) = self
                    .window
                    .floating
                    .mapping
                    .as_mut()
                    .filter(|w| w.path() == path)
                {
                    w.error = Some(text.clone());
                }
                self.error(text);
            }
        }
    }

    /// Reads a measured frequency response with the engine (in `unit`, else the header's, at
    /// `sample_rate_hz`) and keeps it for the flexible identification; a refusal opens (or
    /// updates) the window asking for the unit and the rate, with the engine's message.
    fn load_response(&mut self, path: PathBuf, unit: Option<ResponseUnit>, sample_rate_hz: f64) {
        match measured_response::read(&path, unit, sample_rate_hz) {
            Ok(frf) => {
                self.window.measured.loaded += 1;
                let lines = frf.frequency_hz.len();
                self.window.measured.response = Some(Arc::new(MeasuredFrf {
                    id: self.window.measured.loaded,
                    path: path.clone(),
                    frf,
                }));
                self.window.floating.response = None;
                self.info(format!(
                    "Read a measured response of {lines} lines from {} (Identify flexible model \
                     fits it).",
                    path.display()
                ));
            }
            Err(e) => {
                let text = e.to_string();
                match self
                    .window
                    .floating
                    .response
                    .as_mut()
                    .filter(|w| w.path() == path)
                {
                    Some(w) => w.error = text.clone(),
                    None => {
                        let window =
                            ResponseWindow::new(path.clone(), sample_rate_hz, text.clone());
                        self.window.floating.response = Some(window);
                    }
                }
                self.error(format!(
                    "Could not read the measured response {}: {text}. Nothing was changed.",
                    path.display()
                ));
            }
        }
    }

    fn undo(&mut self) {
        match self.window.history.undo(&self.state.scenario) {
            Some((s, what)) => {
                self.state.scenario = s;
                self.window.rejection = None;
                self.info(format!("Undid {what}."));
            }
            None => self.info("Nothing to undo.".to_owned()),
        }
    }

    fn redo(&mut self) {
        match self.window.history.redo(&self.state.scenario) {
            Some((s, what)) => {
                self.state.scenario = s;
                self.window.rejection = None;
                self.info(format!("Redid {what}."));
            }
            None => self.info("Nothing to redo.".to_owned()),
        }
    }

    fn pin(&mut self) {
        self.window.pinned.clone_from(&self.work.runs);
        if self.window.pinned.is_some() {
            self.info("Pinned the current runs as a faint reference.".to_owned());
        }
    }

    /// Applies `scenario` as the step `what` and confirms `done`; says so when it changes nothing.
    fn apply(&mut self, scenario: Scenario, what: String, done: String) {
        if scenario == self.state.scenario {
            self.info("Nothing changed: the scenario already holds these values.".to_owned());
        } else if self.edit(scenario, None, Some(what)) {
            self.info(done);
        }
    }

    /// Applies a tuned scenario; only when the engine accepts it are the runs before it pinned
    /// and "Accepted" said. The search's result stays shown until the next search. A refusal shows as any refused edit.
    fn accept_tuning(&mut self, scenario: Scenario) {
        if scenario == self.state.scenario {
            self.info("The scenario already holds the tuned values: nothing to accept.".to_owned());
            return;
        }
        let before = self.work.runs.clone();
        let what = "accepting the auto-tuner's tuning".to_owned();
        if !self.edit(scenario, None, Some(what)) {
            return;
        }
        self.window.pinned = before;
        self.info(
            "Accepted the tuning; the runs before it are pinned as a faint reference \
             (Edit > Undo reverts the tuning)."
                .to_owned(),
        );
    }

    fn show_identify(&mut self) {
        if self.window.floating.identify.is_none() {
            self.window.floating.identify = Some(IdentifyWindow::new(
                &self.state.scenario,
                self.window.measured.trace.as_deref(),
            ));
        }
    }

    fn screenshot(&mut self, path: PathBuf, ctx: &egui::Context) {
        // The window as it is, without the confirmation of what was done before.
        self.window.message = None;
        self.window.rejection = None;
        let tx = self.window.screenshots.tx.clone();
        let repaint = ctx.clone();
        self.window.screenshots.pending = Some(path.clone());
        ctx.send_viewport_cmd(ViewportCommand::Screenshot(ScreenshotCallback::new(
            move |image| {
                let _ = tx.send((path, image));
                repaint.request_repaint();
            },
        )));
    }

    /// Asks for a file name for `action`, starting from a name suggested by the scenario's file.
    fn ask(&mut self, action: FileAction, ctx: &egui::Context) {
        let suggested = match action {
            FileAction::Open | FileAction::ImportMeasured | FileAction::ImportResponse => {
                self.state.path.clone()
            }
            FileAction::SaveAs => Some(
                self.state
                    .path
                    .clone()
                    .unwrap_or_else(|| self.suggested(".ron")),
            ),
            FileAction::ExportCsv => Some(self.suggested("-traces.csv")),
            FileAction::Screenshot => Some(self.suggested("-screenshot.png")),
            FileAction::ExportReport => Some(self.suggested("-report")),
            FileAction::ExportDrive => Some(self.suggested("-drive.md")),
            FileAction::ExportController(_) => Some(self.suggested("-controller")),
        };
        self.window.dialogs.ask(action, suggested.as_deref(), ctx);
    }

    fn suggested(&self, suffix: &str) -> PathBuf {
        let path = self.state.path.as_deref();
        let stem = path.and_then(Path::file_stem).map_or_else(
            || self.state.scenario.strategy.key().to_owned(),
            |s| s.to_string_lossy().into_owned(),
        );
        let dir = path
            .and_then(Path::parent)
            .map(Path::to_path_buf)
            .unwrap_or_default();
        dir.join(format!("{stem}{suffix}"))
    }

    pub(super) fn error(&mut self, text: String) {
        self.window.message = Some(Message {
            level: Level::Error,
            text,
        });
    }

    fn warn(&mut self, text: String) {
        self.window.message = Some(Message {
            level: Level::Warning,
            text,
        });
    }

    pub(super) fn info(&mut self, text: String) {
        self.window.message = Some(Message {
            level: Level::Info,
            text,
        });
    }
}

/// An edit in words, by the fields it changes: "the change of plant.m1_kg".
fn edit_words(before: &Scenario, after: &Scenario) -> String {
    match schema::changed(before, after).as_slice() {
        [] => "an edit".to_owned(),
        [one] => format!("the change of {one}"),
        [first, second] => format!("the change of {first} and 1 more field ({second})"),
        [first, rest @ ..] => format!("the change of {first} and {} more fields", rest.len()),
    }
}

/// What became of stale expected metrics, in words.
fn stale_words(stale: Option<StaleExpectations>) -> &'static str {
    match stale {
        Some(StaleExpectations::Rebless) => "its expected metrics re-blessed from the current run",
        Some(StaleExpectations::Drop) => "its expected metrics dropped",
        Some(StaleExpectations::Keep) | None => "its expected metrics kept",
    }
}
