//! The measured-response reader's unit tests: each format rule, the refusals, the axis's terms.

use super::super::rows::ReadOptions;
use super::*;

/// A response with a resonance's shape in m/A at line `f` \[Hz].
fn h(f: f64) -> Complex64 {
    let s = Complex64::new(0.0, TAU * f);
    1.0 / (s * s * 2.0 + s * 3.0 + 4.0e3)
}

const LINES: [f64; 5] = [1.0, 2.5, 7.0, 15.0, 40.0];

fn read(text: &str, unit: Option<&str>) -> Result<ReadResponse, ResponseError> {
    let file = RecordFile::from_text(text, ReadOptions::default())?;
    let unit = unit.map(|u| ResponseUnit::parse(u).expect("a unit"));
    read_response(&file, &[], unit)
}

fn close(read: &ReadResponse, scale: f64) {
    for (k, f) in LINES.iter().enumerate() {
        let want = h(*f) * scale;
        assert!(
            (read.response[k] - want).norm() < 1e-9 * want.norm(),
            "line {k}: {} against {want}",
            read.response[k]
        );
        assert!(
            (read.frequency_hz[k] - f).abs() < 1e-12 * f,
            "frequency {k}"
        );
    }
}

#[test]
fn decibels_in_degrees_with_decimal_commas_are_read_in_the_unit_given() {
    let mut text = String::from("Frequency [Hz];Magnitude [dB];Phase [deg];Coherence\n");
    for f in LINES {
        let hm = h(f) * 1e3;
        text += &format!(
            "{};{};{};0,98\n",
            f,
            20.0 * hm.norm().log10(),
            hm.arg().to_degrees()
        )
        .replace('.', ",");
    }
    let r = read(&text, Some("mm/A")).expect("reads");
    close(&r, 1.0);
    assert_eq!(r.coherence, Some(vec![0.98; 5]), "the coherence as written");
    let err = read(&text, None).expect_err("no unit");
    assert!(
        err.to_string().contains("--frf-unit UNIT"),
        "names the flag: {err}"
    );
    let stated = text.replacen("Magnitude [dB]", "Magnitude [dB re um/A]", 1);
    let r = read(&stated, None).expect("the unit in the header");
    close(&r, 1e-3);
}

#[test]
fn absolute_magnitudes_in_radians_and_kilohertz_are_read() {
    let mut text = String::from("freq (kHz),gain [mm/A],arg [rad]\n");
    for f in LINES {
        let hm = h(f) * 1e3;
        text += &format!("{},{},{}\n", f / 1e3, hm.norm(), hm.arg());
    }
    let r = read(&text, None).expect("reads");
    close(&r, 1.0);
    assert_eq!(r.coherence, None, "no coherence column");
    let unitless = text.replacen(" [rad]", "", 1);
    let r = read(&unitless, None).expect("reads a phase without unit");
    assert!(
        r.notes.iter().any(|n| n.contains("read in degrees")),
        "a note says the phase is read in degrees: {:?}",
        r.notes
    );
    assert!(
        (r.response[2].arg() - h(7.0).arg().to_radians()).abs() < 1e-9,
        "the unitless phase is read in degrees"
    );
}

#[test]
fn real_and_imaginary_parts_in_rad_per_s_are_read() {
    let mut text = String::from("f [rad/s],re,im\n");
    for f in LINES {
        let v = h(f) * Complex64::new(0.0, TAU * f);
        text += &format!("{},{},{}\n", TAU * f, v.re, v.im);
    }
    let r = read(&text, Some("m/s/A")).expect("reads");
    assert_eq!(r.unit.output, GivenOutput::Speed, "a speed");
    for (k, f) in LINES.iter().enumerate() {
        let want = h(*f) * Complex64::new(0.0, TAU * f);
        assert!(
            (r.response[k] - want).norm() < 1e-9 * want.norm(),
            "line {k}"
        );
        assert!((r.frequency_hz[k] - f).abs() < 1e-9, "rad/s to Hz");
    }
}

