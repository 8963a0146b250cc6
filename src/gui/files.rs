//! Files: native dialogs (rfd) that never block the window, a typed path where no dialog can
//! open, the presets folder, and the CSV and PNG exports.
//!
//! A dialog runs on its own thread; the window keeps drawing and offers a typed path at once.
//! When rfd answers "nothing" almost immediately, no dialog could open (a bare Linux without an
//! XDG desktop portal, or Xvfb): the window says so and asks for a typed path. Writes go through
//! the engine's atomic write, so a failed export or save leaves the old file intact.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::time::{Duration, Instant};

use egui::{Align2, Key, RichText, Ui};

use super::command::{Command, FileAction};
use super::simulator::RunSet;
use super::widgets::BAD;
use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::scenario::write_atomically;

/// An answer from rfd sooner than this means no dialog was shown.
const NO_DIALOG_WITHIN: Duration = Duration::from_millis(400);

#[derive(Debug)]
struct Pending {
    action: FileAction,
    started: Instant,
    answer: Receiver<Option<PathBuf>>,
}

#[derive(Debug)]
struct Typed {
    action: FileAction,
    text: String,
    reason: Option<String>,
    focused: bool,
}

/// The file-name asking machinery.
#[derive(Debug, Default)]
pub struct Dialogs {
    pending: Option<Pending>,
    typed: Option<Typed>,
}

impl Dialogs {
    /// Asks for a file name for `action`, starting from `suggested`.
    pub fn ask(&mut self, action: FileAction, suggested: Option<&Path>) {
        self.typed = None;
        let (tx, rx) = mpsc::channel();
        let suggested = suggested.map(Path::to_path_buf);
        let spawned = std::thread::Builder::new()
            .name("pfc-file-dialog".to_owned())
            .spawn(move || {
                let ext = action.extension();
                let mut dialog = rfd::FileDialog::new().set_title(action.title());
                for e in action.extensions() {
                    dialog = dialog.add_filter(e.to_uppercase(), &[*e]);
                }
                if let Some(dir) = suggested
                    .as_deref()
                    .and_then(Path::parent)
                    .filter(|d| d.is_dir())
                {
                    dialog = dialog.set_directory(dir);
                }
                let answer = match action {
                    FileAction::Open | FileAction::ImportMeasured => dialog.pick_file(),
                    FileAction::ExportReport => dialog.pick_folder(),
                    FileAction::SaveAs
                    | FileAction::ExportCsv
                    | FileAction::Screenshot
                    | FileAction::ExportDrive => {
                        let name = suggested.as_deref().and_then(Path::file_stem).map_or_else(
                            || "scenario".to_owned(),
                            |s| s.to_string_lossy().into_owned(),
                        );
                        dialog.set_file_name(format!("{name}.{ext}")).save_file()
                    }
                };
                let _ = tx.send(answer);
            });
        if spawned.is_ok() {
            self.pending = Some(Pending {
                action,
                started: Instant::now(),
                answer: rx,
            });
        } else {
            self.type_path(
                action,
                Some("No file dialog could be started. Type a path instead.".to_owned()),
            );
        }
    }

    /// Opens the typed-path window for `action`.
    pub fn type_path(&mut self, action: FileAction, reason: Option<String>) {
        self.pending = None;
        let text = match action {
            FileAction::Open | FileAction::ImportMeasured => String::new(),
            FileAction::ExportReport => "report".to_owned(),
            FileAction::ExportDrive => "drive-parameters.md".to_owned(),
            FileAction::SaveAs => "scenario.ron".to_owned(),
            FileAction::ExportCsv => "traces.csv".to_owned(),
            FileAction::Screenshot => "screenshot.png".to_owned(),
        };
        self.typed = Some(Typed {
            action,
            text,
            reason,
            focused: false,
        });
    }

    /// Whether a dialog or the typed-path window is open.
    #[must_use]
    pub fn is_open(&self) -> bool {
        self.pending.is_some() || self.typed.is_some()
    }

    /// Checks the dialog thread; a chosen file becomes a command.
    pub fn poll(&mut self, ctx: &egui::Context) -> Option<Command> {
        let pending = self.pending.as_ref()?;
        match pending.answer.try_recv() {
            Ok(Some(path)) => {
                let action = pending.action;
                self.pending = None;
                Some(action.with_path(path))
            }
            Ok(None) | Err(TryRecvError::Disconnected) => {
                let (action, quick) =
                    (pending.action, pending.started.elapsed() < NO_DIALOG_WITHIN);
                self.pending = None;
                if quick {
                    self.type_path(
                        action,
                        Some("No file dialog could open on this desktop (no XDG desktop portal?). Type a path instead.".to_owned()),
                    );
                }
                None
            }
            Err(TryRecvError::Empty) => {
                ctx.request_repaint_after(Duration::from_millis(50));
                None
            }
        }
    }

