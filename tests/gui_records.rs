//! The window's column-mapping dialog on records from real axes: a scope's `;` export with
//! decimal commas and units in its header is pre-filled by the engine's guess, shows the
//! reader's notes and is overlaid in its units; a mapping remembered in the units of before
//! (`Milli`) still loads and is applied. It is not the reader's test (`tests/records.rs`).

mod common;

use common::{harness, harness_with, settle};
use egui_kittest::kittest::Queryable as _;
use pfc_workbench::engine::identification::{ColumnMapping, Unit};
use pfc_workbench::gui::{Command, PersistedState};

/// `rows` samples of a move at 1 kHz from 3 s: time [s], motor position [m], current [A].
fn samples(rows: usize) -> Vec<[f64; 3]> {
    (0..rows)
        .map(|k| {
            let t = 3.0 + k as f64 * 1e-3;
            let phase = std::f64::consts::TAU * (t - 3.0);
            [t, 0.02 * (1.0 - phase.cos()), 2.0 * phase.cos()]
        })
        .collect()
}

#[test]
fn a_semicolon_export_with_decimal_commas_is_guessed_its_notes_shown_and_overlaid_in_mm() {
    let mut harness = harness();
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("scope.csv");
    let rows = samples(300);
    let mut text = String::from("# Drive 3 scope\nZeit [ms];Ist Position [mm];iq\n");
    for [t, x, i] in &rows {
        let row = format!("{:.3};{:.6};{:.6}\n", 1e3 * t, 1e3 * x, i);
        text.push_str(&row.replace('.', ","));
    }
    std::fs::write(&path, text).expect("write the export");
    harness.state_mut().queue(Command::ImportMeasured(path));
    settle(&mut harness);
    harness.get_by_label("`iq` has no unit in the header: read as A");
    harness.get_by_label("the numbers are read with decimal commas");
    harness.get_by_label("Overlay measured trace").click();
    settle(&mut harness);
    let trace = &harness.state().measured().expect("overlaid").trace;
    assert_eq!(trace.t_s.len(), rows.len(), "every row");
    for (k, [t, x, _]) in rows.iter().enumerate() {
        assert!(
            (trace.t_s[k] - (t - 3.0)).abs() < 1e-9,
            "ms read in s from 0, sample {k}: {}",
            trace.t_s[k]
        );
        assert!(
            (trace.motor_pos_m[k] - x).abs() < 1e-9,
            "mm read in m, sample {k}: {}",
            trace.motor_pos_m[k]
        );
    }
    let remembered = harness.state().persisted().measured_mappings;
    let mapping = remembered.values().next().expect("remembered");
    assert_eq!(
        mapping.motor_position.unit,
        Unit::Millimetre,
        "remembered in mm"
    );
}

#[test]
fn a_mapping_remembered_in_the_former_units_loads_and_is_applied() {
    let stored = "(time: (name: \"time\", unit: Milli), motor_position: (name: \"pos\", unit: \
                  Micro), current: Some((name: \"iq\", unit: Si)), load_position: None, \
                  load_acceleration: None)";
    let mapping: ColumnMapping = ron::from_str(stored).expect("the former mapping loads");
    let mut state = PersistedState::default();
    state
        .measured_mappings
        .insert("time,pos,iq".to_owned(), mapping);
    let mut harness = harness_with(state);
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("old.csv");
    let rows = samples(100);
    let mut text = String::from("time,pos,iq\n");
    for [t, x, i] in &rows {
        text.push_str(&format!("{},{},{i}\n", 1e3 * t, 1e6 * x));
    }
    std::fs::write(&path, text).expect("write the record");
    harness.state_mut().queue(Command::ImportMeasured(path));
    settle(&mut harness);
    harness.get_by_label("Overlay measured trace").click();
    settle(&mut harness);
    let trace = &harness.state().measured().expect("overlaid").trace;
    for (k, [_, x, _]) in rows.iter().enumerate() {
        assert!(
            (trace.motor_pos_m[k] - x).abs() < 1e-12,
            "the remembered µm, not the guess's m, sample {k}: {}",
            trace.motor_pos_m[k]
        );
    }
    assert!(
        (trace.t_s[99] - 0.099).abs() < 1e-12,
        "the remembered ms: {}",
        trace.t_s[99]
    );
}
