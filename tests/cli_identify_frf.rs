//! `identify --frf`: the flexible model fitted to a measured frequency response read from a
//! file, as a drive tool exports it (written by the tests from a simulated experiment's
//! measured response), against the time record's fit; its format rules, refusals and notches.

#[path = "common/cli.rs"]
mod cli;

use std::f64::consts::TAU;
use std::path::Path;

use cli::{run, stderr, stdout};

/// One measured line of the motor's response: frequency \[Hz], magnitude \[m/A], phase \[deg],
/// coherence.
type Line = (f64, f64, f64, f64);

/// The fitted band's lines of the motor's measured response in a `--bode` file.
fn motor_lines(bode: &Path) -> Vec<Line> {
    let text = std::fs::read_to_string(bode).expect("bode read");
    text.lines()
        .skip(1)
        .filter_map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            (cells[0] == "motor_position_m_per_a" && cells[7] == "1").then(|| {
                let n = |k: usize| cells[k].parse::<f64>().expect("a number");
                (n(1), n(2), n(3), n(4))
            })
        })
        .collect()
}

/// A JSON figure's value: `m1_kg` and `m2_kg` the model's first and second masses,
/// `stiffness_n_per_m` its first spring's.
fn value(json: &serde_json::Value, key: &str) -> f64 {
    let figure = match key {
        "m1_kg" => &json["masses_kg"][0],
        "m2_kg" => &json["masses_kg"][1],
        "stiffness_n_per_m" => &json["stiffness_n_per_m"][0],
        other => &json[other],
    };
    figure["value"].as_f64().expect("a value")
}

