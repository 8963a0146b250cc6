//! Small widgets shared by the panels: a slider for a physical quantity with its unit, the
//! strategies' colours, and the display of a refused value.
//!
//! Values are SI inside; a [`Quantity`] converts to the unit shown (mm, ms, kN/m…) at the edge of
//! the UI only. A slider's field, range, scale and doc are the engine's schema
//! (`engine::scenario::schema`); its range is the typical one, narrower than what the engine
//! accepts, and a typed value may go beyond it and is then judged by the engine's own check.

use egui::{Color32, Response, RichText, Slider, SliderClamping, Ui};

use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::scenario::Scenario;
use crate::engine::scenario::schema::{self, Number, Optional, PfcLoop, Real, Scale};

/// The fixed colour of a strategy in plots, legends and the scorecard.
#[must_use]
pub fn strategy_color(strategy: Strategy) -> Color32 {
    let (r, g, b) = crate::report::strategy_rgb(strategy);
    Color32::from_rgb(r, g, b)
}

/// Red for values that fail a specification.
pub const BAD: Color32 = Color32::from_rgb(200, 40, 40);
/// Orange for what was done but has a consequence to know.
pub const WARNING: Color32 = Color32::from_rgb(200, 120, 0);
/// Green for values that meet it.
pub const GOOD: Color32 = Color32::from_rgb(20, 140, 60);

/// A value the engine refused: which field, and its message.
#[derive(Clone, Debug, PartialEq)]
pub struct Rejection {
    /// Field path as the engine names it, e.g. `plant.m1_kg`.
    pub field: String,
    /// The engine's message (field, value and allowed range).
    pub message: String,
    /// The value the scenario keeps instead, e.g. `plant.m1_kg stays at 2 kg`.
    pub kept: Option<String>,
}

impl Rejection {
    /// From an engine error.
    #[must_use]
    pub fn from_error(error: &ScenarioError) -> Self {
        let field = match error {
            ScenarioError::OutOfRange { field, .. } | ScenarioError::Inconsistent { field, .. } => {
                field.clone()
            }
            ScenarioError::Override { path, .. } | ScenarioError::UnknownField { path, .. } => {
                path.clone()
            }
            ScenarioError::Parse { .. }
            | ScenarioError::Version { .. }
            | ScenarioError::Io { .. }
            | ScenarioError::RunTooLong { .. }
            | ScenarioError::UnknownPreset { .. }
            | ScenarioError::NotFound { .. }
            | ScenarioError::Cancelled { .. }
            | ScenarioError::Solver { .. } => String::new(),
        };
        Self {
            field,
            message: error.to_string(),
            kept: None,
        }
    }

    /// From an engine error about an edit of `kept`, the scenario that stays: names the value
    /// the refused field keeps.
    #[must_use]
    pub fn keeping(error: &ScenarioError, kept: &Scenario) -> Self {
        let mut rejection = Self::from_error(error);
        rejection.kept = schema::find(&rejection.field).map(|entry| {
            let unit = match entry.unit() {
                "-" | "bool" | "text" => String::new(),
                unit => format!(" {unit}"),
            };
            format!("{} stays at {}{unit}", entry.path(), entry.text(kept))
        });
        rejection
    }

    /// The message and, when known, the value kept.
    #[must_use]
    pub fn text(&self) -> String {
        match &self.kept {
            Some(kept) => format!("{}; {kept}", self.message),
            None => self.message.clone(),
        }
    }

    /// Whether it concerns `field` or a field under it.
    #[must_use]
    pub fn concerns(&self, field: &str) -> bool {
        !field.is_empty() && (self.field == field || self.field.starts_with(&format!("{field}.")))
    }
}

/// How one numeric scenario field is shown and edited: the field (its path, allowed range, slider
/// scale and range, and doc come from the engine's schema) and what only the window decides,
/// the label, the unit shown and the decimals.
pub struct Quantity<S: 'static> {
    /// Label, unique in the window (tests and screen readers find the slider by it).
    pub label: &'static str,
    /// Unit shown, e.g. `mm`.
    pub unit: &'static str,
    /// Shown value per SI value, e.g. 1000 for mm.
    pub scale: f64,
    /// Most decimals shown.
    pub decimals: usize,
    /// The schema's field.
    pub field: Number<S>,
    /// The path of the section `S` sits at (a PFC tuning's), empty for the scenario itself.
    pub section: &'static str,
}

