//! The flexible window's layout, its roof: the intro, the options, the progress line or the
//! cancelled fit, the model shown (greyed while a new fit runs), Apply and the notches, the notes,
//! the stages and the plots, each drawn by its file. It holds no state of its own.

use egui::{RichText, Ui};

use super::super::command::Command;
use super::super::job::fmt_elapsed;
use super::super::widgets::{BAD, WARNING, side_window};
use super::fitting::{FlexibleSource, Records, progress_ui};
use super::window::FlexibleWindow;
use super::{plots, results};
use crate::engine::scenario::Scenario;

impl FlexibleWindow {
    /// Draws the window inside `area` (the central area under the tab strip), at its right;
    /// returns the edit of "Apply to plant". `open` is cleared when it is closed.
    pub fn ui(
        &mut self,
        ui: &Ui,
        area: egui::Rect,
        open: &mut bool,
        scenario: &Scenario,
        records: Records<'_>,
    ) -> Option<Command> {
        let mut command = None;
        side_window("Identify flexible model", area, 620.0, open).show(ui.ctx(), |ui| {
            command = self.contents_ui(ui, scenario, records);
        });
        command
    }

    fn contents_ui(
        &mut self,
        ui: &mut Ui,
        scenario: &Scenario,
        records: Records<'_>,
    ) -> Option<Command> {
        let shown = self.last().and_then(|f| f.as_ref().ok());
        ui.label(results::intro_text(shown));
        self.options_ui(ui, records);
        ui.separator();
        if let Some(reason) = self.refusal() {
            ui.label(RichText::new(format!("No fit: {reason}")).color(BAD));
            return None;
        }
        if let Some(e) = &self.worker.error {
            ui.label(RichText::new(format!("No fit: {e}")).color(BAD));
        }
        let running = self.is_fitting();
        if running {
            progress_ui(ui, &self.worker, self.source);
        } else if self.was_cancelled() {
            ui.horizontal_wrapped(|ui| {
                ui.label(RichText::new("The fit was cancelled: no model.").color(WARNING));
                if ui
                    .button("Fit again")
                    .on_hover_text("fit the record again with these options")
                    .clicked()
                {
                    self.started = None;
                }
            });
            return None;
        }
        let fitted = self.worker.result.as_ref()?;
        let Ok(fit) = &fitted.outcome else {
            return None;
        };
        // The fitted response, when it is the measured one's: its lines and coherence.
        let given = records
            .1
            .filter(|_| fitted.key.source == FlexibleSource::Response);
        let heading = given.map(|r| results::response_heading(fit, &r.frf));
        let coherence = given.is_none_or(|r| r.frf.coherence.is_some());
        let elapsed = fmt_elapsed(fitted.elapsed);
        ui.add_enabled_ui(!running, |ui| {
            if running {
                ui.weak("The last fit, for other options, while the new one runs:");
            }
            results::results_ui(ui, fit, scenario, (heading, elapsed));
        });
        let mut command = if running {
            None
        } else {
            self.apply_ui(ui, scenario)
        };
        if let Some(Ok(fit)) = self.last() {
            ui.add_enabled_ui(!running, |ui| {
                results::notes_ui(ui, fit);
            });
        }
        if !running {
            command = command.or_else(|| self.notches_ui(ui, scenario));
        }
        if let Some(Ok(fit)) = self.last() {
            ui.add_enabled_ui(!running, |ui| {
                results::stages_ui(ui, fit);
                plots::response_plots_ui(ui, fit, coherence);
            });
        }
        command
    }
}
