//! The workbench's layout: menu, toolbar, status bar, parameters, scorecard, the tab strip and
//! its tabs, the floating windows.
//!
//! [`WorkbenchApp::ui`] draws one frame from the state and returns the [`Command`]s the panels
//! asked for; it edits only window settings in place (the view, the tabs' settings, typed
//! text), and starts nothing: [`WorkbenchApp::run`] executes the commands afterwards.

use std::path::Path;
use std::time::Instant;

use egui::{Color32, Id, Key, KeyboardShortcut, Modifiers, RichText, Ui};

use super::super::command::{Command, FileAction};
use super::super::files;
use super::super::parameters::{ParamsContext, parameters_ui};
use super::super::persisted::MainTab;
use super::super::scorecard::{runs_text, scorecard_ui};
use super::super::stability::stability_ui;
use super::super::widgets::{BAD, WARNING, strategy_color};
use super::{Level, Message, WorkbenchApp};
use crate::engine::control::law::Precision;
use crate::engine::control::strategy::Strategy;
use crate::engine::scenario::caption::caption;

impl WorkbenchApp {
    /// The layout half of a frame: draws every panel and returns what they asked for.
    pub fn ui(&mut self, ui: &mut Ui) -> Vec<Command> {
        let start = Instant::now();
        let mut commands = self.shortcuts(ui);
        // A gesture (one drag, one typed value) ends when the pointer is up and no text is typed.
        if !ui.input(|i| i.pointer.any_down()) && !ui.ctx().egui_wants_keyboard_input() {
            self.window.history.group = None;
        }
        commands.extend(self.menu_bar(ui));
        commands.extend(self.toolbar(ui));
        self.status_bar(ui);
        commands.extend(self.side_panels_ui(ui));
        egui::CentralPanel::default().show(ui, |ui| {
            commands.extend(self.message_ui(ui));
            commands.extend(self.central_ui(ui));
        });
        commands.extend(self.windows_ui(ui));
        if self.state.view.debug_overlay {
            self.debug_overlay(ui);
        }
        let interval = f64::from(ui.input(|i| i.unstable_dt));
        self.window
            .frame_times
            .add(start.elapsed().as_secs_f64(), interval);
        commands
    }