    /// The waiting note and the typed-path window.
    pub fn ui(&mut self, ui: &Ui) -> Option<Command> {
        let ctx = ui.ctx().clone();
        if let Some(pending) = &self.pending {
            let action = pending.action;
            let mut type_instead = false;
            egui::Window::new("Waiting for the file dialog")
                .collapsible(false)
                .resizable(false)
                .anchor(Align2::CENTER_TOP, [0.0, 60.0])
                .show(&ctx, |ui| {
                    ui.label(format!("{}: choose a file in the dialog.", action.title()));
                    type_instead = ui.button("type a path instead").clicked();
                });
            if type_instead {
                self.type_path(action, None);
            }
            return None;
        }
        let typed = self.typed.as_mut()?;
        let mut command = None;
        let mut close = false;
        egui::Window::new(typed.action.title())
            .collapsible(false)
            .resizable(false)
            .anchor(Align2::CENTER_TOP, [0.0, 60.0])
            .show(&ctx, |ui| {
                if let Some(reason) = &typed.reason {
                    ui.label(RichText::new(reason).color(BAD));
                }
                let label = ui.label(if typed.action.is_folder() {
                    "path of the folder (created if needed):".to_owned()
                } else {
                    let exts: Vec<String> = typed
                        .action
                        .extensions()
                        .iter()
                        .map(|e| format!(".{e}"))
                        .collect();
                    format!("path of the {} file:", exts.join(" / "))
                });
                let edit = ui
                    .add(egui::TextEdit::singleline(&mut typed.text).desired_width(420.0))
                    .labelled_by(label.id);
                if !typed.focused {
                    edit.request_focus();
                    typed.focused = true;
                }
                let enter = edit.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter));
                ui.horizontal(|ui| {
                    let ok = ui.button("OK").clicked() || enter;
                    if ok && !typed.text.trim().is_empty() {
                        command = Some(typed.action.with_path(PathBuf::from(typed.text.trim())));
                        close = true;
                    }
                    if ui.button("Cancel").clicked() {
                        close = true;
                    }
                });
            });
        if close {
            self.typed = None;
        }
        command
    }
}

/// The `.ron` files of the `presets/` folder of the working directory, sorted.
#[must_use]
pub fn preset_files() -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir("presets") else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    files
}

/// The traces of the visible strategies as one CSV: the engine's columns, prefixed by the
/// strategy's key.
#[must_use]
pub fn traces_csv(runs: &RunSet, visible: &[Strategy]) -> String {
    let mut out = String::new();
    for &s in visible {
        let Some(r) = runs.result(s) else { continue };
        let csv = r.traces.to_csv();
        let mut lines = csv.lines();
        if out.is_empty()
            && let Some(header) = lines.next()
        {
            out.push_str("strategy,");
            out.push_str(header);
            out.push('\n');
        } else {
            lines.next();
        }
        for line in lines {
            out.push_str(s.key());
            out.push(',');
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

/// Writes the CSV atomically.
///
/// # Errors
/// When the file cannot be written (the old one is then intact), or nothing is visible.
pub fn export_csv(
    path: &Path,
    runs: &RunSet,
    visible: &[Strategy],
) -> Result<usize, ScenarioError> {
    let csv = traces_csv(runs, visible);
    if csv.is_empty() {
        return Err(ScenarioError::Io {
            path: path.display().to_string(),
            message: "no visible strategy has traces".to_owned(),
        });
    }
    write_atomically(path, csv.as_bytes())?;
    Ok(csv.lines().count().saturating_sub(1))
}

/// Encodes a screenshot as PNG and writes it atomically.
///
/// # Errors
/// When it cannot be encoded or written.
pub fn save_png(path: &Path, image: &Arc<egui::ColorImage>) -> Result<(), ScenarioError> {
    let io = |message: String| ScenarioError::Io {
        path: path.display().to_string(),
        message,
    };
    let [w, h] = image.size;
    let rgba: Vec<u8> = image
        .pixels
        .iter()
        .flat_map(|c| c.to_srgba_unmultiplied())
        .collect();
    let buffer = image::RgbaImage::from_raw(
        u32::try_from(w).map_err(|e| io(e.to_string()))?,
        u32::try_from(h).map_err(|e| io(e.to_string()))?,
        rgba,
    )
    .ok_or_else(|| io("the screenshot has the wrong size".to_owned()))?;
    let mut png = Vec::new();
    buffer
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| io(e.to_string()))?;
    write_atomically(path, &png)
}
