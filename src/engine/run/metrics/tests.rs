//! The scores' unit tests: each score against its definition on a constructed run, the streamed
//! scores against the whole trace's bit for bit, the catalogue's order and keys, the disturbance's
//! recovery.

use super::*;
use crate::engine::model::plant::MAX_CHAIN;
use crate::engine::run::Traces;

fn scoring() -> Scoring {
    Scoring {
        target_m: 1.0,
        direction: 1.0,
        trajectory_duration_s: 2.0,
        motor_window_m: 0.05,
        load_window_m: 0.05,
        dwell_s: 0.0,
        overshoot_limit_m: 0.1,
        current_limit_a: 5.0,
        sample_time_s: 1.0,
        load_mode_period_s: 2.0,
        further_mode_periods_s: [0.0; MAX_CHAIN],
        disturbance_from_s: None,
    }
}

fn traces(motor: &[f64], load: &[f64], current: &[f64]) -> Traces {
    let n = motor.len();
    Traces {
        t_s: (0..n).map(|i| i as f64).collect(),
        ref_pos_m: vec![1.0; n],
        ref_vel_m_s: vec![0.0; n],
        motor_pos_m: motor.to_vec(),
        motor_vel_m_s: vec![0.0; n],
        load_pos_m: load.to_vec(),
        load_vel_m_s: vec![0.0; n],
        current_a: current.to_vec(),
    }
}

#[test]
fn cycle_time_is_the_first_sample_inside_the_band_for_good() {
    let t = traces(&[0.0, 0.9, 1.2, 0.99, 1.0], &[0.0; 5], &[0.0; 5]);
    let m = Metrics::compute(&t, &scoring(), None);
    assert_eq!(m.cycle_time_s, Some(3.0), "enters at 3 s and stays");
    let t = traces(&[0.0, 0.0, 0.0, 0.0, 0.5], &[0.0; 5], &[0.0; 5]);
    let m = Metrics::compute(&t, &scoring(), None);
    assert_eq!(m.cycle_time_s, None, "never settles");
    let t = traces(&[1.0, 1.0], &[0.0; 2], &[0.0; 2]);
    let m = Metrics::compute(&t, &scoring(), Some(1.0));
    assert_eq!(m.cycle_time_s, None, "a diverged run has no cycle time");
}

#[test]
fn samples_scored_one_by_one_score_as_the_whole_trace_at_once() {
    // 1000 samples (not a whole number of blocks): a motor that swings through the band and
    // leaves it again across block boundaries, a ringing load with a kick at the start of
    // a block (sample 640, read only by the window that the block before begins), a
    // current at the limit.
    let n = 1000;
    let wave = |f: fn(f64) -> f64| -> Vec<f64> { (0..n).map(|k| f(k as f64)).collect() };
    let motor = wave(|k| 1.0 + 0.3 * (0.021 * k).cos() * (-0.0037 * k).exp());
    let load = wave(|k| {
        let kick = if k == 640.0 { 0.2 } else { 0.0 };
        1.0 + 0.3 * (0.021 * k).cos() * (-0.0037 * k).exp() + 0.01 * (0.7 * k).sin() + kick
    });
    let current = wave(|k| (6.0 * (0.013 * k).sin()).clamp(-5.0, 5.0));
    let t = traces(&motor, &load, &current);
    let at_once = Metrics::compute(&t, &scoring(), None);
    let mut scorer = Scorer::new(&scoring());
    for k in 0..n {
        scorer.add(t.t_s[k], t.ref_pos_m[k], motor[k], load[k], current[k]);
    }
    assert_eq!(scorer.finish(None), at_once, "the same scores, bit for bit");
    // The kick is the ringing: 0.2 less the window's average of it (half-weight edges).
    assert!(
        at_once.load_ringing_m.is_some_and(|r| r > 0.09),
        "{:?}",
        at_once.load_ringing_m
    );
    // The cycle time is the sample after the motor's last one outside the band, here in
    // the middle of a block.
    let last_outside = motor.iter().rposition(|x| (x - 1.0).abs() > 0.05);
    let entered = last_outside.map(|k| t.t_s[k + 1]);
    assert_eq!(
        at_once.cycle_time_s, entered,
        "enters for good after the last swing out"
    );
    assert!(
        entered.is_some_and(|t| t % 64.0 != 0.0),
        "not at a block's start: {entered:?}"
    );
    // In position (no dwell here) from the sample after the last one with either outside
    // its window, the kick's sample among them: a stretch in position before the kick, in
    // an earlier block, does not count.
    let last_out =
        (0..n).rposition(|k| (motor[k] - 1.0).abs() > 0.05 || (load[k] - 1.0).abs() > 0.05);
    assert!(last_out.is_some_and(|k| k >= 640), "{last_out:?}");
    assert_eq!(
        at_once.end_effector_ready_time_s,
        last_out.map(|k| t.t_s[k + 1]),
        "in position after the last sample out"
    );
    let squares: f64 = current.iter().map(|c| c * c).sum();
    assert_eq!(
        at_once.rms_current_a,
        (squares / n as f64).sqrt(),
        "√(Σi²/n)"
    );
    assert!(
        at_once.time_at_current_limit_s > 0.0,
        "some samples at the limit"
    );
}

