//! Files: native dialogs (rfd) that never block the window, a typed path where no dialog can
//! open, the presets folders, and the CSV and PNG exports. Paths are made absolute before they are
//! used, so that prompts and messages say where a file is.
//!
//! A dialog is rfd's `AsyncFileDialog`, created on the UI thread (macOS shows dialogs from the
//! main thread only, as a sheet of the window; Windows and the XDG backend run theirs on a thread
//! of rfd's) and polled each frame; it wakes the window when the user answers, and an answer of
//! "no file" is the user's cancel, however quick. On Linux and the BSDs rfd asks the XDG desktop
//! portal's file chooser over D-Bus and falls back to zenity; where neither exists (a bare X
//! server, Xvfb, a window manager without a portal) no dialog can open. Whether one can is probed
//! once, off the UI thread, before the first dialog ([`DialogSupport::probe`]); where none can,
//! the typed-path prompt opens at once and says why. "Type a path instead" stays beside every
//! dialog. Writes go through the engine's atomic write, so a failed export or save leaves the old
//! file intact.

use std::future::Future;
use std::path::{Path, PathBuf};
use std::pin::Pin;
use std::sync::Arc;
use std::sync::mpsc::{self, Receiver};
use std::task::{Context, Poll, Wake, Waker};

use egui::{Align2, Key, RichText, Ui};

use super::command::{Command, FileAction};
use super::simulator::RunSet;
use super::widgets::BAD;
use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::scenario::write_atomically;

/// Whether a native file dialog can open on this desktop.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DialogSupport {
    /// rfd can show one.
    Native,
    /// None can: why, for the typed-path prompt.
    Unavailable(String),
}

impl DialogSupport {
    /// What a Linux or BSD desktop offers, from the answer of its XDG desktop portal's file
    /// chooser and whether zenity (rfd's fallback) is installed.
    #[must_use]
    pub fn from_desktop(portal: Result<(), String>, zenity: bool) -> Self {
        match portal {
            Ok(()) => Self::Native,
            Err(_) if zenity => Self::Native,
            Err(e) => Self::Unavailable(format!(
                "No file dialog can open on this desktop: no XDG desktop portal file chooser \
                 answers ({e}) and zenity is not installed. Type a path instead."
            )),
        }
    }

    /// Probes this desktop. On Linux and the BSDs it asks the session bus for the portal's file
    /// chooser (a D-Bus round trip, which may start the portal: run it off the UI thread) and
    /// looks for zenity on the `PATH`; macOS and Windows always have their dialogs.
    #[must_use]
    pub fn probe() -> Self {
        #[cfg(all(unix, not(target_os = "macos")))]
        {
            Self::from_desktop(portal_file_chooser(), on_path("zenity"))
        }
        #[cfg(not(all(unix, not(target_os = "macos"))))]
        {
            Self::Native
        }
    }
}

/// Asks the XDG desktop portal for its file chooser's version: `Ok` when one answers.
#[cfg(all(unix, not(target_os = "macos")))]
fn portal_file_chooser() -> Result<(), String> {
    async_io::block_on(async {
        let connection = zbus::connection::Builder::session()
            .map_err(|e| e.to_string())?
            .method_timeout(std::time::Duration::from_secs(5))
            .build()
            .await
            .map_err(|e| format!("no session bus: {e}"))?;
        connection
            .call_method(
                Some("org.freedesktop.portal.Desktop"),
                "/org/freedesktop/portal/desktop",
                Some("org.freedesktop.DBus.Properties"),
                "Get",
                &("org.freedesktop.portal.FileChooser", "version"),
            )
            .await
            .map(drop)
            .map_err(|e| e.to_string())
    })
}

/// Whether an executable file named `program` is in a folder of the `PATH`.
#[cfg(all(unix, not(target_os = "macos")))]
fn on_path(program: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|dir| dir.join(program).is_file()))
}

/// A dialog's answer: the path chosen, or `None` when the user cancelled.
pub type DialogFuture = Pin<Box<dyn Future<Output = Option<PathBuf>> + Send>>;

/// Opens the dialog of an action, starting from a suggested path (rfd's in the window; tests
/// answer at once).
pub type Opener = fn(FileAction, Option<&Path>) -> DialogFuture;

/// Finds out whether a dialog can open ([`DialogSupport::probe`]; tests answer at once).
pub type Prober = fn() -> DialogSupport;