    /// The parameters on the left and the scorecard at the bottom.
    fn side_panels_ui(&mut self, ui: &mut Ui) -> Option<Command> {
        let Self {
            state,
            work,
            tabs: _,
            window,
        } = self;
        let mut command = None;
        // A small window leaves the plots most of its width and height.
        let screen = ui.ctx().content_rect().size();
        egui::Panel::left("parameters")
            .resizable(true)
            .default_size((0.3 * screen.x).clamp(280.0, 380.0))
            .min_size(280.0)
            .max_size((0.35 * screen.x).max(280.0))
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .auto_shrink([false, false])
                    .show(ui, |ui| {
                        let ctx = ParamsContext {
                            runs: work.runs.as_deref(),
                            rejection: window.rejection.as_ref(),
                        };
                        command = parameters_ui(ui, &state.scenario, &ctx);
                    });
            });
        egui::Panel::bottom("scorecard")
            .resizable(true)
            .default_size((0.25 * screen.y).clamp(120.0, 210.0))
            .min_size(120.0)
            .max_size((0.4 * screen.y).max(120.0))
            .show(ui, |ui| {
                scorecard_ui(
                    ui,
                    work.runs.as_deref(),
                    work.comparison.as_ref(),
                    work.simulator.comparison_pending(),
                    &mut state.view,
                );
            });
        command
    }

    /// The dialogs, the identification window and the column-mapping window.
    fn windows_ui(&mut self, ui: &Ui) -> Vec<Command> {
        let Self {
            state,
            work: _,
            tabs: _,
            window,
        } = self;
        // Escape closes the identification window in front (the flexible one over the rigid
        // one) when nothing else takes it: no file dialog, question or column mapping open, and
        // no field being edited (where Escape cancels the edit).
        let escape = ui.input(|i| i.key_pressed(egui::Key::Escape))
            && ui.ctx().memory(|m| m.focused().is_none())
            && !window.dialogs.is_open()
            && window.question.is_none()
            && window.floating.mapping.is_none()
            && window.floating.response.is_none();
        let mut commands: Vec<Command> = window.dialogs.ui(ui).into_iter().collect();
        if escape {
            if window.floating.identify_flexible.is_some() {
                window.floating.identify_flexible = None;
            } else {
                window.floating.identify = None;
            }
        }
        let area = window.below_tabs.unwrap_or_else(|| ui.ctx().content_rect());
        let (scenario, measured) = (&state.scenario, window.measured.trace.as_deref());
        let response = window.measured.response.as_deref();
        commands.extend(closable_ui(&mut window.floating.identify, |w, open| {
            w.ui(ui, area, open, scenario, measured)
        }));
        commands.extend(closable_ui(
            &mut window.floating.identify_flexible,
            |w, open| w.ui(ui, area, open, scenario, (measured, response)),
        ));
        if let Some(question) = window.question.as_ref() {
            commands.extend(question.ui(ui));
        }
        if let Some(mapping) = window.floating.mapping.as_mut() {
            let mut close = false;
            commands.extend(mapping.ui(ui, &mut close));
            if close {
                window.floating.mapping = None;
            }
        }
        if let Some(asking) = window.floating.response.as_mut() {
            let mut close = false;
            commands.extend(asking.ui(ui, &mut close));
            if close {
                window.floating.response = None;
            }
        }
        commands
    }

    /// The tab strip and the tab it selects.
    fn central_ui(&mut self, ui: &mut Ui) -> Option<Command> {
        let Self {
            state,
            work,
            tabs,
            window,
        } = self;
        ui.horizontal(|ui| {
            for tab in MainTab::ALL {
                ui.selectable_value(&mut state.view.tab, tab, tab.label());
            }
        });
        ui.separator();
        let below = ui
            .max_rect()
            .intersect(egui::Rect::everything_below(ui.cursor().top()));
        window.below_tabs = Some(below);
        let scenario = &state.scenario;
        match state.view.tab {
            MainTab::Traces => {
                window.plots.ui(
                    ui,
                    work.runs.as_deref(),
                    window.pinned.as_deref(),
                    window.measured.trace.as_deref(),
                    &mut state.view,
                );
                None
            }
            MainTab::VibrationSuppression => {
                let t = &mut tabs.suppression;
                t.settings.ui(ui, scenario, &t.worker)
            }
            MainTab::Envelope => {
                let t = &mut tabs.envelope;
                t.settings.ui(ui, scenario, &t.worker)
            }
            // Its settings, scores and the fastest-move table outgrow the plots' height.
            MainTab::AutoTune => {
                egui::ScrollArea::vertical()
                    .auto_shrink([false, false])
                    .show(ui, |ui| {
                        let t = &mut tabs.autotune;
                        t.settings.ui(ui, scenario, &t.worker)
                    })
                    .inner
            }
            MainTab::Maps => {
                let t = &mut tabs.map;
                t.settings.ui(ui, scenario, &t.worker)
            }
            MainTab::Stability => stability_ui(
                ui,
                work.runs.as_deref(),
                &mut state.view,
                work.simulator.runs_pending(),
                (scenario, &mut tabs.filters),
            ),
        }
    }

    /// The keyboard shortcuts pressed this frame.
    fn shortcuts(&mut self, ui: &Ui) -> Vec<Command> {
        let typing = ui.ctx().egui_wants_keyboard_input();
        let shortcut = |m: Modifiers, k: Key| KeyboardShortcut::new(m, k);
        let cmd_shift = Modifiers::COMMAND | Modifiers::SHIFT;
        let mut commands = Vec::new();
        ui.input_mut(|i| {
            if i.consume_shortcut(&shortcut(Modifiers::COMMAND, Key::O)) {
                commands.push(Command::Ask(FileAction::Open));
            }
            if i.consume_shortcut(&shortcut(cmd_shift, Key::S)) {
                commands.push(Command::Ask(FileAction::SaveAs));
            } else if i.consume_shortcut(&shortcut(Modifiers::COMMAND, Key::S)) {
                commands.push(Command::Save);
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
                commands.push(Command::Redo);
            } else if i.consume_shortcut(&shortcut(Modifiers::COMMAND, Key::Z)) {
                commands.push(Command::Undo);
            }
        });
        commands
    }

    fn menu_bar(&mut self, ui: &mut Ui) -> Option<Command> {
        let mut command = None;
        egui::Panel::top("menu").show(ui, |ui| {
            egui::MenuBar::new().ui(ui, |ui| {
                ui.menu_button("File", |ui| command = self.file_menu_ui(ui));
                ui.menu_button("Edit", |ui| command = self.edit_menu_ui(ui));
                ui.menu_button("Presets", |ui| command = self.presets_menu_ui(ui));
                ui.menu_button("View", |ui| {
                    ui.checkbox(
                        &mut self.state.view.debug_overlay,
                        "Frame-time overlay (F12)",
                    );
                    ui.separator();
                    theme_ui(ui);
                });
                ui.separator();
                self.file_name_ui(ui);
            });
        });
        command
    }

    fn file_menu_ui(&self, ui: &mut Ui) -> Option<Command> {
        let mut command = None;
        let mut item = |ui: &mut Ui, text: &str, shortcut: &str, c: Command| {
            if ui
                .add(egui::Button::new(text).shortcut_text(shortcut))
                .clicked()
            {
                command = Some(c);
                ui.close();
            }
        };
        let ask = Command::Ask;
        item(ui, "Open…", "Ctrl+O", ask(FileAction::Open));
        item(ui, "Save", "Ctrl+S", Command::Save);
        item(ui, "Save as…", "Ctrl+Shift+S", ask(FileAction::SaveAs));
        ui.separator();
        let csv = ask(FileAction::ExportCsv);
        item(ui, "Export visible traces as CSV…", "", csv);
        let png = ask(FileAction::Screenshot);
        item(ui, "Save screenshot as PNG…", "", png);
        ui.separator();
        let measured = ask(FileAction::ImportMeasured);
        item(ui, "Import measured trace…", "", measured);
        if self.window.measured.trace.is_some() {
            item(ui, "Remove measured trace", "", Command::ClearMeasured);
        }
        let response = ask(FileAction::ImportResponse);
        item(ui, "Import measured frequency response…", "", response);
        if self.window.measured.response.is_some() {
            let clear = Command::ClearResponse;
            item(ui, "Remove measured frequency response", "", clear);
        }
        item(ui, "Identify rigid model…", "", Command::ShowIdentify);
        item(
            ui,
            "Identify flexible model…",
            "",
            Command::ShowIdentifyFlexible,
        );
        ui.separator();
        item(ui, "Export report…", "", ask(FileAction::ExportReport));
        let drive = ask(FileAction::ExportDrive);
        item(ui, "Export drive parameters…", "", drive);
        let code = ask(FileAction::ExportController(Precision::Double));
        item(ui, "Export controller code…", "", code);
        let code = ask(FileAction::ExportController(Precision::Single));
        item(ui, "Export controller code, single precision…", "", code);
        command
    }

    fn edit_menu_ui(&self, ui: &mut Ui) -> Option<Command> {
        let (undo, redo) = self.window.history.next();
        let mut command = None;
        for (next, text, shortcut, c) in [
            (undo, "Undo", "Ctrl+Z", Command::Undo),
            (redo, "Redo", "Ctrl+Shift+Z", Command::Redo),
        ] {
            let button = egui::Button::new(text).shortcut_text(shortcut);
            let response = ui.add_enabled(next.is_some(), button);
            let response = match next {
                Some(what) => response.on_hover_text(format!("{text} {what}")),
                None => response,
            };
            if response.clicked() {
                command = Some(c);
                ui.close();
            }
        }
        command
    }

    fn presets_menu_ui(&self, ui: &mut Ui) -> Option<Command> {
        let mut command = None;
        ui.label(RichText::new("Built in").weak());
        for (key, name) in &self.window.builtin {
            if ui.button(format!("{key} — {name}")).clicked() {
                command = Some(Command::LoadBuiltin((*key).to_owned()));
                ui.close();
            }
        }
        // Each folder looked in, and what it holds.
        for folder in &self.window.preset_folders {
            ui.separator();
            ui.label(RichText::new(folder.display().to_string()).weak());
            match files::preset_files(folder) {
                None => {
                    ui.weak("(no such folder)");
                }
                Some(files) if files.is_empty() => {
                    ui.weak("(no .ron files)");
                }
                Some(files) => {
                    for path in files {
                        let name = path.file_name().map_or_else(
                            || path.display().to_string(),
                            |n| n.to_string_lossy().into_owned(),
                        );
                        if ui
                            .button(name)
                            .on_hover_text(path.display().to_string())
                            .clicked()
                        {
                            command = Some(Command::Open(path));
                            ui.close();
                        }
                    }
                }
            }
        }
        command
    }

    /// The scenario's file (or name) and the unsaved-changes marker.
    fn file_name_ui(&self, ui: &mut Ui) {
        let file = self
            .state
            .path
            .as_deref()
            .and_then(Path::file_name)
            .map_or_else(
                || format!("“{}”", self.state.scenario.name),
                |n| n.to_string_lossy().into_owned(),
            );
        let name = ui.label(RichText::new(file).strong());
        if let Some(path) = &self.state.path {
            name.on_hover_text(path.display().to_string());
        }
        if self.is_unsaved() {
            ui.label(RichText::new("• unsaved changes").color(Color32::from_rgb(200, 120, 0)))
                .on_hover_text("the scenario differs from its file or preset; Ctrl+S saves it");
        }
    }

    fn toolbar(&mut self, ui: &mut Ui) -> Option<Command> {
        let Self {
            state,
            work,
            tabs: _,
            window,
        } = self;
        let mut command = None;
        egui::Panel::top("toolbar").show(ui, |ui| {
            ui.horizontal(|ui| {
                ui.label("Strategies:");
                for &s in Strategy::ALL {
                    let mut on = state.view.is_visible(s);
                    let text = RichText::new(s.label()).color(strategy_color(s)).strong();
                    if ui
                        .toggle_value(&mut on, text)
                        .on_hover_text("show or hide this strategy")
                        .changed()
                    {
                        state.view.set_visible(s, on);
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
                if window.pinned.is_some() && ui.button("Unpin").clicked() {
                    command = Some(Command::Unpin);
                }
                if work.simulator.runs_pending() {
                    ui.spinner();
                    ui.weak("simulating…");
                }
                if let Some(m) = window.message.as_ref().filter(|m| m.level == Level::Info) {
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

    /// The engine's caption of the scenario, bold while a screenshot is being taken.
    fn status_bar(&self, ui: &mut Ui) {
        egui::Panel::bottom("status").show(ui, |ui| {
            ui.horizontal_wrapped(|ui| {
                let text = caption(&self.state.scenario, &self.state.view.visible).one_line();
                if self.window.screenshots.pending.is_some() {
                    ui.label(RichText::new(text).strong());
                } else {
                    ui.label(RichText::new(text).small());
                }
            });
        });
    }

    fn message_ui(&self, ui: &mut Ui) -> Option<Command> {
        let rejection = self.window.rejection.as_ref().map(|r| Message {
            level: Level::Error,
            text: format!("Refused: {}", r.text()),
        });
        // Confirmations go to the toolbar; the banner is for what went wrong.
        let message = self
            .window
            .message
            .clone()
            .filter(|m| m.level != Level::Info)
            .or(rejection)?;
        let color = match message.level {
            Level::Warning => WARNING,
            Level::Info | Level::Error => BAD,
        };
        let mut command = None;
        egui::Frame::group(ui.style()).show(ui, |ui| {
            ui.horizontal_wrapped(|ui| {
                ui.label(RichText::new(&message.text).color(color));
                if self.window.message.is_some() && ui.small_button("dismiss").clicked() {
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
        let work = &self.work;
        let (runs_ms, runs) = work.runs.as_ref().map_or((0.0, 0), |r| {
            (r.elapsed.as_secs_f64() * 1e3, r.results.len())
        });
        let analyses_ms = work
            .runs
            .as_ref()
            .map_or(0.0, |r| r.stability.elapsed.as_secs_f64() * 1e3);
        let times = &self.window.frame_times;
        let text = format!(
            "UI {:.2} ms/frame · frame interval {:.1} ms · engine {runs_ms:.1} ms for {}, \
             {analyses_ms:.1} ms for their loop analyses{}",
            times.cpu_s * 1e3,
            times.interval_s * 1e3,
            runs_text(runs),
            if work.simulator.runs_pending() {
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
}

/// The theme switch, in words (egui's own shows icons that the shipped fonts lack).
fn theme_ui(ui: &mut Ui) {
    let mut preference = ui.ctx().options(|o| o.theme_preference);
    let before = preference;
    for (choice, text) in [
        (egui::ThemePreference::Light, "Light theme"),
        (egui::ThemePreference::Dark, "Dark theme"),
        (egui::ThemePreference::System, "Theme of the system"),
    ] {
        ui.radio_value(&mut preference, choice, text);
    }
    if preference != before {
        ui.ctx().set_theme(preference);
    }
}

/// Draws the window held in `slot` with `window_ui` (given the window and its `open` flag) and
/// drops it when closed; what it returned.
fn closable_ui<W>(
    slot: &mut Option<W>,
    window_ui: impl FnOnce(&mut W, &mut bool) -> Option<Command>,
) -> Option<Command> {
    let w = slot.as_mut()?;
    let mut open = true;
    let command = window_ui(w, &mut open);
    if !open {
        *slot = None;
    }
    command
}
