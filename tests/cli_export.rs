//! `export` and `codegen` on the command line: the drive's parameter header names the PFC gains
//! and compiles, and the controller's C modules compile cleanly under the strictest C99 in
//! double and single precision, with or without the planner.

use std::process::Command;

#[path = "common/cli.rs"]
mod cli;
#[path = "common/strict_cc.rs"]
mod strict_cc;

use cli::{run, stderr, stdout};
use strict_cc::strict_cc;

#[test]
fn export_c_header_compiles_and_names_the_pfc_gains() {
    let o = run(&["export", "cascaded_pfc", "--format", "c"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let header = stdout(&o);
    for name in [
        "PFCWB_CASCADED_PFC_POSITION_K0",
        "PFCWB_CASCADED_PFC_SPEED_ALPHA",
        "PFCWB_INDUSTRIAL_SPEED_KV",
        "PFCWB_PFC_GLOBAL_VX_1",
    ] {
        assert!(header.contains(name), "{name} exported");
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("p.h");
    std::fs::write(&path, &header).expect("write");
    if let Ok(cc) = Command::new("cc")
        .args([
            "-fsyntax-only",
            "-Wall",
            "-Werror",
            "-Wno-unused-const-variable",
            "-x",
            "c",
        ])
        .arg(&path)
        .output()
    {
        assert!(
            cc.status.success(),
            "the header must compile: {}",
            String::from_utf8_lossy(&cc.stderr)
        );
    }
    let csv = stdout(&run(&["export", "pfc", "--format", "csv"]));
    assert!(
        csv.starts_with("strategy,loop,parameter,value,unit,meaning"),
        "CSV header"
    );
}

#[test]
fn codegen_writes_c_modules_that_compile_cleanly_in_either_precision_with_or_without_planner() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().to_str().expect("utf-8");
    for extra in [&[][..], &["--precision", "single"], &["--no-planner"]] {
        let mut args = vec!["codegen", "composite_pfc", "--out", out];
        args.extend_from_slice(extra);
        let o = run(&args);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
    }
    let header =
        std::fs::read_to_string(dir.path().join("pfcwb_composite_pfc.h")).expect("the header");
    for text in [
        "pfcwb_composite_pfc_init",
        "pfcwb_composite_pfc_step",
        "Composite PFC, from scenario",
        "w[0]: ",
        "typedef double pfcwb_composite_pfc_real;",
    ] {
        assert!(header.contains(text), "the header has `{text}`");
    }
    assert!(
        !header.contains("_references"),
        "written last without the planner"
    );
    let single = std::fs::read_to_string(dir.path().join("pfcwb_composite_pfc_f32.h"))
        .expect("the single-precision header");
    for text in [
        "typedef float pfcwb_composite_pfc_f32_real;",
        "void pfcwb_composite_pfc_f32_references(unsigned long n",
        "PFCWB_COMPOSITE_PFC_F32_MOVE_DURATION_S",
    ] {
        assert!(
            single.contains(text),
            "the single-precision header has `{text}`"
        );
    }
    for module in ["pfcwb_composite_pfc", "pfcwb_composite_pfc_f32"] {
        let cc = strict_cc()
            .args(["-c", "-o"])
            .arg(dir.path().join(format!("{module}.o")))
            .arg(dir.path().join(format!("{module}.c")))
            .output()
            .expect("the system C compiler runs");
        assert!(
            cc.status.success(),
            "{module}: {}",
            String::from_utf8_lossy(&cc.stderr)
        );
    }
    let o = run(&[
        "codegen",
        "composite_pfc",
        "--out",
        out,
        "--precision",
        "half",
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "an unknown precision is bad input"
    );
    assert!(stderr(&o).contains("single"), "{}", stderr(&o));
}
