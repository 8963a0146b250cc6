//! `stability --json` exports minimal controllers: the loop a user rebuilds from the exported
//! plant and controller (here with nalgebra, from the JSON alone) has as its eigenvalues exactly
//! the closed-loop poles the tool prints, and as its spectral radius the printed one, for every
//! strategy on the default scenario and on a preset with a chain; the PFC models' unread position
//! states are listed beside the controller, not hidden in it.

use nalgebra::{Complex, DMatrix};
use pfc_workbench::engine::model::eigen::eigenvalues;

#[path = "common/cli.rs"]
mod cli;
#[path = "common/state_space.rs"]
mod state_space;

use cli::{run, stderr, stdout};
use state_space::matrix;

/// The closed loop's state matrix as a user writes it: the plant `x⁺ = Ap x + Bp u`, `y = Cp x`
/// (no feed-through), the controller `xc⁺ = Ac xc + By y`, `u = Cc xc + Dy y` (its first input
/// the measured position, the reference signals at zero).
fn closed_loop(plant: &serde_json::Value, controller: &serde_json::Value) -> DMatrix<f64> {
    let (ap, bp, cp) = (
        matrix(&plant["a"]),
        matrix(&plant["b"]),
        matrix(&plant["c"]),
    );
    let (ac, bc, cc, dc) = (
        matrix(&controller["a"]),
        matrix(&controller["b"]),
        matrix(&controller["c"]),
        matrix(&controller["d"]),
    );
    let (np, nc) = (ap.nrows(), ac.nrows());
    let by = bc.columns(0, 1).into_owned();
    let dy = dc[(0, 0)];
    let mut a = DMatrix::zeros(np + nc, np + nc);
    a.view_mut((0, 0), (np, np))
        .copy_from(&(&ap + &bp * &cp * dy));
    if nc > 0 {
        a.view_mut((0, np), (np, nc)).copy_from(&(&bp * &cc));
        a.view_mut((np, 0), (nc, np)).copy_from(&(&by * &cp));
        a.view_mut((np, np), (nc, nc)).copy_from(&ac);
    }
    a
}

/// Sorted as the tool sorts its poles: by decreasing modulus, then increasing imaginary part.
fn sorted(mut poles: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
    poles.sort_by(|p, q| q.norm().total_cmp(&p.norm()).then(p.im.total_cmp(&q.im)));
    poles
}

