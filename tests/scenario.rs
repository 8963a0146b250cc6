//! Scenario files: presets round-trip, bad files are refused with the field, saves are atomic;
//! the schema's paths, ranges and the scenario chapter's table (`docs/scenario-format.md`).

use std::path::Path;

use pfc_workbench::engine::control::pfc::{Coincidence, SetpointHandling};
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::error::ScenarioError;
use pfc_workbench::engine::scenario::presets;
use pfc_workbench::engine::scenario::{Scenario, schema};

#[test]
fn every_preset_file_parses_checks_and_saves_back_identically() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("presets");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).expect("presets/ exists") {
        let path = entry.expect("entry").path();
        if path.extension().is_none_or(|e| e != "ron") {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("readable");
        let scenario =
            Scenario::from_ron(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(
            scenario.get().to_ron(),
            text,
            "{} must save back identically",
            path.display()
        );
        count += 1;
    }
    assert!(count >= 4, "one preset per strategy");
}

#[test]
fn builtin_presets_match_the_files_and_their_strategy() {
    for &strategy in Strategy::ALL {
        let preset = presets::for_strategy(strategy).expect("built in");
        assert_eq!(
            preset.get().strategy,
            strategy,
            "{} preset runs its strategy",
            strategy.key()
        );
    }
}

#[test]
fn save_then_load_gives_the_same_scenario() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("s.ron");
    let mut s = presets::default_scenario();
    s.plant.m2_kg = 23.5;
    s.plant.encoder_resolution_m = Some(1e-6);
    s.tuning.pfc.coincidence =
        pfc_workbench::engine::control::pfc::Coincidence::Samples(vec![10, 30, 90]);
    s.save(&path).expect("saves");
    assert_eq!(
        Scenario::load(&path).expect("loads").get(),
        &s,
        "round trip"
    );
}

fn error_of(text: &str) -> String {
    Scenario::from_ron(text)
        .expect_err("must be refused")
        .to_string()
}

#[test]
fn out_of_range_value_names_field_value_and_range() {
    let text = presets::default_scenario()
        .to_ron()
        .replace("m1_kg: 30.0", "m1_kg: -2.0");
    assert_eq!(
        error_of(&text),
        "plant.m1_kg = -2 is out of range (allowed: 0.1 to 10000 kg)",
        "full message"
    );
}

#[test]
fn unknown_field_is_refused_with_its_name_and_position() {
    let text = presets::default_scenario()
        .to_ron()
        .replace("m1_kg: 30.0", "m1_kg: 30.0,\n        mass_3_kg: 1.0");
    let msg = error_of(&text);
    assert!(
        msg.contains("mass_3_kg") && msg.contains(':'),
        "names the field and where: {msg}"
    );
}

#[test]
fn malformed_syntax_gives_line_and_column() {
    let msg = error_of("(version: 1, plant: (m1_kg: ))");
    assert!(
        msg.starts_with("cannot read scenario: 1:"),
        "line:column first: {msg}"
    );
}

#[test]
fn other_format_version_is_refused() {
    assert!(
        matches!(
            Scenario::from_ron("(version: 7)"),
            Err(ScenarioError::Version {
                found: 7,
                supported: 1
            })
        ),
        "version 7 is not this build's"
    );
}

#[test]
fn inconsistent_pfc_tuning_is_refused_with_the_field() {
    let mut s = presets::default_scenario();
    s.tuning.cascaded.speed.base_functions = 3;
    s.tuning.cascaded.speed.coincidence =
        pfc_workbench::engine::control::pfc::Coincidence::Samples(vec![5, 10]);
    let msg = s
        .check()
        .expect_err("3 base functions on 2 points")
        .to_string();
    assert!(
        msg.starts_with("tuning.cascaded.speed.base_functions = 3"),
        "{msg}"
    );
}

#[test]
fn failed_save_leaves_the_old_file_intact() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("keep.ron");
    std::fs::write(&path, "old contents").expect("write");
    // Block the temporary file's name with a directory so that the write fails.
    std::fs::create_dir(
        dir.path()
            .join(format!(".keep.ron.tmp-{}", std::process::id())),
    )
    .expect("mkdir");
    let err = presets::default_scenario()
        .save(&path)
        .expect_err("cannot write the temporary file");
    assert!(
        matches!(err, ScenarioError::Io { .. }),
        "an I/O error: {err}"
    );
    assert_eq!(
        std::fs::read_to_string(&path).expect("read"),
        "old contents",
        "old file untouched"
    );
}