impl<S> Quantity<S> {
    /// The slider of `field`, shown in `unit` (`scale` shown units per SI unit).
    #[must_use]
    pub const fn real(
        label: &'static str,
        unit: &'static str,
        scale: f64,
        field: &'static Real<S>,
    ) -> Self {
        Self::new(label, unit, scale, Number::Real(field))
    }

    /// The slider of an optional `field`, shown while it is on.
    #[must_use]
    pub const fn optional(
        label: &'static str,
        unit: &'static str,
        scale: f64,
        field: &'static Optional<S>,
    ) -> Self {
        Self::new(label, unit, scale, Number::Optional(field))
    }

    const fn new(label: &'static str, unit: &'static str, scale: f64, field: Number<S>) -> Self {
        Self {
            label,
            unit,
            scale,
            decimals: 3,
            field,
            section: "",
        }
    }

    /// At most this many decimals.
    #[must_use]
    pub const fn decimals(mut self, decimals: usize) -> Self {
        self.decimals = decimals;
        self
    }

    /// The field of the PFC tuning at `tuning`.
    #[must_use]
    pub const fn within(mut self, tuning: &'static PfcLoop) -> Self {
        self.section = tuning.path;
        self
    }

    /// The field of the section at `path` (a chain mass's, `plant.chain[0]`).
    #[must_use]
    pub const fn at(mut self, path: &'static str) -> Self {
        self.section = path;
        self
    }

    /// The field's whole path, as the engine names it in a refusal.
    #[must_use]
    pub fn path(&self) -> String {
        schema::join(self.section, self.field.path())
    }

    /// A slider with a typed value for the field in `section`; changes it only when the user
    /// does. Nothing (`None`) for an optional field that is off.
    pub fn ui(
        &self,
        ui: &mut Ui,
        section: &mut S,
        rejection: Option<&Rejection>,
    ) -> Option<Response> {
        let value_si = self.field.value_mut(section)?;
        let mut shown = *value_si * self.scale;
        let before = shown;
        let suffix = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        let slider = self.field.slider();
        let range = slider.min_si * self.scale..=slider.max_si * self.scale;
        // A typed text that is no number changes nothing; say so, and what stays.
        let not_a_number = std::cell::RefCell::new(None);
        let parser = |text: &str| {
            let parsed = parse_number(text);
            if parsed.is_none() {
                *not_a_number.borrow_mut() = Some(text.to_owned());
            }
            parsed
        };
        let response = ui
            .add(
                Slider::new(&mut shown, range)
                    .text(self.label)
                    .suffix(suffix.clone())
                    .logarithmic(slider.scale == Scale::Log)
                    .clamping(SliderClamping::Never)
                    .max_decimals(self.decimals)
                    .smallest_positive(1e-6)
                    // A typed value applies on Enter or when the box loses focus, not on every
                    // keystroke (typing 1e9 would apply 1 first); dragging stays live.
                    .update_while_editing(false)
                    .custom_parser(parser),
            )
            .on_hover_text(self.tooltip());
        let notice = egui::Id::unique(("not a number", self.path()));
        if let Some(text) = not_a_number.into_inner() {
            let kept = format!(
                "{}{suffix}",
                egui::emath::format_with_decimals_in_range(before, 0..=self.decimals,)
            );
            let words = format!(
                "“{}” is not a number: {} stays at {kept}",
                text.trim(),
                self.label
            );
            ui.data_mut(|d| d.insert_temp(notice, words));
        }
        if shown != before {
            *value_si = shown / self.scale;
            ui.data_mut(|d| d.remove::<String>(notice));
        }
        if let Some(words) = ui.data(|d| d.get_temp::<String>(notice)) {
            ui.label(RichText::new(words).color(BAD).small());
        }
        rejection_ui(ui, rejection, &self.path());
        Some(response)
    }

