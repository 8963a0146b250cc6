//! The window's layout at its sizes and its floating windows, headless and without GPU
//! (egui_kittest): at the enforced minimum size the plots stack and at a large size they stand
//! side by side, at both nothing overlaps or is cut and the flexible identification window stays
//! in the central area; Escape closes the column-mapping window and the identification windows,
//! the one in front first.

mod common;

use common::{harness, harness_at, settle};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use pfc_workbench::gui::{Command, PersistedState, WorkbenchApp};

/// The plots' headers: their titles and view switches, whose rects must not overlap.
const HEADERS: [&str; 8] = [
    "Motor",
    "position x1",
    "error ref − x1",
    "Load",
    "position x2",
    "x2 − target",
    "x2 − x1",
    "Current",
];

fn rect_of(harness: &Harness<'static, WorkbenchApp>, label: &str) -> egui::Rect {
    harness.get_by_label(label).rect()
}

/// Checks the traces tab's layout at `size`: plots and headers apart and not cut at the sides;
/// the flexible identification window inside the central area.
fn lays_out_at(size: [f32; 2]) {
    let mut harness = harness_at(size, PersistedState::default());
    let screen = egui::Rect::from_min_size(egui::Pos2::ZERO, size.into());
    let frames = harness
        .state()
        .plots()
        .frames()
        .map(|f| f.expect("each plot is drawn"));
    for (i, a) in frames.iter().enumerate() {
        assert!(
            a.left() >= 0.0 && a.right() <= screen.right(),
            "plot {i} lies inside the window's width at {size:?}: {a:?}"
        );
        for b in &frames[i + 1..] {
            assert!(
                !a.intersects(*b),
                "the plots do not overlap at {size:?}: {a:?} and {b:?}"
            );
        }
    }
    let headers: Vec<(&str, egui::Rect)> =
        HEADERS.iter().map(|&l| (l, rect_of(&harness, l))).collect();
    for (i, (la, a)) in headers.iter().enumerate() {
        assert!(
            screen.contains_rect(*a),
            "“{la}” lies inside the window at {size:?}: {a:?}"
        );
        for (lb, b) in &headers[i + 1..] {
            assert!(
                !a.intersects(*b),
                "“{la}” and “{lb}” do not overlap at {size:?}: {a:?} and {b:?}"
            );
        }
    }
    let central_left = rect_of(&harness, "Traces").left();
    // The parameters panel's longest line wraps inside the panel rather than running under the
    // plots.
    let figure = harness.get_by_label_contains("Tj / (2π/ω) =").rect();
    assert!(
        figure.right() <= central_left,
        "the jerk time's figure stays in the panel (up to x = {central_left}) at {size:?}: \
         {figure:?}"
    );
    harness.state_mut().queue(Command::ShowIdentifyFlexible);
    settle(&mut harness);
    harness.run();
    let window = harness
        .get_by_role_and_label(Role::Window, "Identify flexible model")
        .rect();
    assert!(
        window.left() >= central_left - 1.0 && window.right() <= screen.right() + 1.0,
        "the window lies in the central area (from x = {central_left}) at {size:?}: {window:?}"
    );
}

#[test]
fn at_the_minimum_size_the_plots_stack_and_nothing_overlaps_or_is_cut() {
    let min = pfc_workbench::gui::viewport()
        .min_inner_size
        .expect("the window enforces a minimum size");
    assert_eq!(
        <[f32; 2]>::from(min),
        pfc_workbench::gui::MIN_INNER_SIZE,
        "the window enforces the stated minimum"
    );
    lays_out_at(pfc_workbench::gui::MIN_INNER_SIZE);
}

#[test]
fn at_a_large_size_the_plots_stand_side_by_side_inside_the_window() {
    let size = [2560.0, 1440.0];
    lays_out_at(size);
    let harness = harness_at(size, PersistedState::default());
    let screen = egui::Rect::from_min_size(egui::Pos2::ZERO, size.into());
    let frames = harness.state().plots().frames().map(|f| f.expect("drawn"));
    assert!(
        frames.iter().all(|f| screen.contains_rect(*f)),
        "every plot is inside the window: {frames:?}"
    );
    assert!(
        frames[0].top() == frames[1].top() && frames[1].right() < frames[2].left(),
        "side by side: {frames:?}"
    );
    // Room under each plot for its time axis, above the scorecard.
    let scorecard = rect_of(&harness, "Scorecard").top();
    assert!(
        frames.iter().all(|f| f.bottom() + 24.0 <= scorecard),
        "the time axes stand above the scorecard (at y = {scorecard}): {frames:?}"
    );
}

#[test]
fn escape_closes_the_column_mapping_window() {
    let mut harness = harness();
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("scope.csv");
    let csv = {
        let runs = harness.state().runs().expect("the runs arrived");
        runs.results[0].traces.to_csv()
    };
    std::fs::write(&path, csv).expect("write the scope CSV");
    harness.state_mut().queue(Command::ImportMeasured(path));
    settle(&mut harness);
    harness.get_by_role_and_label(Role::Window, "Measured trace columns");
    harness.key_press(egui::Key::Escape);
    settle(&mut harness);
    assert_eq!(
        harness
            .query_all_by_role_and_label(Role::Window, "Measured trace columns")
            .count(),
        0,
        "Escape closes it"
    );
}

#[test]
fn escape_closes_the_identification_windows_the_one_in_front_first() {
    let mut harness = harness();
    harness.state_mut().queue(Command::ShowIdentify);
    harness.state_mut().queue(Command::ShowIdentifyFlexible);
    settle(&mut harness);
    assert!(harness.state().identify_window().is_some());
    assert!(harness.state().flexible_window().is_some());
    harness.key_press(egui::Key::Escape);
    settle(&mut harness);
    assert!(
        harness.state().flexible_window().is_none(),
        "Escape closes the flexible window"
    );
    assert!(
        harness.state().identify_window().is_some(),
        "one window per Escape"
    );
    harness.key_press(egui::Key::Escape);
    settle(&mut harness);
    assert!(harness.state().identify_window().is_none());
}
