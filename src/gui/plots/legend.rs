//! The legend above the three plots, in one order for all of them: the strategies, their pinned
//! runs, the reference, the measured trace, then the marks (end of move, cycle times, tolerance
//! band, current limit). Each entry is painted as its line's sample and text and announced to
//! screen readers as one list item. Not the plots' own items.

use egui::{Color32, Sense, Shape, Stroke, Ui, Vec2};

use super::Pinned;
use crate::gui::measured::Measured;
use crate::gui::persisted::{LoadView, MotorView, ViewState};
use crate::gui::simulator::RunSet;
use crate::gui::widgets::strategy_color;

/// How a legend entry's sample is drawn.
#[derive(Clone, Copy, Debug)]
enum Swatch {
    Line {
        width: f32,
    },
    Dashed,
    Dotted,
    /// A vertical dashed line (a time marker).
    Marker,
    Band,
}

/// One legend entry.
pub(super) struct Entry {
    text: String,
    color: Color32,
    swatch: Swatch,
    hover: &'static str,
}

/// The legend's entries, in one fixed order: the strategies, their pinned runs, the reference,
/// the measured trace, then the marks.
pub(super) fn legend(
    runs: &RunSet,
    pinned: Pinned<'_>,
    measured: Option<&Measured>,
    view: &ViewState,
) -> Vec<Entry> {
    let scenario = runs.scenario.get();
    let mut entries: Vec<Entry> = view
        .visible
        .iter()
        .filter(|&&s| runs.result(s).is_some())
        .map(|&s| Entry {
            text: s.label().to_owned(),
            color: strategy_color(s),
            swatch: Swatch::Line {
                width: if s == scenario.strategy { 2.2 } else { 1.6 },
            },
            hover: "the strategy's run (thicker: the tuned strategy)",
        })
        .collect();
    if let Some((_, changed)) = pinned {
        entries.extend(
            view.visible
                .iter()
                .filter(|s| changed.contains(s))
                .map(|&s| Entry {
                    text: format!("{} (pinned)", s.label()),
                    color: strategy_color(s).gamma_multiply(0.35),
                    swatch: Swatch::Line { width: 1.0 },
                    hover: "the run pinned before it changed",
                }),
        );
    }
    let shows_reference = view.motor == MotorView::Position || view.load == LoadView::Position;
    if shows_reference {
        entries.push(Entry {
            text: "reference".to_owned(),
            color: Color32::from_gray(110),
            swatch: Swatch::Dashed,
            hover: "the planned move, in the position views",
        });
    }
    if measured.is_some() {
        entries.push(Entry {
            text: "measured".to_owned(),
            color: Color32::PLACEHOLDER,
            swatch: Swatch::Dashed,
            hover: "the imported trace, in the plots whose signal it holds",
        });
    }
    entries.extend(marks(runs, view));
    entries
}

/// The legend entries of the marks: end of move, cycle times, tolerance band, current limit.
fn marks(runs: &RunSet, view: &ViewState) -> Vec<Entry> {
    let spec = &runs.scenario.get().spec;
    let mut entries = vec![Entry {
        text: "end of move".to_owned(),
        color: Color32::from_gray(140),
        swatch: Swatch::Dotted,
        hover: "the end of the planned move",
    }];
    if view.visible.iter().any(|&s| {
        runs.result(s)
            .is_some_and(|r| r.metrics.cycle_time_s.is_some())
    }) {
        entries.push(Entry {
            text: "cycle time (in the strategy's colour)".to_owned(),
            color: Color32::from_gray(90),
            swatch: Swatch::Marker,
            hover: "when the motor stays within the tolerance of the target",
        });
    }
    if view.motor == MotorView::Error || view.load == LoadView::ToTarget {
        entries.push(Entry {
            text: format!("±{} mm motor window", trim(spec.motor_window_m * 1e3)),
            color: Color32::from_rgba_unmultiplied(120, 120, 120, 60),
            swatch: Swatch::Band,
            hover: "the motor's in-position window (spec.motor_window_m), in the error views",
        });
    }
    entries.push(Entry {
        text: "current limit".to_owned(),
        color: Color32::from_rgb(200, 80, 80),
        swatch: Swatch::Dashed,
        hover: "the drive's current limit, in the current plot",
    });
    entries
}

/// The legend in one wrapped row; each entry is one item for screen readers.
pub(super) fn legend_ui(ui: &mut Ui, entries: &[Entry]) {
    let ink = ui.visuals().strong_text_color();
    let text_color = ui.visuals().text_color();
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 14.0;
        for e in entries {
            let color = if e.color == Color32::PLACEHOLDER {
                ink
            } else {
                e.color
            };
            let font = egui::TextStyle::Small.resolve(ui.style());
            let galley = ui
                .painter()
                .layout_no_wrap(e.text.clone(), font, text_color);
            let sample = Vec2::new(26.0, galley.size().y.max(12.0));
            let size = Vec2::new(sample.x + 4.0 + galley.size().x, sample.y);
            let (rect, response) = ui.allocate_exact_size(size, Sense::hover());
            let swatch = egui::Rect::from_min_size(rect.min, sample);
            let (l, r, c) = (swatch.left_center(), swatch.right_center(), swatch.center());
            let painter = ui.painter();
            match e.swatch {
                Swatch::Line { width } => {
                    painter.line_segment([l, r], Stroke::new(width, color));
                }
                Swatch::Dashed => {
                    painter.extend(Shape::dashed_line(
                        &[l, r],
                        Stroke::new(1.5, color),
                        5.0,
                        3.0,
                    ));
                }
                Swatch::Dotted => {
                    painter.extend(Shape::dashed_line(
                        &[l, r],
                        Stroke::new(1.5, color),
                        1.5,
                        2.0,
                    ));
                }
                Swatch::Marker => {
                    let (top, bottom) = (swatch.center_top(), swatch.center_bottom());
                    painter.extend(Shape::dashed_line(
                        &[top, bottom],
                        Stroke::new(1.5, color),
                        3.0,
                        2.0,
                    ));
                }
                Swatch::Band => {
                    painter.rect_filled(
                        egui::Rect::from_center_size(c, Vec2::new(sample.x, sample.y * 0.6)),
                        0.0,
                        color,
                    );
                }
            }
            let text_pos = egui::pos2(
                swatch.right() + 4.0,
                rect.center().y - galley.size().y / 2.0,
            );
            painter.galley(text_pos, galley, text_color);
            response.widget_info(|| {
                egui::WidgetInfo::labeled(egui::accesskit::Role::ListItem, true, &e.text)
            });
            response.on_hover_text(e.hover);
        }
    });
}

/// A tick value without trailing zeros.
pub(super) fn trim(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_owned()
    } else {
        s.to_owned()
    }
}
