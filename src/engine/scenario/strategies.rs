//! What each strategy is, in one place: its key and label, its colour, its tuning as schema rows
//! (in the order the window shows them), what the auto-tuner searches, how captions name its
//! tuning, its drive terms, what the row of its drive filters says (their key is its key,
//! `tuning.filters.<key>`) and the name of its generated C module.
//!
//! A strategy is three things: its control law (built by
//! [`Controller::new`](crate::engine::control::strategy::Controller::new) from the blocks of
//! `engine::control`), its [`StrategyDescriptor`] here, and its preset (`presets/<key>.ron`,
//! compiled in by [`presets`](super::presets)). Everything else (the scorecard, the window's
//! panel, the auto-tuner, captions, the drive-terms export, code generation, the stability view)
//! reads the descriptor and the law, so a new strategy needs no other file. The lookup
//! [`Strategy::descriptor`] is an exhaustive `match`: a strategy without a descriptor does not
//! build.

use crate::engine::control::pfc::{ModelAlignment, PfcDesign};
use crate::engine::control::strategy::{Designs, Strategy};
use crate::engine::scenario::Scenario;
use crate::engine::scenario::schema::{
    self, Bound, Entry, Field, FiltersRow, Flag, PfcLoop, Real, Value,
};

/// Everything the workbench knows about a strategy besides its control law.
pub struct StrategyDescriptor {
    /// The strategy.
    pub strategy: Strategy,
    /// Its machine name: preset key, command-line argument, table column, file names.
    pub key: &'static str,
    /// Its name for people: menus, legends, tables.
    pub label: &'static str,
    /// The colour of its traces in the window and the reports (sRGB).
    pub rgb: (u8, u8, u8),
    /// The schema section its tuning lives in (`tuning.cascaded`): every row of
    /// [`tuning`](Self::tuning) and [`knobs`](Self::knobs) lies under it.
    pub schema_group: &'static str,
    /// Its tuning, part by part, as the window's panel shows it: every field of
    /// [`schema_group`](Self::schema_group), each once.
    pub tuning: &'static [TuningPart],
    /// What the auto-tuner searches, each on its logarithm within its range.
    pub knobs: &'static [Knob],
    /// How a caption names its tuning, term by term after its label.
    pub caption: &'static [CaptionTerm],
    /// What a drive needs of it, in the drive-terms export.
    pub drive_terms: &'static [DriveTerm],
    /// What the schema's row of its drive filters, `tuning.filters.<key>`, says of it.
    pub filters: FiltersRow,
    /// The C identifier of its generated module (double precision; `_f32` is appended in
    /// single precision).
    pub codegen_name: &'static str,
}

/// One part of a strategy's tuning in the window's panel.
pub enum TuningPart {
    /// A number, edited by a slider and a typed value.
    Number(ShownNumber),
    /// A switch.
    Switch(ShownSwitch),
    /// A choice among a field's values.
    Choice(ShownChoice),
    /// A PFC loop's tuning: rise time, coincidence points, base functions, set-point handling,
    /// integral gain and internal model.
    Pfc(PfcPart),
    /// A line between parts.
    Separator,
}

/// A number of a strategy's tuning as the panel shows it.
pub struct ShownNumber {
    /// The schema row.
    pub row: &'static Real<Scenario>,
    /// Its label, unique in the window.
    pub label: &'static str,
    /// The unit shown, e.g. `ms`.
    pub unit: &'static str,
    /// Shown units per SI unit (1000 for ms).
    pub scale: f64,
    /// Most decimals shown.
    pub decimals: usize,
}

/// A switch of a strategy's tuning as the panel shows it.
pub struct ShownSwitch {
    /// The schema row.
    pub row: &'static Flag<Scenario>,
    /// Its label, unique in the window.
    pub label: &'static str,
}

/// A choice of a strategy's tuning as the panel shows it.
pub struct ShownChoice {
    /// The schema row.
    pub row: &'static Value<Scenario>,
    /// Its label beside the choice, if any (the selected option's text names it otherwise).
    pub label: Option<&'static str>,
    /// Each value as the schema writes it (`Literal`) with its text in the panel.
    pub options: &'static [(&'static str, &'static str)],
    /// A note shown under the choice while the value is the first of the pair.
    pub note: Option<(&'static str, &'static str)>,
}

/// A PFC loop of a strategy as the panel shows it.
pub struct PfcPart {
    /// Its tuning's place in the scenario.
    pub tuning: &'static PfcLoop,
    /// Its heading, with the model it is designed on.
    pub title: &'static str,
    /// Its controls' labels, unique in the window.
    pub labels: &'static PfcLabels,
    /// Whether it reads the planner's future set-points (and so offers their handling).
    pub reads_planner: bool,
    /// Which of the strategy's PFC designs it is.
    pub design: DesignSlot,
}