/// rfd's asynchronous dialog for `action`. Call it on the UI thread.
fn rfd_dialog(action: FileAction, suggested: Option<&Path>) -> DialogFuture {
    let mut dialog = rfd::AsyncFileDialog::new().set_title(action.title());
    for e in action.extensions() {
        dialog = dialog.add_filter(e.to_uppercase(), &[*e]);
    }
    if let Some(dir) = suggested.and_then(Path::parent).filter(|d| d.is_dir()) {
        dialog = dialog.set_directory(dir);
    }
    let answer: Pin<Box<dyn Future<Output = Option<rfd::FileHandle>> + Send>> = match action {
        FileAction::Open | FileAction::ImportMeasured | FileAction::ImportResponse => {
            Box::pin(dialog.pick_file())
        }
        FileAction::ExportReport | FileAction::ExportController(_) => {
            Box::pin(dialog.pick_folder())
        }
        FileAction::SaveAs
        | FileAction::ExportCsv
        | FileAction::Screenshot
        | FileAction::ExportDrive => {
            let name = suggested.and_then(Path::file_stem).map_or_else(
                || "scenario".to_owned(),
                |s| s.to_string_lossy().into_owned(),
            );
            let file = format!("{name}.{}", action.extension());
            Box::pin(dialog.set_file_name(file).save_file())
        }
    };
    Box::pin(async move { answer.await.map(PathBuf::from) })
}

/// Wakes the window when a dialog answers.
struct Repaint(egui::Context);

impl Wake for Repaint {
    fn wake(self: Arc<Self>) {
        self.0.request_repaint();
    }
}

/// What is known of the desktop's dialogs.
#[derive(Debug)]
enum Support {
    /// Not probed yet.
    Unknown,
    /// The probe is running on its thread.
    Probing(Receiver<DialogSupport>),
    /// Probed.
    Known(DialogSupport),
}

/// A file name being asked for.
struct Pending {
    action: FileAction,
    suggested: Option<PathBuf>,
    /// The open dialog; `None` until the probe has answered.
    dialog: Option<DialogFuture>,
}

impl std::fmt::Debug for Pending {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Pending")
            .field("action", &self.action)
            .field("dialog_open", &self.dialog.is_some())
            .finish_non_exhaustive()
    }
}

#[derive(Debug)]
struct Typed {
    action: FileAction,
    text: String,
    reason: Option<String>,
    focused: bool,
}

/// The file-name asking machinery.
#[derive(Debug)]
pub struct Dialogs {
    support: Support,
    pending: Option<Pending>,
    typed: Option<Typed>,
    /// A command from a dialog that answered while it was being opened.
    answered: Option<Command>,
    opener: Opener,
    prober: Prober,
}

impl Default for Dialogs {
    /// rfd's dialogs, after probing the desktop.
    fn default() -> Self {
        Self::new(rfd_dialog, DialogSupport::probe)
    }
}

impl Dialogs {
    /// Dialogs opened by `opener` once `prober` has said that they can open.
    #[must_use]
    pub fn new(opener: Opener, prober: Prober) -> Self {
        Self {
            support: Support::Unknown,
            pending: None,
            typed: None,
            answered: None,
            opener,
            prober,
        }
    }

    /// Asks for a file name for `action`, starting from `suggested`: opens the dialog, or the
    /// typed-path window where no dialog can open (probing the desktop the first time).
    pub fn ask(&mut self, action: FileAction, suggested: Option<&Path>, ctx: &egui::Context) {
        self.typed = None;
        self.answered = None;
        self.pending = Some(Pending {
            action,
            suggested: suggested.map(Path::to_path_buf),
            dialog: None,
        });
        if matches!(self.support, Support::Unknown) {
            self.start_probe(ctx);
        }
        self.answered = self.advance(ctx);
    }

    fn start_probe(&mut self, ctx: &egui::Context) {
        let (tx, rx) = mpsc::channel();
        let prober = self.prober;
        let wake = ctx.clone();
        let spawned = std::thread::Builder::new()
            .name("pfc-dialog-probe".to_owned())
            .spawn(move || {
                let _ = tx.send(prober());
                wake.request_repaint();
            });
        self.support = match spawned {
            Ok(_) => Support::Probing(rx),
            Err(e) => Support::Known(DialogSupport::Unavailable(format!(
                "No file dialog could be started ({e}). Type a path instead."
            ))),
        };
    }

