//! The workbench window ([`WorkbenchApp`], an [`eframe::App`]): one frame lays out the panels,
//! collects their [`Command`]s and runs them in one place at the end.
//!
//! Data flow: the panels edit a copy of the [`Scenario`]; an accepted edit (the engine's `check`
//! passes) replaces it and is recorded for undo; a changed scenario is sent to the background
//! [`Simulator`]; the plots and the scorecard borrow the last [`RunSet`] it returned. Nothing
//! here computes physics.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{self, Receiver, Sender};
use std::time::{Duration, Instant};

use egui::{
    Color32, Id, Key, KeyboardShortcut, Modifiers, RichText, ScreenshotCallback, Ui,
    ViewportCommand,
};

use super::autotune::AutoTuneTab;
use super::command::{Command, FileAction};
use super::envelope::EnvelopeTab;
use super::files::{self, Dialogs};
use super::identify::IdentifyWindow;
use super::jerk::JerkTab;
use super::measured::{MappingWindow, Measured, header_key, read_header};
use super::parameters::{ParamsContext, parameters_ui};
use super::persisted::{MainTab, PersistedState, STORAGE_KEY, ScoreTab, ViewState};
use super::plots::{PlotsState, visible_labels};
use super::scorecard::scorecard_ui;
use super::simulator::{Arrivals, ComparisonSet, RunSet, Simulator};
use super::stability::StabilityTab;
use super::widgets::{BAD, Rejection, fmt_si, strategy_color};
use crate::engine::control::strategy::Strategy;
use crate::engine::data::export::DriveTable;
use crate::engine::data::measured;
use crate::engine::scenario::presets;
use crate::engine::scenario::{Scenario, write_atomically};
use crate::report;

/// Most undo steps kept.
const MAX_UNDO: usize = 200;

/// How a message is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    /// A confirmation.
    Info,
    /// Something failed; the scenario was left as it was.
    Error,
}

/// A message shown in the window until dismissed or replaced.
#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    /// Its weight.
    pub level: Level,
    /// Its text.
    pub text: String,
}

/// Undo and redo of scenario edits; one slider drag is one step.
#[derive(Debug, Default)]
struct History {
    undo: Vec<Scenario>,
    redo: Vec<Scenario>,
    group: Option<Id>,
}

impl History {
    fn record(&mut self, before: Scenario, group: Option<Id>) {
        if group.is_none() || group != self.group {
            self.undo.push(before);
            if self.undo.len() > MAX_UNDO {
                self.undo.remove(0);
            }
        }
        self.redo.clear();
        self.group = group;
    }

    fn undo(&mut self, current: &Scenario) -> Option<Scenario> {
        let previous = self.undo.pop()?;
        self.redo.push(current.clone());
        self.group = None;
        Some(previous)
    }

    fn redo(&mut self, current: &Scenario) -> Option<Scenario> {
        let next = self.redo.pop()?;
        self.undo.push(current.clone());
        self.group = None;
        Some(next)
    }
}

/// Frame-time statistics for the debug overlay.
#[derive(Debug, Default)]
struct FrameTimes {
    /// Smoothed time spent building the UI [s].
    cpu_s: f64,
    /// Smoothed interval between frames [s].
    interval_s: f64,
}

impl FrameTimes {
    fn add(&mut self, cpu_s: f64, interval_s: f64) {
        let mix = |old: f64, new: f64| {
            if old == 0.0 {
                new
            } else {
                0.9 * old + 0.1 * new
            }
        };
        self.cpu_s = mix(self.cpu_s, cpu_s);
        self.interval_s = mix(self.interval_s, interval_s);
    }
}

type Screenshot = (PathBuf, Arc<egui::ColorImage>);

/// The workbench.
pub struct WorkbenchApp {
    state: PersistedState,
    /// The scenario as in its file or preset; `None` when there is none to compare with.
    saved: Option<Scenario>,
    history: History,
    simulator: Simulator,
    runs: Option<Arc<RunSet>>,
    pinned: Option<Arc<RunSet>>,
    comparison: Option<ComparisonSet>,
    requested: Option<Scenario>,
    comparison_requested: Option<Scenario>,
    rejection: Option<Rejection>,
    message: Option<Message>,
    plots: PlotsState,
    dialogs: Dialogs,
    screenshot_tx: Sender<Screenshot>,
    screenshot_rx: Receiver<Screenshot>,
    screenshot_pending: Option<PathBuf>,
    queue: Vec<Command>,
    mapping: Option<MappingWindow>,
    measured: Option<Arc<Measured>>,
    measured_count: u64,
    identify: Option<IdentifyWindow>,
    jerk: JerkTab,
    envelope: EnvelopeTab,
    autotune: AutoTuneTab,
    stability: StabilityTab,
    frame_times: FrameTimes,
    builtin: Vec<(&'static str, String)>,
}

impl std::fmt::Debug for WorkbenchApp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WorkbenchApp")
            .field("state", &self.state)
            .finish_non_exhaustive()
    }
}

