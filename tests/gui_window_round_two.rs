//! Behaviour tests of what the window does at every size and what it acknowledges, headless and
//! without GPU (egui_kittest): an action that changes nothing adds no undo step, the plots' hover
//! read-out shows each trace's value at the pointer's time, the layout fits the minimum and a
//! large window, the move map's cells say what they hold and set, and messages expire.

mod common;
#[path = "common/tabs.rs"]
mod tabs;

use common::{harness, settle};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable as _};
use pfc_workbench::gui::persisted::{MainTab, MotorView, ViewState};
use pfc_workbench::gui::{Command, PersistedState, WorkbenchApp};
use tabs::{open_tab, settle_all};

fn message(harness: &Harness<'static, WorkbenchApp>) -> String {
    harness
        .state()
        .message()
        .map(|m| m.text.clone())
        .unwrap_or_default()
}

#[test]
fn an_edit_that_changes_nothing_adds_no_undo_step() {
    let mut harness = harness();
    let same = harness.state().scenario().clone();
    harness.state_mut().queue(Command::Edit {
        scenario: Box::new(same),
        group: None,
    });
    settle(&mut harness);
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    settle(&mut harness);
    assert_eq!(
        message(&harness),
        "Nothing to undo.",
        "an edit to the same values is no step to undo"
    );
}

#[test]
fn accept_is_disabled_once_applied_and_one_undo_reverts_the_tuning() {
    let mut harness = harness();
    let before = harness.state().scenario().clone();
    open_tab(&mut harness, MainTab::AutoTune);
    harness
        .state_mut()
        .tabs_mut()
        .autotune
        .settings
        .ringing_bound_m = Some(1.5e-4);
    harness.get_by_label("Run auto-tune").click();
    settle_all(&mut harness);
    harness
        .get_by_role_and_label(Role::Button, "Accept")
        .click();
    settle(&mut harness);
    assert_ne!(
        harness.state().scenario().tuning,
        before.tuning,
        "Accept applies the tuned values"
    );
    assert!(
        harness
            .get_by_role_and_label(Role::Button, "Accept")
            .accesskit_node()
            .is_disabled(),
        "Accept is disabled once its result is applied"
    );
    // A second Accept (a queued click) changes nothing and adds no step.
    let tuned = harness.state().scenario().clone();
    harness
        .state_mut()
        .queue(Command::AcceptTuning(Box::new(tuned)));
    settle(&mut harness);
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &before,
        "one Ctrl+Z reverts the tuning"
    );
}

/// The value after "`name`: " in the read-out `text`, in its unit.
fn read_value(text: &str, name: &str) -> Option<f64> {
    text.lines()
        .find_map(|l| l.strip_prefix(&format!("{name}: ")))
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|v| v.replace('\u{2212}', "-").parse().ok())
}

#[test]
fn the_hover_read_out_shows_each_traces_value_at_the_pointers_time_not_its_height() {
    let mut harness = common::harness_with(PersistedState {
        view: ViewState {
            motor: MotorView::Error,
            ..ViewState::default()
        },
        ..PersistedState::default()
    });
    let frame = harness.state().plots().frames()[0].expect("the motor plot is drawn");
    let [t0, t1] = harness.state().plots().time_ranges()[0].expect("drawn");
    let runs = harness.state().runs().expect("the runs arrived");
    let strategy = runs.scenario.get().strategy;
    let move_end = runs.results[0].metrics.trajectory_duration_s;
    let traces = runs
        .result(strategy)
        .expect("the tuned strategy ran")
        .traces
        .clone();
    // Half-way through the move, near the top of the plot: far above the error trace.
    let t = 0.5 * move_end;
    let x = frame.left() + ((t - t0) / (t1 - t0)) as f32 * frame.width();
    harness.hover_at(egui::pos2(x, frame.top() + 4.0));
    harness.run();
    let text = harness
        .query_all_by_label_contains(" at t = ")
        .find_map(|n| n.value())
        .expect("the read-out is shown");
    let shown_t: f64 = text
        .split(" at t = ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .expect("the read-out names its time");
    assert!(
        (shown_t - t).abs() < 0.02 * move_end,
        "the read-out is at the pointer's time {t} s: {text}"
    );
    let n = traces.t_s.partition_point(|&x| x < shown_t);
    let expected = traces.tracking_error_m(n) * 1e3;
    let shown = read_value(&text, strategy.label()).expect("the tuned strategy's value is shown");
    let [y0, y1] = harness.state().plots().value_ranges()[0].expect("drawn");
    assert!(
        (shown - expected).abs() < 0.01 * (y1 - y0),
        "the read-out shows the trace's {expected} mm at {shown_t} s, not the pointer's \
         height near {y1} mm: {text}"
    );
}

/// The window at `size` on the default state, its first runs shown.
fn harness_at(size: [f32; 2]) -> Harness<'static, WorkbenchApp> {
    let app = WorkbenchApp::new(PersistedState::default(), None);
    let mut harness = Harness::builder()
        .with_size(size)
        .with_max_steps(12)
        .build_ui_state(|ui, app: &mut WorkbenchApp| app.frame(ui), app);
    settle(&mut harness);
    harness
}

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
    let mut harness = harness_at(size);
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
    let harness = harness_at(size);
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
fn a_map_cell_shows_its_stroke_payload_and_value_and_a_click_says_what_it_set() {
    use pfc_workbench::engine::control::strategy::Strategy;
    use pfc_workbench::engine::studies::map::{self, MapConfig};
    use pfc_workbench::gui::map::MapView;
    let mut harness = harness();
    let before = harness.state().scenario().clone();
    open_tab(&mut harness, MainTab::Maps);
    let config = MapConfig {
        strokes_m: map::logarithmic(2e-3, 0.9, 4),
        payloads_kg: map::linear(0.0, 20.0, 3),
        ..MapConfig::of(&before)
    };
    harness.state_mut().queue(Command::RunMap(config.clone()));
    harness.state_mut().tabs_mut().map.settings.view = MapView::Strategy(Strategy::CascadedPfc);
    settle_all(&mut harness);
    let plants = before.uncertainty.cases();
    harness.get_by_label_contains(&format!(
        "12 cells × 4 strategies × 2 profiles = {} runs, each the worst of {plants} plants",
        config.cells()
    ));
    let map = harness
        .get_by_role_and_label(Role::Image, "move map")
        .rect();
    harness.hover_at(map.center());
    harness.run();
    let readout = harness
        .query_all_by_label_contains("click to open this cell")
        .find_map(|n| n.value())
        .expect("hovering a cell shows its read-out");
    assert!(
        readout.contains("stroke ") && readout.contains("payload ") && readout.contains(" s"),
        "the read-out names the cell's stroke, payload and value: {readout}"
    );
    harness
        .get_by_role_and_label(Role::Image, "move map")
        .click();
    settle_all(&mut harness);
    let opened = harness.state().scenario().clone();
    assert_ne!(opened, before, "the click opened the cell");
    assert!(
        message(&harness).starts_with("Opened the map's cell: stroke "),
        "the click says what it set: {}",
        message(&harness)
    );
    assert_eq!(
        harness
            .query_all_by_label_contains("has changed since this map ran")
            .count(),
        0,
        "a cell of the map does not make the map stale"
    );
    harness
        .get_by_role_and_label(Role::Image, "move map")
        .click();
    settle_all(&mut harness);
    assert_eq!(harness.state().scenario(), &opened, "the same cell again");
    assert!(
        message(&harness).starts_with("Nothing changed"),
        "a click that sets what is set says so: {}",
        message(&harness)
    );
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &before,
        "one undo goes back from the cell"
    );
}

