//! The schema's own tests: every scenario field has one row, paths are unique, the defaults
//! pass the checks and lie within their sliders, and bounds and messages read as documented.

use super::*;
use crate::engine::control::filter::{DriveFilter, FilterConfig};
use crate::engine::control::strategy::Strategy;
use crate::engine::model::shaper::ShaperKind;
use crate::engine::scenario::expected;

/// The leaf paths of a JSON tree; an enum with data (a one-key object named by its
/// variant) and the map of expected metrics count as leaves.
fn leaves(path: &str, value: &serde_json::Value, out: &mut Vec<String>) {
    let variant = |map: &serde_json::Map<String, serde_json::Value>| {
        map.len() == 1 && map.keys().all(|k| k.starts_with(char::is_uppercase))
    };
    match value {
        serde_json::Value::Object(map)
            if ![
                "expected",
                "plant.end_effector_mass",
                "trajectory.second_shaper",
            ]
            .contains(&path)
                && !variant(map) =>
        {
            for (k, v) in map {
                leaves(&join(path, k), v, out);
            }
        }
        _ => out.push(path.to_owned()),
    }
}

#[test]
fn every_scenario_field_is_in_the_schema() {
    let mut s = Scenario::default();
    s.plant
        .chain
        .push(crate::engine::model::plant::ChainMass::default());
    s.plant.end_effector_mass = Some(3);
    s.trajectory.second_shaper = Some(crate::engine::model::trajectory::ModeShaper {
        kind: ShaperKind::Zv,
        frequency_hz: 40.0,
        damping_ratio: 0.02,
    });
    s.tuning.filters.phase_budget_deg = 30.0;
    for &strategy in Strategy::ALL {
        s.tuning.filters.of_mut(strategy).push(DriveFilter {
            place: crate::engine::control::filter::FilterPlace::CurrentSetpoint,
            filter: FilterConfig::LowPass {
                frequency_hz: 300.0,
                damping_ratio: 0.7,
            },
        });
    }
    s.expected.insert(
        "cycle_time_s".to_owned(),
        expected::Expected {
            value: 1.0,
            tolerance: 0.1,
        },
    );
    let tree = serde_json::to_value(&s).expect("a scenario is plain data");
    let mut fields = Vec::new();
    leaves("", &tree, &mut fields);
    fields.sort();
    let mut schema: Vec<String> = entries().iter().map(Entry::path).collect();
    schema.sort();
    assert_eq!(fields, schema, "one schema entry per scenario field");
}

#[test]
fn schema_paths_are_unique() {
    let mut paths: Vec<String> = entries().iter().map(Entry::path).collect();
    let count = paths.len();
    paths.sort();
    paths.dedup();
    assert_eq!(paths.len(), count, "no path twice");
}

#[test]
fn the_defaults_pass_the_checks_and_lie_within_their_sliders() {
    let s = Scenario::default();
    assert_eq!(check(&s), Ok(()), "the default scenario is valid");
    for e in entries() {
        let Some((range, slider)) = e.range().zip(e.slider()) else {
            continue;
        };
        let (min, max) = range.limits(s.simulation.sample_time_s);
        assert!(
            min <= slider.min_si && slider.max_si <= max && slider.min_si < slider.max_si,
            "{}: the slider lies within the allowed range",
            e.path()
        );
        if slider.scale == Scale::Log {
            assert!(
                slider.min_si > 0.0,
                "{}: a log slider starts above 0",
                e.path()
            );
        }
        if let Some(on) = e.when_on() {
            assert!(
                (min..=max).contains(&on),
                "{}: the on value is allowed",
                e.path()
            );
        }
    }
}

#[test]
fn a_rise_time_bound_follows_the_sample_time() {
    let mut s = Scenario::default();
    s.simulation.sample_time_s = 1e-3;
    s.tuning.cascaded.speed.clrt_s = 1.5e-3;
    let err = check(&s).expect_err("CLRT below 2·Te");
    assert_eq!(
        err.to_string(),
        "tuning.cascaded.speed.clrt_s = 0.0015 is out of range (allowed: 0.002 to 10 s)",
        "the bound is 2·Te"
    );
}

#[test]
fn a_stroke_next_to_zero_is_refused_with_the_gap() {
    let mut s = Scenario::default();
    s.trajectory.stroke_m = 1e-7;
    assert_eq!(
        check(&s).expect_err("no length").to_string(),
        "trajectory.stroke_m = 0.0000001 is out of range (allowed: -100 to 100 m, at least \
         1e-6 m away from 0)",
        "same text as before the schema"
    );
}

#[test]
fn nearest_paths_of_a_typo_include_the_field_meant() {
    assert!(
        nearest("plant.m1kg").contains(&"plant.m1_kg".to_owned()),
        "{:?}",
        nearest("plant.m1kg")
    );
    assert!(
        nearest("tuning.pfc.clrt").contains(&"tuning.pfc.clrt_s".to_owned()),
        "{:?}",
        nearest("tuning.pfc.clrt")
    );
}

#[test]
fn table_numbers_are_short() {
    assert_eq!(
        [1e4, 1.27e5, 5e-4, 0.05, 0.07884, -100.0, 0.0, 1e-3, 0.01].map(number),
        [
            "1e4", "1.27e5", "5e-4", "0.05", "0.07884", "-100", "0", "1e-3", "0.01"
        ],
        "short forms"
    );
}
