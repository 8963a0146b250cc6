//! The one reader of records (`engine::identification::read_record`) on files written here as
//! drive scopes and data loggers write them: a byte-order mark, `;` with decimal commas, tabs,
//! a units row, metadata lines, the usual header names with their units, a sample index, time in
//! ms and µs, rotary positions in rad, deg, rev and counts through a lead, commands in V and ‰;
//! and the refusals (two candidates, none, a unit of another quantity, a missing figure), each
//! naming the columns or the flag. Every record carries what real ones do: noise, a start time
//! that is not 0, an offset on the position. It is not the fits' test.

use std::f64::consts::TAU;
use std::path::PathBuf;

use pfc_workbench::engine::identification::{
    AxisError, AxisSetup, AxisUnits, CommandKind, MeasuredTrace, ReadError, ReadOptions,
    RecordError, Signal, StatedColumn, read_record,
};

/// A deterministic noise in [-1, 1] (a linear congruential generator).
fn noise(n: usize) -> Vec<f64> {
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    (0..n)
        .map(|_| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        })
        .collect()
}

/// A move of `n` samples at 1 kHz starting at 12.5 s: time [s], motor position [m] (an offset
/// of 37 mm, a 1 µm noise), current [A] (a 10 mA noise).
fn axis_move(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let e = noise(2 * n);
    let t: Vec<f64> = (0..n).map(|k| 12.5 + k as f64 * 1e-3).collect();
    let x = (0..n)
        .map(|k| 0.037 + 0.05 * (1.0 - (TAU * 2.0 * (t[k] - 12.5)).cos()) + 1e-6 * e[k])
        .collect();
    let i = (0..n)
        .map(|k| 3.0 * (TAU * 2.0 * (t[k] - 12.5)).cos() + 0.01 * e[n + k])
        .collect();
    (t, x, i)
}

/// The text written to a temporary file, which lives as long as the returned folder.
fn file(text: &[u8]) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("record.csv");
    std::fs::write(&path, text).expect("write the record");
    (dir, path)
}

fn read(text: &[u8], axis: &AxisSetup) -> Result<MeasuredTrace, ReadError> {
    let (_dir, path) = file(text);
    read_record(&path, &[], &[], ReadOptions::default(), axis)
}

/// `a` and `b` agree to `relative` of `b`'s largest magnitude.
fn close(a: &[f64], b: &[f64], relative: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let scale = b.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(1e-300);
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= relative * scale,
            "{what}, sample {k}: {x} against {y}"
        );
    }
}

/// The time from its first sample.
fn from_zero(t: &[f64]) -> Vec<f64> {
    t.iter().map(|v| v - t[0]).collect()
}

#[test]
fn a_scope_header_with_units_is_read_in_them_and_its_reference_is_no_position() {
    let (t, x, i) = axis_move(400);
    let mut text = String::from(
        "\u{feff}Time [s],Reference [mm],Position [mm],Load position [mm],Current [A],\
         Excitation [A]\n",
    );
    for k in 0..t.len() {
        text.push_str(&format!(
            "{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}\n",
            t[k],
            1e3 * (x[k] + 0.002),
            1e3 * x[k],
            1e3 * (x[k] - 1e-4),
            i[k],
            0.1 * i[k]
        ));
    }
    text.push_str("\n\n");
    let trace = read(text.as_bytes(), &AxisSetup::default()).expect("reads");
    close(&trace.t_s, &from_zero(&t), 1e-9, "time from 0");
    close(
        &trace.motor_pos_m,
        &x,
        1e-7,
        "the position in mm, read in m",
    );
    close(
        trace.load_pos_m.as_deref().expect("the load"),
        &x.iter().map(|v| v - 1e-4).collect::<Vec<_>>(),
        1e-7,
        "the load in m",
    );
    close(
        trace.current_a.as_deref().expect("the current"),
        &i,
        1e-6,
        "A",
    );
    assert_eq!(trace.units, AxisUnits::Linear, "a linear axis");
    assert!(
        trace.notes.is_empty(),
        "every unit is in the header: {:?}",
        trace.notes
    );
}

