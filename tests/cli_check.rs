//! `check` on the command line: every preset passes its expected metrics, a moved metric fails
//! until it is blessed again, and every scenario a command writes after changing one (auto-tuned,
//! fastest move, identified, a report's) passes its own check under a name that says what
//! changed.

#[path = "common/cli.rs"]
mod cli;

use cli::{run, stderr, stdout};

#[test]
fn check_passes_on_the_presets_and_fails_when_a_metric_moves() {
    let o = run(&["check", "presets"]);
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    assert_eq!(
        stdout(&o).matches(": ok (").count(),
        pfc_workbench::engine::scenario::presets::BUILTIN.len(),
        "every preset carries expectations: {}",
        stdout(&o)
    );

    let dir = tempfile::tempdir().expect("tempdir");
    let moved = dir.path().join("moved.ron");
    let text = std::fs::read_to_string("presets/cascaded_pfc.ron").expect("preset");
    std::fs::write(&moved, text.replace("m2_kg: 20.0", "m2_kg: 26.0")).expect("write");
    let o = run(&["check", moved.to_str().expect("utf-8")]);
    assert_eq!(o.status.code(), Some(1), "a moved metric fails the check");
    assert!(
        stdout(&o).contains("FAILED") && stdout(&o).contains("expected"),
        "{}",
        stdout(&o)
    );

    let o = run(&["check", "--bless", moved.to_str().expect("utf-8")]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        run(&["check", moved.to_str().expect("utf-8")])
            .status
            .success(),
        "blessed values pass"
    );
}

/// `check` on `file` passes (exit 0) and says how many metrics it checked, and the file's name
/// ends with `(change)`.
fn passes_its_own_check(file: &std::path::Path, change: &str) {
    let text = std::fs::read_to_string(file).expect("written");
    assert!(
        text.contains(&format!("({change})\"")),
        "the name says what changed ({change}):\n{}",
        text.lines().nth(2).unwrap_or_default()
    );
    let o = run(&["check", file.to_str().expect("utf-8")]);
    assert!(
        o.status.success() && stdout(&o).contains(": ok ("),
        "{} passes its own check: {}{}",
        file.display(),
        stdout(&o),
        stderr(&o)
    );
}

/// Every command that writes a scenario after changing it writes one that passes its own
/// `check`: its expected metrics re-blessed from what it wrote, its name saying what changed (or,
/// with `--drop-expected`, no expected metrics).
#[test]
fn every_scenario_a_command_writes_after_a_change_passes_its_own_check() {
    let dir = tempfile::tempdir().expect("tempdir");
    let at = |name: &str| dir.path().join(name);
    let fresh = |name: &str| {
        let file = at(name);
        std::fs::copy("presets/cascaded_pfc.ron", &file).expect("copy");
        file
    };
    let s = |p: &std::path::Path| p.to_str().expect("utf-8").to_owned();
    let source = s(&fresh("source.ron"));

    let tuned = at("tuned.ron");
    let o = run(&["autotune", &source, "--out", &s(&tuned)]);
    assert!(o.status.success(), "{}", stderr(&o));
    passes_its_own_check(&tuned, "auto-tuned");

    let fastest = at("fastest.ron");
    let o = run(&[
        "autotune",
        &source,
        "--move",
        "--strategy",
        "cascaded_pfc",
        "--suppressors",
        "jerk",
        "--restarts",
        "0",
        "--out",
        &s(&fastest),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    passes_its_own_check(&fastest, "fastest move");

    let mv = s(&at("move.csv"));
    assert!(
        run(&["simulate", "cascaded_pfc", "--csv", &mv])
            .status
            .success()
    );
    let rigid = fresh("rigid.ron");
    let o = run(&["identify", &mv, "--count-m", "1e-6", "--apply", &s(&rigid)]);
    assert!(o.status.success(), "{}", stderr(&o));
    passes_its_own_check(&rigid, "rigid model identified");

    let record = s(&at("record.csv"));
    let o = run(&["excite", "cascaded_pfc", "--simulate", "--out", &record]);
    assert!(o.status.success(), "{}", stderr(&o));
    let flexible = fresh("flexible.ron");
    let o = run(&["identify", "--flexible", &record, "--apply", &s(&flexible)]);
    assert!(o.status.success(), "{}", stderr(&o));
    passes_its_own_check(&flexible, "flexible model identified");

    let report = at("report");
    let o = run(&[
        "report",
        &source,
        "--set",
        "plant.m2_kg=25",
        "--strategies",
        "cascaded_pfc",
        "--out",
        &s(&report),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    passes_its_own_check(&report.join("scenario.ron"), "set plant.m2_kg=25");

    let dropped = at("dropped.ron");
    let o = run(&[
        "autotune",
        &source,
        "--drop-expected",
        "--out",
        &s(&dropped),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&["check", &s(&dropped)]);
    assert!(
        o.status.success() && stdout(&o).contains("no expected metrics"),
        "--drop-expected writes none: {}",
        stdout(&o)
    );
}
