//! The desktop workbench (eframe/egui): edits a scenario, calls the engine, shows its result.
//!
//! A first window only; the workbench itself is issue 3.

/// Opens the workbench window.
///
/// # Errors
/// When no window can be created.
pub fn run() -> eframe::Result {
    eframe::run_native(
        "PFC Workbench",
        eframe::NativeOptions::default(),
        Box::new(|_cc| Ok(Box::new(Placeholder))),
    )
}

struct Placeholder;

impl eframe::App for Placeholder {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        ui.label("PFC Workbench: the workbench window is in progress; see `pfc-workbench --help`.");
    }
}
