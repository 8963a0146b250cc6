//! `stability` on the command line: every strategy's margins and Bode data, an unstable tuning
//! marked, each loop exported as state-space matrices that rebuild its margins with independent
//! arithmetic, and notches placed on the drive and written into a scenario that passes its check.

use nalgebra::{Complex, DMatrix};

#[path = "common/cli.rs"]
mod cli;
#[path = "common/state_space.rs"]
mod state_space;

use cli::{run, stderr, stdout};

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

/// A matrix of a state-space export (a list of rows) as a complex nalgebra matrix.
fn matrix(v: &serde_json::Value) -> DMatrix<Complex<f64>> {
    state_space::matrix(v).map(|x| Complex::new(x, 0.0))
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
fn the_phase_budget_is_set_on_the_command_line_and_decides_where_it_binds() {
    let place = |budget: &str| {
        run(&[
            "stability",
            "gantry_two_modes",
            "--strategies",
            "composite_pfc",
            "--place-notches",
            "--set",
            &format!("tuning.filters.phase_budget_deg={budget}"),
        ])
    };
    let tight = place("15");
    assert!(tight.status.success(), "{}", stderr(&tight));
    let text = stdout(&tight);
    assert!(
        text.contains("mode 15.18 Hz")
            && text.contains("no notch needed: phase-stabilised")
            && text.contains("over the 15.0° phase budget")
            && !text.contains("warning:"),
        "{text}"
    );
    let loose = place("20");
    let text = stdout(&loose);
    assert!(
        text.contains("phase budget 20.0°") && text.contains("notch at 15.18 Hz"),
        "{text}"
    );
    let refused = place("120");
    assert_eq!(refused.status.code(), Some(2), "{}", stderr(&refused));
    assert!(
        stderr(&refused).contains("tuning.filters.phase_budget_deg"),
        "{}",
        stderr(&refused)
    );
}
