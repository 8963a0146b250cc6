//! Behaviour tests of the time plots, the scorecard's notes and the study tabs' results,
//! headless and without GPU (egui_kittest): the settling window, the shared legend (a strategy
//! toggled or a measured trace imported adds its row) and the pinned runs, the empty view, the
//! hover read-out at the pointer's time and the plain wheel that leaves a plot as it was, the
//! envelope's limits and cancel, the auto-tuner's wording and its Accept.

mod common;
#[path = "common/tabs.rs"]
mod tabs;

use common::{harness, harness_with, settle};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable as _};
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::studies::{COST_EXPLAINED, Sampling};
use pfc_workbench::gui::command::Study;
use pfc_workbench::gui::persisted::{LoadView, MainTab, MotorView, TimeWindow, ViewState};
use pfc_workbench::gui::{Command, PersistedState, WorkbenchApp};
use tabs::{open_tab, settle_all};

fn with_view(view: ViewState) -> Harness<'static, WorkbenchApp> {
    harness_with(PersistedState {
        view,
        ..PersistedState::default()
    })
}

/// The legend entries labelled `label` (the legend stands above the plots, once).
fn legend_entries(harness: &Harness<'static, WorkbenchApp>, label: &str) -> usize {
    harness
        .query_all_by_role_and_label(Role::ListItem, label)
        .count()
}

#[test]
fn the_settling_window_fits_the_axes_to_what_follows_the_move_and_is_remembered() {
    let mut harness = with_view(ViewState {
        load: LoadView::ToTarget,
        ..ViewState::default()
    });
    let whole = harness.state().plots().value_ranges()[1].expect("the load plot is drawn");
    harness.get_by_label("settling").click();
    harness.run();
    harness.run();
    let runs = harness.state().runs().expect("the runs arrived");
    let move_end = runs.results[0].metrics.trajectory_duration_s;
    let last = *runs.results[0].traces.t_s.last().expect("samples");
    let tolerance_mm = runs.scenario.get().spec.motor_window_m * 1e3;
    let [t0, t1] = harness.state().plots().time_ranges()[1].expect("drawn");
    assert!(
        t0 > 0.5 * move_end && t0 < move_end && (t1 - last).abs() < 1e-6 * last,
        "the window runs from just before the move's end ({move_end} s) to the end ({last} s): \
         {t0}..{t1}"
    );
    let [y0, y1] = harness.state().plots().value_ranges()[1].expect("drawn");
    assert!(
        y0 < -tolerance_mm && y1 > tolerance_mm,
        "the ±{tolerance_mm} mm band is in view: {y0}..{y1}"
    );
    assert!(
        (y1 - y0) < 0.1 * (whole[1] - whole[0]),
        "the values are fitted to the settling, not to the whole {whole:?} mm move: {y0}..{y1}"
    );
    let ranges = harness.state().plots().time_ranges();
    assert!(
        ranges.iter().all(|r| *r == ranges[1]),
        "the three plots share the window: {ranges:?}"
    );
    let stored = harness.state().persisted().to_stored();
    let (restored, message) = PersistedState::from_stored(Some(&stored));
    assert_eq!(message, None, "the state reads back");
    assert_eq!(
        restored.view.window,
        TimeWindow::Settling,
        "the window is remembered with the view"
    );
}

#[test]
fn with_no_strategy_shown_the_plots_keep_one_time_axis_and_say_so() {
    let harness = with_view(ViewState {
        visible: Vec::new(),
        ..ViewState::default()
    });
    assert!(
        harness
            .query_all_by_label("No strategy is shown: switch one on in the toolbar.")
            .count()
            >= 2,
        "the plots and the scorecard say that no strategy is shown"
    );
    let runs = harness.state().runs().expect("the runs arrived");
    let last = *runs.results[0].traces.t_s.last().expect("samples");
    let ranges = harness.state().plots().time_ranges();
    for range in ranges {
        let [t0, t1] = range.expect("each plot is drawn");
        assert!(
            t0 <= 0.0 && t1 >= last,
            "each plot spans the run 0..{last} s: {t0}..{t1}"
        );
        assert_eq!(range, ranges[0], "the three time axes stay linked");
    }
}

#[test]
fn the_scorecard_counts_the_runs_the_engine_made() {
    let harness = harness();
    let runs = harness.state().runs().expect("the runs arrived");
    let made = runs.results.len();
    assert_eq!(
        harness
            .query_all_by_label_contains(&format!("Engine time for the {made} runs:"))
            .count(),
        1,
        "the note counts the {made} runs made"
    );
}

