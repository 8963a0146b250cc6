//! The desktop workbench (eframe/egui): edits a scenario, calls the engine, shows its result.
//!
//! It computes no physics. The parameters panel edits a copy of the engine's
//! [`Scenario`](crate::engine::scenario::Scenario) and returns a [`Command`]; the app runs the
//! commands at the end of the frame, asks the engine to `check` an edit (a refused value keeps the
//! old scenario and shows the engine's reason), and sends a changed scenario to a background
//! worker that calls `simulate_all` and the loop analysis on every strategy (and the paper's
//! comparison when its tab is open). The plots, the scorecard and the Stability tab borrow the
//! last result; the other tabs' studies run on workers the app starts when a tab asks for one.
//!
//! | module | what it is |
//! |---|---|
//! | `app` | [`WorkbenchApp`], the `eframe::App`: its state in four groups; `logic` (what a frame polls, the work it starts), `execute` (what each command does) and `layout` (the `ui`) |
//! | [`command`] | [`Command`], what panels ask for, run in one place |
//! | [`persisted`] | [`PersistedState`], what survives a restart |
//! | `parameters` | the left panel of grouped sliders with units, a file per group of them |
//! | `plots` | motor, load and current plots with a shared time axis, decimated to the plot's pixel width |
//! | `scorecard` | the engine's metrics and the paper's tables |
//! | `simulator` | the background worker around the engine: runs and loop analyses |
//! | `measured` | the measured-trace column mapping and overlay |
//! | `measured_response` | the measured frequency response read for the flexible identification, and the window asking its unit and rate |
//! | `identify`, `identify_flexible` | the rigid- and flexible-model identification windows (the flexible fit on a worker, with its order and band) |
//! | `record_choice` | the identification windows' one choice of record: the measured trace or a simulated one |
//! | `suppression`, `envelope`, `autotune`, `stability`, [`map`] | the tabs beside the traces (`suppression` is the Vibration suppression tab) |
//! | `filters` | the Stability tab's drive filters and its notch placement |
//! | `job` | one background engine call at a time, for a tab's study |
//! | [`questions`] | what the window asks before replacing unsaved edits or writing stale expectations |
//! | [`files`] | dialogs, typed paths, presets folders, CSV and PNG |
//! | [`widgets`] | quantity sliders, colours, refusals |
//!
//! The linked modules are public because the GUI tests (`tests/gui*.rs`) use them; the others
//! are the window's own.

mod app;
mod autotune;
pub mod command;
mod envelope;
pub mod files;
mod filters;
mod identify;
mod identify_flexible;
mod job;
pub mod map;
mod measured;
mod measured_response;
mod parameters;
pub mod persisted;
mod plots;
pub mod questions;
mod record_choice;
mod scorecard;
mod simulator;
mod stability;
mod suppression;
pub mod widgets;

pub use app::WorkbenchApp;
pub use command::{Command, FileAction};
pub use persisted::PersistedState;

/// The window's title.
pub const TITLE: &str = "PFC Workbench";

/// The smallest inner size the window can be given \[points]: the plots stack below three
/// columns of `plots::MIN_PLOT_WIDTH` (300 points), and at this size every panel still lays out
/// inside it (the plots' stack and the tables scroll).
pub const MIN_INNER_SIZE: [f32; 2] = [960.0, 640.0];

/// The window as it opens: 1600×1000 points, never smaller than [`MIN_INNER_SIZE`].
#[must_use]
pub fn viewport() -> egui::ViewportBuilder {
    egui::ViewportBuilder::default()
        .with_title(TITLE)
        .with_app_id("pfc-workbench")
        .with_inner_size([1600.0, 1000.0])
        .with_min_inner_size(MIN_INNER_SIZE)
}

/// The rendering backend asked for: `PFC_WORKBENCH_RENDERER=wgpu` or `glow`; `None` lets the
/// workbench choose.
fn requested_renderer() -> Option<eframe::Renderer> {
    match std::env::var("PFC_WORKBENCH_RENDERER").as_deref() {
        Ok("wgpu") => Some(eframe::Renderer::Wgpu),
        Ok("glow") => Some(eframe::Renderer::Glow),
        _ => None,
    }
}

/// Opens the workbench window on the embedded default scenario (or the last session's).
///
/// It draws with OpenGL (glow) unless `PFC_WORKBENCH_RENDERER=wgpu`: on this CPU-only machine
/// (Mesa's software rasterisers under Xvfb) glow draws the default window in about 50 ms a frame
/// and wgpu in about 170 ms. When OpenGL cannot start and no renderer was asked for, it tries
/// wgpu (eframe keeps its event loop for a second window).
///
/// # Errors
/// When no window can be created.
pub fn run() -> eframe::Result {
    let requested = requested_renderer();
    let first = requested.unwrap_or(eframe::Renderer::Glow);
    match open_window(first) {
        Err(e) if requested.is_none() => {
            eprintln!("pfc-workbench: OpenGL could not start ({e}); trying wgpu");
            open_window(eframe::Renderer::Wgpu)
        }
        outcome => outcome,
    }
}

fn open_window(renderer: eframe::Renderer) -> eframe::Result {
    let options = eframe::NativeOptions {
        viewport: viewport(),
        renderer,
        ..eframe::NativeOptions::default()
    };
    eframe::run_native(
        TITLE,
        options,
        Box::new(|cc| Ok(Box::new(WorkbenchApp::from_creation_context(cc)))),
    )
}