    fn tooltip(&self) -> String {
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" [{}]", self.unit)
        };
        let si = self.field.unit();
        format!(
            "{}{unit}: {} — scenario field {}, allowed {}{}",
            self.label,
            self.field.doc(),
            self.path(),
            self.field.range().describe(),
            if si.is_empty() {
                String::new()
            } else {
                format!(" {si}")
            }
        )
    }
}

/// A typed number as egui reads one: spaces ignored, the minus sign (U+2212) as `-`; `None`
/// when it is no number.
fn parse_number(text: &str) -> Option<f64> {
    let text: String = text
        .chars()
        .filter(|c| !c.is_whitespace())
        .map(|c| if c == '\u{2212}' { '-' } else { c })
        .collect();
    text.parse().ok()
}

/// The tooltip of a control that is not a slider: the schema's doc and the field's path.
#[must_use]
pub fn field_tooltip(doc: &str, path: &str) -> String {
    format!("{doc} — scenario field {path}")
}

/// The engine's refusal, in red, if it concerns `field`.
pub fn rejection_ui(ui: &mut Ui, rejection: Option<&Rejection>, field: &str) {
    if let Some(r) = rejection.filter(|r| r.concerns(field)) {
        ui.label(
            RichText::new(format!("refused: {}", r.text()))
                .color(BAD)
                .small(),
        );
    }
}

/// A read-only derived figure in a weak colour, e.g. `load mode 12.7 Hz`.
pub fn figure_ui(ui: &mut Ui, text: impl Into<String>) {
    ui.label(RichText::new(text.into()).weak());
}

/// The red mark of a loop the engine finds unstable on the flexible plant, with its largest
/// closed-loop pole modulus.
pub fn unstable_ui(ui: &mut Ui, spectral_radius: f64) -> Response {
    ui.label(
        RichText::new(format!(
            "UNSTABLE on the flexible plant (largest pole |z| = {spectral_radius:.4})"
        ))
        .color(BAD)
        .strong(),
    )
}

/// Formats a value with a fixed number of significant digits and a unit.
#[must_use]
pub fn fmt_si(value: f64, digits: usize, unit: &str) -> String {
    if !value.is_finite() {
        return format!("— {unit}");
    }
    let magnitude = if value == 0.0 {
        0
    } else {
        value.abs().log10().floor() as i64
    };
    let decimals = (digits as i64 - 1 - magnitude).clamp(0, 9) as usize;
    if unit.is_empty() {
        format!("{value:.decimals$}")
    } else {
        format!("{value:.decimals$} {unit}")
    }
}

/// Formats a gain compactly: four significant digits, scientific notation for very large or
/// very small values.
#[must_use]
pub fn fmt_gain(value: f64) -> String {
    let a = value.abs();
    if value == 0.0 {
        "0".to_owned()
    } else if !(1e-3..1e4).contains(&a) {
        format!("{value:.3e}")
    } else {
        fmt_si(value, 4, "")
    }
}

/// A strategy picker labelled `label`: "the tuned strategy" (`None`, follows the scenario) or
/// one of the strategies.
pub fn strategy_choice_ui(
    ui: &mut Ui,
    label: &str,
    choice: &mut Option<Strategy>,
    tuned: Strategy,
) -> Response {
    let label = ui.label(label);
    let shown = choice.map_or_else(
        || format!("tuned: {}", tuned.label()),
        |s| s.label().to_owned(),
    );
    egui::ComboBox::from_id_salt(("strategy-choice", label.id))
        .selected_text(shown)
        .show_ui(ui, |ui| {
            ui.selectable_value(choice, None, format!("tuned: {}", tuned.label()));
            for &s in Strategy::ALL {
                ui.selectable_value(
                    choice,
                    Some(s),
                    RichText::new(s.label()).color(strategy_color(s)),
                );
            }
        })
        .response
        .labelled_by(label.id)
}

