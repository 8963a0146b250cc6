//! The command line, run as a user would: exit codes, JSON keys, CSV header, one-line errors.

use std::process::{Command, Output, Stdio};

use nalgebra::{Complex, DMatrix};

#[path = "common/strict_cc.rs"]
mod strict_cc;

use strict_cc::strict_cc;

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pfc-workbench"))
        .args(args)
        .output()
        .expect("binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `args`, expects bad input (exit code 2, one line on standard error) and returns the line.
fn refused(args: &[&str]) -> String {
    let o = run(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?} is bad input: {err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(o.stdout.is_empty(), "nothing on standard output");
    err.trim_end().to_owned()
}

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
fn compare_prints_the_papers_tables() {
    let o = run(&["compare", "--markdown"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("Table 1") && text.contains("Cycle time (%)"),
        "{text}"
    );
    let csv = stdout(&run(&["compare", "pfc", "--csv"]));
    assert_eq!(csv.lines().count(), 17, "header and 16 runs");
}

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

#[test]
fn export_c_header_compiles_and_names_the_pfc_gains() {
    let o = run(&["export", "cascaded_pfc", "--format", "c"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let header = stdout(&o);
    for name in [
        "PFCWB_CASCADED_PFC_POSITION_K0",
        "PFCWB_CASCADED_PFC_SPEED_ALPHA",
        "PFCWB_INDUSTRIAL_SPEED_KV",
        "PFCWB_PFC_GLOBAL_VX_1",
    ] {
        assert!(header.contains(name), "{name} exported");
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("p.h");
    std::fs::write(&path, &header).expect("write");
    if let Ok(cc) = Command::new("cc")
        .args([
            "-fsyntax-only",
            "-Wall",
            "-Werror",
            "-Wno-unused-const-variable",
            "-x",
            "c",
        ])
        .arg(&path)
        .output()
    {
        assert!(
            cc.status.success(),
            "the header must compile: {}",
            String::from_utf8_lossy(&cc.stderr)
        );
    }
    let csv = stdout(&run(&["export", "pfc", "--format", "csv"]));
    assert!(
        csv.starts_with("strategy,loop,parameter,value,unit,meaning"),
        "CSV header"
    );
}

#[test]
fn identify_fits_a_simulated_trace_and_applies_it_to_a_scenario() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = dir.path().join("move.csv");
    let scenario = dir.path().join("s.ron");
    std::fs::copy("presets/pfc.ron", &scenario).expect("copy");
    let o = run(&[
        "simulate",
        "cascaded_pfc",
        "--csv",
        csv.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&[
        "identify",
        csv.to_str().expect("utf-8"),
        "--apply",
        scenario.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("mass                50.1"),
        "{}",
        stdout(&o)
    );
    let applied = std::fs::read_to_string(&scenario).expect("read");
    assert!(
        applied.contains("mass_kg: 50.1"),
        "the model mass was written"
    );
    let o = run(&[
        "identify",
        csv.to_str().expect("utf-8"),
        "--current",
        "nope",
    ]);
    assert_eq!(o.status.code(), Some(2), "a missing column is bad input");
    assert!(stderr(&o).contains("`nope`"), "{}", stderr(&o));
}

#[test]
fn codegen_writes_c_modules_that_compile_cleanly_in_either_precision_with_or_without_planner() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().to_str().expect("utf-8");
    for extra in [&[][..], &["--precision", "single"], &["--no-planner"]] {
        let mut args = vec!["codegen", "composite_pfc", "--out", out];
        args.extend_from_slice(extra);
        let o = run(&args);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
    }
    let header =
        std::fs::read_to_string(dir.path().join("pfcwb_composite_pfc.h")).expect("the header");
    for text in [
        "pfcwb_composite_pfc_init",
        "pfcwb_composite_pfc_step",
        "Composite PFC, from scenario",
        "w[0]: ",
        "typedef double pfcwb_composite_pfc_real;",
    ] {
        assert!(header.contains(text), "the header has `{text}`");
    }
    assert!(
        !header.contains("_references"),
        "written last without the planner"
    );
    let single = std::fs::read_to_string(dir.path().join("pfcwb_composite_pfc_f32.h"))
        .expect("the single-precision header");
    for text in [
        "typedef float pfcwb_composite_pfc_f32_real;",
        "void pfcwb_composite_pfc_f32_references(unsigned long n",
        "PFCWB_COMPOSITE_PFC_F32_MOVE_DURATION_S",
    ] {
        assert!(
            single.contains(text),
            "the single-precision header has `{text}`"
        );
    }
    for module in ["pfcwb_composite_pfc", "pfcwb_composite_pfc_f32"] {
        let cc = strict_cc()
            .args(["-c", "-o"])
            .arg(dir.path().join(format!("{module}.o")))
            .arg(dir.path().join(format!("{module}.c")))
            .output()
            .expect("the system C compiler runs");
        assert!(
            cc.status.success(),
            "{module}: {}",
            String::from_utf8_lossy(&cc.stderr)
        );
    }
    let o = run(&[
        "codegen",
        "composite_pfc",
        "--out",
        out,
        "--precision",
        "half",
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "an unknown precision is bad input"
    );
    assert!(stderr(&o).contains("single"), "{}", stderr(&o));
}

#[test]
fn report_with_the_map_writes_its_pages_and_the_wins_cover_every_cell() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("report");
    let o = run(&[
        "report",
        "cascaded_pfc",
        "--out",
        out.to_str().expect("utf-8"),
        "--strategies",
        "cascaded_pfc",
        "--map",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for name in ["map.svg", "map.png", "map.md", "map.csv"] {
        assert!(out.join(name).is_file(), "{name} written");
    }
    let svg = std::fs::read_to_string(out.join("map.svg")).expect("svg");
    for text in [
        "stroke [mm] (logarithmic)",
        "payload on the load [kg]",
        "Industrial P/PI: end-effector ready time [s]",
        "Cascaded PFC − industrial [s]",
    ] {
        assert!(svg.contains(text), "the map figure shows `{text}`");
    }
    // 40 strokes × 20 payloads: each profile's row of wins (and cells where no strategy is
    // within the specification) counts every cell once.
    let page = std::fs::read_to_string(out.join("map.md")).expect("page");
    let rows: Vec<&str> = page
        .lines()
        .filter(|l| l.starts_with("| none") || l.starts_with("| jerk"))
        .collect();
    assert_eq!(rows.len(), 2, "one row per profile:\n{page}");
    for row in rows {
        let total: usize = row
            .split('|')
            .filter_map(|c| c.trim().parse::<usize>().ok())
            .sum();
        assert_eq!(total, 800, "{row}");
    }
    let csv = std::fs::read_to_string(out.join("map.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 1 + 6400, "a header and every cell");
}

#[test]
fn report_writes_figures_tables_and_the_scenario() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("report");
    let o = run(&[
        "report",
        "cascaded_pfc",
        "--out",
        out.to_str().expect("utf-8"),
        "--strategies",
        "industrial,cascaded_pfc",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for name in [
        "figures.svg",
        "figures.png",
        "scorecard.md",
        "scorecard.csv",
        "tables.md",
        "tables.csv",
        "scenario.ron",
        "controller/controller.md",
        "controller/pfcwb_industrial.h",
        "controller/pfcwb_industrial.c",
        "controller/pfcwb_industrial_bench.c",
        "controller/pfcwb_cascaded_pfc.c",
    ] {
        assert!(out.join(name).is_file(), "{name} written");
    }
    let listing = std::fs::read_to_string(out.join("controller/controller.md")).expect("listed");
    for text in [
        "| Industrial P/PI | `pfcwb_industrial` | double |",
        "| Cascaded PFC | `pfcwb_cascaded_pfc` | double | 4 | c(n), c(n+33), c(n+50), c(n+100) |",
        "`pfcwb_cascaded_pfc_bench.c`",
    ] {
        assert!(listing.contains(text), "the list has `{text}`:\n{listing}");
    }
    assert!(!listing.contains("  "), "its sentences flow: {listing}");
    let svg = std::fs::read_to_string(out.join("figures.svg")).expect("svg");
    for text in [
        "time [s]",
        "reference − x1 [mm]",
        "x2 − x1 [mm]",
        "current [A]",
        "Industrial P/PI",
        "Cascaded PFC",
        "Tj 78.8 ms",
    ] {
        assert!(svg.contains(text), "the figure shows `{text}`");
    }
    let png = image::open(out.join("figures.png")).expect("a PNG");
    assert_eq!(
        (png.width(), png.height()),
        pfc_workbench::report::FIGURE_SIZE,
        "page-wide figure"
    );
    let rerun = run(&[
        "simulate",
        out.join("scenario.ron").to_str().expect("utf-8"),
        "--json",
    ]);
    assert!(
        rerun.status.success(),
        "the report's scenario re-runs: {}",
        stderr(&rerun)
    );
    let bad = run(&[
        "report",
        "pfc",
        "--out",
        out.to_str().expect("utf-8"),
        "--strategies",
        "fuzzy",
    ]);
    assert_eq!(bad.status.code(), Some(2), "unknown strategy is bad input");
}

#[test]
fn sweep_writes_one_row_per_grid_point_and_shards_split_the_grid() {
    let full = run(&[
        "sweep",
        "cascaded_pfc",
        "--vary",
        "plant.m2_kg=15..35:3",
        "--vary",
        "tuning.cascaded.speed.clrt_s=0.04..0.08:2",
    ]);
    assert!(full.status.success(), "{}", stderr(&full));
    let text = stdout(&full);
    let header = text.lines().next().expect("header");
    assert!(
        header.starts_with("index,plant.m2_kg,tuning.cascaded.speed.clrt_s,")
            && header.contains("cycle_time_s"),
        "{header}"
    );
    assert_eq!(text.lines().count(), 1 + 6, "3 × 2 points");
    let mut from_shards: Vec<String> = Vec::new();
    for shard in ["0/2", "1/2"] {
        let o = run(&[
            "sweep",
            "cascaded_pfc",
            "--vary",
            "plant.m2_kg=15..35:3",
            "--vary",
            "tuning.cascaded.speed.clrt_s=0.04..0.08:2",
            "--shard",
            shard,
        ]);
        from_shards.extend(stdout(&o).lines().skip(1).map(String::from));
    }
    assert_eq!(
        from_shards,
        text.lines().skip(1).map(String::from).collect::<Vec<_>>(),
        "shards add up to the grid"
    );
    let bad = run(&["sweep", "pfc", "--vary", "plant.nothing=1..2:2"]);
    assert_eq!(
        bad.status.code(),
        Some(2),
        "an unknown path is bad input: {}",
        stderr(&bad)
    );
}

#[test]
fn jerk_designer_and_envelope_print_their_tables() {
    let o = run(&["jerk", "cascaded_pfc", "--steps", "5", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    assert_eq!(
        v["tj_sweep"]["points"].as_array().map(Vec::len),
        Some(5),
        "five Tj"
    );
    let o = run(&["envelope", "cascaded_pfc", "--cases", "8"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("8 cases") && stdout(&o).contains("worst"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn shapers_prints_every_suppressor_and_writes_its_curves() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = dir.path().join("shapers.csv");
    let o = run(&[
        "shapers",
        "cascaded_pfc",
        "--set",
        "trajectory.shaper_damping_ratio=0",
        "--csv",
        csv.to_str().expect("utf-8 path"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    for label in ["jerk time", "ZV ", "MZV", "ZVD", "EI ", "2-hump EI"] {
        assert!(text.contains(label), "{label} in {text}");
    }
    // Undamped design on a lightly damped mode: ZVD's 5 % band is close to ±14.4 %.
    let zvd = text
        .lines()
        .find(|l| l.starts_with("ZVD"))
        .expect("a ZVD row");
    assert!(zvd.contains("-14.") && zvd.contains("+14."), "{zvd}");
    let curves = std::fs::read_to_string(&csv).expect("the CSV");
    let mut lines = curves.lines();
    assert_eq!(
        lines.next(),
        Some(
            "suppressor,error_pct,relative_vibration,ideal_residual_m,load_ringing_m,\
             end_effector_ready_time_s,peak_current_a"
        )
    );
    assert_eq!(lines.count(), 7 * 201, "seven suppressors, 201 errors");
    let o = run(&["shapers", "cascaded_pfc", "--max-error-pct", "150"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("outside 1 to 90 %"), "{}", stderr(&o));
    let message = refused(&["simulate", "pfc", "--set", "trajectory.shaper=Zvv"]);
    assert!(
        message.contains("trajectory.shaper") && message.contains("`TwoHumpEi`"),
        "{message}"
    );
}

#[test]
fn map_writes_one_row_per_cell() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("map.csv");
    let o = run(&[
        "map",
        "cascaded_pfc",
        "--strokes",
        "0.01..0.9:3",
        "--payloads",
        "0..20:2",
        "--strategies",
        "industrial,cascaded_pfc",
        "--profiles",
        "jerk",
        "--out",
        out.to_str().expect("utf-8 path"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains(
            "wrote 12 cells (3 strokes × 2 payloads × 2 strategies × 1 profiles, each the worst \
             case over stiffness ×0.9..×1.1"
        ),
        "{}",
        stdout(&o)
    );
    let csv = std::fs::read_to_string(&out).expect("the CSV");
    let mut lines = csv.lines();
    assert!(
        lines
            .next()
            .is_some_and(|h| h.starts_with("strategy,profile,stroke_m,payload_kg,")),
        "{csv}"
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 12);
    assert!(
        rows[0].starts_with("industrial,jerk,1e-2,0e0,"),
        "{}",
        rows[0]
    );
    let o = run(&["map", "pfc", "--strokes", "0.9..0.1:3"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("MIN must not exceed MAX"),
        "{}",
        stderr(&o)
    );
}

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
/// limit and the ringing bound in every one, its worst ready time the one reported.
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
    assert_eq!(longest, worst("after", "end_effector_ready_time_s"));
    let check = run(&["check", out.to_str().expect("utf-8")]);
    assert!(check.status.success(), "{}", stderr(&check));
}

#[test]
fn stability_reports_margins_and_writes_bode_data() {
    let dir = tempfile::tempdir().expect("tempdir");
    let bode = dir.path().join("bode.csv");
    let bode_arg = bode.to_string_lossy().into_owned();
    let o = run(&["stability", "cascaded_pfc", "--json", "--bode", &bode_arg]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    let rows = v["strategies"].as_array().expect("one row per strategy");
    assert_eq!(rows.len(), 4, "every strategy by default");
    for row in rows {
        assert_eq!(row["stable"], true, "default tunings are stable: {row}");
        assert!(
            row["margins"]["phase_margin"]["margin_deg"]
                .as_f64()
                .is_some(),
            "phase margin in {row}"
        );
    }
    let csv = std::fs::read_to_string(&bode).expect("bode written");
    let header = csv.lines().next().expect("header");
    assert!(
        header.starts_with("frequency_hz,industrial_open_loop_db,industrial_open_loop_deg"),
        "{header}"
    );
    assert!(csv.lines().count() > 500, "a dense frequency grid");

    // The speed loop's gain margin at the default kv = 100 is 35.5 dB (60 times): 80 times kv is
    // unstable.
    let o = run(&[
        "stability",
        "industrial",
        "--strategies",
        "industrial",
        "--set",
        "tuning.industrial.kv_a_per_m_per_s=8000",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("NO"), "marked unstable: {}", stdout(&o));
}

#[test]
fn compare_prints_exactly_the_one_format_asked_for() {
    let markdown = stdout(&run(&["compare", "pfc"]));
    assert!(markdown.contains("Table 1"), "Markdown by default");
    for args in [["--markdown"], ["--format=markdown"]] {
        assert_eq!(
            stdout(&run(&[&["compare", "pfc"][..], &args].concat())),
            markdown,
            "{args:?} is the default"
        );
    }
    let csv = stdout(&run(&["compare", "pfc", "--csv"]));
    assert_ne!(csv, markdown, "CSV is not Markdown");
    assert_eq!(
        stdout(&run(&["compare", "pfc", "--format", "csv"])),
        csv,
        "--csv is --format csv"
    );
    let json = stdout(&run(&["compare", "pfc", "--json"]));
    assert!(
        serde_json::from_str::<serde_json::Value>(&json).is_ok(),
        "JSON: {json}"
    );
    assert_eq!(
        stdout(&run(&["compare", "pfc", "--format", "json"])),
        json,
        "--json is --format json"
    );
    for clash in [
        &["compare", "--csv", "--json"][..],
        &["compare", "--markdown", "--csv"],
        &["compare", "--format", "csv", "--json"],
    ] {
        let o = run(clash);
        assert_eq!(o.status.code(), Some(2), "{clash:?} asks for two formats");
        assert!(stderr(&o).contains("cannot be used with"), "{}", stderr(&o));
    }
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
fn a_bad_shard_is_reported_as_the_shard() {
    let base = ["sweep", "pfc", "--vary", "plant.m2_kg=15..35:3", "--shard"];
    assert_eq!(
        refused(&[&base[..], &["9/8"]].concat()),
        "error: --shard 9/8: shard 9 of 8 does not exist (allowed: 0 ≤ I < N)",
        "an index past the count"
    );
    assert_eq!(
        refused(&[&base[..], &["two"]].concat()),
        "error: --shard two: expected I/N, two whole numbers such as 2/8",
        "not I/N"
    );
}

#[test]
fn a_bad_vary_is_reported_as_the_vary_and_says_what_is_wrong() {
    let cases = [
        (
            "plant.m2_kg=15..35",
            "error: --vary plant.m2_kg=15..35: expected :steps after the range",
        ),
        (
            "plant.m2_kg=a..35:3",
            "error: --vary plant.m2_kg=a..35:3: start `a` is not a finite number",
        ),
        (
            "plant.m2_kg=15..35:0",
            "error: --vary plant.m2_kg=15..35:0: steps `0` is out of range (allowed: whole numbers 1 to 100000)",
        ),
        (
            "plant.nothing=1..2:2",
            "error: --vary plant.nothing=1..2:2: `plant.nothing` cannot be swept: no such scenario field (nearest: plant.m1_kg, plant.m2_kg, plant.damping_ratio)",
        ),
    ];
    for (spec, message) in cases {
        assert_eq!(
            refused(&["sweep", "pfc", "--vary", spec]),
            message,
            "{spec}"
        );
    }
}

#[test]
fn a_bad_column_unit_names_the_flag_the_unit_and_the_allowed_names() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = dir.path().join("move.csv");
    std::fs::write(&csv, "t_s,motor_pos_m,current_a\n0,0,0\n0.001,0,1\n").expect("write");
    let err = refused(&[
        "identify",
        csv.to_str().expect("utf-8"),
        "--time",
        "t_s:lightyears",
    ]);
    assert!(
        err.starts_with(
            "error: --time t_s:lightyears: unit `lightyears` is not known (allowed: s, ms, us,"
        ),
        "{err}"
    );
    assert!(!err.contains("scenario"), "not a scenario error: {err}");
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

/// The scenario chapter's table is what `schema` prints, and its JSON lists the same fields.
#[test]
fn schema_prints_the_scenario_chapters_table_and_json_with_every_field() {
    let o = run(&["schema"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = stdout(&o);
    let chapter = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/scenario-format.md"
    ))
    .expect("docs/scenario-format.md");
    assert!(
        chapter.contains(&table),
        "docs/scenario-format.md holds the printed table; regenerate it from `pfc-workbench schema`"
    );
    let o = run(&["schema", "--format", "json"]);
    let rows: Vec<serde_json::Value> = serde_json::from_str(&stdout(&o)).expect("JSON");
    assert_eq!(
        rows.len(),
        table.lines().count() - 2,
        "one JSON row per table row"
    );
    assert!(
        rows.iter()
            .any(|r| r["path"] == "plant.m1_kg" && r["unit"] == "kg"),
        "a field with its unit"
    );
}

/// The paper chapter's tables are what `compare` prints.
#[test]
fn the_paper_chapter_holds_the_tables_that_compare_prints() {
    let o = run(&["compare"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let chapter = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/paper.md"))
        .expect("docs/paper.md");
    assert!(
        chapter.contains(stdout(&o).trim_end()),
        "docs/paper.md holds `compare`'s tables; regenerate them from `pfc-workbench compare`"
    );
}

/// `compare --paper` sets the paper's 32 cells beside ours, in Markdown and as JSON.
#[test]
fn compare_paper_lists_every_cell_of_the_paper_beside_ours() {
    let o = run(&["compare", "--paper"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let rows = text
        .lines()
        .filter(|l| l.starts_with("| 1 |") || l.starts_with("| 2 |"));
    assert_eq!(
        rows.count(),
        128,
        "28 numeric cells and 4 NO cells, under three readings and under the closest:\n{text}"
    );
    assert!(
        text.contains("| 1 | cycle time | PFC | unloaded | -34 % |"),
        "{text}"
    );
    assert!(text.contains("| NO |"), "{text}");
    let chapter = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/paper.md"))
        .expect("docs/paper.md");
    assert!(
        chapter.contains(text.trim_end()),
        "docs/paper.md holds `compare --paper`'s cells; regenerate them from \
         `pfc-workbench compare --paper`"
    );
    let o = run(&["compare", "--paper", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    assert_eq!(v[0]["cells"].as_array().map(Vec::len), Some(32), "{v}");
    assert_eq!(
        v[1]["reading"], "speed loops following their reference",
        "{v}"
    );
    let o = run(&["compare", "--paper", "--csv"]);
    assert_eq!(stdout(&o).lines().count(), 97, "a header and 3 × 32 rows");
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

#[test]
fn excite_then_identify_flexible_finds_the_plant_and_applies_it() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = |name: &str| dir.path().join(name).to_str().expect("utf-8").to_owned();
    // The excitation alone: its columns, one row per sample of 10 s at 2 kHz.
    let o = run(&["excite", "cascaded_pfc", "--out", &path("e.csv")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(path("e.csv")).expect("read");
    assert!(text.starts_with("t_s,excitation_a\n"), "{}", &text[..40]);
    assert_eq!(text.lines().count(), 20_001);
    // The experiment on the preset's plant, identified and applied to a copy of the preset.
    let o = run(&[
        "excite",
        "cascaded_pfc",
        "--simulate",
        "--noise-a-rms",
        "0.05",
        "--set",
        "plant.encoder_resolution_m=1e-6",
        "--out",
        &path("record.csv"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("clipped at 0 of 20000 samples"),
        "{}",
        stdout(&o)
    );
    let o = run(&["preset", "cascaded_pfc"]);
    std::fs::write(path("s.ron"), stdout(&o)).expect("write");
    let o = run(&[
        "identify",
        "--flexible",
        &path("record.csv"),
        "--apply",
        &path("s.ron"),
        "--bode",
        &path("bode.csv"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("\nresonance                   16.3"), "{out}");
    assert!(out.contains("\nanti-resonance (load mode)  12.6"), "{out}");
    assert!(out.contains("applied m1, m2, k, ζ and fv"), "{out}");
    let applied = std::fs::read_to_string(path("s.ron")).expect("read");
    assert!(applied.contains("stiffness_n_per_m: 127"), "{applied}");
    let bode = std::fs::read_to_string(path("bode.csv")).expect("read");
    assert!(bode.starts_with("response,frequency_hz,measured_magnitude,"));
    assert!(
        bode.contains("\nload_position_m_per_a,"),
        "the load's response too"
    );
    // The report includes the identification: its figure and its table.
    let o = run(&[
        "report",
        "cascaded_pfc",
        "--strategies",
        "cascaded_pfc",
        "--identify",
        &path("record.csv"),
        "--out",
        &path("report"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for name in [
        "identification.svg",
        "identification.png",
        "identification.md",
    ] {
        assert!(
            dir.path().join("report").join(name).exists(),
            "{name} written"
        );
    }
    let table = std::fs::read_to_string(dir.path().join("report/identification.md")).expect("read");
    assert!(table.contains("| resonance | 16.3"), "{table}");
    // The excitation alone is no record: its file has no motor position.
    let err = refused(&["identify", "--flexible", &path("e.csv")]);
    assert!(
        err.contains("column `motor_pos_m` is not in the header"),
        "{err}"
    );
}

#[test]
fn an_excitation_out_of_range_names_its_field_and_the_limit() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("e.csv");
    let err = refused(&[
        "excite",
        "cascaded_pfc",
        "--amplitude-a",
        "60",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(
        err.contains("amplitude_a = 60: above 0 and at most the current limit, 30 A"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written");
}

#[test]
fn identify_reads_the_load_mode_from_the_ringing_after_a_move() {
    // A stiff industrial loop with feed-forward holds the motor after the move, and the load
    // rings at its closed-loop mode (12.548 Hz, ζ 0.0257: tests/ringing_identification.rs).
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = dir.path().join("move.csv");
    let o = run(&[
        "simulate",
        "industrial",
        "--set",
        "trajectory.profile=BangBangAcceleration",
        "--set",
        "simulation.settling_window_s=2",
        "--set",
        "plant.damping_ratio=0.01",
        "--set",
        "plant.dry_friction_n=0",
        "--set",
        "tuning.industrial.kv_a_per_m_per_s=2000",
        "--set",
        "tuning.industrial.velocity_feedforward=true",
        "--set",
        "tuning.industrial.acceleration_feedforward=true",
        "--csv",
        csv.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&[
        "identify",
        csv.to_str().expect("utf-8"),
        "--ringing-from-s",
        "1.2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("natural frequency       12.54"), "{out}");
    assert!(out.contains("damping ratio           0.025"), "{out}");
    // Too late a window leaves too few periods, and the message says what to change.
    let err = refused(&[
        "identify",
        csv.to_str().expect("utf-8"),
        "--ringing-from-s",
        "2.8",
    ]);
    assert!(err.contains("record longer after the move"), "{err}");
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

/// A matrix of a state-space export (a list of rows) as a complex nalgebra matrix.
fn matrix(v: &serde_json::Value) -> DMatrix<Complex<f64>> {
    let rows: Vec<Vec<f64>> = v
        .as_array()
        .expect("rows")
        .iter()
        .map(|r| {
            r.as_array()
                .expect("a row")
                .iter()
                .map(|x| x.as_f64().expect("a number"))
                .collect()
        })
        .collect();
    let columns = rows.first().map_or(0, Vec::len);
    DMatrix::from_fn(rows.len(), columns, |i, j| Complex::new(rows[i][j], 0.0))
}

/// `C (zI − A)⁻¹ B[:, input] + D[0, input]` of a state-space export at `z`, solved by nalgebra's
/// LU decomposition, independent of the engine's own response code.
fn response(system: &serde_json::Value, input: usize, z: Complex<f64>) -> Complex<f64> {
    let (a, b, c, d) = (
        matrix(&system["a"]),
        matrix(&system["b"]),
        matrix(&system["c"]),
        matrix(&system["d"]),
    );
    let n = a.nrows();
    let shifted = DMatrix::from_diagonal_element(n, n, z) - a;
    let x = shifted
        .lu()
        .solve(&b.column(input).into_owned())
        .expect("z is not a pole");
    (c.row(0) * x)[(0, 0)] + d[(0, input)]
}

/// The loop that `stability --json` exports is the loop its margins are of: rebuilt from the
/// exported matrices alone (the plant's and each controller's, as python-control or MATLAB
/// would), `L = −K_y·P` has magnitude 1 at the phase-margin frequency with the reported margin,
/// and the phase −180° at the gain-margin frequency with the reported margin.
#[test]
fn stability_json_exports_each_loop_as_state_space_matrices_that_rebuild_its_margins() {
    let o = run(&["stability", "cascaded_pfc", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    let plant = &v["plant"];
    let te = plant["sample_time_s"].as_f64().expect("Te");
    assert_eq!(
        plant["inputs"][0]["unit"], "A",
        "the plant's input is the current"
    );
    assert_eq!(
        plant["outputs"][0]["unit"], "m",
        "its output the motor position"
    );
    let open_loop = |k: &serde_json::Value, f: f64| {
        let z = Complex::from_polar(1.0, std::f64::consts::TAU * f * te);
        -response(k, 0, z) * response(plant, 0, z)
    };
    for row in v["strategies"].as_array().expect("strategies") {
        let k = &row["controller"];
        assert_eq!(k["sample_time_s"].as_f64(), Some(te), "one sample time");
        assert_eq!(
            k["inputs"][0]["unit"], "m",
            "the first input is the measured position"
        );
        assert_eq!(k["outputs"][0]["unit"], "A", "the output is the current");
        assert_eq!(
            k["states"].as_array().map(Vec::len),
            k["a"].as_array().map(Vec::len),
            "every state named"
        );
        let pm = &row["margins"]["phase_margin"];
        let f = pm["frequency_hz"].as_f64().expect("crossover");
        let l = open_loop(k, f);
        assert!(
            (l.norm() - 1.0).abs() < 1e-6,
            "{}: |L| = 1 at the crossover {f} Hz: {}",
            row["strategy"],
            l.norm()
        );
        let margin = l.arg().to_degrees() + 180.0;
        let margin = if margin > 180.0 {
            margin - 360.0
        } else {
            margin
        };
        assert!(
            (margin - pm["margin_deg"].as_f64().expect("margin")).abs() < 1e-6,
            "{}: the phase margin {margin}° rebuilt",
            row["strategy"]
        );
        let gm = &row["margins"]["gain_margin"];
        if let (Some(f), Some(db)) = (gm["frequency_hz"].as_f64(), gm["margin_db"].as_f64()) {
            let Complex { re, im } = open_loop(k, f);
            assert!(
                im.abs() < 1e-6 * re.abs().max(1e-12) && re < 0.0,
                "{}: L is real and negative at the phase crossover {f} Hz: {re} + {im}i",
                row["strategy"]
            );
            assert!(
                (-20.0 * re.abs().log10() - db).abs() < 1e-6,
                "{}: the gain margin {db} dB rebuilt",
                row["strategy"]
            );
        }
    }
}

/// `identify --flexible --band` takes LOW..HIGH in Hz and refuses anything else by its shape.
#[test]
fn identify_band_is_low_to_high_in_hz() {
    let o = run(&["identify", "no.csv", "--flexible", "--band", "150..2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("the band needs 0 < LOW < HIGH"),
        "{}",
        stderr(&o)
    );
    let o = run(&["identify", "no.csv", "--flexible", "--band", "2-150"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("is not a band LOW..HIGH in Hz"),
        "{}",
        stderr(&o)
    );
    let o = run(&["identify", "no.csv", "--band", "2..150"]);
    assert_eq!(o.status.code(), Some(2), "--band needs --flexible");
}

#[test]
fn stability_places_notches_and_writes_a_scenario_that_passes_its_check() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("notched.ron");
    let out_arg = out.to_string_lossy().into_owned();
    let o = run(&[
        "stability",
        "gantry_two_modes",
        "--strategies",
        "industrial",
        "--set",
        "tuning.industrial.kv_a_per_m_per_s=200",
        "--place-notches",
        "--out",
        &out_arg,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("mode 40.26 Hz") && text.contains("→ 6.0 dB; notch at 40.26 Hz"),
        "{text}"
    );
    let written = std::fs::read_to_string(&out).expect("written");
    assert!(written.contains("Notch(frequency_hz: 40.257"), "{written}");
    let check = run(&["check", &out_arg]);
    assert!(check.status.success(), "{}", stdout(&check));
    let json = run(&[
        "stability",
        &out_arg,
        "--strategies",
        "industrial",
        "--place-notches",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&json)).expect("JSON");
    // Placing again on the written scenario replaces its notch by the same one.
    let mode = &v[0]["modes"][0];
    assert!(
        (mode["margin_without_db"].as_f64().expect("a margin") - 3.49).abs() < 0.01
            && mode["margin_with_db"].as_f64().expect("a margin") >= 6.0 - 1e-6,
        "{mode}"
    );
    assert!(
        written.contains(&format!(
            "width_hz: {}",
            mode["notch"]["Notch"]["width_hz"]
                .as_f64()
                .expect("a width")
        )),
        "the same notch: {mode}"
    );
    assert!(run(&["stability", "pfc", "--target-db", "3"]).status.code() == Some(2));
}

#[test]
fn identify_places_notches_from_the_measured_response_and_writes_them_with_the_plant() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scenario = dir.path().join("drive_train.ron");
    let record = dir.path().join("record.csv");
    let (scenario_arg, record_arg) = (
        scenario.to_string_lossy().into_owned(),
        record.to_string_lossy().into_owned(),
    );
    // The scenario the plant and notches are written into: the default one, composite PFC.
    let preset = stdout(&run(&["preset", "default"]));
    assert!(preset.contains("strategy: CascadedPfc"), "{preset}");
    std::fs::write(
        &scenario,
        preset.replace("strategy: CascadedPfc", "strategy: CompositePfc"),
    )
    .expect("written");
    // The record of an axis with a 3 kg motor on a 2 MN/m coupling to a 27 kg carriage, the
    // 20 kg load behind it: a 137 Hz resonance the motor sees.
    let mut excite = vec!["excite", scenario_arg.as_str()];
    for set in [
        "plant.m1_kg=3",
        "plant.m2_kg=27",
        "plant.stiffness_n_per_m=2e6",
        "plant.damping_ratio=0.02",
        "plant.chain=[(mass_kg: 20, stiffness_n_per_m: 1.27e5, damping_ratio: 0.03)]",
    ] {
        excite.extend(["--set", set]);
    }
    excite.extend([
        "--simulate",
        "--duration-s",
        "10",
        "--f-max-hz",
        "300",
        "--out",
        &record_arg,
    ]);
    let o = run(&excite);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&[
        "identify",
        &record_arg,
        "--flexible",
        "--apply",
        &scenario_arg,
        "--place-notches",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("notches placed from the measured response") && out.contains("; notch at 13"),
        "{out}"
    );
    let written = std::fs::read_to_string(&scenario).expect("written");
    assert!(
        written.contains("(place: CurrentSetpoint, filter: Notch(frequency_hz: 13"),
        "{written}"
    );
    let check = run(&["check", &scenario_arg]);
    assert!(check.status.success(), "{}", stdout(&check));
}