impl WorkbenchApp {
    /// A workbench on `state`, with `message` shown (e.g. why the last session was not restored).
    #[must_use]
    pub fn new(state: PersistedState, message: Option<String>) -> Self {
        let (screenshot_tx, screenshot_rx) = mpsc::channel();
        let builtin = presets::BUILTIN
            .iter()
            .map(|(key, _)| {
                (
                    *key,
                    presets::builtin(key)
                        .map_or_else(|_| (*key).to_owned(), |s| s.get().name.clone()),
                )
            })
            .collect();
        let saved = (!state.unsaved).then(|| state.scenario.clone());
        Self {
            state,
            saved,
            history: History::default(),
            simulator: Simulator::start(),
            runs: None,
            pinned: None,
            comparison: None,
            requested: None,
            comparison_requested: None,
            rejection: None,
            message: message.map(|text| Message {
                level: Level::Error,
                text,
            }),
            plots: PlotsState::default(),
            dialogs: Dialogs::default(),
            screenshot_tx,
            screenshot_rx,
            screenshot_pending: None,
            queue: Vec::new(),
            mapping: None,
            measured: None,
            measured_count: 0,
            identify: None,
            jerk: JerkTab::default(),
            envelope: EnvelopeTab::default(),
            autotune: AutoTuneTab::default(),
            stability: StabilityTab::default(),
            frame_times: FrameTimes::default(),
            builtin,
        }
    }

    /// The workbench as eframe creates it: the stored state if there is one.
    #[must_use]
    pub fn from_creation_context(cc: &eframe::CreationContext<'_>) -> Self {
        let stored = cc.storage.and_then(|s| s.get_string(STORAGE_KEY));
        if stored.is_none() {
            cc.egui_ctx.set_theme(egui::Theme::Light);
        }
        // Small text (legends, derived figures, the caption) readable in a report's figure.
        cc.egui_ctx.all_styles_mut(|style| {
            style
                .text_styles
                .insert(egui::TextStyle::Small, egui::FontId::proportional(11.0));
        });
        let (state, message) = PersistedState::from_stored(stored.as_deref());
        Self::new(state, message)
    }

    /// The scenario being edited.
    #[must_use]
    pub fn scenario(&self) -> &Scenario {
        &self.state.scenario
    }

    /// The persisted part (scenario, file, view).
    #[must_use]
    pub fn persisted(&self) -> PersistedState {
        PersistedState {
            unsaved: self.is_unsaved(),
            ..self.state.clone()
        }
    }

    /// How the scenario is shown.
    #[must_use]
    pub fn view(&self) -> &ViewState {
        &self.state.view
    }

    /// How the scenario is shown, to change.
    pub fn view_mut(&mut self) -> &mut ViewState {
        &mut self.state.view
    }

    /// The last runs, if any arrived.
    #[must_use]
    pub fn runs(&self) -> Option<&RunSet> {
        self.runs.as_deref()
    }

    /// The runs pinned as a faint reference, if any.
    #[must_use]
    pub fn pinned(&self) -> Option<&RunSet> {
        self.pinned.as_deref()
    }

    /// The message shown, if any.
    #[must_use]
    pub fn message(&self) -> Option<&Message> {
        self.message.as_ref()
    }

    /// The value the engine refused last, if any.
    #[must_use]
    pub fn rejection(&self) -> Option<&Rejection> {
        self.rejection.as_ref()
    }

    /// Whether the scenario differs from its file or preset.
    #[must_use]
    pub fn is_unsaved(&self) -> bool {
        self.saved.as_ref() != Some(&self.state.scenario)
    }

    /// Queues a command for the end of the next frame (tests use it with temporary paths).
    pub fn queue(&mut self, command: Command) {
        self.queue.push(command);
    }

    /// Waits until the simulations asked for so far have arrived and takes them (for tests and
    /// headless use; the window never waits).
    pub fn wait_for_simulation(&mut self) {
        let arrivals = self.simulator.wait(Duration::from_secs(60));
        self.take(arrivals);
    }

    /// Waits until the simulations and every tab's background computation asked for so far
    /// have finished, and takes them (tests).
    pub fn wait_for_background(&mut self) {
        self.wait_for_simulation();
        let timeout = Duration::from_secs(120);
        self.jerk.wait(timeout);
        self.envelope.wait(timeout);
        self.autotune.wait(timeout);
        self.stability.wait(timeout);
    }

