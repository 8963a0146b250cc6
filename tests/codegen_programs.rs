//! The programs built around a generated C module: the benchmark program of every strategy, in
//! either precision, with or without the planner, builds without a warning, runs every step of
//! the move and reports a finite cost per call; and the interrupt example of
//! `docs/controller-code.md` compiles against the generated module and pushes the axis forward.

use std::process::Command;

use pfc_workbench::engine::control::law::Precision;
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::export::codegen::{
    CodeOptions, controller_code, controller_module, write_code, write_module,
};
use pfc_workbench::engine::scenario::presets;

#[path = "common/strict_cc.rs"]
mod strict_cc;

use strict_cc::strict_cc;

#[test]
fn the_generated_benchmark_builds_runs_and_reports_the_cost_of_a_step() {
    // Timing is not asserted (docs/controller-code.md states what it measured); the program
    // must build without a warning, run every step of the move and print a finite cost per call.
    let checked = presets::default_scenario().check().expect("checks");
    let dir = tempfile::tempdir().expect("a temporary directory");
    for &strategy in Strategy::ALL {
        for precision in Precision::ALL {
            for planner in [true, false] {
                let options = CodeOptions {
                    precision,
                    planner,
                    benchmark: true,
                };
                let code = controller_code(&checked, strategy, options).expect("the law builds");
                let files = write_code(&code, dir.path()).expect("written");
                let exe = dir.path().join("bench");
                let out = strict_cc()
                    .arg("-o")
                    .arg(&exe)
                    .args(&files[1..])
                    .output()
                    .expect("cc runs");
                let what = format!("{strategy:?}, {precision:?}, planner {planner}");
                assert!(
                    out.status.success(),
                    "{what}: {}",
                    String::from_utf8_lossy(&out.stderr)
                );
                let run = Command::new(&exe).arg("2").output().expect("it runs");
                assert!(run.status.success(), "{what}: the benchmark runs");
                let text = String::from_utf8_lossy(&run.stdout);
                let lines: Vec<&str> = text.lines().collect();
                assert_eq!(lines.len(), 1 + usize::from(planner), "{what}: {text}");
                let name = &code.module.name;
                assert!(lines[0].starts_with(&format!("{name}_step: ")), "{text}");
                for line in lines {
                    let ns: f64 = line
                        .split_whitespace()
                        .nth(1)
                        .and_then(|v| v.parse().ok())
                        .unwrap_or(f64::NAN);
                    assert!(ns.is_finite() && ns >= 0.0, "{what}: {line}");
                    let calls = 2 * checked.samples(&checked.trajectory());
                    assert!(
                        line.ends_with(&format!("({calls} calls)")),
                        "{what}: {line}"
                    );
                }
            }
        }
    }
    let refused = Command::new(dir.path().join("bench"))
        .arg("0")
        .output()
        .expect("it runs");
    assert_eq!(refused.status.code(), Some(2), "no repeats is refused");
}

#[test]
fn the_interrupt_example_in_the_docs_compiles_against_the_generated_module() {
    let chapter = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/controller-code.md"
    ))
    .expect("docs/controller-code.md");
    let section = chapter
        .split("## Calling it from the drive")
        .nth(1)
        .expect("docs/controller-code.md's section on calling the module");
    let example = section
        .split("```c\n")
        .nth(1)
        .and_then(|rest| rest.split("```").next())
        .expect("its C example");
    let checked = presets::default_scenario().check().expect("checks");
    let dir = tempfile::tempdir().expect("a temporary directory");
    let module = controller_module(&checked, Strategy::CascadedPfc, CodeOptions::default())
        .expect("the law builds");
    let files = write_module(&module, dir.path()).expect("written");
    // The drive's functions, declared before the example and defined after it.
    let program = format!(
        "double encoder_position_m(void);\nvoid set_current_reference_a(double current_a);\n\
         {example}\nstatic double applied_a;\ndouble encoder_position_m(void) {{ return 0.0; }}\n\
         void set_current_reference_a(double current_a) {{ applied_a = current_a; }}\n\
         int main(void) {{\n    int k;\n    start_move();\n    for (k = 0; k < 10; ++k) {{\n        \
         control_isr_2khz();\n    }}\n    return applied_a > 0.0 ? 0 : 1;\n}}\n"
    );
    let main = dir.path().join("example.c");
    std::fs::write(&main, program).expect("written");
    let exe = dir.path().join("example");
    let out = strict_cc()
        .arg("-o")
        .arg(&exe)
        .arg(&main)
        .arg(&files[1])
        .output()
        .expect("cc runs");
    assert!(
        out.status.success(),
        "docs/controller-code.md's example compiles: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = Command::new(&exe).output().expect("it runs");
    assert!(
        run.status.success(),
        "the axis held at rest at the start is pushed forward by the move"
    );
}
