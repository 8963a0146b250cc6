//! `identify` on records from real axes, on the command line: the workbench's own simulated move
//! rewritten as a scope writes it (a header with units in mm, a reference column; a rotary
//! encoder in rad behind a 10 mm lead with a torque constant; a sample index) gives the same
//! rigid fit as the record it came from, and the reader's notes print before the fit; an
//! `excite --simulate` experiment rewritten with its positions in mm gives the same flexible fit
//! (k in the hundred thousands of N/m, not a thousandth of it). It is not the fits' test
//! (`tests/identify.rs`, `tests/cli_identify.rs`, `tests/flexible_identification.rs`).

#[path = "common/cli.rs"]
mod cli;

use std::f64::consts::TAU;
use std::path::Path;

use cli::{run, stderr, stdout};

/// The columns of `simulate --csv`'s record: time [s], motor position [m], current [A].
fn simulated(dir: &Path) -> (String, Vec<[f64; 3]>) {
    let csv = dir.join("move.csv");
    let path = csv.to_str().expect("utf-8").to_owned();
    let o = run(&["simulate", "cascaded_pfc", "--csv", &path]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).expect("read the record");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let at = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("`{name}` in {header:?}"))
    };
    let (t, x, i) = (at("t_s"), at("motor_pos_m"), at("current_a"));
    let rows = lines
        .map(|l| {
            let cells: Vec<f64> = l.split(',').map(|c| c.parse().expect("a number")).collect();
            [cells[t], cells[x], cells[i]]
        })
        .collect();
    (path, rows)
}

/// The fit's figures (mass, viscous and dry friction, constant force: `None` when not fitted)
/// from `identify --json` with `args`.
fn figures(args: &[&str]) -> Vec<Option<f64>> {
    let json: serde_json::Value =
        serde_json::from_str(&identify(&[args, &["--json"]].concat())).expect("identify's JSON");
    assert!(json["mass_kg"]["value"].is_f64(), "a mass in {json}");
    [
        "mass_kg",
        "viscous_friction_n_s_per_m",
        "dry_friction_n",
        "constant_force_n",
    ]
    .iter()
    .map(|key| json[key]["value"].as_f64())
    .collect()
}

/// Whether two fits agree to the rounding of a record rewritten in other units.
fn assert_same_fit(a: &[Option<f64>], b: &[Option<f64>], what: &str) {
    for (x, y) in a.iter().zip(b) {
        let same = match (x, y) {
            (Some(x), Some(y)) => (x - y).abs() <= 1e-9 * x.abs().max(1.0),
            (None, None) => true,
            _ => false,
        };
        assert!(same, "{what}: {a:?} against {b:?}");
    }
}

fn identify(args: &[&str]) -> String {
    let o = run(&[&["identify"], args].concat());
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    stdout(&o)
}

#[test]
fn a_scope_header_in_mm_with_a_reference_gives_the_fit_of_the_record_in_m() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let (own, rows) = simulated(dir.path());
    let linear = figures(&[&own]);
    let mut text = String::from("\u{feff}Time [s];Reference [mm];Position [mm];Current [A]\n");
    for [t, x, i] in &rows {
        let row = format!("{t:e};{:e};{:e};{i:e}\n", 1e3 * x + 0.5, 1e3 * x);
        text.push_str(&row);
    }
    let scope = dir.path().join("scope.csv");
    std::fs::write(&scope, text).expect("write");
    let read = figures(&[scope.to_str().expect("utf-8")]);
    assert_same_fit(&linear, &read, "the same fit in mm as in m");
}