#[test]
fn scores_follow_their_definitions_on_a_constructed_run() {
    let t = traces(
        &[0.0, 0.5, 1.2, 1.05, 1.01],
        &[0.0, 0.4, 1.3, 1.0, 0.98],
        &[5.0, -3.0, 4.0, 0.0, 0.0],
    );
    let m = Metrics::compute(&t, &scoring(), None);
    assert!((m.motor_overshoot_m - 0.2).abs() < 1e-12, "1.2 − 1");
    assert!(!m.overshoot_within_spec, "0.2 > 0.1");
    assert!((m.load_overshoot_m - 0.3).abs() < 1e-12, "1.3 − 1");
    assert!((m.static_error_m + 0.01).abs() < 1e-12, "ends 0.01 beyond");
    assert!(
        (m.max_tracking_error_m - 1.0).abs() < 1e-12,
        "|1 − 0| at t = 0"
    );
    // After the move (t ≥ 2 s): |x2 − x1| = 0.1, 0.05, 0.03.
    assert!(
        (m.load_peak_deflection_after_move_m - 0.1).abs() < 1e-12,
        "from t = 2 s"
    );
    assert!((m.peak_current_a - 5.0).abs() < 1e-12, "largest |i|");
    assert!(
        (m.rms_current_a - (50.0_f64 / 5.0).sqrt()).abs() < 1e-12,
        "√(Σi²/n)"
    );
    assert!(
        (m.time_at_current_limit_s - 1.0).abs() < 1e-12,
        "one sample at 5 A"
    );
    assert_eq!(m.load_settling_time_s, Some(3.0), "load inside from 3 s");
}

#[test]
fn every_metric_has_one_descriptor_in_declaration_order() {
    for (i, d) in METRICS.iter().enumerate() {
        assert_eq!(d.metric as usize, i, "{} in order", d.key);
        assert_eq!(Metric::from_key(d.key), Some(d.metric), "{} by key", d.key);
        let si = d.key.rsplit('_').next().unwrap_or_default();
        let expected = match d.unit {
            ShownUnit::Seconds => "s",
            ShownUnit::Millimetres => "m",
            ShownUnit::Amperes => "a",
        };
        assert_eq!(si, expected, "{}: the key carries the SI unit", d.key);
    }
    let m = Metrics::compute(&traces(&[1.0], &[1.0], &[2.5]), &scoring(), None);
    let json = serde_json::to_value(&m).expect("serialises");
    for d in &METRICS {
        assert_eq!(
            json.get(d.key).and_then(serde_json::Value::as_f64),
            d.metric.value(&m),
            "{}: the descriptor reads the field of that name",
            d.key
        );
    }
    assert_eq!(Metric::PeakCurrent.format(&m), "2.5 A", "one decimal");
    assert_eq!(
        Metric::MotorOvershoot.descriptor().format(Some(1e-4)),
        "0.100 mm",
        "mm, three decimals"
    );
}

#[test]
fn a_decaying_deviation_recovers_when_it_enters_the_band_for_good() {
    // Deviations A·e^(−t/τ) of the motor and half that of the load from t0 = 3 s, sampled
    // every millisecond; tolerance 0.05, A = 0.8, τ = 0.5 s: inside from
    // τ·ln(A/tol) = 1.386 s after t0, to a sample.
    let scoring = Scoring {
        sample_time_s: 1e-3,
        disturbance_from_s: Some(3.0),
        ..scoring()
    };
    let mut scorer = Scorer::new(&scoring);
    for n in 0..10_000 {
        let t = n as f64 * 1e-3;
        let deviation = if t < 3.0 {
            // Before the disturbance: large, and not scored.
            9.0
        } else {
            0.8 * (-(t - 3.0) / 0.5).exp()
        };
        scorer.add(t, 1.0, 1.0, 1.0, 0.0);
        scorer.add_deviation(
            t,
            deviation,
            -0.5 * deviation,
            if t < 3.0 { 7.0 } else { 2.0 },
        );
    }
    let m = scorer.finish(None);
    let recovery = 0.5 * (0.8_f64 / 0.05).ln();
    let got = m.disturbance_recovery_s.expect("recovered");
    assert!((got - recovery).abs() <= 1e-3, "{got} vs {recovery}");
    assert_eq!(m.disturbance_motor_deviation_m, Some(0.8));
    assert_eq!(m.disturbance_load_deviation_m, Some(0.4));
    assert_eq!(
        m.disturbance_peak_current_a,
        Some(2.0),
        "from the start on only"
    );

    // A deviation that settles at an offset beyond the band never recovers.
    let mut scorer = Scorer::new(&scoring);
    for n in 3000..6000 {
        scorer.add_deviation(n as f64 * 1e-3, 0.06, 0.0, 0.0);
    }
    let never = scorer.finish(None);
    assert_eq!(never.disturbance_recovery_s, None);
    assert_eq!(
        Metric::DisturbanceRecovery.format(&never),
        "not recovered",
        "disturbed, never back in the band"
    );

    // Undisturbed runs have none of these scores, and nothing to recover from.
    let m = Scorer::new(&super::tests::scoring()).finish(None);
    assert_eq!(m.disturbance_motor_deviation_m, None);
    assert_eq!(m.disturbance_peak_current_a, None);
    for metric in DISTURBANCE_METRICS {
        assert_eq!(
            metric.format(&m),
            "no disturbance",
            "{metric:?} undisturbed"
        );
        assert_eq!(metric.cell(&m), "no disturbance", "{metric:?} undisturbed");
    }
}