    /// The jerk-designer tab.
    #[must_use]
    pub fn jerk_tab(&self) -> &JerkTab {
        &self.jerk
    }

    /// The envelope tab.
    #[must_use]
    pub fn envelope_tab(&self) -> &EnvelopeTab {
        &self.envelope
    }

    /// The envelope tab, to change its settings (tests).
    pub fn envelope_tab_mut(&mut self) -> &mut EnvelopeTab {
        &mut self.envelope
    }

    /// The auto-tune tab.
    #[must_use]
    pub fn autotune_tab(&self) -> &AutoTuneTab {
        &self.autotune
    }

    /// The auto-tune tab, to change its settings (tests).
    pub fn autotune_tab_mut(&mut self) -> &mut AutoTuneTab {
        &mut self.autotune
    }

    /// The stability tab.
    #[must_use]
    pub fn stability_tab(&self) -> &StabilityTab {
        &self.stability
    }

    /// The identification window, when it is open.
    #[must_use]
    pub fn identify_window(&self) -> Option<&IdentifyWindow> {
        self.identify.as_ref()
    }

    /// The identification window, to change its options (tests).
    pub fn identify_window_mut(&mut self) -> Option<&mut IdentifyWindow> {
        self.identify.as_mut()
    }

    fn take(&mut self, arrivals: Arrivals) {
        if let Some(runs) = arrivals.runs {
            self.runs = Some(Arc::new(runs));
        }
        if let Some(c) = arrivals.comparison {
            self.comparison = Some(c);
        }
    }

    /// One frame of the whole window.
    pub fn ui(&mut self, ui: &mut Ui) {
        let start = Instant::now();
        let ctx = ui.ctx().clone();
        self.simulator.set_context(&ctx);
        let arrivals = self.simulator.poll();
        self.take(arrivals);
        self.receive_screenshots();
        if let Some(c) = self.dialogs.poll(&ctx) {
            self.queue.push(c);
        }
        self.shortcuts(ui);
        // A gesture (one drag, one typed value) ends when the pointer is up and no text is typed.
        if !ui.input(|i| i.pointer.any_down()) && !ctx.egui_wants_keyboard_input() {
            self.history.group = None;
        }

        let mut commands = std::mem::take(&mut self.queue);
        commands.extend(self.menu_bar(ui));
        commands.extend(self.toolbar(ui));
        self.status_bar(ui);
        egui::Panel::left("parameters")
            .resizable(true)
            .default_size(380.0)
            .min_size(280.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .auto_shrink([false, false])
                    .show(ui, |ui| {
                        let ctx = ParamsContext {
                            runs: self.runs.as_deref(),
                            rejection: self.rejection.as_ref(),
                        };
                        commands.extend(parameters_ui(ui, &self.state.scenario, &ctx));
                    });
            });
        egui::Panel::bottom("scorecard")
            .resizable(true)
            .default_size(210.0)
            .min_size(120.0)
            .show(ui, |ui| {
                scorecard_ui(
                    ui,
                    self.runs.as_deref(),
                    self.comparison.as_ref(),
                    self.simulator.comparison_pending(),
                    &mut self.state.view,
                );
            });
        egui::CentralPanel::default().show(ui, |ui| {
            commands.extend(self.message_ui(ui));
            commands.extend(self.central_ui(ui));
        });
        commands.extend(self.dialogs.ui(ui));
        if let Some(window) = self.identify.as_mut() {
            let mut open = true;
            commands.extend(window.ui(
                ui,
                &mut open,
                &self.state.scenario,
                self.runs.as_deref(),
                self.measured.as_deref(),
            ));
            if !open {
                self.identify = None;
            }
        }
        if let Some(window) = self.mapping.as_mut() {
            let mut close = false;
            commands.extend(window.ui(ui, &mut close));
            if close {
                self.mapping = None;
            }
        }
        if self.state.view.debug_overlay {
            self.debug_overlay(ui);
        }