#[test]
fn a_rotary_record_behind_a_10_mm_lead_gives_the_fit_of_its_linear_twin() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let (own, rows) = simulated(dir.path());
    let lead = 0.010;
    let linear = figures(&[&own, "--force-constant-n-per-a", "20"]);
    let mut text = String::from("n,theta [rad],iq [mA]\n");
    for (k, [_, x, i]) in rows.iter().enumerate() {
        text.push_str(&format!("{k},{:e},{:e}\n", x * TAU / lead, 1e3 * i));
    }
    let rotary = dir.path().join("rotary.csv");
    std::fs::write(&rotary, text).expect("write");
    let path = rotary.to_str().expect("utf-8");
    let rate = format!("{}", 1.0 / (rows[1][0] - rows[0][0]));
    let kt = format!("{:e}", 20.0 * lead / TAU);
    let twin = [
        path,
        "--sample-rate-hz",
        &rate,
        "--lead-m-per-rev",
        "0.01",
        "--torque-constant-nm-per-a",
        &kt,
    ];
    assert_same_fit(&linear, &figures(&twin), "the twin's fit");
    let read = identify(&twin);
    let note = read
        .lines()
        .position(|l| {
            l == "the motor position `theta [rad]` is read in the axis's m through the lead of \
                  0.01 m/rev"
        })
        .unwrap_or_else(|| panic!("the transmission said: {read}"));
    let mass = read
        .lines()
        .position(|l| l.starts_with("mass"))
        .expect("a mass");
    assert!(note < mass, "the notes print before the fit: {read}");

    // Without the lead the fit is rotary, in kg·m²; without the torque constant it is refused.
    let rotary_fit = identify(&[
        path,
        "--sample-rate-hz",
        &rate,
        "--torque-constant-nm-per-a",
        &kt,
    ]);
    assert!(
        rotary_fit
            .lines()
            .any(|l| l.starts_with("mass") && l.contains(" kg·m² ± ")),
        "{rotary_fit}"
    );
    let o = run(&[
        "identify",
        "--flexible",
        path,
        "--sample-rate-hz",
        &rate,
        "--torque-constant-nm-per-a",
        &kt,
    ]);
    assert!(!o.status.success(), "the flexible model is a linear axis's");
    assert!(
        stderr(&o).contains(
            "the record's motor position is rotary and the flexible model is a linear axis's: \
             give the transmission (--lead-m-per-rev, or --gear-ratio with --pinion-radius-m)"
        ),
        "{}",
        stderr(&o)
    );
    let o = run(&["identify", path, "--sample-rate-hz", &rate]);
    assert!(!o.status.success(), "no torque constant");
    assert!(
        stderr(&o).contains("give torque_constant_nm_per_a (--torque-constant-nm-per-a)"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn an_experiment_rewritten_with_a_header_in_mm_gives_the_flexible_fit_of_its_record_in_m() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let own = dir.path().join("record.csv");
    let o = run(&[
        "excite",
        "cascaded_pfc",
        "--simulate",
        "--noise-a-rms",
        "0.05",
        "--set",
        "plant.encoder_resolution_m=1e-6",
        "--out",
        own.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&own).expect("read the record");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let at = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("`{name}` in {header:?}"))
    };
    let columns = [
        at("t_s"),
        at("motor_pos_m"),
        at("load_pos_m"),
        at("current_a"),
        at("excitation_a"),
    ];
    let mut scope = String::from(
        "Time [s],Reference [mm],Position [mm],Load position [mm],Current [A],Excitation [A]\n",
    );
    for line in lines {
        let cells: Vec<f64> = line
            .split(',')
            .map(|c| c.parse().expect("a number"))
            .collect();
        let [t, x1, x2, i, e] = columns.map(|k| cells[k]);
        scope.push_str(&format!(
            "{t:e},{:e},{:e},{:e},{i:e},{e:e}\n",
            1e3 * x1 + 1.0,
            1e3 * x1,
            1e3 * x2
        ));
    }
    let rewritten = dir.path().join("scope.csv");
    std::fs::write(&rewritten, scope).expect("write");
    let fit = |path: &Path| identify(&["--flexible", path.to_str().expect("utf-8")]);
    let (a, b) = (fit(&own), fit(&rewritten));
    assert!(
        a.contains("\nstiffness k                 127"),
        "a fit: {a}"
    );
    // Every figure alike; the solver's iterations may differ, the positions' last bits
    // differing after ×1000 and back.
    let figures = |out: &str| -> Vec<String> {
        out.lines()
            .filter(|l| !l.starts_with("fit residual"))
            .map(str::to_owned)
            .collect()
    };
    assert_eq!(
        figures(&a),
        figures(&b),
        "the same flexible fit read in mm as in m"
    );
    let residual = |out: &str| {
        out.lines()
            .find(|l| l.starts_with("fit residual"))
            .and_then(|l| l.split(" (").next().map(str::to_owned))
    };
    assert_eq!(residual(&a), residual(&b), "the same residual");
}