#[test]
fn set_overrides_fields_by_path() {
    let mut s = presets::default_scenario();
    s.set("plant.m2_kg=32").expect("number");
    s.set("strategy=Industrial").expect("enum");
    s.set("plant.encoder_resolution_m=1e-6").expect("option");
    s.set("trajectory.profile=BangBangAcceleration")
        .expect("enum");
    assert_eq!(
        (s.plant.m2_kg, s.strategy),
        (32.0, Strategy::Industrial),
        "applied"
    );
    assert_eq!(s.plant.encoder_resolution_m, Some(1e-6), "option set");
    let err = s
        .set("plant.mass=3")
        .expect_err("no such field")
        .to_string();
    assert!(
        err.contains("plant.mass") && err.contains("mass"),
        "names the path: {err}"
    );
    assert!(s.set("plant.m2_kg=heavy").is_err(), "a string is no mass");
}

#[test]
fn the_shaper_is_set_by_its_name_in_any_case_and_saved_with_the_scenario() {
    use pfc_workbench::engine::model::shaper::ShaperKind;
    let mut s = presets::default_scenario();
    s.set("trajectory.shaper=zvd").expect("a shaper by name");
    assert_eq!(s.trajectory.shaper, Some(ShaperKind::Zvd));
    s.set("trajectory.shaper=Some(TwoHumpEi)").expect("as RON");
    s.set("trajectory.shaper_frequency_hz=11.5")
        .expect("a frequency");
    let back = Scenario::from_ron(&s.to_ron()).expect("reads back");
    assert_eq!(back.get(), &s, "saved and read back");
    assert!(s.check().is_ok());
    s.set("trajectory.shaper=None").expect("off");
    assert_eq!(s.trajectory.shaper, None);
    let err = s
        .set("trajectory.shaper=zvv")
        .expect_err("no such shaper")
        .to_string();
    assert!(
        err.contains("trajectory.shaper") && err.contains("Zvd"),
        "{err}"
    );
}

#[test]
fn jerk_time_ratio_is_one_at_the_load_mode_period_and_follows_the_load_mass() {
    let mut s = presets::default_scenario();
    s.trajectory.jerk_time_s = s.plant.figures().cancelling_jerk_time_s;
    assert!((s.jerk_time_ratio() - 1.0).abs() < 1e-15, "cancelling Tj");
    // The period 2π·√(m2/k) doubles when the load mass is four times larger.
    s.plant.m2_kg *= 4.0;
    assert!(
        (s.jerk_time_ratio() - 0.5).abs() < 1e-12,
        "{}",
        s.jerk_time_ratio()
    );
}

#[test]
fn a_file_without_a_version_reads_as_version_1() {
    let scenario = Scenario::from_ron("(name: \"no version\")").expect("version 1 is assumed");
    assert_eq!(scenario.get().version, 1, "the documented default");
    assert!(
        matches!(
            Scenario::from_ron("(version: 2)"),
            Err(ScenarioError::Version { found: 2, .. })
        ),
        "an explicit other version is still refused"
    );
}

#[test]
fn the_scenario_chapters_table_is_the_schemas_markdown() {
    let chapter = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scenario-format.md"),
    )
    .expect("docs/scenario-format.md is readable");
    let begin = chapter
        .find("<!-- schema:begin")
        .and_then(|i| chapter[i..].find('\n').map(|n| i + n + 1))
        .expect("docs/scenario-format.md marks the table's start with <!-- schema:begin ... -->");
    let end = chapter
        .find("<!-- schema:end -->")
        .expect("docs/scenario-format.md marks the table's end with <!-- schema:end -->");
    let generated = schema::markdown();
    assert!(
        chapter[begin..end] == generated,
        "docs/scenario-format.md's table differs from `pfc-workbench schema`; paste this \
         between the markers:\n{generated}"
    );
}

#[test]
fn set_with_an_unknown_path_names_the_nearest_known_paths() {
    let mut s = presets::default_scenario();
    let before = s.clone();
    let err = s.set("plant.m1kg=3").expect_err("no such field");
    let ScenarioError::UnknownField { path, nearest } = &err else {
        panic!("a typed unknown-field error, got {err:?}");
    };
    assert_eq!(path, "plant.m1kg", "names the path as given");
    assert_eq!(
        nearest.first().map(String::as_str),
        Some("plant.m1_kg"),
        "the field meant comes first: {err}"
    );
    assert!(
        err.to_string().contains("plant.m1_kg"),
        "and says so: {err}"
    );
    assert!(
        matches!(
            s.set("tuning.pfc=1"),
            Err(ScenarioError::UnknownField { .. })
        ),
        "a section is not a field"
    );
    assert_eq!(s, before, "a refused path changes nothing");
}

