//! The workbench window ([`WorkbenchApp`], an [`eframe::App`]), shaped as egui's demo `WrapApp`.
//!
//! Its state comes in four groups: [`PersistedState`] (what survives a restart), [`Work`] (the
//! engine's runs of the scenario off the UI thread and what they last returned), [`StudyTabs`]
//! (each study tab's settings, job and result together) and [`WindowState`] (everything else the
//! window keeps between frames: undo, messages, the plots' ranges, the floating windows, the
//! measured overlay). A frame has two halves:
//!
//! - [`logic`](WorkbenchApp::logic) (in `app/logic.rs`): takes what the workers finished, runs
//!   the queued [`Command`]s, and starts the work the state asks for (a re-simulation when the
//!   scenario changed, the jerk sweep while its tab is shown). [`run`](WorkbenchApp::run) is the
//!   one place that executes commands (each by [`execute`](WorkbenchApp::execute), in
//!   `app/execute.rs`) and starts workers.
//! - [`ui`](WorkbenchApp::ui) (in `app/layout.rs`): lays out the panels and tabs, which only
//!   return commands; `run` executes them at the end of the frame.
//!
//! Data flow: the panels edit a copy of the [`Scenario`]; an accepted edit (the engine's `check`
//! passes) replaces it and is recorded for undo; a changed scenario is sent to the background
//! [`Simulator`]; the plots, the scorecard and the Stability tab borrow the last [`RunSet`] it
//! returned. Nothing here computes physics.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::mpsc::{self, Receiver, Sender};
use std::time::Duration;

use egui::{Id, Ui};

use super::autotune::{AutoTuneTab, TuneOutcome};
use super::command::Command;
use super::envelope::{EnvelopeOutcome, EnvelopeTab};
use super::files::Dialogs;
use super::identify::IdentifyWindow;
use super::identify_flexible::FlexibleWindow;
use super::job::{Background, Worker};
use super::map::{MapOutcome, MapTab};
use super::measured::{MappingWindow, Measured};
use super::measured_response::{MeasuredFrf, ResponseWindow};
use super::persisted::{PersistedState, STORAGE_KEY, ViewState};
use super::plots::PlotsState;
use super::questions::Question;
use super::simulator::{ComparisonSet, RunSet, Simulator};
use super::suppression::{SuppressionOutcome, SuppressionTab};
use super::widgets::Rejection;
use crate::engine::control::strategy::Strategy;
use crate::engine::scenario::Scenario;
use crate::engine::scenario::presets;

mod execute;
mod layout;
mod logic;

/// Most undo steps kept.
const MAX_UNDO: usize = 200;

/// How a message is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    /// A confirmation.
    Info,
    /// Done, but with a consequence to know (a file that `check` will fail on).
    Warning,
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

/// One undo (or redo) step: the scenario to go back to and what the step did, in words
/// ("the change of plant.m1_kg", "loading the built-in preset pfc").
#[derive(Debug)]
struct Step {
    scenario: Scenario,
    what: String,
}

/// Undo and redo of scenario edits; one slider drag is one step.
#[derive(Debug, Default)]
struct History {
    undo: Vec<Step>,
    redo: Vec<Step>,
    group: Option<Id>,
}

impl History {
    /// Records the step from `before` to `after`; a step that changes nothing is not recorded
    /// (an undo must always undo something).
    fn record(&mut self, before: Scenario, after: &Scenario, what: String, group: Option<Id>) {
        if before == *after {
            return;
        }
        if group.is_none() || group != self.group {
            self.undo.push(Step {
                scenario: before,
                what,
            });
            if self.undo.len() > MAX_UNDO {
                self.undo.remove(0);
            }
        }
        self.redo.clear();
        self.group = group;
    }

    /// The scenario before the last step, and what that step did.
    fn undo(&mut self, current: &Scenario) -> Option<(Scenario, String)> {
        let step = self.undo.pop()?;
        self.redo.push(Step {
            scenario: current.clone(),
            what: step.what.clone(),
        });
        self.group = None;
        Some((step.scenario, step.what))
    }