#[test]
fn a_semicolon_file_with_decimal_commas_and_metadata_is_read() {
    let (t, x, i) = axis_move(300);
    let mut text = String::from(
        "Device;Drive 3\nSample rate;1000 Hz\n\nZeit [ms];Ist Position [µm];Strom [mA]\n",
    );
    for k in 0..t.len() {
        let row = format!("{:.3};{:.3};{:.3}\n", 1e3 * t[k], 1e6 * x[k], 1e3 * i[k]);
        text.push_str(&row.replace('.', ","));
    }
    let trace = read(text.as_bytes(), &AxisSetup::default()).expect("reads");
    close(&trace.t_s, &from_zero(&t), 1e-9, "ms with decimal commas");
    close(&trace.motor_pos_m, &x, 1e-8, "µm");
    close(trace.current_a.as_deref().expect("Strom"), &i, 1e-6, "mA");
    assert_eq!(
        trace.notes,
        [
            "2 lines before the header on line 4 skipped (comments or metadata)",
            "the numbers are read with decimal commas"
        ],
        "said"
    );
}

#[test]
fn a_tab_file_with_a_units_row_and_time_in_microseconds_is_read() {
    let (t, x, i) = axis_move(300);
    let mut text = String::from("# logger export\ntime\tx\tiq\nus\tmm\tA\n");
    for k in 0..t.len() {
        text.push_str(&format!(
            "{:.1}\t{:.6}\t{:.6}\n",
            1e6 * t[k],
            1e3 * x[k],
            i[k]
        ));
    }
    let trace = read(text.as_bytes(), &AxisSetup::default()).expect("reads");
    close(&trace.t_s, &from_zero(&t), 1e-9, "µs");
    close(&trace.motor_pos_m, &x, 1e-7, "mm from the units row");
    assert!(
        trace
            .notes
            .contains(&"the units row on line 3 read".to_owned()),
        "{:?}",
        trace.notes
    );
}

#[test]
fn columns_without_units_are_si_and_each_is_said() {
    let (t, x, i) = axis_move(50);
    let mut text = String::from("time,position,current\n");
    for k in 0..t.len() {
        text.push_str(&format!("{},{},{}\n", t[k], x[k], i[k]));
    }
    let trace = read(text.as_bytes(), &AxisSetup::default()).expect("`time` is the time");
    close(&trace.motor_pos_m, &x, 1e-15, "m");
    assert_eq!(
        trace.notes,
        [
            "`time` has no unit in the header: read as s",
            "`position` has no unit in the header: read as m",
            "`current` has no unit in the header: read as A"
        ],
        "no unit guessed silently"
    );
}

#[test]
fn a_sample_index_needs_the_sample_rate_and_is_refused_without_it_naming_the_flag() {
    let (_, x, _) = axis_move(100);
    let mut text = String::from("sample,pos [mm]\n");
    for (k, v) in x.iter().enumerate() {
        text.push_str(&format!("{},{:.6}\n", k + 7, 1e3 * v));
    }
    let err = read(text.as_bytes(), &AxisSetup::default()).expect_err("no rate");
    assert_eq!(
        err.to_string(),
        "column `sample` is a sample index: its time needs the sample rate: give \
         sample_rate_hz (--sample-rate-hz)",
        "names the flag"
    );
    let trace = read(
        text.as_bytes(),
        &AxisSetup {
            sample_rate_hz: Some(4000.0),
            ..AxisSetup::default()
        },
    )
    .expect("with the rate");
    assert!(
        (trace.t_s[99] - 99.0 / 4000.0).abs() < 1e-15 && trace.t_s[0] == 0.0,
        "n / rate from 0: {}",
        trace.t_s[99]
    );
}