#[test]
fn set_reads_choices_with_data_as_ron_or_json_and_switches_options_off() {
    let mut s = presets::default_scenario();
    s.set("tuning.pfc.setpoint=Polynomial(2)").expect("RON");
    s.set("tuning.pfc.coincidence={\"Samples\":[5,10]}")
        .expect("JSON");
    s.set("tuning.cascaded.speed.coincidence=Samples([4, 8, 16])")
        .expect("RON");
    s.set("plant.current_loop_bandwidth_hz=800").expect("on");
    s.set("plant.encoder_resolution_m=1e-6").expect("on");
    s.set("plant.encoder_resolution_m=null").expect("off");
    assert_eq!(
        s.tuning.pfc.setpoint,
        SetpointHandling::Polynomial(2),
        "RON variant with data"
    );
    assert_eq!(
        s.tuning.pfc.coincidence,
        Coincidence::Samples(vec![5, 10]),
        "JSON variant with data"
    );
    assert_eq!(
        s.tuning.cascaded.speed.coincidence,
        Coincidence::Samples(vec![4, 8, 16]),
        "under the cascade's path"
    );
    assert_eq!(
        (
            s.plant.current_loop_bandwidth_hz,
            s.plant.encoder_resolution_m
        ),
        (Some(800.0), None),
        "optional numbers on and off"
    );
}

#[test]
fn every_numeric_field_set_beyond_its_range_is_refused_naming_its_path_and_range() {
    let base = presets::default_scenario();
    for entry in schema::entries() {
        let Some((min, max)) = entry.limits(&base) else {
            continue;
        };
        for value in [max + max.abs() + 1.0, min - min.abs() - 1.0, f64::NAN] {
            let mut s = base.clone();
            s.set(&format!("{}={value}", entry.path()))
                .unwrap_or_else(|e| panic!("{}: a number is read: {e}", entry.path()));
            let err = s.check().expect_err("out of range");
            let ScenarioError::OutOfRange { field, allowed, .. } = &err else {
                panic!("{}: an out-of-range error, got {err:?}", entry.path());
            };
            assert_eq!(field, &entry.path(), "names the field: {err}");
            assert!(
                allowed.starts_with(&format!("{min} to {max}")),
                "{}: gives the range: {err}",
                entry.path()
            );
        }
    }
}

#[test]
fn every_numeric_field_accepts_its_limits_and_set_reads_them_back() {
    let base = presets::default_scenario();
    for entry in schema::entries() {
        let Some((min, max)) = entry.limits(&base) else {
            continue;
        };
        let away = entry.range().and_then(|r| r.away_from_zero).unwrap_or(0.0);
        for value in [min, max] {
            let value = if value.abs() < away { away } else { value };
            let mut s = base.clone();
            s.set(&format!("{}={value}", entry.path()))
                .unwrap_or_else(|e| panic!("{}: {e}", entry.path()));
            assert_eq!(entry.number(&s), Some(value), "{}: read back", entry.path());
            s.check()
                .unwrap_or_else(|e| panic!("{} = {value} is allowed: {e}", entry.path()));
        }
    }
}

/// A file of the format before the `spec` section: its tolerance band and overshoot
/// specification under `simulation`.
const FORMER_FILE: &str = "(
    version: 1,
    name: \"older\",
    simulation: (
        sample_time_s: 0.0005,
        settling_window_s: 1.0,
        position_tolerance_m: 0.0004,
        overshoot_spec_m: 0.0003,
    ),
)";

#[test]
fn a_file_of_the_former_format_reads_its_band_and_overshoot_into_the_spec() {
    let checked = Scenario::from_ron(FORMER_FILE).expect("the former format reads");
    let s = checked.get();
    assert_eq!(
        s.spec.motor_window_m, 4e-4,
        "the band is the motor's window"
    );
    assert_eq!(
        s.spec.overshoot_limit_m, 3e-4,
        "the specification is the limit"
    );
    assert_eq!(
        (
            s.simulation.position_tolerance_m,
            s.simulation.overshoot_spec_m
        ),
        (None, None),
        "nothing is left under the former names"
    );
    let written = s.to_ron();
    assert!(
        !written.contains("position_tolerance_m") && written.contains("motor_window_m: 0.0004"),
        "it is written in the present format:\n{written}"
    );
    assert_eq!(
        Scenario::from_ron(&written).expect("reads back").get(),
        s,
        "and reads back the same"
    );
}