/// Simulates the default axis's experiment, fits it with `--flexible --json --bode`; returns the
/// fit and the fitted band's lines.
fn simulated(dir: &Path) -> (serde_json::Value, Vec<Line>) {
    let record = dir.join("record.csv");
    let bode = dir.join("bode.csv");
    let o = run(&[
        "excite",
        "default",
        "--simulate",
        "--out",
        record.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&[
        "identify",
        "--flexible",
        record.to_str().expect("utf-8"),
        "--json",
        "--bode",
        bode.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let fit = serde_json::from_str(&stdout(&o)).expect("json");
    let lines = motor_lines(&bode);
    assert!(lines.len() > 100, "the band's lines: {}", lines.len());
    (fit, lines)
}

/// The lines as a drive tool's export: `;`-separated with decimal commas, magnitude in dB of
/// mm/A, phase in degrees, coherence.
fn decibel_file(lines: &[Line]) -> String {
    let mut text = String::from("Frequency [Hz];Magnitude [dB];Phase [deg];Coherence\n");
    for (f, m, p, c) in lines {
        text += &format!("{f};{};{p};{c}\n", 20.0 * (m * 1e3).log10()).replace('.', ",");
    }
    text
}

/// The lines as the speed's real and imaginary parts in m/s/A (`jω` times the position's).
fn speed_file(lines: &[Line]) -> String {
    let mut text = String::from("f,re,im\n");
    for (f, m, p, _) in lines {
        let (re, im) = (m * p.to_radians().cos(), m * p.to_radians().sin());
        let w = TAU * f;
        text += &format!("{f},{},{}\n", -w * im, w * re);
    }
    text
}

/// `identify --frf` on `file` with `extra` flags, successful: its output.
fn frf_run(file: &Path, extra: &[&str]) -> String {
    let mut args = vec!["identify", "--frf", file.to_str().expect("utf-8")];
    args.extend(extra);
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    stdout(&o)
}

/// `identify --frf` on `file` with `extra` flags, as JSON.
fn frf_json(file: &Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["--json"];
    args.extend(extra);
    serde_json::from_str(&frf_run(file, &args)).expect("json")
}

/// The decibel file's flags: in mm/A, sampled at 2 kHz.
const DB_FLAGS: [&str; 4] = ["--frf-unit", "mm/A", "--sample-rate-hz", "2000"];

/// The acceptance: a measured-FRF file of a simulated two-mass axis gives the time-record fit's
/// k, m1, m2 within 1 %, from dB/deg in mm/A with decimal commas and from re/im of the speed.
#[test]
fn a_measured_response_file_gives_the_time_record_fit_within_one_percent() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (fit, lines) = simulated(dir.path());
    let db = dir.path().join("db.csv");
    std::fs::write(&db, decibel_file(&lines)).expect("written");
    let speed = dir.path().join("speed.csv");
    std::fs::write(&speed, speed_file(&lines)).expect("written");
    for (file, unit) in [(&db, "mm/A"), (&speed, "m/s/A")] {
        let given = frf_json(file, &["--frf-unit", unit, "--sample-rate-hz", "2000"]);
        assert_eq!(given["source"], "given", "the source key");
        for key in ["m1_kg", "m2_kg", "stiffness_n_per_m"] {
            let (a, b) = (value(&given, key), value(&fit, key));
            assert!(
                ((a - b) / b).abs() < 0.01,
                "{unit}: {key} {a} from the file against {b} from the record"
            );
        }
    }
    let out = frf_run(&db, &DB_FLAGS);
    assert!(
        out.contains(&format!(
            "flexible two-mass model from a measured response of {} lines",
            lines.len()
        )) && !out.contains("NaN")
            && !out.contains("inf"),
        "{out}"
    );
}

/// The format rules from the command line give one fit: real and imaginary parts of the speed,
/// absolute magnitudes in rad and kHz (a unit in the header needs no flag), an acceleration per
/// % of the rated current, and a rotary response through a lead with its columns named.
#[test]
fn every_format_gives_the_same_fit() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (_, lines) = simulated(dir.path());
    let mut text = String::from("freq [kHz],gain [um/A],arg [rad]\n");
    for (f, m, p, _) in &lines {
        text += &format!("{},{},{}\n", f / 1e3, m * 1e6, p.to_radians());
    }
    let absolute = dir.path().join("absolute.csv");
    std::fs::write(&absolute, text).expect("written");
    let mut text = String::from("Frequency [Hz],Re [mm/s2/%],Im [mm/s2/%]\n");
    for (f, m, p, _) in &lines {
        let w2 = (TAU * f).powi(2);
        let h = -w2 * m * 1e3 * 0.04;
        text += &format!(
            "{f},{},{}\n",
            h * p.to_radians().cos(),
            h * p.to_radians().sin()
        );
    }
    let acceleration = dir.path().join("acceleration.csv");
    std::fs::write(&acceleration, text).expect("written");
    // A rotary response in rad/A behind a 10 mm lead (s = 0.01/2π m/rad), the torque constant
    // 20·s N·m/A giving the same 20 N/A; its columns named, not guessed.
    let s = 0.01 / TAU;
    let mut text = String::from("Hz,X,Y\n");
    for (f, m, p, _) in &lines {
        let h = m / s;
        text += &format!(
            "{f},{},{}\n",
            h * p.to_radians().cos(),
            h * p.to_radians().sin()
        );
    }
    let rotary = dir.path().join("rotary.csv");
    std::fs::write(&rotary, text).expect("written");
    let kt = format!("{}", 20.0 * s);
    let from_rotary = frf_json(
        &rotary,
        &[
            "--sample-rate-hz",
            "2000",
            "--frf-unit",
            "rad/A",
            "--lead-m-per-rev",
            "0.01",
            "--torque-constant-nm-per-a",
            &kt,
            "--frf-column",
            "frequency=Hz",
            "--frf-column",
            "real=X",
            "--frf-column",
            "imaginary=Y",
        ],
    );
    // The speed's real and imaginary parts, without coherence as the others.
    let speed = dir.path().join("speed.csv");
    std::fs::write(&speed, speed_file(&lines)).expect("written");
    let reference = frf_json(&speed, &["--frf-unit", "m/s/A", "--sample-rate-hz", "2000"]);
    let from_absolute = frf_json(&absolute, &["--sample-rate-hz", "2000"]);
    let from_acceleration = frf_json(
        &acceleration,
        &["--sample-rate-hz", "2000", "--rated-current-a", "4"],
    );
    for key in ["m1_kg", "m2_kg", "stiffness_n_per_m"] {
        let want = value(&reference, key);
        for (what, json) in [
            ("um/A, rad, kHz", &from_absolute),
            ("mm/s2/%", &from_acceleration),
            ("rad/A through a lead, named columns", &from_rotary),
        ] {
            let got = value(json, key);
            assert!(
                ((got - want) / want).abs() < 1e-6,
                "{what}: {key} {got} against {want}"
            );
        }
    }
}

/// The refusals name what is missing: the unit's flag, the sample rate's flag, the line and
/// column of a frequency that decreases, the missing column with the columns seen.
#[test]
fn bad_files_are_refused_naming_the_flag_the_line_or_the_column() {
    let dir = tempfile::tempdir().expect("tempdir");
    let file = |name: &str, text: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).expect("written");
        path.to_str().expect("utf-8").to_owned()
    };
    let mut rows = String::from("f [Hz],re,im\n");
    for k in 1..=20 {
        rows += &format!("{k},{},-1\n", 1.0 / f64::from(k));
    }
    let good = file("good.csv", &rows);
    let refused = |args: &[&str], says: &[&str]| {
        let o = run(args);
        assert!(!o.status.success(), "{args:?} refused");
        for said in says {
            assert!(stderr(&o).contains(said), "{args:?}: {}", stderr(&o));
        }
        assert!(!stderr(&o).contains("panicked"), "no panic");
    };
    // A file read in m/A at 1 kHz.
    let in_m_per_a = |path: &str, says: &[&str]| {
        refused(
            &[
                "identify",
                "--frf",
                path,
                "--frf-unit",
                "m/A",
                "--sample-rate-hz",
                "1000",
            ],
            says,
        );
    };
    refused(
        &["identify", "--frf", &good, "--sample-rate-hz", "1000"],
        &["give it with --frf-unit UNIT"],
    );
    refused(
        &["identify", "--frf", &good, "--frf-unit", "m/A"],
        &["give its sample rate with --sample-rate-hz HZ"],
    );
    refused(
        &[
            "identify",
            "--frf",
            &good,
            "--frf-unit",
            "m/A",
            "--sample-rate-hz",
            "30",
        ],
        &["is not below the Nyquist frequency 15 Hz"],
    );
    let decreasing = file("decreasing.csv", &rows.replacen("\n3,", "\n1.5,", 1));
    in_m_per_a(
        &decreasing,
        &["line 4, column `f [Hz]`: the frequency must increase"],
    );
    let missing = file(
        "missing.csv",
        &rows.replacen("f [Hz],re,im", "f [Hz],re,imag part", 1),
    );
    in_m_per_a(
        &missing,
        &[
            "no column is the imaginary part",
            "the columns seen: `f [Hz]`, `re`, `imag part`",
        ],
    );
    refused(
        &[
            "identify",
            "--frf",
            &good,
            "--frf-unit",
            "rad/A",
            "--sample-rate-hz",
            "1000",
        ],
        &["the flexible model is a linear axis's"],
    );
    refused(
        &["identify", "--frf", &good, "--frf-unit", "mm"],
        &["is no response per command unit"],
    );
    refused(
        &["identify", "--frf", &good, "trace.csv"],
        &["cannot be used with"],
    );
}

/// `--apply --place-notches` from a file writes the fitted plant and the notches into a
/// scenario that passes `check`.
#[test]
fn a_response_file_places_notches_into_a_scenario_that_checks() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (_, lines) = simulated(dir.path());
    let db = dir.path().join("db.csv");
    std::fs::write(&db, decibel_file(&lines)).expect("written");
    let scenario = dir.path().join("s.ron");
    std::fs::write(&scenario, stdout(&run(&["preset", "default"]))).expect("written");
    let scenario_arg = scenario.to_str().expect("utf-8");
    let mut flags = DB_FLAGS.to_vec();
    flags.extend(["--apply", scenario_arg, "--place-notches"]);
    let out = frf_run(&db, &flags);
    assert!(
        out.contains("notches placed from the measured response")
            && out.contains("applied m1, m2, k, ζ and fv"),
        "{out}"
    );
    let written = std::fs::read_to_string(&scenario).expect("read");
    assert!(written.contains("stiffness_n_per_m: 127"), "{written}");
    let check = run(&["check", scenario_arg]);
    assert!(check.status.success(), "{}", stdout(&check));
}