#[test]
fn bad_files_are_refused_naming_the_line_the_column_or_the_flag() {
    let err = read("f [Hz],re,im\n1,1,1\n3,1,1\n2,1,1\n", Some("m/A")).expect_err("decreases");
    assert_eq!(
        err.to_string(),
        "line 4, column `f [Hz]`: the frequency must increase",
        "line and column"
    );
    let err = read("f [Hz],re,im\n1,1,1\n2,x,1\n", Some("m/A")).expect_err("no number");
    assert_eq!(
        err.to_string(),
        "line 3, column `re`: `x` is not a number",
        "cell"
    );
    let err = read("f [Hz],re,gain\n1,1,1\n2,1,1\n", Some("m/A")).expect_err("no imaginary");
    let text = err.to_string();
    assert!(
        text.contains("imaginary part") && text.contains("`f [Hz]`, `re`, `gain`"),
        "the missing column and the columns seen: {text}"
    );
    let err = read("hz,re,im\n1,1,1\n2,1,1\n", Some("m/A")).expect_err("no frequency");
    assert!(
        err.to_string().contains("--frf-column frequency=NAME"),
        "{err}"
    );
    let err = read("f [s],re,im\n1,1,1\n2,1,1\n", Some("m/A")).expect_err("seconds");
    assert!(err.to_string().contains("allowed: Hz, kHz, rad/s"), "{err}");
}

#[test]
fn stated_columns_are_read_and_two_candidates_are_refused() {
    let text = "Hz,X,Y,coherence\n1,1,0,0.9\n2,0,1,0.8\n";
    let file = RecordFile::from_text(text, ReadOptions::default()).expect("header");
    let err = read_response(&file, &[], None).expect_err("no frequency column");
    assert!(
        err.to_string().contains("--frf-column frequency=NAME"),
        "{err}"
    );
    let stated = [
        (ResponseColumn::Frequency, "Hz".to_owned()),
        (ResponseColumn::Real, "X".to_owned()),
        (ResponseColumn::Imaginary, "Y".to_owned()),
    ];
    let unit = ResponseUnit::parse("m/A").ok();
    let r = read_response(&file, &stated, unit).expect("named");
    assert_eq!(
        r.response,
        [Complex64::new(1.0, 0.0), Complex64::new(0.0, 1.0)],
        "X and Y as real and imaginary parts"
    );
    assert_eq!(r.coherence, Some(vec![0.9, 0.8]), "the coherence guessed");
    let err = read("f,re,real,im\n1,1,1,1\n2,1,1,1\n", Some("m/A")).expect_err("two");
    assert!(
        err.to_string().contains("`re`, `real`") && err.to_string().contains("real=NAME"),
        "{err}"
    );
}

#[test]
fn the_axis_terms_need_the_sample_rate_and_take_a_rotary_response_through_the_lead() {
    let text = "f [Hz],re [rad/A],im [rad/A]\n1,2,0\n40,0,-1\n";
    let read_it = || read(text, None).expect("reads");
    let err = axis_response(read_it(), &AxisSetup::default()).expect_err("no rate");
    assert!(err.to_string().contains("--sample-rate-hz"), "{err}");
    let at = |rate: f64| AxisSetup {
        sample_rate_hz: Some(rate),
        ..AxisSetup::default()
    };
    let err = axis_response(read_it(), &at(80.0)).expect_err("Nyquist");
    assert!(
        err.to_string()
            .contains("40 Hz, is not below the Nyquist frequency 40 Hz"),
        "{err}"
    );
    let err = axis_response(read_it(), &at(1e3)).expect_err("rotary");
    assert!(matches!(err, ResponseError::Rotary { .. }), "{err}");
    let lead = 0.01;
    let setup = AxisSetup {
        lead_m_per_rev: Some(lead),
        torque_constant_nm_per_a: Some(0.5),
        ..at(1e3)
    };
    let r = axis_response(read_it(), &setup).expect("through the lead");
    let s = lead / TAU;
    assert!((r.response[0].re - 2.0 * s).abs() < 1e-15, "rad to m");
    assert!(
        (r.command.force_per_unit - 0.5 / s).abs() < 1e-9,
        "kt/s: {}",
        r.command.force_per_unit
    );
    assert_eq!(r.sample_time_s, 1e-3, "1/rate");
    let shares = "f [Hz],re [mm/%],im [mm/%]\n1,2,0\n40,0,-1\n";
    let read_share = read(shares, None).expect("reads");
    let err = axis_response(read_share.clone(), &at(1e3)).expect_err("no rated current");
    assert!(err.to_string().contains("--rated-current-a"), "{err}");
    let r = axis_response(
        read_share,
        &AxisSetup {
            rated_current_a: Some(4.0),
            ..at(1e3)
        },
    )
    .expect("per A");
    assert!(
        (r.response[0].re - 2.0e-3 / 0.01 / 4.0).abs() < 1e-12,
        "per % to per A: {}",
        r.response[0].re
    );
}