    /// Opens the typed-path window for `action`, holding the absolute path it would use: the
    /// suggested one, or a default name in the working directory (for a file to read, the folder
    /// to start from).
    pub fn type_path(
        &mut self,
        action: FileAction,
        suggested: Option<&Path>,
        reason: Option<String>,
    ) {
        self.pending = None;
        let default = match action {
            FileAction::Open | FileAction::ImportMeasured | FileAction::ImportResponse => "",
            FileAction::ExportReport => "report",
            FileAction::ExportDrive => "drive-parameters.md",
            FileAction::ExportController(_) => "controller",
            FileAction::SaveAs => "scenario.ron",
            FileAction::ExportCsv => "traces.csv",
            FileAction::Screenshot => "screenshot.png",
        };
        let text = match action {
            FileAction::Open | FileAction::ImportMeasured | FileAction::ImportResponse => {
                let folder = suggested
                    .and_then(Path::parent)
                    .map_or_else(PathBuf::new, Path::to_path_buf);
                let mut text = absolute(folder).display().to_string();
                if !text.ends_with(std::path::MAIN_SEPARATOR) {
                    text.push(std::path::MAIN_SEPARATOR);
                }
                text
            }
            _ => absolute(suggested.map_or_else(|| PathBuf::from(default), Path::to_path_buf))
                .display()
                .to_string(),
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

    /// Takes the probe's answer, opens the dialog it allows and takes the dialog's answer; a
    /// chosen file becomes a command.
    pub fn poll(&mut self, ctx: &egui::Context) -> Option<Command> {
        self.answered.take().or_else(|| self.advance(ctx))
    }

    fn advance(&mut self, ctx: &egui::Context) -> Option<Command> {
        if let Support::Probing(rx) = &self.support
            && let Ok(answer) = rx.try_recv()
        {
            self.support = Support::Known(answer);
        }
        let pending = self.pending.as_mut()?;
        if pending.dialog.is_none() {
            match &self.support {
                Support::Known(DialogSupport::Native) => {
                    pending.dialog =
                        Some((self.opener)(pending.action, pending.suggested.as_deref()));
                }
                Support::Known(DialogSupport::Unavailable(reason)) => {
                    let (action, reason) = (pending.action, reason.clone());
                    let suggested = pending.suggested.clone();
                    self.type_path(action, suggested.as_deref(), Some(reason));
                    return None;
                }
                // The probe wakes the window when it answers.
                Support::Unknown | Support::Probing(_) => return None,
            }
        }
        let dialog = pending.dialog.as_mut()?;
        let waker = Waker::from(Arc::new(Repaint(ctx.clone())));
        match dialog.as_mut().poll(&mut Context::from_waker(&waker)) {
            Poll::Pending => None,
            Poll::Ready(answer) => {
                let action = pending.action;
                self.pending = None;
                // No file: the user cancelled.
                answer.map(|path| action.with_path(path))
            }
        }
    }

    /// The waiting note and the typed-path window.
    pub fn ui(&mut self, ui: &Ui) -> Option<Command> {
        let ctx = ui.ctx().clone();
        if let Some(pending) = &self.pending {
            let action = pending.action;
            let suggested = pending.suggested.clone();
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
                self.type_path(action, suggested.as_deref(), None);
            }
            return None;
        }
        let typed = self.typed.as_mut()?;
        let mut command = None;
        // Escape closes it as Cancel does.
        let mut close = ui.input(|i| i.key_pressed(Key::Escape));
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
                        let path = absolute(PathBuf::from(typed.text.trim()));
                        command = Some(typed.action.with_path(path));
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

/// `path` made absolute against the working directory (as it stands when the path is used), so
/// that prompts and messages say where a file goes; unchanged if the working directory is gone.
#[must_use]
pub fn absolute(path: PathBuf) -> PathBuf {
    std::path::absolute(&path).unwrap_or(path)
}

/// The folders the Presets menu looks in, in order and without repeats: `presets/` in the working
/// directory, beside the executable, and in the workbench's data folder (eframe's storage
/// folder, where it keeps the last session: `~/.local/share/pfc-workbench/presets` on Linux).
#[must_use]
pub fn preset_folders() -> Vec<PathBuf> {
    let exe_dir = std::env::current_exe()
        .ok()
        .and_then(|exe| exe.parent().map(Path::to_path_buf));
    let candidates = [
        Some(absolute(PathBuf::from("presets"))),
        exe_dir.map(|d| d.join("presets")),
        eframe::storage_dir("pfc-workbench").map(|d| d.join("presets")),
    ];
    let mut folders: Vec<PathBuf> = Vec::new();
    for folder in candidates.into_iter().flatten() {
        let same = |f: &PathBuf| {
            f == &folder
                || (f.canonicalize().ok()).is_some_and(|c| Some(c) == folder.canonicalize().ok())
        };
        if !folders.iter().any(same) {
            folders.push(folder);
        }
    }
    folders
}

/// The `.ron` files of `folder`, sorted; `None` when it cannot be read (it does not exist).
#[must_use]
pub fn preset_files(folder: &Path) -> Option<Vec<PathBuf>> {
    let entries = std::fs::read_dir(folder).ok()?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    Some(files)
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

#[cfg(test)]
mod tests {
    use std::time::{Duration, Instant};

    use super::*;

    fn answers_none(_: FileAction, _: Option<&Path>) -> DialogFuture {
        Box::pin(std::future::ready(None))
    }

    fn answers_a_file(_: FileAction, _: Option<&Path>) -> DialogFuture {
        Box::pin(std::future::ready(Some(PathBuf::from("chosen.ron"))))
    }

    fn never_opens(_: FileAction, _: Option<&Path>) -> DialogFuture {
        panic!("no dialog may open on a desktop that has none")
    }

    fn native() -> DialogSupport {
        DialogSupport::Native
    }

    fn bare_x_server() -> DialogSupport {
        DialogSupport::from_desktop(Err("no session bus".to_owned()), false)
    }

    /// Polls until the probe has answered and the dialog has been handled, as frames would.
    fn poll_until_settled(dialogs: &mut Dialogs, ctx: &egui::Context) -> Option<Command> {
        let deadline = Instant::now() + Duration::from_secs(10);
        loop {
            let command = dialogs.poll(ctx);
            let probing = matches!(dialogs.support, Support::Probing(_) | Support::Unknown);
            if command.is_some() || !probing || Instant::now() > deadline {
                return command;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    #[test]
    fn a_desktop_with_a_portal_or_zenity_can_open_a_dialog_and_one_with_neither_cannot() {
        assert_eq!(
            DialogSupport::from_desktop(Ok(()), false),
            DialogSupport::Native,
            "the portal's file chooser"
        );
        assert_eq!(
            DialogSupport::from_desktop(Err("no portal".to_owned()), true),
            DialogSupport::Native,
            "rfd falls back to zenity"
        );
        let DialogSupport::Unavailable(reason) = bare_x_server() else {
            panic!("neither: no dialog can open");
        };
        assert!(reason.contains("no session bus"), "says why: {reason}");
        assert!(reason.contains("Type a path"), "and what to do: {reason}");
    }

    #[test]
    fn a_dialog_cancelled_at_once_closes_without_offering_a_typed_path() {
        let ctx = egui::Context::default();
        let mut dialogs = Dialogs::new(answers_none, native);
        dialogs.ask(FileAction::Open, None, &ctx);
        let command = poll_until_settled(&mut dialogs, &ctx);
        assert_eq!(command, None, "a cancel asks for nothing");
        assert!(
            dialogs.typed.is_none(),
            "a quick cancel is not taken for a missing dialog"
        );
        assert!(!dialogs.is_open(), "nothing is left open");
    }

    #[test]
    fn a_file_chosen_in_the_dialog_becomes_its_command() {
        let ctx = egui::Context::default();
        let mut dialogs = Dialogs::new(answers_a_file, native);
        dialogs.ask(FileAction::SaveAs, Some(Path::new("old.ron")), &ctx);
        let command = poll_until_settled(&mut dialogs, &ctx);
        assert_eq!(
            command,
            Some(Command::SaveAs(PathBuf::from("chosen.ron"))),
            "the chosen file is saved to"
        );
        assert!(!dialogs.is_open(), "and the dialog is closed");
    }

    #[test]
    fn where_no_dialog_can_open_the_typed_path_window_opens_and_says_why() {
        let ctx = egui::Context::default();
        let mut dialogs = Dialogs::new(never_opens, bare_x_server);
        dialogs.ask(FileAction::ExportCsv, None, &ctx);
        let command = poll_until_settled(&mut dialogs, &ctx);
        assert_eq!(command, None, "nothing is chosen yet");
        let typed = dialogs
            .typed
            .as_ref()
            .expect("the typed-path window is open");
        assert_eq!(typed.action, FileAction::ExportCsv, "for the action asked");
        assert!(
            typed
                .reason
                .as_deref()
                .is_some_and(|r| r.contains("No file dialog can open")),
            "with the reason: {:?}",
            typed.reason
        );
        // The probe is not repeated: the next ask goes straight to the typed path.
        dialogs.ask(FileAction::Open, None, &ctx);
        assert!(
            dialogs
                .typed
                .as_ref()
                .is_some_and(|t| t.action == FileAction::Open),
            "the second ask knows the answer"
        );
    }
}
