//! The study tabs under test, for the GUI test files that open them (included by path beside
//! [`crate::common`]).

use egui_kittest::Harness;
use pfc_workbench::gui::WorkbenchApp;
use pfc_workbench::gui::persisted::MainTab;

/// As [`crate::common::settle`], waiting for the tabs' background computations too.
pub(crate) fn settle_all(harness: &mut Harness<'static, WorkbenchApp>) {
    harness.run_ok();
    harness.state_mut().wait_for_background();
    harness.run_ok();
    harness.state_mut().wait_for_background();
    harness.run();
}

/// Shows `tab` and waits for what it computes.
pub(crate) fn open_tab(harness: &mut Harness<'static, WorkbenchApp>, tab: MainTab) {
    harness.state_mut().view_mut().tab = tab;
    settle_all(harness);
}
