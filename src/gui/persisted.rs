//! What survives a restart: the last scenario, its file, how the window showed it, and the
//! column mappings chosen for measured files.
//!
//! A small `#[serde(default)]` struct stored by eframe's persistence under one key. Results,
//! traces, undo history and pinned runs are never stored; they are recomputed or dropped. A
//! stored state that cannot be read, or whose scenario no longer passes the engine's checks,
//! falls back to the default with a message saying why.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::engine::control::strategy::Strategy;
use crate::engine::identification::ColumnMapping;
use crate::engine::scenario::Scenario;
use crate::engine::scenario::presets;

/// The key under which the state is stored.
pub const STORAGE_KEY: &str = "pfc-workbench-state";

/// What the motor plot shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum MotorView {
    /// Motor position `x1` with the reference.
    #[default]
    Position,
    /// Tracking error `ref − x1` with the tolerance band.
    Error,
}

/// What the load plot shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum LoadView {
    /// Load position `x2` with the reference.
    Position,
    /// `x2 − target`, with the tolerance band.
    ToTarget,
    /// Spring deflection `x2 − x1`: stretch and ringing.
    #[default]
    Deflection,
}

/// Which part of the run the time plots show.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum TimeWindow {
    /// The whole run, every axis fitted to all of it.
    #[default]
    WholeRun,
    /// Settling: from just before the end of the move to the end of the run, each y axis fitted
    /// to what the traces do after the move (and to the tolerance band).
    Settling,
}

/// Which tab the scorecard shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ScoreTab {
    /// One row per visible strategy.
    #[default]
    Metrics,
    /// The paper's Tables 1 and 2 for the current plant.
    PaperTables,
}

/// What the Stability tab plots.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum StabilityView {
    /// The open loop's Bode magnitude and phase.
    #[default]
    OpenLoop,
    /// The sensitivity functions S, T, KS and the load-force responses.
    Sensitivities,
}

/// What the central area shows, chosen by the tab strip above it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum MainTab {
    /// The motor, load and current plots.
    #[default]
    Traces,
    /// The jerk time and the input shapers side by side (a stored `JerkDesigner` reads as it).
    #[serde(alias = "JerkDesigner")]
    VibrationSuppression,
    /// Min-max bands over plant mismatches and the worst case.
    Envelope,
    /// The auto-tuner.
    AutoTune,
    /// Open-loop Bode plots, margins and closed-loop stability.
    Stability,
    /// Heat maps over strokes × payloads.
    Maps,
}

impl MainTab {
    /// Every tab, in the strip's order.
    pub const ALL: [Self; 6] = [
        Self::Traces,
        Self::VibrationSuppression,
        Self::Envelope,
        Self::AutoTune,
        Self::Stability,
        Self::Maps,
    ];

    /// The tab's title.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::Traces => "Traces",
            Self::VibrationSuppression => "Vibration suppression",
            Self::Envelope => "Envelope",
            Self::AutoTune => "Auto-tune",
            Self::Stability => "Stability",
            Self::Maps => "Move maps",
        }
    }
}

/// How the window shows the scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ViewState {
    /// The strategies drawn, in [`Strategy::ALL`] order.
    pub visible: Vec<Strategy>,
    /// Motor plot content.
    pub motor: MotorView,
    /// Load plot content.
    pub load: LoadView,
    /// The part of the run the time plots show.
    pub window: TimeWindow,
    /// Scorecard tab.
    pub score_tab: ScoreTab,
    /// What the Stability tab plots.
    pub stability: StabilityView,
    /// Frame-time overlay.
    pub debug_overlay: bool,
    /// What the central area shows.
    pub tab: MainTab,
}

impl Default for ViewState {
    fn default() -> Self {
        Self {
            visible: Strategy::ALL.to_vec(),
            motor: MotorView::default(),
            load: LoadView::default(),
            window: TimeWindow::default(),
            score_tab: ScoreTab::default(),
            stability: StabilityView::default(),
            debug_overlay: false,
            tab: MainTab::default(),
        }
    }
}

impl ViewState {
    /// Whether `strategy` is drawn.
    #[must_use]
    pub fn is_visible(&self, strategy: Strategy) -> bool {
        self.visible.contains(&strategy)
    }

    /// Shows or hides `strategy`, keeping the paper's order.
    pub fn set_visible(&mut self, strategy: Strategy, visible: bool) {
        self.visible.retain(|&s| s != strategy);
        if visible {
            self.visible.push(strategy);
        }
        self.visible.sort();
        self.visible.dedup();
    }
}

/// The persisted part of the workbench.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PersistedState {
    /// The scenario being edited.
    pub scenario: Scenario,
    /// The file it was last opened from or saved to.
    pub path: Option<PathBuf>,
    /// Whether it differed from that file (or from the preset it came from).
    pub unsaved: bool,
    /// How it is shown.
    pub view: ViewState,
    /// The column mapping chosen for each measured-file header (see `measured::header_key`).
    pub measured_mappings: BTreeMap<String, ColumnMapping>,
}

impl Default for PersistedState {
    fn default() -> Self {
        Self {
            scenario: presets::default_scenario(),
            path: None,
            unsaved: false,
            view: ViewState::default(),
            measured_mappings: BTreeMap::new(),
        }
    }
}

impl PersistedState {
    /// Reads the stored text; `None` when nothing was stored. A state that cannot be read or
    /// whose scenario the engine refuses gives the default and a message.
    #[must_use]
    pub fn from_stored(text: Option<&str>) -> (Self, Option<String>) {
        let Some(text) = text else {
            return (Self::default(), None);
        };
        match ron::from_str::<Self>(text) {
            Ok(mut state) => match state
                .scenario
                .migrate()
                .and_then(|()| state.scenario.check())
            {
                Ok(_) => (state, None),
                Err(e) => (
                    Self {
                        scenario: presets::default_scenario(),
                        ..state
                    },
                    Some(format!(
                        "The last session's scenario was refused ({e}); opened the default scenario."
                    )),
                ),
            },
            Err(e) => (
                Self::default(),
                Some(format!(
                    "The last session could not be restored ({e}); opened the default scenario."
                )),
            ),
        }
    }

    /// The state as stored text.
    #[must_use]
    pub fn to_stored(&self) -> String {
        ron::to_string(self).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stored_view_keeps_its_tab_and_reads_the_former_tab_name() {
        let mut state = PersistedState::default();
        state.view.tab = MainTab::VibrationSuppression;
        let stored = state.to_stored();
        let (read, message) = PersistedState::from_stored(Some(&stored));
        assert_eq!(message, None, "read without complaint");
        assert_eq!(read.view.tab, MainTab::VibrationSuppression, "round trip");
        let former = stored.replace("VibrationSuppression", "JerkDesigner");
        assert_ne!(former, stored, "the stored text names the tab");
        let (read, message) = PersistedState::from_stored(Some(&former));
        assert_eq!(message, None, "the former name is read without complaint");
        assert_eq!(
            read.view.tab,
            MainTab::VibrationSuppression,
            "the former name is the same tab"
        );
    }
}