#[test]
fn a_file_giving_a_field_under_both_names_differently_is_refused_naming_both() {
    let both = FORMER_FILE.replace(
        "    ),\n)",
        "    ),\n    spec: (motor_window_m: 0.0002),\n)",
    );
    let e = Scenario::from_ron(&both).expect_err("two values for one field");
    let text = e.to_string();
    assert!(
        text.contains("spec.motor_window_m") && text.contains("simulation.position_tolerance_m"),
        "names both: {text}"
    );
}

#[test]
fn a_former_path_sets_the_field_it_names_now() {
    let mut s = Scenario::default();
    s.set("simulation.position_tolerance_m=0.001")
        .expect("the former path is taken");
    assert_eq!(s.spec.motor_window_m, 1e-3, "it set the motor's window");
}

#[test]
fn a_file_with_the_former_filters_keys_reads_as_the_same_scenario() {
    let list = "[(place: CurrentSetpoint, filter: Notch(frequency_hz: 40, depth: 0.1, width_hz: \
                20)), (place: SpeedFeedback, filter: LowPass(frequency_hz: 300, damping_ratio: 0.7))]";
    let file = |cascaded: &str, composite: &str| {
        format!("(tuning: (filters: ({cascaded}: {list}, {composite}: {list})))")
    };
    let former = Scenario::from_ron(&file("cascaded", "composite")).expect("the former keys read");
    let now = Scenario::from_ron(&file("cascaded_pfc", "composite_pfc")).expect("the keys read");
    assert_eq!(former.get(), now.get(), "the same scenario");
    for strategy in [Strategy::CascadedPfc, Strategy::CompositePfc] {
        assert_eq!(
            now.get().tuning.filters.of(strategy).len(),
            2,
            "{} carries its two filters",
            strategy.key()
        );
    }
    let written = former.get().to_ron();
    assert!(
        written.contains("cascaded_pfc: [") && written.contains("composite_pfc: ["),
        "written with the keys: {written}"
    );
    let unknown = Scenario::from_ron("(tuning: (filters: (cascade: [])))")
        .expect_err("an unknown key")
        .to_string();
    assert!(
        unknown.contains("`cascade`") && unknown.contains("`cascaded_pfc`"),
        "refused naming the key and the keys allowed: {unknown}"
    );
}

#[test]
fn drive_filters_are_set_saved_and_refused_naming_the_section_and_its_field() {
    let mut s = presets::default_scenario();
    s.set(
        "tuning.filters.industrial=[(place: SpeedFeedback, filter: LowPass(frequency_hz: 300, \
         damping_ratio: 0.7)), (filter: Notch(frequency_hz: 40, depth: 0.1, width_hz: 20))]",
    )
    .expect("RON");
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("filtered.ron");
    s.save(&path).expect("saves");
    let back = Scenario::load(&path).expect("a pair of filters loads and checks");
    assert_eq!(back.get(), &s, "saved and read back");
    let refused = |set: &str| {
        let mut t = s.clone();
        t.set(set).expect("a value of the field's type");
        t.check().expect_err("refused").to_string()
    };
    // Nyquist is 1 kHz at Te = 0.5 ms; 0.9 of it is allowed.
    let msg = refused(
        "tuning.filters.industrial=[(filter: Notch(frequency_hz: 950, depth: 0.1, width_hz: 20))]",
    );
    assert!(
        msg.starts_with("tuning.filters.industrial[0].frequency_hz = 950"),
        "{msg}"
    );
    let msg = refused(
        "tuning.filters.composite_pfc=[(filter: Notch(frequency_hz: 40, depth: 1.5, width_hz: \
         20))]",
    );
    assert!(
        msg.starts_with("tuning.filters.composite_pfc[0].depth = 1.5"),
        "{msg}"
    );
    // The former name of cascaded PFC's filters is taken, and the error names them now.
    let five = format!(
        "tuning.filters.cascaded=[{}]",
        ["(filter: LowPass(frequency_hz: 300, damping_ratio: 0.7))"; 5].join(", ")
    );
    let msg = refused(&five);
    assert!(msg.starts_with("tuning.filters.cascaded_pfc = 5"), "{msg}");
    let msg = refused(
        "tuning.filters.pfc=[(place: SpeedFeedback, filter: LowPass(frequency_hz: 300, \
         damping_ratio: 0.7))]",
    );
    assert!(
        msg.starts_with("tuning.filters.pfc") && msg.contains("current set-point"),
        "the literal global PFC reads no speed: {msg}"
    );
}