#[test]
fn rotary_positions_in_rad_deg_rev_and_counts_are_the_same_angle() {
    let (t, x, _) = axis_move(200);
    let angle: Vec<f64> = x.iter().map(|v| v * 300.0).collect();
    let counts_per_rev = 4096.0;
    for (unit, per_rad, digits) in [
        ("rad", 1.0, 9),
        ("deg", 180.0 / std::f64::consts::PI, 7),
        ("rev", 1.0 / TAU, 9),
        ("counts", counts_per_rev / TAU, 0),
    ] {
        let mut text = format!("t [s],theta [{unit}]\n");
        for k in 0..t.len() {
            let value = angle[k] * per_rad;
            let value = if unit == "counts" {
                value.round()
            } else {
                value
            };
            text.push_str(&format!("{:.3},{value:.digits$}\n", t[k]));
        }
        let trace = read(
            text.as_bytes(),
            &AxisSetup {
                counts_per_rev: Some(counts_per_rev),
                ..AxisSetup::default()
            },
        )
        .expect(unit);
        assert_eq!(trace.units, AxisUnits::Rotary, "{unit}: rotary");
        // Half a count of 41 rad at most for counts.
        let tolerance = if unit == "counts" { 3e-5 } else { 1e-7 };
        close(&trace.motor_pos_m, &angle, tolerance, unit);
        assert_eq!(
            trace.count.is_some(),
            unit == "counts",
            "{unit}: a count known only for counts"
        );
        assert!(
            trace
                .notes
                .iter()
                .any(|n| n.contains("the fit is in rotary units")),
            "{unit}: {:?}",
            trace.notes
        );
    }
}

#[test]
fn a_rotary_record_through_a_10_mm_lead_is_its_linear_twin() {
    let (t, x, i) = axis_move(500);
    let lead = 0.010;
    let (mut linear, mut rotary) = (
        String::from("t [s],x [m],iq [A]\n"),
        String::from("t [s],theta [rad],iq [A]\n"),
    );
    for k in 0..t.len() {
        linear.push_str(&format!("{:.3},{:e},{:e}\n", t[k], x[k], i[k]));
        rotary.push_str(&format!("{:.3},{:e},{:e}\n", t[k], x[k] * TAU / lead, i[k]));
    }
    let twin = read(
        linear.as_bytes(),
        &AxisSetup {
            force_constant_n_per_a: Some(45.0),
            ..AxisSetup::default()
        },
    )
    .expect("linear");
    // A torque constant kt through the lead gives the force constant kt·2π/lead.
    let kt = 45.0 * lead / TAU;
    let through = read(
        rotary.as_bytes(),
        &AxisSetup {
            lead_m_per_rev: Some(lead),
            torque_constant_nm_per_a: Some(kt),
            ..AxisSetup::default()
        },
    )
    .expect("rotary through the lead");
    assert_eq!(through.units, AxisUnits::Linear, "linear through the lead");
    close(
        &through.motor_pos_m,
        &twin.motor_pos_m,
        1e-14,
        "the same positions",
    );
    close(
        &through.force().expect("a force"),
        &twin.force().expect("a force"),
        1e-14,
        "the same force",
    );
    assert!(
        through
            .notes
            .iter()
            .any(|n| n.contains("through the lead of 0.01 m/rev")),
        "{:?}",
        through.notes
    );
    // A gear and a pinion: x = r·θ/N.
    let geared = read(
        rotary.as_bytes(),
        &AxisSetup {
            gear_ratio: Some(5.0),
            pinion_radius_m: Some(5.0 * lead / TAU),
            torque_constant_nm_per_a: Some(kt),
            ..AxisSetup::default()
        },
    )
    .expect("through a gear and a pinion");
    close(
        &geared.motor_pos_m,
        &twin.motor_pos_m,
        1e-14,
        "the same as the lead",
    );
    close(
        &geared.force().expect("a force"),
        &twin.force().expect("a force"),
        1e-14,
        "the same force",
    );
}