/// The labels of a PFC loop's controls in the window's panel.
pub struct PfcLabels {
    /// The rise time's slider.
    pub clrt: &'static str,
    /// The base functions' slider.
    pub base_functions: &'static str,
    /// The coincidence points, together.
    pub points: &'static str,
    /// One coincidence point, for the add and remove buttons.
    pub point: &'static str,
    /// The button that resets the points to eq. 14.
    pub rule: &'static str,
    /// What each point's name starts with (`h` for `h1`).
    pub point_prefix: &'static str,
    /// The set-point handling's choice.
    pub setpoint: &'static str,
    /// The integral gain's slider.
    pub integral: &'static str,
}

/// The labels of a strategy's only or inner PFC loop.
pub const LOOP_LABELS: PfcLabels = PfcLabels {
    clrt: "CLRT",
    base_functions: "base functions",
    points: "coincidence points",
    point: "coincidence point",
    rule: "rule of thumb (eq. 14)",
    point_prefix: "h",
    setpoint: "set-point",
    integral: "integral gain",
};

/// The labels of the cascade's position loop, apart from its speed loop's.
pub const POSITION_LOOP_LABELS: PfcLabels = PfcLabels {
    clrt: "position-loop CLRT",
    base_functions: "position-loop base functions",
    points: "position-loop coincidence points",
    point: "position-loop coincidence point",
    rule: "position-loop rule of thumb (eq. 14)",
    point_prefix: "position h",
    setpoint: "position-loop set-point",
    integral: "position-loop integral gain",
};

/// Which PFC design of a strategy's controller a loop is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DesignSlot {
    /// The loop that outputs the current (global PFC, or a speed PFC).
    Inner,
    /// The cascade's position PFC.
    Outer,
}

/// A quantity the auto-tuner searches: a schema row and the range searched.
#[derive(Clone, Copy, Debug)]
pub struct Knob {
    /// The schema row.
    pub row: Entry,
    /// The smallest value searched.
    pub min: Bound,
    /// The largest value searched.
    pub max: Bound,
}

/// One term of a caption's tuning text: `text` then the row's value, written as `format` says.
#[derive(Clone, Copy, Debug)]
pub struct CaptionTerm {
    /// What precedes the value (`"CLRT "`, `", kv "`).
    pub text: &'static str,
    /// The schema row.
    pub row: Entry,
    /// How the value is written.
    pub format: CaptionFormat,
}

/// How a caption writes a value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CaptionFormat {
    /// A duration in seconds, written in ms with three significant digits.
    Milliseconds,
    /// Three significant digits, then the unit.
    Significant(&'static str),
}

/// One entry of a strategy's drive terms.
#[derive(Clone, Copy, Debug)]
pub enum DriveTerm {
    /// A tuned value (a switch as 0 or 1).
    Value {
        /// The loop it belongs to (`position`, `speed`).
        loop_name: &'static str,
        /// Its name in the table.
        name: &'static str,
        /// The schema row.
        row: Entry,
        /// Its unit in the table.
        unit: &'static str,
        /// What it does, in one line.
        meaning: &'static str,
    },
    /// A PFC loop's per-sample law: gains, coincidence points, model matrices.
    Pfc {
        /// The loop's name (`global`, `position`, `speed`).
        loop_name: &'static str,
        /// Which design.
        design: DesignSlot,
        /// The units of its output and of its measured variable (`A`, `m/s`).
        units: (&'static str, &'static str),
    },
}

impl std::fmt::Debug for StrategyDescriptor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "StrategyDescriptor({})", self.key)
    }
}

impl Strategy {
    /// Its descriptor.
    #[must_use]
    pub const fn descriptor(self) -> &'static StrategyDescriptor {
        match self {
            Self::Industrial => &INDUSTRIAL,
            Self::Pfc => &GLOBAL_PFC,
            Self::CascadedPfc => &CASCADED_PFC,
            Self::CompositePfc => &COMPOSITE_PFC,
        }
    }

    /// A short human name.
    #[must_use]
    pub fn label(self) -> &'static str {
        self.descriptor().label
    }

    /// A machine name, as used for preset files, command-line arguments, table columns and the
    /// key of its drive filters (`tuning.filters.<key>`).
    #[must_use]
    pub const fn key(self) -> &'static str {
        self.descriptor().key
    }

    /// The strategy whose key is `key`, if any.
    #[must_use]
    pub fn from_key(key: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|s| s.key() == key)
    }
}

