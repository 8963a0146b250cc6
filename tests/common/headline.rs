//! The scorecard's headline, for the GUI test files that read it (included by path beside
//! [`crate::common`]).

use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable as _};
use pfc_workbench::gui::WorkbenchApp;

/// The text of the scorecard's headline for the tuned strategy.
pub(crate) fn shown_cycle_time(harness: &Harness<'static, WorkbenchApp>) -> String {
    let node = harness.get_by_label_contains("cycle time:");
    node.accesskit_node().value().unwrap_or_default()
}
