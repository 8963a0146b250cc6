//! The window under test, shared by the GUI test files: a headless harness at the window size
//! the manual measures (`docs/speed.md`) or at another, and the wait for the engine's background
//! runs.
//!
//! The folder also holds what test files include by path (`#[path = "common/…"]`), each only
//! where it is used: `tabs.rs` (the study tabs, for the GUI tests that open them), `headline.rs`
//! (the scorecard's headline), `cli.rs` (the command line run as a user would) with `refused.rs`
//! (its bad input), `allowed.rs` (allowed scenarios drawn from the schema), `strict_cc.rs` (the C
//! compiler at its strictest), `c_proof.rs` (a generated C module proved against the engine),
//! `stiff_axis.rs` (the stiff axis the notch-placement tests identify), `flexible_records.rs`
//! (simulated records of flexible axes with real records' defects, for the flexible fit's tests,
//! on the chain simulator of `flexible_chain.rs`, which it includes), `flexible_window.rs` (the
//! flexible identification window opened, refitted and read) and `sources.rs` (the crate's source
//! files, for the tests that read the code).

use egui_kittest::Harness;
use pfc_workbench::gui::{PersistedState, WorkbenchApp};

/// The window on `state`, its first runs shown.
pub(crate) fn harness_with(state: PersistedState) -> Harness<'static, WorkbenchApp> {
    harness_at([1600.0, 1000.0], state)
}

/// The window at `size` on `state`, its first runs shown.
pub(crate) fn harness_at(size: [f32; 2], state: PersistedState) -> Harness<'static, WorkbenchApp> {
    let app = WorkbenchApp::new(state, None);
    let mut harness = Harness::builder()
        .with_size(size)
        .with_max_steps(12)
        .build_ui_state(|ui, app: &mut WorkbenchApp| app.frame(ui), app);
    settle(&mut harness);
    harness
}

/// The window on the default state (the embedded default scenario).
pub(crate) fn harness() -> Harness<'static, WorkbenchApp> {
    harness_with(PersistedState::default())
}

/// Runs frames, waits for the background simulation, and runs again to show its result.
pub(crate) fn settle(harness: &mut Harness<'static, WorkbenchApp>) {
    harness.run_ok();
    harness.state_mut().wait_for_simulation();
    harness.run();
}
