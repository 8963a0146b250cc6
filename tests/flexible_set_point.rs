//! Closed-loop records excited through the position loop's set-point, the reference of an
//! indirect estimate (`S_rx/S_ri`, the set-point `r` in its own unit, which cancels): the fit
//! gives the axis's modes as from an excitation added to the current; without the set-point it
//! estimates from the current, which a stiff loop biases, and says so. On the command line a
//! scope's set-point column in mm is named as the excitation (`--excitation`) and read.

#[path = "common/cli.rs"]
mod cli;
#[path = "common/flexible_records.rs"]
#[expect(
    dead_code,
    reason = "the zoo serves several test files; this one uses some builders"
)]
mod flexible_records;

use flexible_records::{Axis, Load, TE_2_KHZ, set_point_record};
use pfc_workbench::engine::identification::{FitOptions, ResponseSource, identify_flexible_with};

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// A position loop at half the axis's lowest mode: stiff enough that the current follows the
/// loop as much as the set-point.
fn loop_hz(axis: Axis) -> f64 {
    0.5 * axis.chain().modes(true, TE_2_KHZ)[0].0
}

/// The two-mass axis and the three-mass one (a mode below the main one), each excited through
/// its set-point under the stiff loop: the model of the axis, each resonance within 1 % of the
/// axis's, no misfit, estimated from the set-point (the excitation column).
#[test]
fn a_set_point_excitation_gives_the_axis_modes_in_closed_loop() {
    for (axis, modes) in [(Axis::TwoMass, 1), (Axis::ThreeMass, 2)] {
        let truth = axis.chain();
        let free = truth.modes(false, TE_2_KHZ);
        let record = set_point_record(&truth, TE_2_KHZ, loop_hz(axis));
        let fit = identify_flexible_with(
            &record.record(Load::None),
            &truth.setup(),
            FitOptions::default(),
        )
        .unwrap_or_else(|e| panic!("{axis:?}: {e}"));
        assert_eq!(fit.source, ResponseSource::Excitation);
        assert_eq!(fit.modes, modes, "{axis:?}: {}", fit.order_note);
        let resonances: Vec<f64> = match fit.chosen_chain() {
            Some(chain) => chain.resonances_hz.iter().map(|e| e.value).collect(),
            None => vec![fit.resonance_hz.value],
        };
        for (got, want) in resonances.iter().zip(&free) {
            assert!(
                relative(*got, want.0) < 0.01,
                "{axis:?}: {got} Hz against {} Hz",
                want.0
            );
        }
        assert!(!fit.misfit, "{axis:?}: {:?}", fit.warnings);
    }
}

/// The same record without its set-point column: the response is estimated from the current,
/// and the fit says so (the loop biases it).
#[test]
fn without_its_set_point_the_fit_says_it_estimated_from_the_current() {
    let truth = Axis::TwoMass.chain();
    let mut record = set_point_record(&truth, TE_2_KHZ, loop_hz(Axis::TwoMass));
    record.excitation_a = None;
    let fit = identify_flexible_with(
        &record.record(Load::None),
        &truth.setup(),
        FitOptions::default(),
    )
    .expect("a fit");
    assert_eq!(fit.source, ResponseSource::Current);
    assert!(
        fit.warnings.iter().any(|w| w.contains("closed loop")),
        "{:?}",
        fit.warnings
    );
}

/// A scope's export of the set-point experiment, positions in mm, the set-point named as the
/// excitation on the command line: the two-mass model, its resonance within 1 % of the axis's.
#[test]
fn a_set_point_column_in_mm_is_read_as_the_excitation() {
    let truth = Axis::TwoMass.chain();
    let record = set_point_record(&truth, TE_2_KHZ, loop_hz(Axis::TwoMass));
    let set_point = record.excitation_a.as_ref().expect("the set-point column");
    let mut scope = String::from("Time [s],Set-point [mm],Position [mm],Current [A]\n");
    for (n, t) in record.t_s.iter().enumerate() {
        scope.push_str(&format!(
            "{t:e},{:e},{:e},{:e}\n",
            1e3 * set_point[n],
            1e3 * record.motor_pos_m[n],
            record.current_a[n]
        ));
    }
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("scope.csv");
    std::fs::write(&path, scope).expect("write");
    let o = cli::run(&[
        "identify",
        "--flexible",
        path.to_str().expect("utf-8"),
        "--excitation",
        "Set-point",
        "--json",
    ]);
    assert!(o.status.success(), "{}", cli::stderr(&o));
    let json: serde_json::Value = serde_json::from_str(&cli::stdout(&o)).expect("JSON");
    let resonance = json["resonances_hz"][0]["value"]
        .as_f64()
        .unwrap_or_else(|| panic!("a resonance in {json}"));
    let want = truth.modes(false, TE_2_KHZ)[0].0;
    assert!(
        relative(resonance, want) < 0.01,
        "{resonance} Hz against {want} Hz"
    );
}