const fn real(row: &'static Real<Scenario>) -> Entry {
    Entry::Scenario(Field::Real(row))
}

const fn flag(row: &'static Flag<Scenario>) -> Entry {
    Entry::Scenario(Field::Flag(row))
}

const fn clrt(tuning: &'static PfcLoop) -> Entry {
    Entry::Pfc(tuning, Field::Real(&schema::CLRT_S))
}

/// A rise time searched from 4·Te to 2 s.
const fn clrt_knob(tuning: &'static PfcLoop) -> Knob {
    Knob {
        row: clrt(tuning),
        min: Bound::SampleTimes(4.0),
        max: Bound::Value(2.0),
    }
}

/// A gain searched from `min` to `max`.
const fn knob(row: &'static Real<Scenario>, min: f64, max: f64) -> Knob {
    Knob {
        row: real(row),
        min: Bound::Value(min),
        max: Bound::Value(max),
    }
}

const POSITION_GAIN: &str = "position gain: v_ref = kp (x_ref - x)";
const PLANNER_SPEED: &str = "adds the planner's speed";
const SPEED_LOOP_READINGS: &[(&str, &str)] = &[
    ("Literal", "speed loop as tuned (the paper's text)"),
    (
        "FollowsReference",
        "speed loop follows its reference (h = 1)",
    ),
];
const SPEED_LOOP_NOTE: Option<(&str, &str)> = Some((
    "FollowsReference",
    "the coincidence points and base functions below are not used: one point, h = 1",
));
const SPEED_PFC_TITLE: &str = "Speed loop: PFC on kf / (m s + fv)";

/// The industrial cascade: P position loop → PI speed loop.
pub const INDUSTRIAL: StrategyDescriptor = StrategyDescriptor {
    strategy: Strategy::Industrial,
    key: "industrial",
    label: "Industrial P/PI",
    rgb: (214, 120, 30),
    schema_group: "tuning.industrial",
    tuning: &[
        TuningPart::Number(ShownNumber {
            row: &schema::INDUSTRIAL_KP_PER_S,
            label: "kp",
            unit: "1/s",
            scale: 1.0,
            decimals: 3,
        }),
        TuningPart::Number(ShownNumber {
            row: &schema::INDUSTRIAL_KV_A_PER_M_PER_S,
            label: "kv",
            unit: "A/(m/s)",
            scale: 1.0,
            decimals: 2,
        }),
        TuningPart::Number(ShownNumber {
            row: &schema::INDUSTRIAL_INTEGRAL_TIME_S,
            label: "integral time",
            unit: "ms",
            scale: 1e3,
            decimals: 3,
        }),
        TuningPart::Switch(ShownSwitch {
            row: &schema::INDUSTRIAL_VELOCITY_FEEDFORWARD,
            label: "speed feed-forward",
        }),
        TuningPart::Switch(ShownSwitch {
            row: &schema::INDUSTRIAL_ACCELERATION_FEEDFORWARD,
            label: "acceleration feed-forward",
        }),
    ],
    knobs: &[
        knob(&schema::INDUSTRIAL_KP_PER_S, 0.5, 500.0),
        knob(&schema::INDUSTRIAL_KV_A_PER_M_PER_S, 1.0, 5000.0),
        knob(&schema::INDUSTRIAL_INTEGRAL_TIME_S, 1e-3, 1.0),
    ],
    caption: &[
        CaptionTerm {
            text: "kp ",
            row: real(&schema::INDUSTRIAL_KP_PER_S),
            format: CaptionFormat::Significant("1/s"),
        },
        CaptionTerm {
            text: ", kv ",
            row: real(&schema::INDUSTRIAL_KV_A_PER_M_PER_S),
            format: CaptionFormat::Significant("A/(m/s)"),
        },
        CaptionTerm {
            text: ", Ti ",
            row: real(&schema::INDUSTRIAL_INTEGRAL_TIME_S),
            format: CaptionFormat::Milliseconds,
        },
    ],
    drive_terms: &[
        DriveTerm::Value {
            loop_name: "position",
            name: "kp",
            row: real(&schema::INDUSTRIAL_KP_PER_S),
            unit: "1/s",
            meaning: POSITION_GAIN,
        },
        DriveTerm::Value {
            loop_name: "position",
            name: "velocity_feedforward",
            row: flag(&schema::INDUSTRIAL_VELOCITY_FEEDFORWARD),
            unit: "0/1",
            meaning: PLANNER_SPEED,
        },
        DriveTerm::Value {
            loop_name: "speed",
            name: "kv",
            row: real(&schema::INDUSTRIAL_KV_A_PER_M_PER_S),
            unit: "A/(m/s)",
            meaning: "speed gain",
        },
        DriveTerm::Value {
            loop_name: "speed",
            name: "integral_time",
            row: real(&schema::INDUSTRIAL_INTEGRAL_TIME_S),
            unit: "s",
            meaning: "speed-loop integral time",
        },
        DriveTerm::Value {
            loop_name: "speed",
            name: "acceleration_feedforward",
            row: flag(&schema::INDUSTRIAL_ACCELERATION_FEEDFORWARD),
            unit: "0/1",
            meaning: "adds (m a + fv v)/kf",
        },
    ],
    filters: FiltersRow {
        whose: "the industrial cascade's speed loop",
        reads_speed: |_| true,
    },
    codegen_name: "pfcwb_industrial",
};