#[test]
fn pinning_draws_only_the_strategies_that_changed_under_one_legend() {
    let mut harness = harness();
    harness.state_mut().queue(Command::Pin);
    settle(&mut harness);
    for &s in Strategy::ALL {
        assert_eq!(
            legend_entries(&harness, &format!("{} (pinned)", s.label())),
            0,
            "nothing has changed yet, so {} shows no pinned run",
            s.label()
        );
    }
    let mut edited = harness.state().scenario().clone();
    edited.tuning.cascaded.speed.clrt_s *= 1.5;
    harness.state_mut().queue(Command::Edit {
        scenario: Box::new(edited),
        group: None,
    });
    settle(&mut harness);
    for &s in Strategy::ALL {
        let expected = usize::from(s == Strategy::CascadedPfc);
        assert_eq!(
            legend_entries(&harness, &format!("{} (pinned)", s.label())),
            expected,
            "only the changed cascaded PFC shows its pinned run, once ({})",
            s.label()
        );
    }
    let x: Vec<f32> = Strategy::ALL
        .iter()
        .map(|s| {
            let entries: Vec<_> = harness
                .query_all_by_role_and_label(Role::ListItem, s.label())
                .collect();
            assert_eq!(entries.len(), 1, "one legend entry for {}", s.label());
            entries[0].rect().left()
        })
        .collect();
    assert!(
        x.windows(2).all(|w| w[0] < w[1]),
        "the legend lists the strategies in the toolbar's order: {x:?}"
    );
}

#[test]
fn toggling_a_strategy_adds_its_legend_row() {
    let view = ViewState {
        visible: vec![Strategy::CascadedPfc],
        ..ViewState::default()
    };
    let mut harness = harness_with(PersistedState {
        view,
        ..PersistedState::default()
    });
    assert_eq!(legend_entries(&harness, "PFC"), 0, "PFC is hidden at first");
    assert_eq!(
        legend_entries(&harness, "Cascaded PFC"),
        1,
        "one legend row above the three plots"
    );
    harness.get_by_role_and_label(Role::Button, "PFC").click();
    harness.run();
    assert_eq!(
        legend_entries(&harness, "PFC"),
        1,
        "PFC now has a legend row"
    );
    harness.get_by_role_and_label(Role::Button, "PFC").click();
    harness.run();
    assert_eq!(
        legend_entries(&harness, "PFC"),
        0,
        "and hiding it removes them"
    );
}

/// Writes the tuned strategy's simulated traces as a scope CSV (the engine's own column names).
fn simulated_scope_csv(harness: &Harness<'static, WorkbenchApp>, path: &std::path::Path) {
    let runs = harness.state().runs().expect("the runs arrived");
    let strategy = harness.state().scenario().strategy;
    let csv = runs
        .result(strategy)
        .expect("the tuned strategy ran")
        .traces
        .to_csv();
    std::fs::write(path, csv).expect("write the scope CSV");
}

#[test]
fn an_imported_trace_is_overlaid_in_the_three_plots_and_its_mapping_remembered() {
    let mut harness = harness();
    let dir = tempfile::tempdir().expect("a temporary directory");
    let path = dir.path().join("scope.csv");
    simulated_scope_csv(&harness, &path);
    harness
        .state_mut()
        .queue(Command::ImportMeasured(path.clone()));
    harness.run();
    assert_eq!(legend_entries(&harness, "measured"), 0, "not overlaid yet");
    harness.get_by_label("Overlay measured trace").click();
    harness.run();
    assert_eq!(
        legend_entries(&harness, "measured"),
        1,
        "the measured trace has a legend row"
    );
    let persisted = harness.state().persisted();
    assert_eq!(
        persisted.measured_mappings.len(),
        1,
        "the mapping is remembered for this header"
    );

    // A bad cell: the engine's line and column are shown, the overlay is left as it was.
    let before = harness.state().measured().map(|m| m.id);
    let bad = dir.path().join("bad.csv");
    let text = std::fs::read_to_string(&path).expect("read back");
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    lines[2] = lines[2].replacen(|c: char| c.is_ascii_digit(), "x", 1);
    std::fs::write(&bad, lines.join("\n")).expect("write the bad CSV");
    harness.state_mut().queue(Command::ImportMeasured(bad));
    harness.run();
    harness.get_by_label("Overlay measured trace").click();
    harness.run();
    assert!(
        harness
            .query_all_by_label_contains("line 3, column")
            .count()
            >= 1,
        "the engine's line and column are shown"
    );
    assert_eq!(
        harness.state().measured().map(|m| m.id),
        before,
        "the overlay is unchanged"
    );
}

