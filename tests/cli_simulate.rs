//! `simulate` run as a user would, and the command line's front door: the JSON's metrics named
//! with their units, the CSV's header, presets and the embedded default scenario by name, bad
//! input refused with exit code 2 and one line naming what is wrong, a run too long to keep
//! refused for traces and streamed for metrics, and a reader that closes at once ending the
//! output quietly.

use std::process::{Command, Stdio};

#[path = "common/cli.rs"]
mod cli;
#[path = "common/refused.rs"]
mod refused;

use cli::{run, stderr, stdout};
use refused::refused;

#[test]
fn simulate_json_has_metrics_named_with_units() {
    let o = run(&["simulate", "cascaded_pfc", "--json", "--repeat", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    for key in [
        "cycle_time_s",
        "motor_overshoot_m",
        "load_ringing_m",
        "load_peak_deflection_after_move_m",
        "end_effector_ready_time_s",
        "cycle_time_first_entry_s",
        "peak_current_a",
        "wall_time_per_run_s",
    ] {
        assert!(v.get(key).is_some(), "key {key} in {v}");
    }
    assert_eq!(v["strategy"], "cascaded_pfc", "names the strategy");
}

#[test]
fn simulate_writes_csv_with_header() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = dir.path().join("t.csv");
    let o = run(&[
        "simulate",
        "presets/pfc.ron",
        "--set",
        "plant.m2_kg=32",
        "--csv",
        csv.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).expect("csv written");
    let header = text.lines().next().expect("header");
    for column in [
        "t_s",
        "ref_pos_m",
        "motor_pos_m",
        "load_pos_m",
        "motor_vel_m_s",
        "load_vel_m_s",
        "current_a",
    ] {
        assert!(
            header.split(',').any(|c| c == column),
            "column {column} in {header}"
        );
    }
    assert!(text.lines().count() > 1000, "one row per sample");
}

#[test]
fn bad_override_exits_2_with_one_line() {
    let o = run(&["simulate", "pfc", "--set", "plant.m1_kg=-1"]);
    assert_eq!(o.status.code(), Some(2), "bad input is exit code 2");
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(err.contains("plant.m1_kg = -1 is out of range"), "{err}");
}

#[test]
fn missing_file_exits_2() {
    let o = run(&["simulate", "no/such/file.ron"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("no/such/file.ron"), "names the file");
}

#[test]
fn an_unknown_preset_is_named_with_the_known_ones() {
    let known = "default, industrial, pfc, cascaded_pfc, composite_pfc, cascaded_pfc_following_speed_loop, gantry_two_modes";
    assert_eq!(
        refused(&["preset", "fuzzy"]),
        format!("error: no built-in preset `fuzzy` (known: {known})"),
        "not a parse error"
    );
    assert_eq!(
        refused(&["simulate", "fuzzy"]),
        format!("error: fuzzy: no such file or built-in preset (presets: {known})"),
        "neither a file nor a preset"
    );
}

#[test]
fn a_reader_that_closes_at_once_ends_the_output_quietly() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_pfc-workbench"))
        .arg("compare")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("binary starts");
    // Close the reading end before the comparison (sixteen runs) has printed anything.
    drop(child.stdout.take());
    let o = child.wait_with_output().expect("binary ends");
    let err = stderr(&o);
    assert!(!err.contains("panicked"), "no panic: {err}");
    assert!(err.is_empty(), "no error text: {err}");
    assert!(
        o.status.success(),
        "exits as the command did: {:?}",
        o.status
    );
}

/// 64 m at 1 mm/s asks for a 64 000 s run: it is refused at once, naming the fields that set the
/// horizon, and writes nothing; the metrics alone of a run too long to keep are scored without
/// keeping it.
#[test]
fn a_run_too_long_to_keep_is_refused_for_traces_and_streamed_for_metrics() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = dir.path().join("t.csv");
    let err = refused(&[
        "simulate",
        "cascaded_pfc",
        "--set",
        "trajectory.stroke_m=64",
        "--set",
        "trajectory.max_velocity_m_per_s=0.001",
        "--csv",
        csv.to_str().expect("utf-8"),
    ]);
    for field in [
        "trajectory.stroke_m",
        "trajectory.max_velocity_m_per_s",
        "simulation.settling_window_s",
        "simulation.sample_time_s",
    ] {
        assert!(err.contains(field), "{err} names {field}");
    }
    assert!(!csv.exists(), "no file written");
    let o = run(&[
        "simulate",
        "industrial",
        "--set",
        "trajectory.stroke_m=0.3",
        "--set",
        "trajectory.max_velocity_m_per_s=0.001",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    assert!(
        v["trajectory_duration_s"]
            .as_f64()
            .is_some_and(|t| t > 300.0),
        "a 300 s move, more samples than a traced run keeps: {v}"
    );
}

/// A speed loop's first-order model cannot be re-aligned: the refusal names the field.
#[test]
fn a_realigned_speed_model_is_refused_naming_the_field() {
    let message = refused(&[
        "simulate",
        "cascaded_pfc",
        "--set",
        "tuning.cascaded.speed.model=VelocityRealigned",
    ]);
    assert!(
        message.contains("tuning.cascaded.speed.model") && message.contains("Independent"),
        "{message}"
    );
    let o = run(&[
        "simulate",
        "pfc",
        "--set",
        "tuning.pfc.model=VelocityRealigned",
    ]);
    assert!(o.status.success(), "a position loop may: {}", stderr(&o));
}

/// The embedded default scenario is accepted by its name wherever a preset is: it is the
/// cascaded-PFC preset, and an unknown name lists it among the known ones.
#[test]
fn the_default_scenario_is_accepted_by_name_wherever_a_preset_is() {
    let by_name = run(&["simulate", "default", "--json"]);
    assert!(by_name.status.success(), "{}", stderr(&by_name));
    let by_key = run(&["simulate", "cascaded_pfc", "--json"]);
    assert_eq!(
        stdout(&by_name),
        stdout(&by_key),
        "default is the cascaded-PFC preset"
    );
    let preset = run(&["preset", "default"]);
    assert!(preset.status.success(), "{}", stderr(&preset));
    assert_eq!(
        stdout(&preset),
        stdout(&run(&["preset", "cascaded_pfc"])),
        "preset default prints it"
    );
    for args in [
        &["compare", "default"][..],
        &["stability", "default"],
        &["export", "default"],
        &["shapers", "default"],
    ] {
        let o = run(args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    }
    let o = run(&["simulate", "defualt"]);
    assert_eq!(o.status.code(), Some(2), "an unknown name is refused");
    assert!(
        stderr(&o).contains("default"),
        "the known names include default: {}",
        stderr(&o)
    );
}