/// One global PFC on the rigid model.
pub const GLOBAL_PFC: StrategyDescriptor = StrategyDescriptor {
    strategy: Strategy::Pfc,
    key: "pfc",
    label: "PFC",
    rgb: (40, 110, 210),
    schema_group: "tuning.pfc",
    tuning: &[TuningPart::Pfc(PfcPart {
        tuning: &schema::TUNING_PFC,
        title: "PFC on the rigid model kf / (m s² + fv s)",
        labels: &LOOP_LABELS,
        reads_planner: true,
        design: DesignSlot::Inner,
    })],
    knobs: &[clrt_knob(&schema::TUNING_PFC)],
    caption: &[CaptionTerm {
        text: "CLRT ",
        row: clrt(&schema::TUNING_PFC),
        format: CaptionFormat::Milliseconds,
    }],
    drive_terms: &[DriveTerm::Pfc {
        loop_name: "global",
        design: DesignSlot::Inner,
        units: ("A", "m"),
    }],
    filters: FiltersRow {
        whose: "the global PFC (on its speed feedback with the velocity-realigned model only)",
        reads_speed: |s| s.tuning.pfc.model == ModelAlignment::VelocityRealigned,
    },
    codegen_name: "pfcwb_pfc",
};

/// PFC in the position loop and in the speed loop.
pub const CASCADED_PFC: StrategyDescriptor = StrategyDescriptor {
    strategy: Strategy::CascadedPfc,
    key: "cascaded_pfc",
    label: "Cascaded PFC",
    rgb: (30, 150, 70),
    schema_group: "tuning.cascaded",
    tuning: &[
        TuningPart::Choice(ShownChoice {
            row: &schema::CASCADED_SPEED_LOOP,
            label: None,
            options: SPEED_LOOP_READINGS,
            note: SPEED_LOOP_NOTE,
        }),
        TuningPart::Pfc(PfcPart {
            tuning: &schema::CASCADED_SPEED,
            title: SPEED_PFC_TITLE,
            labels: &LOOP_LABELS,
            reads_planner: false,
            design: DesignSlot::Inner,
        }),
        TuningPart::Separator,
        TuningPart::Choice(ShownChoice {
            row: &schema::SPEED_LOOP_TIME_CONSTANT,
            label: Some("speed-loop τ in eq. 15"),
            options: &[
                ("FromDesign", "from the speed PFC's design"),
                ("ClrtOverThree", "CLRT / 3 (the paper's)"),
            ],
            note: None,
        }),
        TuningPart::Pfc(PfcPart {
            tuning: &schema::CASCADED_POSITION,
            title: "Position loop: PFC on 1 / (s (1 + τ s)) (eq. 15)",
            labels: &POSITION_LOOP_LABELS,
            reads_planner: true,
            design: DesignSlot::Outer,
        }),
    ],
    knobs: &[
        clrt_knob(&schema::CASCADED_POSITION),
        clrt_knob(&schema::CASCADED_SPEED),
    ],
    caption: &[
        CaptionTerm {
            text: "CLRT speed ",
            row: clrt(&schema::CASCADED_SPEED),
            format: CaptionFormat::Milliseconds,
        },
        CaptionTerm {
            text: " / position ",
            row: clrt(&schema::CASCADED_POSITION),
            format: CaptionFormat::Milliseconds,
        },
    ],
    drive_terms: &[
        DriveTerm::Pfc {
            loop_name: "position",
            design: DesignSlot::Outer,
            units: ("m/s", "m"),
        },
        DriveTerm::Pfc {
            loop_name: "speed",
            design: DesignSlot::Inner,
            units: ("A", "m/s"),
        },
    ],
    filters: FiltersRow {
        whose: "cascaded PFC's speed loop",
        reads_speed: |_| true,
    },
    codegen_name: "pfcwb_cascaded_pfc",
};

