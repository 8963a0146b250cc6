//! `autotune` on the command line: the tuned scenario it writes meets the spec, by default over
//! the uncertainty set (nominal and worst-case scores reported, the result re-simulated on every
//! case of the set), and `--move` prints and writes the fastest move within the drive's limits.

#[path = "common/cli.rs"]
mod cli;

use cli::{run, stderr, stdout};

#[test]
fn autotune_move_prints_the_fastest_move_and_writes_it() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("fast.ron");
    let o = run(&[
        "autotune",
        "cascaded_pfc",
        "--move",
        "--strategy",
        "composite_pfc",
        "--suppressors",
        "zv,jerk",
        "--out",
        out.to_str().expect("utf-8 path"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.starts_with("Fastest move of 900 mm: speed ≤ 2 m/s"),
        "{text}"
    );
    assert!(
        text.contains("acceleration ≤ 12.00 m/s² (kf·Imax/(m1 + m2))"),
        "{text}"
    );
    let row = text
        .lines()
        .find(|l| l.starts_with("Composite PFC "))
        .expect("a composite PFC row");
    assert!(row.contains("ZV") || row.contains("jerk time"), "{row}");
    assert!(!row.contains("violates"), "{row}");
    assert!(text.contains("restarts"), "{text}");
    let tuned = std::fs::read_to_string(&out).expect("the tuned scenario");
    assert!(tuned.contains("max_acceleration_m_per_s2"), "{tuned}");
    let o = run(&["autotune", "pfc", "--move", "--suppressors", "zz"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("`zz` is none of none, jerk, zv"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn autotune_writes_a_tuned_scenario_that_meets_the_spec() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("tuned.ron");
    let o = run(&[
        "autotune",
        "cascaded_pfc",
        "--nominal",
        "--vibration-bound-m",
        "1.5e-4",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("ready time on the nominal plant (--nominal")
            && text.contains("the result meets the constraints"),
        "{text}"
    );
    let tuned = run(&["simulate", out.to_str().expect("utf-8"), "--json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&tuned)).expect("JSON");
    assert_eq!(
        v["overshoot_within_spec"], true,
        "the tuned set meets the 0.2 mm spec"
    );
}

/// By default a search holds the spec over the scenario's uncertainty set: `--json` gives the
/// start's and the result's scores on the nominal plant and in the worst case, and the written
/// scenario, re-simulated on each case of the set (the nominal plant, the eight corners of
/// stiffness ±10 %, load +0..+20 % and damping ×0.5..×2, the samples), meets the overshoot
/// limit and the ringing bound in every one, its worst ready time at most the one reported (which
/// covers the plants the verification found).
#[test]
fn a_robust_autotune_reports_nominal_and_worst_case_and_its_result_meets_the_spec_at_the_corners() {
    use pfc_workbench::engine::scenario::{Scenario, simulate_strategy};

    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("tuned.ron");
    let o = run(&[
        "autotune",
        "cascaded_pfc",
        "--json",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    assert_eq!(v["objective"], "ReadyTime");
    assert_eq!(v["cases"], 17, "nominal, 8 corners, 8 samples");
    assert_eq!(v["uncertainty"]["stiffness_factor_min"], 0.9);
    assert_eq!(v["written"], out.to_str().expect("utf-8"));
    let r = &v["strategies"][0];
    assert_eq!(r["strategy"], "cascaded_pfc");
    for when in ["before", "after"] {
        for case in ["nominal", "worst_case"] {
            assert!(
                r[when][case]["end_effector_ready_time_s"].is_number(),
                "{when} {case}: {r}"
            );
        }
    }
    let worst = |when: &str, key: &str| r[when]["worst_case"][key].as_f64().expect("a number");
    let nominal = |when: &str, key: &str| r[when]["nominal"][key].as_f64().expect("a number");
    assert!(
        worst("before", "motor_overshoot_m") > 2e-4,
        "the default tuning leaves the spec somewhere in the set: {r}"
    );
    assert_eq!(r["after"]["worst_case"]["feasible"], true, "{r}");
    assert!(
        worst("after", "end_effector_ready_time_s")
            >= nominal("after", "end_effector_ready_time_s")
    );
    assert!(!r["changes"].as_array().expect("changes").is_empty());

    let tuned = Scenario::load(&out)
        .expect("the written scenario loads")
        .get()
        .clone();
    let plants = tuned.uncertainty.plants(&tuned.plant);
    assert_eq!(plants.len(), 17);
    let mut longest: f64 = 0.0;
    for (i, plant) in plants.into_iter().enumerate() {
        let case = tuned.with_plant(plant);
        let m = simulate_strategy(&case.check().expect("checks"), tuned.strategy)
            .expect("runs")
            .metrics;
        assert!(
            m.motor_overshoot_m <= tuned.spec.overshoot_limit_m,
            "case {i}: overshoot {} m",
            m.motor_overshoot_m
        );
        let ringing = m.load_ringing_m.expect("read after the move");
        assert!(
            ringing <= tuned.spec.ringing_bound_m,
            "case {i}: ringing {ringing} m"
        );
        longest = longest.max(m.end_effector_ready_time_s.expect("in position"));
    }
    // The worst case reported covers the plants the verification found too.
    assert!(longest <= worst("after", "end_effector_ready_time_s"));
    let check = run(&["check", out.to_str().expect("utf-8")]);
    assert!(check.status.success(), "{}", stderr(&check));
}
