//! The studies over a scenario on the command line: `report` writes its figures, tables, scenario
//! and controller code (and the move map's pages), `sweep` one row per grid point with shards
//! that add up to the grid, `map` one row per cell, `jerk` and `envelope` their tables and
//! `shapers` every suppressor's robustness; a bad shard, vary or range is refused naming it.

#[path = "common/cli.rs"]
mod cli;
#[path = "common/refused.rs"]
mod refused;

use cli::{run, stderr, stdout};
use refused::refused;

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
