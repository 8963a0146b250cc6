//! `excite` and `identify` on the command line: the rigid model fitted from a simulated move and
//! applied to a scenario, the load mode read from the ringing after a move, the flexible model
//! identified from a simulated experiment (its Bode data, its place in a report) and notches
//! placed from the measured response; the columns' units, the band and the excitation checked,
//! each refusal naming what to change.

#[path = "common/cli.rs"]
mod cli;
#[path = "common/refused.rs"]
mod refused;

use cli::{run, stderr, stdout};
use refused::refused;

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
    // The axis reversed: dry friction biases the fitted fv, which is not written.
    assert!(
        out.contains("applied m1, m2, k, ζ (fv kept: the fit does not determine it)"),
        "{out}"
    );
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
    // The light motor's dry friction (the axis reverses about 1300 times) is in the fitted fv
    // and spoils the fit (residual above 1): applied only with confirmation. The notches come
    // from the measured response, not from the fit.
    let identify = [
        "identify",
        &record_arg,
        "--flexible",
        "--apply",
        &scenario_arg,
        "--place-notches",
    ];
    let refused = run(&identify);
    assert_eq!(refused.status.code(), Some(2), "{}", stdout(&refused));
    assert!(
        stderr(&refused).contains("not applied without confirmation (--accept-warnings")
            && stderr(&refused).contains("does not fit the record"),
        "{}",
        stderr(&refused)
    );
    let o = run(&[&identify[..], &["--accept-warnings"]].concat());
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

/// A chain chosen is the model shown: the JSON's top level holds the three masses and two
/// springs of the 2-mode chain (no two-mass stage beside them), the text's table the chain's
/// rows; `--stages` adds the two-mass fit behind it, by name.
#[test]
fn the_model_shown_is_the_chain_chosen_and_its_stages_only_on_request() {
    let dir = tempfile::tempdir().expect("tempdir");
    let record = dir.path().join("record.csv");
    let record_arg = record.to_string_lossy().into_owned();
    // 8 kg behind the default load on a spring whose mode, held at its base, is at 8 Hz.
    let k3 = 8.0 * (std::f64::consts::TAU * 8.0).powi(2);
    let chain = format!("plant.chain=[(mass_kg: 8, stiffness_n_per_m: {k3}, damping_ratio: 0.02)]");
    let o = run(&[
        "excite",
        "default",
        "--set",
        &chain,
        "--simulate",
        "--duration-s",
        "10",
        "--f-min-hz",
        "2",
        "--out",
        &record_arg,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let json = |extra: &[&str]| -> serde_json::Value {
        let o = run(&[&["identify", &record_arg, "--flexible", "--json"], extra].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_str(&stdout(&o)).expect("JSON")
    };
    let plain = json(&[]);
    assert_eq!(plain["model"], "2-mode chain", "{plain}");
    let masses = plain["masses_kg"].as_array().expect("masses");
    assert_eq!(masses.len(), 3, "{plain}");
    assert_eq!(plain["stiffness_n_per_m"].as_array().map(Vec::len), Some(2));
    for (got, want) in masses.iter().zip([30.0, 20.0, 8.0]) {
        let m = got["value"].as_f64().expect("a mass");
        assert!((m / want - 1.0).abs() < 0.05, "{m} kg against {want} kg");
    }
    assert!(
        plain.get("m1_kg").is_none() && plain.get("stages").is_none(),
        "{plain}"
    );
    let staged = json(&["--stages"]);
    assert!(
        staged["stages"]["two_mass"]["m1_kg"]["value"].is_f64()
            && staged["stages"]["chain"]["modes"] == 2,
        "{staged}"
    );
    let o = run(&["identify", &record_arg, "--flexible"]);
    let text = stdout(&o);
    assert!(
        text.starts_with("flexible 2-mode chain")
            && text.contains("\nmass m3 ")
            && !text.contains("load mass m2"),
        "{text}"
    );
}