#[test]
fn apply_to_plant_confirms_and_the_flexible_window_does_not_invite_applying_again() {
    let mut harness = harness();
    harness.state_mut().queue(Command::ShowIdentifyFlexible);
    settle(&mut harness);
    harness
        .get_by_role_and_label(Role::Button, "Apply to plant")
        .click();
    settle(&mut harness);
    settle(&mut harness);
    assert!(
        message(&harness).starts_with("Applied the identified flexible model to the plant"),
        "Apply to plant confirms in the status line: {}",
        message(&harness)
    );
    let applied = harness.state().scenario().clone();
    assert!(
        harness
            .get_by_role_and_label(Role::Button, "Apply to plant")
            .accesskit_node()
            .is_disabled(),
        "the window keeps the fit it applied: nothing more to apply"
    );
    harness.get_by_label_contains("Applied: the plant holds this fit");
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &applied,
        "the plant stays as applied"
    );
}

#[test]
fn undid_does_not_linger_through_a_later_run() {
    let mut harness = harness();
    harness
        .get_by_role_and_label(Role::Slider, "m2")
        .set_value_accesskit(40.0);
    settle(&mut harness);
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    settle(&mut harness);
    assert!(
        message(&harness).starts_with("Undid"),
        "{}",
        message(&harness)
    );
    open_tab(&mut harness, MainTab::Envelope);
    harness.get_by_label("Run envelope").click();
    settle_all(&mut harness);
    assert!(
        !message(&harness).starts_with("Undid"),
        "the undo's confirmation is retired by the next action: {}",
        message(&harness)
    );
}

#[test]
fn typed_garbage_says_it_is_not_a_number_and_which_value_stays() {
    let mut harness = harness();
    let before = harness.state().scenario().clone();
    harness
        .get_by_role_and_label(Role::SpinButton, "m2")
        .click();
    harness.run();
    harness
        .get_by_role_and_label(Role::SpinButton, "m2")
        .type_text("abc");
    harness.run();
    harness.key_press(egui::Key::Enter);
    settle(&mut harness);
    assert_eq!(harness.state().scenario(), &before, "nothing changes");
    harness.get_by_label("“abc” is not a number: m2 stays at 20 kg");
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

#[test]
fn an_edit_of_two_fields_is_named_in_the_singular_for_the_second() {
    let mut harness = harness();
    let mut edited = harness.state().scenario().clone();
    edited.plant.m1_kg += 1.0;
    edited.plant.m2_kg += 1.0;
    harness.state_mut().queue(Command::Edit {
        scenario: Box::new(edited),
        group: None,
    });
    settle(&mut harness);
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    settle(&mut harness);
    let text = message(&harness);
    assert!(
        text.contains("and 1 more field (") && !text.contains("1 more fields"),
        "one more field, singular: {text}"
    );
}

#[test]
fn the_plain_mouse_wheel_over_a_trace_plot_leaves_it_as_it_was() {
    let mut harness = common::harness();
    let frame = harness.state().plots().frames()[0].expect("the motor plot is drawn");
    let before = (
        harness.state().plots().time_ranges()[0],
        harness.state().plots().value_ranges()[0],
    );
    harness.hover_at(frame.center());
    harness.run();
    for _ in 0..5 {
        harness.event(egui::Event::MouseWheel {
            unit: egui::MouseWheelUnit::Point,
            delta: egui::vec2(0.0, -60.0),
            phase: egui::TouchPhase::Move,
            source: egui::MouseWheelSource::Unknown,
            modifiers: egui::Modifiers::NONE,
        });
        harness.run();
    }
    let after = (
        harness.state().plots().time_ranges()[0],
        harness.state().plots().value_ranges()[0],
    );
    assert_eq!(
        after, before,
        "the plain wheel neither pans nor zooms the plot"
    );
}