        if !commands.is_empty() {
            // Show the outcome (a message, a new scenario) in the next frame.
            ctx.request_repaint();
        }
        for command in commands {
            self.execute(command, &ctx);
        }
        self.request_simulation();
        let interval = f64::from(ui.input(|i| i.unstable_dt));
        self.frame_times
            .add(start.elapsed().as_secs_f64(), interval);
    }

    /// The tab strip and the tab it selects.
    fn central_ui(&mut self, ui: &mut Ui) -> Option<Command> {
        let ctx = ui.ctx().clone();
        self.envelope.update();
        self.autotune.update();
        ui.horizontal(|ui| {
            for tab in MainTab::ALL {
                ui.selectable_value(&mut self.state.view.tab, tab, tab.label());
            }
        });
        ui.separator();
        let scenario = &self.state.scenario;
        match self.state.view.tab {
            MainTab::Traces => {
                self.plots.ui(
                    ui,
                    self.runs.as_deref(),
                    self.pinned.as_deref(),
                    self.measured.as_deref(),
                    &mut self.state.view,
                );
                None
            }
            MainTab::JerkDesigner => {
                self.jerk.update(&ctx, scenario);
                self.jerk.ui(ui, scenario)
            }
            MainTab::Envelope => {
                self.envelope.ui(ui, scenario);
                None
            }
            MainTab::AutoTune => self.autotune.ui(ui, scenario),
            MainTab::Stability => {
                self.stability
                    .update(&ctx, scenario, &self.state.view.visible);
                self.stability.ui(ui);
                None
            }
        }
    }

    fn shortcuts(&mut self, ui: &Ui) {
        let typing = ui.ctx().egui_wants_keyboard_input();
        let shortcut = |m: Modifiers, k: Key| KeyboardShortcut::new(m, k);
        let cmd_shift = Modifiers::COMMAND | Modifiers::SHIFT;
        ui.input_mut(|i| {
            if i.consume_shortcut(&shortcut(Modifiers::COMMAND, Key::O)) {
                self.queue.push(Command::Ask(FileAction::Open));
            }
            if i.consume_shortcut(&shortcut(cmd_shift, Key::S)) {
                self.queue.push(Command::Ask(FileAction::SaveAs));
            } else if i.consume_shortcut(&shortcut(Modifiers::COMMAND, Key::S)) {
                self.queue.push(Command::Save);
            }
            if i.consume_shortcut(&shortcut(Modifiers::NONE, Key::F12)) {
                self.state.view.debug_overlay ^= true;
            }
            if typing {
                return;
            }
            if i.consume_shortcut(&shortcut(cmd_shift, Key::Z))
                || i.consume_shortcut(&shortcut(Modifiers::COMMAND, Key::Y))
            {
                self.queue.push(Command::Redo);
            } else if i.consume_shortcut(&shortcut(Modifiers::COMMAND, Key::Z)) {
                self.queue.push(Command::Undo);
            }
        });
    }

    fn menu_bar(&mut self, ui: &mut Ui) -> Option<Command> {
        let mut command = None;
        egui::Panel::top("menu").show(ui, |ui| {
            egui::MenuBar::new().ui(ui, |ui| {
                ui.menu_button("File", |ui| {
                    let mut item = |ui: &mut Ui, text: &str, shortcut: &str, c: Command| {
                        if ui
                            .add(egui::Button::new(text).shortcut_text(shortcut))
                            .clicked()
                        {
                            command = Some(c);
                            ui.close();
                        }
                    };
                    item(ui, "Open…", "Ctrl+O", Command::Ask(FileAction::Open));
                    item(ui, "Save", "Ctrl+S", Command::Save);
                    item(
                        ui,
                        "Save as…",
                        "Ctrl+Shift+S",
                        Command::Ask(FileAction::SaveAs),
                    );
                    ui.separator();
                    item(
                        ui,
                        "Export visible traces as CSV…",
                        "",
                        Command::Ask(FileAction::ExportCsv),
                    );
                    item(
                        ui,
                        "Save screenshot as PNG…",
                        "",
                        Command::Ask(FileAction::Screenshot),
                    );
                    ui.separator();
                    item(
                        ui,
                        "Import measured trace…",
                        "",
                        Command::Ask(FileAction::ImportMeasured),
                    );
                    if self.measured.is_some() {
                        item(ui, "Remove measured trace", "", Command::ClearMeasured);
                    }
                    item(ui, "Identify rigid model…", "", Command::ShowIdentify);
                    ui.separator();
                    item(
                        ui,
                        "Export report…",
                        "",
                        Command::Ask(FileAction::ExportReport),
                    );
                    item(
                        ui,
                        "Export drive parameters…",
                        "",
                        Command::Ask(FileAction::ExportDrive),
                    );
                });
                ui.menu_button("Edit", |ui| {
                    if ui
                        .add_enabled(
                            !self.history.undo.is_empty(),
                            egui::Button::new("Undo").shortcut_text("Ctrl+Z"),
                        )
                        .clicked()
                    {
                        command = Some(Command::Undo);
                        ui.close();
                    }
                    if ui
                        .add_enabled(
                            !self.history.redo.is_empty(),
                            egui::Button::new("Redo").shortcut_text("Ctrl+Shift+Z"),
                        )
                        .clicked()
                    {
                        command = Some(Command::Redo);
                        ui.close();
                    }
                });
                ui.menu_button("Presets", |ui| {
                    ui.label(RichText::new("Built in").weak());
                    for (key, name) in &self.builtin {
                        if ui.button(format!("{key} — {name}")).clicked() {
                            command = Some(Command::LoadBuiltin((*key).to_owned()));
                            ui.close();
                        }
                    }
                    let files = files::preset_files();
                    ui.separator();
                    ui.label(RichText::new("presets/ folder").weak());
                    if files.is_empty() {
                        ui.weak("(no .ron files in ./presets)");
                    }
                    for path in files {
                        if ui.button(path.display().to_string()).clicked() {
                            command = Some(Command::Open(path));
                            ui.close();
                        }
                    }
                });
                ui.menu_button("View", |ui| {
                    ui.checkbox(
                        &mut self.state.view.debug_overlay,
                        "Frame-time overlay (F12)",
                    );
                    ui.separator();
                    egui::widgets::global_theme_preference_buttons(ui);
                });
                ui.separator();
                let file = self
                    .state
                    .path
                    .as_deref()
                    .and_then(Path::file_name)
                    .map_or_else(
                        || format!("“{}”", self.state.scenario.name),
                        |n| n.to_string_lossy().into_owned(),
                    );
                ui.label(RichText::new(file).strong());
                if self.is_unsaved() {
                    ui.label(
                        RichText::new("• unsaved changes").color(Color32::from_rgb(200, 120, 0)),
                    )
                    .on_hover_text("the scenario differs from its file or preset; Ctrl+S saves it");
                }
            });
        });
        command
    }

    fn toolbar(&mut self, ui: &mut Ui) -> Option<Command> {
        let mut command = None;
        egui::Panel::top("toolbar").show(ui, |ui| {
            ui.horizontal(|ui| {
                ui.label("Strategies:");
                for s in Strategy::ALL {
                    let mut on = self.state.view.is_visible(s);
                    let text = RichText::new(s.label()).color(strategy_color(s)).strong();
                    if ui
                        .toggle_value(&mut on, text)
                        .on_hover_text("show or hide this strategy")
                        .changed()
                    {
                        self.state.view.set_visible(s, on);
                    }
                }
                ui.separator();
                if ui
                    .button("Pin run")
                    .on_hover_text("keep the current runs as a faint reference")
                    .clicked()
                {
                    command = Some(Command::Pin);
                }
                if self.pinned.is_some() && ui.button("Unpin").clicked() {
                    command = Some(Command::Unpin);
                }
                if self.simulator.runs_pending() {
                    ui.spinner();
                    ui.weak("simulating…");
                }
                if let Some(m) = self.message.as_ref().filter(|m| m.level == Level::Info) {
                    ui.separator();
                    ui.label(&m.text);
                    if ui.small_button("dismiss").clicked() {
                        command = Some(Command::DismissMessage);
                    }
                }
            });
        });
        command
    }

    fn status_bar(&self, ui: &mut Ui) {
        egui::Panel::bottom("status").show(ui, |ui| {
            ui.horizontal_wrapped(|ui| {
                let caption = caption(&self.state.scenario, &self.state.view);
                if self.screenshot_pending.is_some() {
                    ui.label(RichText::new(caption).strong());
                } else {
                    ui.label(RichText::new(caption).small());
                }
            });
        });
    }

    fn message_ui(&self, ui: &mut Ui) -> Option<Command> {
        let rejection = self.rejection.as_ref().map(|r| Message {
            level: Level::Error,
            text: format!("Refused: {}", r.message),
        });
        // Confirmations go to the toolbar; the banner is for what went wrong.
        let message = self
            .message
            .clone()
            .filter(|m| m.level == Level::Error)
            .or(rejection)?;
        let mut command = None;
        let color = if message.level == Level::Error {
            BAD
        } else {
            ui.visuals().text_color()
        };
        egui::Frame::group(ui.style()).show(ui, |ui| {
            ui.horizontal_wrapped(|ui| {
                ui.label(RichText::new(&message.text).color(color));
                if self.message.is_some() && ui.small_button("dismiss").clicked() {
                    command = Some(Command::DismissMessage);
                }
            });
        });
        command
    }

    /// The frame-time overlay. While it is shown the window repaints continuously, so the frame
    /// interval it reads is what the renderer can sustain, not the pace of the input.
    fn debug_overlay(&self, ui: &Ui) {
        ui.ctx().request_repaint();
        let runs_ms = self
            .runs
            .as_ref()
            .map_or(0.0, |r| r.elapsed.as_secs_f64() * 1e3);
        let text = format!(
            "UI {:.2} ms/frame · frame interval {:.1} ms · engine {:.1} ms for 4 runs{}",
            self.frame_times.cpu_s * 1e3,
            self.frame_times.interval_s * 1e3,
            runs_ms,
            if self.simulator.runs_pending() {
                " · simulating"
            } else {
                ""
            }
        );
        egui::Area::new(Id::unique("debug-overlay"))
            .anchor(egui::Align2::RIGHT_TOP, [-8.0, 24.0])
            .order(egui::Order::Foreground)
            .interactable(false)
            .show(ui.ctx(), |ui| {
                egui::Frame::popup(ui.style()).show(ui, |ui| {
                    ui.label(RichText::new(text).monospace().small());
                });
            });
    }

    fn receive_screenshots(&mut self) {
        while let Ok((path, image)) = self.screenshot_rx.try_recv() {
            self.screenshot_pending = None;
            self.message = Some(match files::save_png(&path, &image) {
                Ok(()) => Message {
                    level: Level::Info,
                    text: format!(
                        "Saved screenshot {} ({}×{} px).",
                        path.display(),
                        image.size[0],
                        image.size[1]
                    ),
                },
                Err(e) => Message {
                    level: Level::Error,
                    text: format!("Could not save the screenshot: {e}"),
                },
            });
        }
    }

    /// Sends the scenario to the simulator when it differs from the last one sent.
    fn request_simulation(&mut self) {
        let scenario = &self.state.scenario;
        let wants_tables = self.state.view.score_tab == ScoreTab::PaperTables;
        let runs_stale = self.requested.as_ref() != Some(scenario);
        let tables_stale = wants_tables && self.comparison_requested.as_ref() != Some(scenario);
        if !runs_stale && !tables_stale {
            return;
        }
        match scenario.check() {
            Ok(checked) => {
                self.simulator.request(checked, wants_tables);
                self.requested = Some(scenario.clone());
                if wants_tables {
                    self.comparison_requested = Some(scenario.clone());
                }
            }
            Err(e) => {
                // Only checked scenarios get here; a defect if not, but say so rather than hang.
                self.requested = Some(scenario.clone());
                self.message = Some(Message {
                    level: Level::Error,
                    text: format!("Cannot simulate: {e}"),
                });
            }
        }
    }

    /// Replaces the scenario by a loaded one (undoable).
    fn replace(&mut self, scenario: Scenario, path: Option<PathBuf>) {
        let before = std::mem::replace(&mut self.state.scenario, scenario);
        if before != self.state.scenario {
            self.history.record(before, None);
        }
        self.state.path = path;
        self.saved = Some(self.state.scenario.clone());
        self.rejection = None;
        let strategy = self.state.scenario.strategy;
        self.state.view.set_visible(strategy, true);
    }

    fn error(&mut self, text: String) {
        self.message = Some(Message {
            level: Level::Error,
            text,
        });
    }

    fn info(&mut self, text: String) {
        self.message = Some(Message {
            level: Level::Info,
            text,
        });
    }

    fn suggested(&self, suffix: &str) -> PathBuf {
        let stem = self
            .state
            .path
            .as_deref()
            .and_then(Path::file_stem)
            .map_or_else(
                || self.state.scenario.strategy.key().to_owned(),
                |s| s.to_string_lossy().into_owned(),
            );
        let dir = self
            .state
            .path
            .as_deref()
            .and_then(Path::parent)
            .map(Path::to_path_buf)
            .unwrap_or_default();
        dir.join(format!("{stem}{suffix}"))
    }

    /// Writes the headless report of the visible strategies into `dir`, as the command line does.
    fn export_report(&mut self, dir: &Path) {
        let visible = self.state.view.visible.clone();
        if visible.is_empty() {
            self.error("Nothing to report: no strategy is shown.".to_owned());
            return;
        }
        let outcome = self
            .state
            .scenario
            .check()
            .and_then(|checked| report::write(&checked, &visible, dir));
        match outcome {
            Ok(files) => self.info(format!(
                "Wrote the report ({} files) to {}.",
                files.len(),
                dir.display()
            )),
            Err(e) => self.error(format!("Could not write the report: {e}")),
        }
    }

    /// Writes the engine's drive-terms table; the extension picks Markdown, CSV or a C header.
    fn export_drive(&mut self, path: &Path) {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_lowercase())
            .unwrap_or_default();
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
        let text = match ext.as_str() {
            "md" => table.to_markdown(),
            "csv" => table.to_csv(),
            "h" => table.to_c_header(),
            _ => {
                self.error(format!(
                    "Could not export the drive parameters to {}: the name must end in .md, .csv or .h.",
                    path.display()
                ));
                return;
            }
        };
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
        let header = std::fs::read_to_string(&path)
            .map_err(|e| e.to_string())
            .and_then(|text| read_header(&text));
        match header {
            Ok(header) => {
                let remembered = self.state.measured_mappings.get(&header_key(&header));
                self.mapping = Some(MappingWindow::new(path, header, remembered));
            }
            Err(e) => self.error(format!(
                "Could not import the measured trace {}: {e}. Nothing was changed.",
                path.display()
            )),
        }
    }

    /// Reads a measured CSV with `mapping` (the engine's parser) and overlays it.
    fn load_measured(&mut self, path: PathBuf, mapping: &measured::ColumnMapping) {
        let parsed = std::fs::read_to_string(&path)
            .map_err(|e| e.to_string())
            .and_then(|text| {
                let header = read_header(&text)?;
                let trace = measured::parse(&text, mapping).map_err(|e| e.to_string())?;
                Ok((header, trace))
            });
        match parsed {
            Ok((header, trace)) => {
                self.state
                    .measured_mappings
                    .insert(header_key(&header), mapping.clone());
                self.measured_count += 1;
                let samples = trace.t_s.len();
                self.measured = Some(Arc::new(Measured {
                    id: self.measured_count,
                    path: path.clone(),
                    trace,
                }));
                self.mapping = None;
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
                if let Some(w) = self.mapping.as_mut().filter(|w| w.path() == path) {
                    w.error = Some(text.clone());
                }
                self.error(text);
            }
        }
    }

    /// The measured trace overlaid, if any.
    #[must_use]
    pub fn measured(&self) -> Option<&Measured> {
        self.measured.as_deref()
    }

    /// Runs one command. Called at the end of the frame for everything the panels returned.
    pub fn execute(&mut self, command: Command, ctx: &egui::Context) {
        match command {
            Command::Edit { scenario, group } => match scenario.check() {
                Ok(_) => {
                    let before = std::mem::replace(&mut self.state.scenario, *scenario);
                    self.history.record(before, group);
                    self.rejection = None;
                }
                Err(e) => self.rejection = Some(Rejection::from_error(&e)),
            },
            Command::LoadBuiltin(key) => match presets::builtin(&key) {
                Ok(checked) => {
                    self.replace(checked.get().clone(), None);
                    self.info(format!("Loaded the built-in preset {key}."));
                }
                Err(e) => self.error(format!(
                    "Could not load the preset {key}: {e}. The scenario was left as it was."
                )),
            },
            Command::Open(path) => match Scenario::load(&path) {
                Ok(checked) => {
                    self.replace(checked.get().clone(), Some(path.clone()));
                    self.info(format!("Opened {}.", path.display()));
                }
                Err(e) => self.error(format!(
                    "Could not open {}: {e}. The scenario was left as it was.",
                    path.display()
                )),
            },
            Command::Save => match self.state.path.clone() {
                Some(path) => self.execute(Command::SaveAs(path), ctx),
                None => self.execute(Command::Ask(FileAction::SaveAs), ctx),
            },
            Command::SaveAs(path) => match self.state.scenario.save(&path) {
                Ok(()) => {
                    self.state.path = Some(path.clone());
                    self.saved = Some(self.state.scenario.clone());
                    self.info(format!("Saved {}.", path.display()));
                }
                Err(e) => self.error(format!(
                    "Could not save: {e}. Any existing file was left intact."
                )),
            },
            Command::ExportCsv(path) => match &self.runs {
                Some(runs) => match files::export_csv(&path, runs, &self.state.view.visible) {
                    Ok(rows) => self.info(format!(
                        "Exported {rows} rows of traces to {}.",
                        path.display()
                    )),
                    Err(e) => self.error(format!("Could not export the traces: {e}")),
                },
                None => {
                    self.error("Nothing to export yet: the simulation has not finished.".to_owned())
                }
            },
            Command::ExportReport(dir) => self.export_report(&dir),
            Command::ExportDrive(path) => self.export_drive(&path),
            Command::ImportMeasured(path) => self.import_measured(path),
            Command::LoadMeasured { path, mapping } => self.load_measured(path, &mapping),
            Command::ClearMeasured => self.measured = None,
            Command::ShowIdentify => {
                if self.identify.is_none() {
                    self.identify = Some(IdentifyWindow::new(
                        &self.state.scenario,
                        self.measured.as_deref(),
                    ));
                }
            }
            Command::Screenshot(path) => {
                let tx = self.screenshot_tx.clone();
                let repaint = ctx.clone();
                self.screenshot_pending = Some(path.clone());
                ctx.send_viewport_cmd(ViewportCommand::Screenshot(ScreenshotCallback::new(
                    move |image| {
                        let _ = tx.send((path, image));
                        repaint.request_repaint();
                    },
                )));
            }
            Command::Ask(action) => {
                let suggested = match action {
                    FileAction::Open | FileAction::SaveAs => self.state.path.clone(),
                    FileAction::ExportCsv => Some(self.suggested("-traces.csv")),
                    FileAction::Screenshot => Some(self.suggested("-screenshot.png")),
                    FileAction::ExportReport => Some(self.suggested("-report")),
                    FileAction::ImportMeasured => self.state.path.clone(),
                    FileAction::ExportDrive => Some(self.suggested("-drive.md")),
                };
                self.dialogs.ask(action, suggested.as_deref());
            }
            Command::Undo => match self.history.undo(&self.state.scenario) {
                Some(s) => {
                    self.state.scenario = s;
                    self.rejection = None;
                }
                None => self.info("Nothing to undo.".to_owned()),
            },
            Command::Redo => match self.history.redo(&self.state.scenario) {
                Some(s) => {
                    self.state.scenario = s;
                    self.rejection = None;
                }
                None => self.info("Nothing to redo.".to_owned()),
            },
            Command::Pin => {
                self.pinned.clone_from(&self.runs);
                if self.pinned.is_some() {
                    self.info("Pinned the current runs as a faint reference.".to_owned());
                }
            }
            Command::AcceptTuning(scenario) => {
                self.pinned.clone_from(&self.runs);
                self.execute(
                    Command::Edit {
                        scenario,
                        group: None,
                    },
                    ctx,
                );
                self.info(
                    "Accepted the tuning; the runs before it are pinned as a faint reference \
                     (Edit > Undo reverts the tuning)."
                        .to_owned(),
                );
            }
            Command::Unpin => self.pinned = None,
            Command::DismissMessage => {
                self.message = None;
                self.rejection = None;
            }
        }
    }
}

