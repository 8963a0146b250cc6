//! `identify` (the rigid fit) on the command line, on a closed-loop record like a ball-screw
//! axis's that the test simulates and writes as a scope would (time, position, a command in A
//! with its force constant): the constant force and every bound in the text, the JSON's keys,
//! and `--apply` refusing a fit with warnings unless `--accept-warnings` confirms it.

#[path = "common/cli.rs"]
mod cli;
#[path = "common/refused.rs"]
mod refused;
#[path = "common/rigid_axis.rs"]
mod rigid_axis;

use cli::{run, stderr, stdout};
use refused::refused;
use rigid_axis::ball_screw;

/// The force constant the record's command is written with \[N/A].
const KF: f64 = 35.15;

/// Writes the ball-screw-like record (`sign` times its position) as `t_s,motor_pos_m,current_a`.
fn write_record(path: &std::path::Path, sign: f64) {
    let (t, x, f) = ball_screw().record();
    let mut text = String::from("t_s,motor_pos_m,current_a\n");
    for ((t, x), f) in t.iter().zip(&x).zip(&f) {
        text.push_str(&format!("{t},{},{}\n", sign * x, f / KF));
    }
    std::fs::write(path, text).expect("write");
}

/// `identify CSV` with the record's force constant and encoder count, then `extra`.
fn identify_args(csv: &std::path::Path, extra: &[&str]) -> Vec<String> {
    let mut args: Vec<String> = [
        "identify",
        csv.to_str().expect("utf-8"),
        "--force-constant-n-per-a",
        &KF.to_string(),
        "--count-m",
        "1e-6",
    ]
    .iter()
    .map(|a| (*a).to_owned())
    .collect();
    args.extend(extra.iter().map(|a| (*a).to_owned()));
    args
}

fn identify(csv: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let args = identify_args(csv, extra);
    run(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

#[test]
fn identify_fits_the_constant_force_and_prints_every_figure_with_its_bound() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = dir.path().join("axis.csv");
    write_record(&csv, 1.0);
    let o = identify(&csv, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.starts_with("rigid model by inverse dynamics (filtered derivatives)"),
        "the method first: {text}"
    );
    for (name, unit) in [
        ("mass", "kg"),
        ("viscous friction", "N·s/m"),
        ("dry friction", "N"),
        ("constant force", "N"),
    ] {
        let line = text
            .lines()
            .find(|l| l.starts_with(name))
            .unwrap_or_else(|| panic!("a line for {name}: {text}"));
        assert!(
            line.contains(&format!(" {unit} ± ")) && line.contains(" %)"),
            "{name} with its unit and bound: {line}"
        );
    }
    assert!(
        text.contains("constant force      -3.1"),
        "f0 = -3.16 N: {text}"
    );
    assert!(text.contains("low-pass"), "the cut-off is stated: {text}");
    assert!(!text.contains("warning"), "no warning: {text}");
    assert!(!text.contains("NaN"), "no NaN: {text}");
    // The manual shows this very output.
    let manual = std::fs::read_to_string("docs/identification.md").expect("read the manual");
    assert!(
        manual.contains(&format!("```text\n{}```", text)),
        "docs/identification.md's rigid model shows the output as it is:\n{text}"
    );
}

#[test]
fn identify_json_holds_each_figure_its_bound_the_method_and_the_warnings() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = dir.path().join("axis.csv");
    write_record(&csv, -1.0);
    let o = identify(&csv, &["--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    assert_eq!(json["method"], "inverse-dynamics");
    let mass = json["mass_kg"]["value"].as_f64().expect("a mass");
    assert!((mass / 95.1 - 1.0).abs() < 0.03, "m = {mass}");
    for key in [
        "mass_kg",
        "viscous_friction_n_s_per_m",
        "dry_friction_n",
        "constant_force_n",
    ] {
        let b = json[key]["bound_95"].as_f64().expect("a bound");
        assert!(b > 0.0, "{key}'s bound {b}");
        assert!(json[key]["undetermined"].is_null(), "{key} is bounded");
    }
    assert_eq!(
        json["position_reversed"], true,
        "the record's sign is reversed"
    );
    assert_eq!(json["warnings"][0]["kind"], "reversed_position");
    assert!(
        json["warnings"][0]["message"]
            .as_str()
            .is_some_and(|m| m.contains("fitted with its sign reversed")),
        "{}",
        json["warnings"]
    );
    assert!(json["cutoff_hz"].as_f64().is_some(), "the cut-off");
}

#[test]
fn apply_refuses_a_fit_with_warnings_unless_they_are_accepted() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = dir.path().join("axis.csv");
    let scenario = dir.path().join("s.ron");
    write_record(&csv, 1.0);
    std::fs::copy("presets/pfc.ron", &scenario).expect("copy");
    let before = std::fs::read_to_string(&scenario).expect("read");
    let target = scenario.to_str().expect("utf-8");
    // Without f0 the record warns of the constant force it holds: not applied.
    let args = identify_args(&csv, &["--no-constant-force", "--apply", target]);
    let err = refused(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(
        err.contains(
            "the fit has warnings, so it is not applied (--accept-warnings applies it anyway)"
        ),
        "{err}"
    );
    assert!(err.contains("constant force"), "names the warning: {err}");
    assert_eq!(
        std::fs::read_to_string(&scenario).expect("read"),
        before,
        "the scenario is untouched"
    );
    let o = identify(
        &csv,
        &[
            "--no-constant-force",
            "--apply",
            target,
            "--accept-warnings",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("applied to the controller model"),
        "{}",
        stdout(&o)
    );
    assert!(
        std::fs::read_to_string(&scenario)
            .expect("read")
            .contains("mass_kg: 9"),
        "the mass was written"
    );
    // A fit without warnings is applied without being confirmed.
    std::fs::write(&scenario, &before).expect("restore");
    let o = identify(&csv, &["--apply", target]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_bad_cutoff_or_method_is_refused_by_name() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = dir.path().join("axis.csv");
    write_record(&csv, 1.0);
    for bad in ["0", "-3", "500"] {
        let flag = format!("--cutoff-hz={bad}");
        let args = identify_args(&csv, &[&flag]);
        let err = refused(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(
            err.contains(&format!(
                "cut-off {bad} Hz: it must be above 0 and at most 100 Hz"
            )),
            "{err}"
        );
    }
    let o = identify(&csv, &["--method", "guess"]);
    assert_eq!(o.status.code(), Some(2), "bad input");
    assert!(
        stderr(&o).contains("`guess` is none of auto, integrated, inverse-dynamics"),
        "{}",
        stderr(&o)
    );
}