    /// The scenario after the last undone step, and what that step did.
    fn redo(&mut self, current: &Scenario) -> Option<(Scenario, String)> {
        let step = self.redo.pop()?;
        self.undo.push(Step {
            scenario: current.clone(),
            what: step.what.clone(),
        });
        self.group = None;
        Some((step.scenario, step.what))
    }

    /// What the next undo and redo would undo and redo.
    fn next(&self) -> (Option<&str>, Option<&str>) {
        (
            self.undo.last().map(|s| s.what.as_str()),
            self.redo.last().map(|s| s.what.as_str()),
        )
    }
}

/// Frame-time statistics for the debug overlay.
#[derive(Debug, Default)]
struct FrameTimes {
    /// Smoothed time spent building the UI \[s].
    cpu_s: f64,
    /// Smoothed interval between frames \[s].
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

/// A screenshot the viewport delivered, with the file it was asked for.
type Screenshot = (PathBuf, Arc<egui::ColorImage>);

/// Screenshots asked of the viewport, which delivers them in a later frame.
#[derive(Debug)]
struct Screenshots {
    tx: Sender<Screenshot>,
    rx: Receiver<Screenshot>,
    /// The file of the screenshot asked for and not yet delivered.
    pending: Option<PathBuf>,
}

impl Default for Screenshots {
    fn default() -> Self {
        let (tx, rx) = mpsc::channel();
        Self {
            tx,
            rx,
            pending: None,
        }
    }
}

/// One tab's study, together: its settings (edited in place by the tab's layout), its worker
/// with the last result, and what the last job was started for.
#[derive(Debug)]
pub struct TabStudy<S, T> {
    /// The tab's settings.
    pub settings: S,
    /// Its background computation, the last result and the last error.
    pub worker: Worker<T>,
    /// The scenario and strategy the last job was started for.
    started_for: Option<(Scenario, Strategy)>,
}

impl<S: Default, T> Default for TabStudy<S, T> {
    fn default() -> Self {
        Self {
            settings: S::default(),
            worker: Worker::default(),
            started_for: None,
        }
    }
}

impl<S, T> TabStudy<S, T> {
    /// Whether the last job was started for `scenario` and `strategy`.
    fn started_for(&self, scenario: &Scenario, strategy: Strategy) -> bool {
        self.started_for
            .as_ref()
            .is_some_and(|(s, st)| s == scenario && *st == strategy)
    }
}

/// The study tabs beside the traces, each with its settings, its job and its result.
#[derive(Debug, Default)]
pub struct StudyTabs {
    /// Vibration suppression: the jerk-time sweep, restarted whenever the scenario changes while
    /// the tab is shown.
    pub suppression: TabStudy<SuppressionTab, SuppressionOutcome>,
    /// The robustness envelope, run when asked.
    pub envelope: TabStudy<EnvelopeTab, EnvelopeOutcome>,
    /// The auto-tuner's search, run when asked.
    pub autotune: TabStudy<AutoTuneTab, TuneOutcome>,
    /// The move map, run when asked.
    pub map: TabStudy<MapTab, MapOutcome>,
    /// The Stability tab's drive-filters panel.
    pub filters: super::filters::FiltersPanel,
}

impl StudyTabs {
    /// Every tab's worker, to poll or wait for whatever its result.
    fn workers(&mut self) -> Vec<&mut dyn Background> {
        vec![
            &mut self.suppression.worker,
            &mut self.envelope.worker,
            &mut self.autotune.worker,
            &mut self.map.worker,
            &mut self.filters.placing,
        ]
    }
}

/// The floating windows, each while it is open.
#[derive(Debug, Default)]
struct FloatingWindows {
    /// The column mapping of a measured CSV being imported.
    mapping: Option<MappingWindow>,
    /// The unit and sample rate of a measured frequency response the engine refused.
    response: Option<ResponseWindow>,
    /// The rigid-model identification.
    identify: Option<IdentifyWindow>,
    /// The flexible-model identification.
    identify_flexible: Option<FlexibleWindow>,
}

/// The measured trace overlaid on the plots.
#[derive(Debug, Default)]
struct MeasuredOverlay {
    /// The trace, if one is loaded.
    trace: Option<Arc<Measured>>,
    /// The measured frequency response, if one is loaded.
    response: Option<Arc<MeasuredFrf>>,
    /// Traces loaded so far (the next one's id).
    loaded: u64,
}

/// The engine's computations off the UI thread, and what they last returned; never persisted.
#[derive(Debug)]
pub(super) struct Work {
    /// Every strategy's run (and the paper's tables when asked) of each new scenario.
    simulator: Simulator,
    /// The last runs that arrived.
    runs: Option<Arc<RunSet>>,
    /// The last tables that arrived.
    comparison: Option<ComparisonSet>,
    /// The scenario last sent for runs.
    runs_for: Option<Scenario>,
    /// The scenario last sent for the paper's tables.
    comparison_for: Option<Scenario>,
}

/// Everything else the window keeps between frames; never persisted.
#[derive(Debug)]
pub(super) struct WindowState {
    /// The scenario as in its file or preset; `None` when there is none to compare with.
    saved: Option<Scenario>,
    /// Undo and redo.
    history: History,
    /// Runs kept as a faint reference.
    pinned: Option<Arc<RunSet>>,
    /// The value the engine refused last.
    rejection: Option<Rejection>,
    /// The message shown.
    message: Option<Message>,
    /// The time plots' visible range and decimated series.
    plots: PlotsState,
    /// File dialogs and the typed-path window.
    dialogs: Dialogs,
    /// Screenshots asked for.
    screenshots: Screenshots,
    /// Commands for the start of the next frame (dialog answers, tests).
    queue: Vec<Command>,
    /// The floating windows.
    floating: FloatingWindows,
    /// The measured trace overlaid.
    measured: MeasuredOverlay,
    /// For the debug overlay.
    frame_times: FrameTimes,
    /// The built-in presets' keys and names, for the menu.
    builtin: Vec<(&'static str, String)>,
    /// The folders the Presets menu lists the `.ron` files of.
    preset_folders: Vec<PathBuf>,
    /// The question waiting for an answer, if any.
    question: Option<Question>,
    /// The central area under the tab strip, where the floating windows open (last frame's).
    below_tabs: Option<egui::Rect>,
}

/// The workbench.
#[derive(Debug)]
pub struct WorkbenchApp {
    /// What survives a restart.
    state: PersistedState,
    /// The engine's runs of the scenario and their results.
    work: Work,
    /// The study tabs: each one's settings, job and result.
    tabs: StudyTabs,
    /// Everything else.
    window: WindowState,
}

impl WorkbenchApp {
    /// A workbench on `state`, with `message` shown (e.g. why the last session was not restored).
    #[must_use]
    pub fn new(state: PersistedState, message: Option<String>) -> Self {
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
            work: Work {
                simulator: Simulator::start(),
                runs: None,
                comparison: None,
                runs_for: None,
                comparison_for: None,
            },
            tabs: StudyTabs::default(),
            window: WindowState {
                saved,
                history: History::default(),
                pinned: None,
                rejection: None,
                message: message.map(|text| Message {
                    level: Level::Error,
                    text,
                }),
                plots: PlotsState::default(),
                dialogs: Dialogs::default(),
                screenshots: Screenshots::default(),
                queue: Vec::new(),
                floating: FloatingWindows::default(),
                measured: MeasuredOverlay::default(),
                frame_times: FrameTimes::default(),
                builtin,
                preset_folders: super::files::preset_folders(),
                question: None,
                below_tabs: None,
            },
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

    /// One whole frame as eframe runs it (tests call this): [`Self::logic`], [`Self::ui`], then
    /// [`Self::run`] of what the layout returned.
    pub fn frame(&mut self, ui: &mut Ui) {
        let ctx = ui.ctx().clone();
        self.logic(&ctx);
        let commands = self.ui(ui);
        self.run(commands, &ctx);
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
        self.work.runs.as_deref()
    }

    /// The runs pinned as a faint reference, if any.
    #[must_use]
    pub fn pinned(&self) -> Option<&RunSet> {
        self.window.pinned.as_deref()
    }

    /// The message shown, if any.
    #[must_use]
    pub fn message(&self) -> Option<&Message> {
        self.window.message.as_ref()
    }

    /// The value the engine refused last, if any.
    #[must_use]
    pub fn rejection(&self) -> Option<&Rejection> {
        self.window.rejection.as_ref()
    }

    /// Whether the scenario differs from its file or preset.
    #[must_use]
    pub fn is_unsaved(&self) -> bool {
        self.window.saved.as_ref() != Some(&self.state.scenario)
    }

    /// Queues a command for the start of the next frame (tests use it with temporary paths).
    pub fn queue(&mut self, command: Command) {
        self.window.queue.push(command);
    }

    /// Waits until the simulations asked for so far have arrived and takes them, and the flexible
    /// identification window's experiment and fit when one runs (for tests and headless use;
    /// the window never waits).
    pub fn wait_for_simulation(&mut self) {
        let arrivals = self.work.simulator.wait(Duration::from_secs(60));
        self.work.take(arrivals);
        if let Some(w) = self.window.floating.identify_flexible.as_mut() {
            w.wait(Duration::from_secs(60));
        }
    }

    /// Waits until the simulations and every study asked for so far have finished, and takes
    /// them (tests).
    pub fn wait_for_background(&mut self) {
        self.wait_for_simulation();
        for worker in self.tabs.workers() {
            worker.wait(Duration::from_secs(120));
        }
    }

    /// The study tabs: each one's settings, job and result.
    #[must_use]
    pub fn tabs(&self) -> &StudyTabs {
        &self.tabs
    }

    /// The study tabs, to change their settings (tests).
    pub fn tabs_mut(&mut self) -> &mut StudyTabs {
        &mut self.tabs
    }

    /// The identification window, when it is open.
    #[must_use]
    pub fn identify_window(&self) -> Option<&IdentifyWindow> {
        self.window.floating.identify.as_ref()
    }

    /// The identification window, to change its options (tests).
    pub fn identify_window_mut(&mut self) -> Option<&mut IdentifyWindow> {
        self.window.floating.identify.as_mut()
    }

    /// The measured frequency response loaded, if any.
    #[must_use]
    pub fn measured_response(&self) -> Option<&MeasuredFrf> {
        self.window.measured.response.as_deref()
    }

    /// The flexible-model identification window, when it is open.
    #[must_use]
    pub fn flexible_window(&self) -> Option<&FlexibleWindow> {
        self.window.floating.identify_flexible.as_ref()
    }

    /// The flexible-model identification window, to change its options (tests).
    pub fn flexible_window_mut(&mut self) -> Option<&mut FlexibleWindow> {
        self.window.floating.identify_flexible.as_mut()
    }

    /// The time plots' state: each plot's ranges as last drawn (tests).
    #[must_use]
    pub fn plots(&self) -> &PlotsState {
        &self.window.plots
    }

    /// The question waiting for an answer, if any.
    #[must_use]
    pub fn question(&self) -> Option<&Question> {
        self.window.question.as_ref()
    }

    /// The folders the Presets menu lists, in the order it looks in them.
    #[must_use]
    pub fn preset_folders(&self) -> &[PathBuf] {
        &self.window.preset_folders
    }

    /// Replaces the folders the Presets menu lists (tests).
    pub fn set_preset_folders(&mut self, folders: Vec<PathBuf>) {
        self.window.preset_folders = folders;
    }

    /// Replaces the file-dialog machinery (tests: a desktop without dialogs).
    pub fn set_dialogs(&mut self, dialogs: Dialogs) {
        self.window.dialogs = dialogs;
    }

    /// The measured trace overlaid, if any.
    #[must_use]
    pub fn measured(&self) -> Option<&Measured> {
        self.window.measured.trace.as_deref()
    }
}

impl eframe::App for WorkbenchApp {
    fn logic(&mut self, ctx: &egui::Context, _frame: &mut eframe::Frame) {
        Self::logic(self, ctx);
    }

    fn ui(&mut self, ui: &mut Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        let commands = Self::ui(self, ui);
        self.run(commands, &ctx);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        storage.set_string(STORAGE_KEY, self.persisted().to_stored());
    }
}