/// Grid marks at 1, 2 or 5 times a power of ten, the labelled step at least `label_px` points
/// apart, with four or five thin lines between labels. egui_plot's default spacer steps by
/// powers of ten only, so a range such as ±30 % in a narrow plot ends up with a single labelled
/// tick ("0"); this one always labels a few.
pub fn nice_grid(label_px: f64) -> impl Fn(egui_plot::GridInput) -> Vec<egui_plot::GridMark> {
    move |input: egui_plot::GridInput| {
        let (lo, hi) = input.bounds;
        // `base_step_size` is the value of egui_plot's smallest grid spacing (8 points).
        let per_point = input.base_step_size / 8.0;
        if !(lo.is_finite() && hi.is_finite() && per_point > 0.0) || hi <= lo {
            return Vec::new();
        }
        let wanted = per_point * label_px;
        let decade = 10f64.powf(wanted.log10().floor());
        let label_step = [1.0, 2.0, 5.0, 10.0]
            .into_iter()
            .map(|m| m * decade)
            .find(|&s| s >= wanted)
            .unwrap_or(10.0 * decade);
        let minor_step = label_step
            / if (label_step / decade - 2.0).abs() < 1e-9 {
                4.0
            } else {
                5.0
            };
        let first = (lo / minor_step).ceil() as i64;
        let last = (hi / minor_step).floor() as i64;
        if last - first > 10_000 {
            return Vec::new();
        }
        (first..=last)
            .map(|k| {
                let value = k as f64 * minor_step;
                let on_label =
                    ((value / label_step).round() * label_step - value).abs() < minor_step * 1e-6;
                if on_label {
                    egui_plot::GridMark {
                        value: (value / label_step).round() * label_step,
                        step_size: label_step,
                    }
                } else {
                    egui_plot::GridMark {
                        value,
                        step_size: minor_step,
                    }
                }
            })
            .collect()
    }
}

/// Decimals enough to tell apart values `step` apart.
#[must_use]
pub fn decimals_for(step: f64) -> usize {
    if !(step.is_finite() && step > 0.0) {
        return 0;
    }
    (-step.log10() - 1e-9).ceil().clamp(0.0, 12.0) as usize
}

/// A tick label: the mark's value with as many decimals as its step needs ("0" never "-0").
#[must_use]
pub fn tick(mark: egui_plot::GridMark) -> String {
    let decimals = decimals_for(mark.step_size);
    let text = format!("{:.decimals$}", mark.value);
    if text
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        "0".to_owned()
    } else {
        text
    }
}

/// A plot's x and y axes labelled with [`nice_grid`] and [`tick`] (`unit` after each x tick).
pub fn nice_axes<'a>(plot: egui_plot::Plot<'a>, x_unit: &'a str) -> egui_plot::Plot<'a> {
    plot.x_grid_spacer(nice_grid(70.0))
        .y_grid_spacer(nice_grid(28.0))
        .x_axis_formatter(move |mark, _| {
            let t = tick(mark);
            if x_unit.is_empty() || t.is_empty() {
                t
            } else {
                format!("{t} {x_unit}")
            }
        })
        .y_axis_formatter(|mark, _| tick(mark))
}

/// How a scenario field is named and shown: its slider's label, unit, scale and decimals.
#[derive(Clone, Debug, PartialEq)]
pub struct Shown {
    /// The label, with the loop it belongs to when the label alone does not say it.
    pub label: String,
    /// Unit shown, e.g. `ms`.
    pub unit: &'static str,
    /// Shown value per SI value.
    pub scale: f64,
    /// Most decimals shown.
    pub decimals: usize,
}

impl Shown {
    /// `value_si` in the unit shown, e.g. `50.00 ms`.
    #[must_use]
    pub fn value(&self, value_si: f64) -> String {
        let decimals = self.decimals;
        let v = value_si * self.scale;
        if self.unit.is_empty() {
            format!("{v:.decimals$}")
        } else {
            format!("{v:.decimals$} {}", self.unit)
        }
    }