/// A P position loop over a speed-loop PFC.
pub const COMPOSITE_PFC: StrategyDescriptor = StrategyDescriptor {
    strategy: Strategy::CompositePfc,
    key: "composite_pfc",
    label: "Composite PFC",
    rgb: (170, 60, 190),
    schema_group: "tuning.composite",
    tuning: &[
        TuningPart::Number(ShownNumber {
            row: &schema::COMPOSITE_KP_PER_S,
            label: "kp",
            unit: "1/s",
            scale: 1.0,
            decimals: 3,
        }),
        TuningPart::Switch(ShownSwitch {
            row: &schema::COMPOSITE_VELOCITY_FEEDFORWARD,
            label: "speed feed-forward",
        }),
        TuningPart::Choice(ShownChoice {
            row: &schema::COMPOSITE_SPEED_LOOP,
            label: None,
            options: SPEED_LOOP_READINGS,
            note: SPEED_LOOP_NOTE,
        }),
        TuningPart::Pfc(PfcPart {
            tuning: &schema::COMPOSITE_SPEED,
            title: SPEED_PFC_TITLE,
            labels: &LOOP_LABELS,
            reads_planner: false,
            design: DesignSlot::Inner,
        }),
    ],
    knobs: &[
        knob(&schema::COMPOSITE_KP_PER_S, 0.5, 500.0),
        clrt_knob(&schema::COMPOSITE_SPEED),
    ],
    caption: &[
        CaptionTerm {
            text: "CLRT ",
            row: clrt(&schema::COMPOSITE_SPEED),
            format: CaptionFormat::Milliseconds,
        },
        CaptionTerm {
            text: ", kp ",
            row: real(&schema::COMPOSITE_KP_PER_S),
            format: CaptionFormat::Significant("1/s"),
        },
    ],
    drive_terms: &[
        DriveTerm::Value {
            loop_name: "position",
            name: "kp",
            row: real(&schema::COMPOSITE_KP_PER_S),
            unit: "1/s",
            meaning: POSITION_GAIN,
        },
        DriveTerm::Value {
            loop_name: "position",
            name: "velocity_feedforward",
            row: flag(&schema::COMPOSITE_VELOCITY_FEEDFORWARD),
            unit: "0/1",
            meaning: PLANNER_SPEED,
        },
        DriveTerm::Pfc {
            loop_name: "speed",
            design: DesignSlot::Inner,
            units: ("A", "m/s"),
        },
    ],
    filters: FiltersRow {
        whose: "composite PFC's speed loop",
        reads_speed: |_| true,
    },
    codegen_name: "pfcwb_composite_pfc",
};

impl TuningPart {
    /// The schema rows it edits, by path (a PFC loop's every field).
    #[cfg(test)]
    #[must_use]
    fn paths(&self) -> Vec<String> {
        match self {
            Self::Number(n) => vec![n.row.path.to_owned()],
            Self::Switch(s) => vec![s.row.path.to_owned()],
            Self::Choice(c) => vec![c.row.path.to_owned()],
            Self::Pfc(p) => schema::PFC_FIELDS
                .iter()
                .map(|f| schema::join(p.tuning.path, f.path()))
                .collect(),
            Self::Separator => Vec::new(),
        }
    }
}

impl ShownChoice {
    /// The panel's text of the value `scenario` holds (its RON text when no option names it).
    #[must_use]
    pub fn selected_text(&self, scenario: &Scenario) -> String {
        let value = (self.row.text)(scenario);
        self.options
            .iter()
            .find(|(v, _)| *v == value)
            .map_or(value, |(_, text)| (*text).to_owned())
    }

    /// The note to show under the choice for the value `scenario` holds, if any.
    #[must_use]
    pub fn note(&self, scenario: &Scenario) -> Option<&'static str> {
        let value = (self.row.text)(scenario);
        self.note
            .filter(|(when, _)| *when == value)
            .map(|(_, text)| text)
    }
}

impl DesignSlot {
    /// This design among a controller's designs.
    #[must_use]
    pub fn of(self, designs: &Designs) -> Option<&PfcDesign> {
        match self {
            Self::Inner => designs.inner.as_ref(),
            Self::Outer => designs.outer.as_ref(),
        }
    }
}

impl Knob {
    /// The range searched at the sample time `te_s`: `(min, max)`.
    #[must_use]
    pub fn range(&self, te_s: f64) -> (f64, f64) {
        (self.min.at(te_s), self.max.at(te_s))
    }
}

#[cfg(test)]
mod tests;
