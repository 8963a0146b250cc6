//! The exit codes of the command line's studies (docs/command-line.md, "Exit codes"): 0 when the
//! result meets what was asked, 1 when the search ran but nothing meets the constraints (nothing
//! written unless `--write-anyway`, and then named so, the file still passing `check`), 2 for bad
//! input, among which a move longer than a study can run, refused up front with the message
//! `simulate` gives. Each search runs on the nominal plant without restarts, in well under a
//! second.

#[path = "common/cli.rs"]
mod cli;

use std::path::Path;

use cli::{run, stderr, stdout};
use pfc_workbench::engine::scenario::Scenario;

/// A ringing bound of 1 nm, which no tuning of a preset's axis meets (its ringing is microns).
const UNREACHABLE: &str = "spec.ringing_bound_m=1e-9";

/// The name of the scenario in the file `path`, which loads and checks.
fn name_in(path: &Path) -> String {
    Scenario::load(path)
        .expect("the written scenario loads and checks")
        .get()
        .name
        .clone()
}

/// Asserts that `o` ended with `code`, showing what it printed otherwise.
fn exits(o: &std::process::Output, code: i32) {
    assert_eq!(o.status.code(), Some(code), "{}{}", stdout(o), stderr(o));
}

/// Asserts that the scenario file `path` passes `check`: exit code 0, its expected metrics met.
fn passes_check(path: &Path) {
    let checked = run(&["check", path.to_str().expect("utf-8 path")]);
    exits(&checked, 0);
    // The industrial preset carries expected metrics: re-blessed from the tuning written.
    assert!(stdout(&checked).contains(": ok ("), "{}", stdout(&checked));
}

/// The quick nominal search of `preset` (`extra` appended), writing to `out`.
fn autotune(preset: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    let out = out.to_str().expect("utf-8 path");
    let args = [
        &[
            "autotune",
            preset,
            "--nominal",
            "--restarts",
            "0",
            "--out",
            out,
        ],
        extra,
    ]
    .concat();
    run(&args)
}

#[test]
fn an_autotune_within_the_constraints_exits_0_and_writes_the_tuning_named_auto_tuned() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("tuned.ron");
    let o = autotune("industrial", &out, &["--ringing-bound-m", "1e-4"]);
    exits(&o, 0);
    assert!(
        stdout(&o).contains("the result meets the constraints"),
        "{}",
        stdout(&o)
    );
    assert!(name_in(&out).ends_with("(auto-tuned)"), "{}", name_in(&out));
}

#[test]
fn an_autotune_that_meets_no_constraint_exits_1_and_writes_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("tuned.ron");
    let o = autotune("industrial", &out, &["--set", UNREACHABLE]);
    exits(&o, 1);
    let text = stdout(&o);
    assert!(
        text.contains("the result violates a constraint")
            && text.contains(&format!(
                "{} not written: no result meets the constraints (--write-anyway writes it, named so)",
                out.display()
            )),
        "{text}"
    );
    assert!(!out.exists(), "nothing written");
    // As JSON: the same verdict, and no file.
    let o = autotune("industrial", &out, &["--set", UNREACHABLE, "--json"]);
    exits(&o, 1);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    assert_eq!(v["meets_constraints"], false, "{v}");
    assert_eq!(v["written"], serde_json::Value::Null, "{v}");
    assert!(!out.exists(), "nothing written");
}

#[test]
fn write_anyway_writes_the_tuning_named_outside_the_constraints_and_it_passes_check() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("tuned.ron");
    let o = autotune(
        "industrial",
        &out,
        &["--set", UNREACHABLE, "--write-anyway"],
    );
    exits(&o, 1);
    assert!(
        stdout(&o).contains(
            "(--write-anyway), its name saying \"(auto-tuned, outside the constraints)\""
        ),
        "{}",
        stdout(&o)
    );
    assert_eq!(
        name_in(&out),
        "Industrial P/PI, paper tuning (auto-tuned, outside the constraints)"
    );
    passes_check(&out);
}

#[test]
fn the_fastest_move_table_exits_1_when_no_move_meets_the_constraints() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("fast.ron");
    let co_design = [
        "--move",
        "--strategy",
        "industrial",
        "--suppressors",
        "none",
    ];
    let o = autotune(
        "industrial",
        &out,
        &[&co_design[..], &["--set", UNREACHABLE]].concat(),
    );
    exits(&o, 1);
    assert!(
        stdout(&o).contains("violates a constraint"),
        "{}",
        stdout(&o)
    );
    assert!(!out.exists(), "nothing written");
    let o = autotune(
        "industrial",
        &out,
        &[&co_design[..], &["--set", UNREACHABLE, "--write-anyway"]].concat(),
    );
    exits(&o, 1);
    assert!(
        name_in(&out).ends_with("(fastest move, outside the constraints)"),
        "{}",
        name_in(&out)
    );
    passes_check(&out);
    // Within the constraints the table exits 0 and writes the move.
    std::fs::remove_file(&out).expect("remove");
    let o = autotune(
        "industrial",
        &out,
        &[&co_design[..], &["--ringing-bound-m", "1e-3"]].concat(),
    );
    exits(&o, 0);
    assert!(
        name_in(&out).ends_with("(fastest move)"),
        "{}",
        name_in(&out)
    );
}

