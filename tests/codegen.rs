//! Each strategy's control law as generated C (issue 14, first step): the module compiles without
//! a warning under `-std=c99 -Wall -Wextra -pedantic`, and driven with the inputs of the engine's
//! own closed-loop run (the measured motor position and the planner's reference signals, sample
//! by sample) it returns the engine's current at every sample.

use std::fmt::Write as _;
use std::path::Path;
use std::process::{Command, Stdio};

use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::model::trajectory::{Profile, Series};
use pfc_workbench::engine::scenario::{CheckedScenario, Scenario, simulate_strategy};

/// The driver: reads `y w[0] … w[NW−1]` per line, prints the current of each step.
fn driver(name: &str, references: usize) -> String {
    let nw = references.max(1);
    format!(
        "#include <stdio.h>\n#include \"{name}.h\"\n\
         int main(void) {{\n    {name}_state s;\n    double y;\n    double w[{nw}] = {{0.0}};\n    \
         int k;\n    long n = 0;\n    while (scanf(\"%lf\", &y) == 1) {{\n        \
         for (k = 0; k < {references}; ++k) {{\n            if (scanf(\"%lf\", &w[k]) != 1) {{\n                \
         return 1;\n            }}\n        }}\n        if (n == 0) {{\n            {name}_init(&s, y);\n        }}\n        \
         printf(\"%.17g\\n\", {name}_step(&s, y, w));\n        ++n;\n    }}\n    return 0;\n}}\n"
    )
}

/// Compiles `name`'s module and its driver in `dir`; panics with the compiler's words.
fn compile(dir: &Path, name: &str) -> std::path::PathBuf {
    let exe = dir.join(name);
    let out = Command::new("cc")
        .args([
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-pedantic",
            "-Werror",
            "-O2",
            "-o",
        ])
        .arg(&exe)
        .arg(dir.join("driver.c"))
        .arg(dir.join(format!("{name}.c")))
        .output()
        .expect("the system C compiler (cc) runs");
    assert!(
        out.status.success(),
        "{name} must compile without warnings:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    exe
}

/// Generates `strategy`'s law of `scenario`, runs the engine and the C module on the same inputs,
/// and returns the largest difference of currents relative to the run's peak current.
fn compare(scenario: &CheckedScenario, strategy: Strategy) -> f64 {
    let run = simulate_strategy(scenario, strategy).expect("the engine runs");
    let controller = scenario.controller(strategy).expect("the law builds");
    let law = &controller.law;
    let name = format!("pfcwb_{}", strategy.key());
    let module = law.c_module(&name, &format!("test module of {}", strategy.label()));
    let dir = tempfile::tempdir().expect("a temporary directory");
    std::fs::write(dir.path().join(format!("{name}.h")), &module.header).expect("header");
    std::fs::write(dir.path().join(format!("{name}.c")), &module.source).expect("source");
    std::fs::write(
        dir.path().join("driver.c"),
        driver(&name, law.references.len()),
    )
    .expect("driver");
    let exe = compile(dir.path(), &name);
    let te = scenario.get().simulation.sample_time_s;
    let samples = run.traces.len();
    let reference = scenario.trajectory().sampled_series(
        te,
        samples + law.horizon() + 1,
        Series {
            acceleration: true,
            jerk: true,
        },
    );
    let mut input = String::new();
    for n in 0..samples {
        let _ = write!(input, "{:.17e}", run.traces.motor_pos_m[n]);
        for r in &law.references {
            let _ = write!(input, " {:.17e}", r.sample(&reference, n));
        }
        input.push('\n');
    }
    // The inputs from a file: a pipe written while the driver's output fills its own would
    // deadlock.
    let inputs = dir.path().join("inputs.txt");
    std::fs::write(&inputs, input).expect("inputs written");
    let out = Command::new(&exe)
        .stdin(Stdio::from(std::fs::File::open(&inputs).expect("inputs")))
        .stdout(Stdio::piped())
        .output()
        .expect("the driver runs");
    assert!(out.status.success(), "the driver read every line");
    let currents: Vec<f64> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| l.trim().parse().expect("a number"))
        .collect();
    assert_eq!(currents.len(), samples, "one current per sample");
    let peak = run
        .traces
        .current_a
        .iter()
        .fold(0.0_f64, |m, c| m.max(c.abs()))
        .max(1e-12);
    currents
        .iter()
        .zip(&run.traces.current_a)
        .fold(0.0_f64, |m, (c, e)| m.max((c - e).abs()))
        / peak
}

fn preset_files() -> Vec<Scenario> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("presets");
    let mut out: Vec<Scenario> = std::fs::read_dir(dir)
        .expect("presets/")
        .filter_map(|e| {
            let path = e.ok()?.path();
            (path.extension()? == "ron").then(|| {
                let text = std::fs::read_to_string(&path).expect("readable");
                Scenario::from_ron(&text)
                    .expect("a preset parses")
                    .get()
                    .clone()
            })
        })
        .collect();
    out.sort_by(|a, b| a.name.cmp(&b.name));
    out
}

#[test]
fn the_generated_c_law_returns_the_engines_current_at_every_sample() {
    for preset in preset_files() {
        for profile in [Profile::BangBangAcceleration, Profile::BangBangJerk] {
            let mut s = preset.clone();
            s.trajectory.profile = profile;
            let checked = s.check().expect("a preset checks");
            for strategy in Strategy::ALL {
                let gap = compare(&checked, strategy);
                assert!(
                    gap <= 1e-9,
                    "{}, {profile:?}, {strategy:?}: {gap:e} of the peak current",
                    preset.name
                );
            }
        }
    }
}

#[test]
fn integral_action_clipping_and_polynomial_set_points_are_the_engines_too() {
    // A current limit the moves reach (the anti-windup rules act), integral action in every PFC
    // loop and the polynomial set-point handling.
    let mut s = pfc_workbench::engine::scenario::presets::default_scenario();
    s.plant.current_limit_a = 9.0;
    s.tuning.industrial.kp_per_s = 20.0;
    s.tuning.pfc.integral_gain = 5.0;
    s.tuning.cascaded.speed.integral_gain = 10.0;
    s.tuning.cascaded.position.integral_gain = 2.0;
    s.tuning.composite.speed.integral_gain = 10.0;
    s.tuning.pfc.setpoint = pfc_workbench::engine::control::pfc::SetpointHandling::Polynomial(2);
    let checked = s.check().expect("checks");
    for strategy in Strategy::ALL {
        let run = simulate_strategy(&checked, strategy).expect("runs");
        assert!(
            run.metrics.time_at_current_limit_s > 0.0,
            "{strategy:?}: the clip acts"
        );
        let gap = compare(&checked, strategy);
        assert!(gap <= 1e-9, "{strategy:?}: {gap:e} of the peak current");
    }
}