/// A one-line description of the scenario for captions and screenshots: strategies, CLRT, Tj
/// and masses, so that a figure explains itself.
#[must_use]
pub fn caption(s: &Scenario, view: &ViewState) -> String {
    let ms = |v: f64| fmt_si(v * 1e3, 3, "ms");
    let t = &s.tuning;
    let tuning = match s.strategy {
        Strategy::Industrial => format!(
            "kp {} 1/s, kv {} A/(m/s), Ti {}",
            fmt_si(t.industrial.kp_per_s, 3, ""),
            fmt_si(t.industrial.kv_a_per_m_per_s, 3, ""),
            ms(t.industrial.integral_time_s)
        ),
        Strategy::Pfc => format!("CLRT {}", ms(t.pfc.clrt_s)),
        Strategy::CascadedPfc => {
            format!(
                "CLRT speed {} / position {}",
                ms(t.cascaded.speed.clrt_s),
                ms(t.cascaded.position.clrt_s)
            )
        }
        Strategy::CompositePfc => format!(
            "CLRT {}, kp {} 1/s",
            ms(t.composite.speed.clrt_s),
            fmt_si(t.composite.kp_per_s, 3, "")
        ),
    };
    let p = &s.plant;
    let extra = if p.extra_load_on {
        format!(" + {} extra load", fmt_si(p.extra_load_kg, 3, "kg"))
    } else {
        String::new()
    };
    format!(
        "PFC Workbench · “{}” · shown: {} · tuned: {} ({tuning}) · {} {} mm, Tj {} · m1 {}, m2 {}{extra}, k {} · Te {}",
        s.name,
        visible_labels(view),
        s.strategy.label(),
        s.trajectory.profile.label(),
        fmt_si(s.trajectory.stroke_m * 1e3, 4, ""),
        ms(s.trajectory.jerk_time_s),
        fmt_si(p.m1_kg, 3, "kg"),
        fmt_si(p.m2_kg, 3, "kg"),
        fmt_si(p.stiffness_n_per_m * 1e-3, 4, "kN/m"),
        ms(s.simulation.sample_time_s),
    )
}

impl eframe::App for WorkbenchApp {
    fn ui(&mut self, ui: &mut Ui, _frame: &mut eframe::Frame) {
        Self::ui(self, ui);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        storage.set_string(STORAGE_KEY, self.persisted().to_stored());
    }
}