fn check_preset(preset: &str) {
    let o = run(&["stability", preset, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    assert_eq!(
        v["minimal_tolerance"].as_f64(),
        Some(1e-10),
        "the tolerance stated"
    );
    let plant = &v["plant"];
    let rows = v["strategies"].as_array().expect("strategies");
    assert_eq!(rows.len(), 4, "every strategy");
    for row in rows {
        let strategy = row["strategy"].as_str().expect("a key");
        let controller = &row["controller"];
        let a = closed_loop(plant, controller);
        let rebuilt = sorted(eigenvalues(&a).expect("the loop's eigenvalues converge"));
        let printed = sorted(
            row["closed_loop_poles"]
                .as_array()
                .expect("poles printed")
                .iter()
                .map(|p| Complex::new(p["re"].as_f64().expect("re"), p["im"].as_f64().expect("im")))
                .collect(),
        );
        assert_eq!(
            rebuilt.len(),
            printed.len(),
            "{preset} {strategy}: one eigenvalue of the rebuilt loop per printed pole"
        );
        for (got, expected) in rebuilt.iter().zip(&printed) {
            assert!(
                (got - expected).norm() <= 1e-9 * expected.norm().max(1.0),
                "{preset} {strategy}: rebuilt {got} vs printed {expected}"
            );
        }
        let radius = rebuilt.iter().map(|p| p.norm()).fold(0.0, f64::max);
        let printed_radius = row["spectral_radius"].as_f64().expect("radius");
        assert!(
            (radius - printed_radius).abs() <= 1e-9 * printed_radius,
            "{preset} {strategy}: rebuilt radius {radius} vs printed {printed_radius}"
        );
        // No eigenvalue of the rebuilt loop sits on the unit circle: a stable loop reads as one.
        assert!(
            radius < 1.0 - 1e-6,
            "{preset} {strategy}: the rebuilt loop is not marginal (radius {radius})"
        );
        // The PFC models' position, which no output reads, is listed beside the controller.
        let left_out = row["states_left_out"].as_array().expect("listed");
        let expected_left_out: &[&str] = match strategy {
            "pfc" => &["PFC model state 0"],
            "cascaded_pfc" => &["position PFC model state 0"],
            _ => &[],
        };
        let names: Vec<&str> = left_out
            .iter()
            .map(|s| s["state"].as_str().expect("a name"))
            .collect();
        assert_eq!(names, expected_left_out, "{preset} {strategy}: left out");
        for s in left_out {
            assert_eq!(s["eigenvalue_re"].as_f64(), Some(1.0), "{s}");
            assert_eq!(s["eigenvalue_im"].as_f64(), Some(0.0), "{s}");
            assert_eq!(
                s["note"], "not read by any output: its eigenvalue 1 is not a pole of the loop",
                "{s}"
            );
        }
    }
}

#[test]
fn the_loop_rebuilt_from_the_export_has_the_printed_poles_on_the_default_scenario() {
    check_preset("cascaded_pfc");
}

#[test]
fn the_loop_rebuilt_from_the_export_has_the_printed_poles_on_a_chain() {
    check_preset("gantry_two_modes");
}

/// The rows of the generated source's `FEEDBACK` table (equation 0 the command, `1 + i` the
/// update of state `x[i]`, columns the values `v[]`, the states first).
fn feedback_rows(source: &str) -> Vec<Vec<f64>> {
    let start = source.find("FEEDBACK[").expect("a FEEDBACK table");
    let body = &source[start..];
    let body = &body[body.find("= {").expect("its rows") + 3..body.find("};").expect("its end")];
    body.lines()
        .filter_map(|l| l.trim().strip_prefix('{'))
        .map(|l| {
            l.trim_end_matches(',')
                .trim_end_matches('}')
                .split(',')
                .map(|x| x.trim().parse::<f64>().expect("a number"))
                .collect()
        })
        .collect()
}

/// The generated C of each strategy names, in its header's comment, the states that no output
/// reads, and the module itself proves it: each such `x[i]` is read by no row of its `FEEDBACK`
/// table but its own update. The other strategies name none.
#[test]
fn the_generated_c_flags_the_states_no_output_reads_and_its_tables_agree() {
    use pfc_workbench::engine::control::strategy::Strategy;
    use pfc_workbench::engine::export::codegen::{CodeOptions, controller_code};
    use pfc_workbench::engine::scenario::presets::builtin;
    for preset in ["cascaded_pfc", "gantry_two_modes"] {
        let checked = builtin(preset).expect("preset");
        for &strategy in Strategy::ALL {
            let code =
                controller_code(&checked, strategy, CodeOptions::default()).expect("generated");
            let expected: &[usize] = match strategy {
                Strategy::Pfc => &[0],
                Strategy::CascadedPfc => &[1],
                _ => &[],
            };
            assert_eq!(
                code.left_out.len(),
                expected.len(),
                "{preset} {strategy:?}: {:?}",
                code.left_out
            );
            let rows = feedback_rows(&code.module.source);
            assert_eq!(
                rows.len(),
                code.states + 1,
                "one row per state and the command"
            );
            for (&i, text) in expected.iter().zip(&code.left_out) {
                assert!(
                    text.starts_with(&format!("x[{i}] (")),
                    "{preset} {strategy:?}: {text}"
                );
                let header: String = code
                    .module
                    .header
                    .lines()
                    .map(|l| l.trim_start_matches(" *").trim())
                    .collect::<Vec<_>>()
                    .join(" ");
                assert!(
                    header.contains(&format!(
                        "State x[{i}] (PFC model state 0) is not read by any output: its \
                         eigenvalue 1 is not a pole of the loop."
                    )) || header.contains(&format!(
                        "State x[{i}] (position PFC model state 0) is not read by any output: \
                         its eigenvalue 1 is not a pole of the loop."
                    )),
                    "{preset} {strategy:?}: flagged in the header:\n{}",
                    code.module.header
                );
                for (e, row) in rows.iter().enumerate() {
                    if e != 1 + i {
                        assert_eq!(
                            row[i], 0.0,
                            "{preset} {strategy:?}: equation {e} reads x[{i}]"
                        );
                    }
                }
            }
        }
    }
}