#[test]
fn bad_input_to_autotune_exits_2_with_one_line_and_writes_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("tuned.ron");
    for (args, says) in [
        (
            vec!["--set", "spec.ringing_bound_m=abc"],
            "spec.ringing_bound_m",
        ),
        (vec!["--set", "spec.ringing_bound_m=-1"], "out of range"),
        (vec!["--strategy", "fastest"], "unknown strategy `fastest`"),
        (vec!["--write-anyways"], "--write-anyways"),
    ] {
        let o = autotune("industrial", &out, &args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
        assert!(!out.exists(), "{args:?}: nothing written");
    }
    // --write-anyway needs a file to write.
    let o = run(&["autotune", "industrial", "--nominal", "--write-anyway"]);
    exits(&o, 2);
    assert!(stderr(&o).contains("--out"), "{}", stderr(&o));
}

/// 1.3 m at 5 mm/s: a legal move of 260 s, 522 317 samples at 0.5 ms, more than the 5·10⁵ a
/// study keeps.
const LONG: [&str; 4] = [
    "--set",
    "trajectory.stroke_m=1.3",
    "--set",
    "trajectory.max_velocity_m_per_s=0.005",
];

/// A map of strokes alone: no payload, the industrial cascade on the bang-bang-jerk move of the
/// preset (so that a cell's move is the scenario's), the nominal plant.
const ONE_COLUMN: [&str; 7] = [
    "--nominal",
    "--payloads",
    "0..0:1",
    "--strategies",
    "industrial",
    "--profiles",
    "jerk",
];

#[test]
fn every_study_refuses_a_move_beyond_its_run_limit_up_front_with_simulates_message() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = dir.path().join("traces.csv");
    let simulated = run(&[
        &["simulate", "pfc"],
        &LONG[..],
        &["--csv", csv.to_str().expect("utf-8 path")],
    ]
    .concat());
    assert_eq!(simulated.status.code(), Some(2), "{}", stderr(&simulated));
    let message = stderr(&simulated);
    assert!(
        message
            .starts_with("error: the run needs 522317 samples, more than the 500000 allowed here")
            && message.contains("trajectory.stroke_m = 1.3 m"),
        "{message}"
    );
    let out = dir.path().join("tuned.ron");
    let out = out.to_str().expect("utf-8 path");
    let studies: [&[&str]; 9] = [
        &["autotune", "pfc", "--nominal", "--restarts", "0"],
        &[
            "autotune",
            "pfc",
            "--nominal",
            "--restarts",
            "0",
            "--out",
            out,
        ],
        &[
            "autotune",
            "pfc",
            "--nominal",
            "--restarts",
            "0",
            "--move",
            "--strategy",
            "pfc",
        ],
        &[&["map", "pfc", "--strokes", "1.3..1.3:1"], &ONE_COLUMN[..]].concat(),
        &["compare", "pfc"],
        &["envelope", "pfc", "--cases", "2"],
        &["jerk", "pfc", "--steps", "2"],
        &["shapers", "pfc"],
        &["autotune", "pfc", "--json"],
    ];
    for study in studies {
        let o = run(&[study, &LONG[..]].concat());
        assert_eq!(o.status.code(), Some(2), "{study:?}: {}", stdout(&o));
        assert_eq!(stderr(&o), message, "{study:?}: simulate's message");
        assert!(o.stdout.is_empty(), "{study:?}: nothing on standard output");
    }
    assert!(!Path::new(out).exists(), "nothing written");
    // Streamed, without traces, simulate runs the move (its limit is 10⁷ samples).
    let o = run(&[&["simulate", "pfc"], &LONG[..]].concat());
    exits(&o, 0);
}

/// The map's longest stroke, 1.3 m spaced logarithmically from 1 cm, is 1.2999… m.
#[test]
fn a_map_refuses_any_cell_whose_move_is_too_long_even_when_the_scenarios_own_move_is_short() {
    let o = run(&[
        &[
            "map",
            "pfc",
            "--set",
            "trajectory.max_velocity_m_per_s=0.005",
            "--strokes",
            "0.01..1.3:3",
        ],
        &ONE_COLUMN[..],
    ]
    .concat());
    assert_eq!(o.status.code(), Some(2), "{}", stdout(&o));
    assert!(
        stderr(&o).starts_with("error: the run needs 522317 samples, more than the 500000 allowed")
            && stderr(&o).contains("(trajectory.stroke_m = 1.29"),
        "{}",
        stderr(&o)
    );
}