    /// The label completed by its group's title (`"Speed loop: …"` gives `CLRT (speed loop)`)
    /// unless it already names a loop.
    #[must_use]
    pub fn in_group(mut self, title: &str) -> Self {
        if let Some((group, _)) = title.split_once(':')
            && !self.label.contains("loop")
        {
            self.label = format!("{} ({})", self.label, group.to_lowercase());
        }
        self
    }
}

impl<S> Quantity<S> {
    /// How the field is named and shown.
    #[must_use]
    pub fn shown(&self) -> Shown {
        Shown {
            label: self.label.to_owned(),
            unit: self.unit,
            scale: self.scale,
            decimals: self.decimals,
        }
    }
}

/// A frequency for a label: Hz with two or three decimals, or kHz.
#[must_use]
pub fn hz(f: f64) -> String {
    if f >= 1e3 {
        format!("{:.3} kHz", f / 1e3)
    } else if f >= 1.0 {
        format!("{f:.2} Hz")
    } else {
        format!("{f:.3} Hz")
    }
}

/// Grid lines at every decade (thick) and at 2…9 times it (thin), in `log10(f)`.
#[must_use]
pub fn log_spacer(input: egui_plot::GridInput) -> Vec<egui_plot::GridMark> {
    let (lo, hi) = input.bounds;
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || hi - lo > 30.0 {
        return Vec::new();
    }
    let mut marks = Vec::new();
    for decade in (lo.floor() as i32)..=(hi.ceil() as i32) {
        for m in 1..=9 {
            let value = f64::from(decade) + f64::from(m).log10();
            if (lo..=hi).contains(&value) {
                let step_size = if m == 1 { 1.0 } else { 0.1 };
                marks.push(egui_plot::GridMark { value, step_size });
            }
        }
    }
    marks
}

/// The tick label of `log10(f)`: decades only.
#[must_use]
pub fn decade_label(mark: egui_plot::GridMark) -> String {
    let rounded = mark.value.round();
    if (mark.value - rounded).abs() > 1e-9 {
        return String::new();
    }
    let f = 10f64.powf(rounded);
    if f >= 1e3 {
        format!("{} kHz", f / 1e3)
    } else {
        format!("{f} Hz")
    }
}

/// The tick label of `log10(f)` at 1, 2 and 5 times a decade, for axes that span too few
/// decades for decade labels alone.
#[must_use]
pub fn log_125_label(mark: egui_plot::GridMark) -> String {
    let decade = mark.value.floor();
    let mantissa = 10f64.powf(mark.value - decade);
    let Some(m) = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .find(|m: &f64| (mantissa - m).abs() < 1e-6 * m)
    else {
        return String::new();
    };
    let f = m * 10f64.powf(decade);
    if f >= 1e3 {
        format!("{} kHz", f / 1e3)
    } else if f >= 1.0 {
        format!("{f} Hz")
    } else {
        format!("{f:.1} Hz")
    }
}

/// The width of the central area below which a side window scrolls sideways \[points].
const NARROW_AREA: f32 = 1000.0;

/// A tool window at the right of `area` (the central area under the tab strip), `width` wide
/// (at most the area's width), as tall as the area and scrolling inside it (sideways too in a
/// narrow area), so that it never covers the parameters panel and the plots' axes stay visible.
pub fn side_window<'open>(
    title: &'static str,
    area: egui::Rect,
    width: f32,
    open: &'open mut bool,
) -> egui::Window<'open> {
    egui::Window::new(title)
        .open(open)
        .default_width(width.min(area.width() - 16.0))
        .max_width(area.width())
        .pivot(egui::Align2::RIGHT_TOP)
        .default_pos(area.right_top() + egui::vec2(-8.0, 8.0))
        .constrain_to(area)
        .default_height(area.height() - 16.0)
        .max_height(area.height())
        // What is taller than the area scrolls inside it. In a wide area text wraps at the
        // window's width and a wide table widens the window; in a narrow one the content scrolls
        // sideways too rather than widening the window past the area.
        .scroll([area.width() < NARROW_AREA, true])
        .resizable(true)
}