#[test]
fn a_voltage_and_a_share_of_the_rated_current_become_forces_with_their_factors() {
    let (t, x, i) = axis_move(100);
    let mut volts = String::from("t [s],x [m],u [V]\n");
    let mut share = String::from("t [s],x [m],Torque current [‰]\n");
    for k in 0..t.len() {
        volts.push_str(&format!("{:.3},{:e},{:e}\n", t[k], x[k], 0.5 * i[k]));
        share.push_str(&format!("{:.3},{:e},{:e}\n", t[k], x[k], 1e3 * i[k] / 8.0));
    }
    let without = read(volts.as_bytes(), &AxisSetup::default()).expect_err("no N/V");
    assert!(
        without
            .to_string()
            .ends_with("give force_per_volt_n_per_v (--force-per-volt-n-per-v)"),
        "{without}"
    );
    let trace = read(
        volts.as_bytes(),
        &AxisSetup {
            force_per_volt_n_per_v: Some(35.15),
            ..AxisSetup::default()
        },
    )
    .expect("volts");
    let command = trace.command.expect("a command");
    assert_eq!(command.kind, CommandKind::Voltage, "a voltage");
    close(
        &trace.force().expect("a force"),
        &i.iter().map(|v| 35.15 * 0.5 * v).collect::<Vec<_>>(),
        1e-12,
        "u·N/V",
    );
    assert!(
        trace
            .notes
            .iter()
            .any(|n| n.contains("back-EMF acts as a viscous friction kf·ke/R")),
        "the back-EMF said: {:?}",
        trace.notes
    );
    let without = read(share.as_bytes(), &AxisSetup::default()).expect_err("no rated current");
    assert!(
        without.to_string().contains("--rated-current-a"),
        "{without}"
    );
    let trace = read(
        share.as_bytes(),
        &AxisSetup {
            rated_current_a: Some(8.0),
            force_constant_n_per_a: Some(20.0),
            ..AxisSetup::default()
        },
    )
    .expect("per mille");
    close(
        trace.current_a.as_deref().expect("a current"),
        &i,
        1e-12,
        "‰ of 8 A",
    );
    close(
        &trace.force().expect("a force"),
        &i.iter().map(|v| 20.0 * v).collect::<Vec<_>>(),
        1e-12,
        "kf·i",
    );
}

#[test]
fn two_candidates_none_or_a_unit_of_another_quantity_are_refused_naming_the_columns() {
    let two = read(b"t,pos,theta,i\n0,0,0,0\n1,1,1,1\n", &AxisSetup::default())
        .expect_err("two positions");
    assert_eq!(
        two,
        ReadError::Record(RecordError::Ambiguous {
            signal: "motor position",
            flag: "position",
            candidates: vec!["pos".to_owned(), "theta".to_owned()],
        }),
        "both listed"
    );
    let none = read(
        b"Time [s],Reference [mm],Foo [A]\n0,0,0\n1,1,1\n",
        &AxisSetup::default(),
    )
    .expect_err("no position");
    assert!(
        none.to_string().ends_with(
            "among `Time [s]`, `Reference [mm]`, `Foo [A]`: name it with --position NAME[:UNIT]"
        ),
        "{none}"
    );
    let (_dir, path) = file(b"Time [s],Reference [mm],Foo [A]\n0,0,0\n0.001,1,1\n");
    let stated = [(
        Signal::MotorPosition,
        StatedColumn::parse(Signal::MotorPosition, "Reference").expect("a name"),
    )];
    let trace = read_record(
        &path,
        &stated,
        &[],
        ReadOptions::default(),
        &AxisSetup::default(),
    )
    .expect("named");
    assert_eq!(
        trace.motor_pos_m,
        [0.0, 1e-3],
        "the stated column in its header's mm"
    );
    assert!(
        StatedColumn::parse(Signal::Command, "iq:mm")
            .expect_err("a length for a command")
            .to_string()
            .starts_with("unit `mm` is a length, not a unit of the command"),
        "refused"
    );
    let wrong = read(
        b"t [s],x [mm],i [mm]\n0,0,0\n1,1,1\n",
        &AxisSetup::default(),
    )
    .expect_err("a current in mm");
    assert!(
        wrong
            .to_string()
            .starts_with("column `i [mm]`: unit `mm` is a length, not a unit of the command"),
        "{wrong}"
    );
    let field = read(
        b"t [s],x [m]\n0,0\n1,1\n",
        &AxisSetup {
            lead_m_per_rev: Some(-0.01),
            ..AxisSetup::default()
        },
    )
    .expect_err("a negative lead");
    assert_eq!(
        field,
        ReadError::Axis(AxisError::Field {
            field: "lead_m_per_rev",
            value: -0.01
        }),
        "names the field"
    );
}
