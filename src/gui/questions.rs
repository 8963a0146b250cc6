//! The questions the window asks before it acts: whether to replace unsaved edits by a loaded
//! scenario, and what to do with expected metrics that the runs no longer meet before a file is
//! written.
//!
//! A [`Question`] is shown as a modal window; its buttons return the command that acts
//! ([`Command::Discard`], [`Command::Write`]) or [`Command::DismissQuestion`]. It decides nothing
//! itself: the deviations it lists are the engine's (`verify_expected`).

use egui::{Id, RichText, Ui};

use super::command::{Command, Load, Target};
use crate::engine::studies::{Deviation, StaleExpectations};

/// A question waiting for the user's answer.
#[derive(Clone, Debug, PartialEq)]
pub enum Question {
    /// Loading `load` would replace the unsaved edits of the scenario named `name`.
    Discard {
        /// What would be loaded.
        load: Load,
        /// The edited scenario's name.
        name: String,
    },
    /// The scenario's expected metrics no longer hold: `deviations` of `count` moved.
    Expectations {
        /// Where the scenario would be written.
        target: Target,
        /// The metrics that left their band, as the engine found them.
        deviations: Vec<Deviation>,
        /// How many metrics the scenario expects.
        count: usize,
    },
}

impl Question {
    /// The question's title, which is also its window's label.
    #[must_use]
    pub fn title(&self) -> &'static str {
        match self {
            Self::Discard { .. } => "Discard the unsaved changes?",
            Self::Expectations { .. } => "The expected metrics no longer hold",
        }
    }

    /// The modal window; the command of the button pressed, if any.
    pub fn ui(&self, ui: &Ui) -> Option<Command> {
        let modal = egui::Modal::new(Id::unique("question")).show(ui.ctx(), |ui| {
            ui.set_max_width(520.0);
            ui.heading(self.title());
            match self {
                Self::Discard { load, name } => discard_ui(ui, load, name),
                Self::Expectations {
                    target,
                    deviations,
                    count,
                } => expectations_ui(ui, target, deviations, *count),
            }
        });
        if modal.should_close() && modal.inner.is_none() {
            return Some(Command::DismissQuestion);
        }
        modal.inner
    }
}

fn discard_ui(ui: &mut Ui, load: &Load, name: &str) -> Option<Command> {
    let what = match load {
        Load::Builtin(key) => format!("the built-in preset {key}"),
        Load::File(path) => path.display().to_string(),
    };
    ui.label(format!(
        "Loading {what} replaces the edited scenario “{name}”, which has unsaved changes."
    ));
    ui.weak("Edit > Undo (Ctrl+Z) brings the edits back after loading.");
    ui.add_space(6.0);
    let mut command = None;
    ui.horizontal(|ui| {
        if ui.button("Discard the changes and load").clicked() {
            command = Some(Command::Discard(load.clone()));
        }
        if ui.button("Cancel").clicked() {
            command = Some(Command::DismissQuestion);
        }
    });
    command
}

fn expectations_ui(
    ui: &mut Ui,
    target: &Target,
    deviations: &[Deviation],
    count: usize,
) -> Option<Command> {
    let place = match target {
        Target::Scenario(path) => path.display().to_string(),
        Target::Report(dir) => format!("the report's scenario.ron in {}", dir.display()),
    };
    ui.label(format!(
        "{} of the {count} metrics the scenario expects moved with the current values, so \
         `pfc-workbench check` would fail on {place}:",
        deviations.len()
    ));
    for d in deviations {
        ui.label(RichText::new(format!("  {d}")).monospace().small());
    }
    ui.add_space(6.0);
    let mut command = None;
    ui.vertical(|ui| {
        for (text, hover, stale) in [
            (
                "Re-bless them from the current run",
                "as `pfc-workbench check --bless`: the expected values become the current run's, \
                 tolerances kept",
                StaleExpectations::Rebless,
            ),
            (
                "Drop the expected metrics",
                "the file expects nothing; `check` says so",
                StaleExpectations::Drop,
            ),
            (
                "Keep them (check will fail)",
                "the file keeps the old expectations",
                StaleExpectations::Keep,
            ),
        ] {
            if ui.button(text).on_hover_text(hover).clicked() {
                command = Some(Command::Write {
                    target: target.clone(),
                    stale,
                });
            }
        }
        if ui.button("Cancel").clicked() {
            command = Some(Command::DismissQuestion);
        }
    });
    ui.weak("Nothing is written until you choose.");
    command
}