#[test]
fn an_envelope_case_count_above_the_maximum_says_so_and_runs_the_maximum() {
    let mut harness = harness();
    open_tab(&mut harness, MainTab::Envelope);
    harness.state_mut().tabs_mut().envelope.settings.cases = 6000;
    harness.run();
    harness.get_by_label("6000 is above the maximum: 5000 cases will run");
    assert_eq!(
        harness.state_mut().tabs_mut().envelope.settings.sampling(),
        Sampling::Random {
            cases: 5000,
            seed: 1
        },
        "the envelope runs the maximum"
    );
}

#[test]
fn a_cancelled_envelope_says_how_far_it_got_and_keeps_what_it_computed() {
    let mut harness = harness();
    open_tab(&mut harness, MainTab::Envelope);
    harness.state_mut().tabs_mut().envelope.settings.cases = 5000;
    harness.get_by_label("Run envelope").click();
    harness.run_ok();
    harness
        .state_mut()
        .queue(Command::CancelStudy(Study::Envelope));
    settle_all(&mut harness);
    let (cases, requested, cancelled) = harness
        .state()
        .tabs()
        .envelope
        .worker
        .result
        .as_ref()
        .and_then(|o| o.envelope.as_ref().ok())
        .map(|e| (e.cases, e.requested, e.cancelled))
        .expect("the partial envelope is kept");
    assert!(cancelled && cases < requested, "{cases} of {requested} ran");
    harness.get_by_label_contains(&format!("Cancelled after {cases} of 5000 cases"));
    harness.get_by_label("worst case");
}

#[test]
fn the_envelopes_nominal_overshoot_over_the_spec_is_flagged_as_in_the_scorecard() {
    let mut harness = harness();
    let mut strict = harness.state().scenario().clone();
    strict.spec.overshoot_limit_m = 0.0;
    harness.state_mut().queue(Command::Edit {
        scenario: Box::new(strict),
        group: None,
    });
    settle(&mut harness);
    let strategy = harness.state().scenario().strategy;
    let nominal = harness
        .state()
        .runs()
        .and_then(|r| r.result(strategy))
        .map(|r| r.metrics.clone())
        .expect("the tuned strategy ran");
    assert!(
        !nominal.overshoot_within_spec,
        "a zero specification is exceeded"
    );
    open_tab(&mut harness, MainTab::Envelope);
    harness.state_mut().tabs_mut().envelope.settings.cases = 4;
    harness.get_by_label("Run envelope").click();
    settle_all(&mut harness);
    assert_eq!(
        harness.query_all_by_label_contains("> spec").count(),
        1,
        "the nominal overshoot says it exceeds the specification (in red)"
    );
}

#[test]
fn auto_tune_results_speak_as_the_sliders_and_stay_after_accept() {
    let mut harness = harness();
    open_tab(&mut harness, MainTab::AutoTune);
    harness
        .state_mut()
        .tabs_mut()
        .autotune
        .settings
        .ringing_bound_m = Some(1.5e-4);
    let labels = |harness: &Harness<'static, WorkbenchApp>, label: &str| {
        harness
            .query_all_by_role_and_label(Role::Label, label)
            .count()
    };
    // The slider's own label, before the table has one.
    let sliders = labels(&harness, "position-loop CLRT");
    harness.get_by_label("Run auto-tune").click();
    settle_all(&mut harness);
    let start = harness.state().scenario().tuning.cascaded.position.clrt_s;
    assert_eq!(
        labels(&harness, "position-loop CLRT"),
        sliders + 1,
        "the changes name the position loop's rise time as its slider does"
    );
    harness.get_by_role_and_label(Role::Label, "CLRT (speed loop)");
    assert!(
        labels(&harness, &format!("{:.2} ms", start * 1e3)) >= 1,
        "its start in ms, as the slider shows it"
    );
    let paths: Vec<String> = harness
        .query_all_by_role_and_label(Role::Label, "tuning.cascaded.position.clrt_s")
        .chain(harness.query_all_by_role_and_label(Role::Label, "tuning.cascaded.speed.clrt_s"))
        .map(|n| format!("{n:?}"))
        .collect();
    assert!(paths.is_empty(), "no field path is shown: {paths:?}");
    harness.get_by_label(COST_EXPLAINED);
    harness.get_by_label("Accept").click();
    settle(&mut harness);
    harness.get_by_label("before, worst case");
    harness.get_by_label("after, nominal");
    harness.get_by_label_contains("Accepted: the scenario holds the tuned values");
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
