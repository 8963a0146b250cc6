//! The descriptors' own tests: each strategy has its own descriptor, key and preset, its panel
//! shows its schema group, its knobs, captions and drive terms read rows of that group, its
//! choices' options are values its rows take, and its C module's name is its own.

use super::*;
use crate::engine::scenario::presets;

#[test]
fn every_strategy_has_its_own_descriptor_and_key() {
    for &s in Strategy::ALL {
        let d = s.descriptor();
        assert_eq!(d.strategy, s, "{}'s descriptor is its own", d.label);
        assert_eq!(Strategy::from_key(d.key), Some(s), "{} by its key", d.label);
    }
    let mut keys: Vec<&str> = Strategy::ALL.iter().map(|s| s.key()).collect();
    keys.sort_unstable();
    keys.dedup();
    assert_eq!(keys.len(), Strategy::ALL.len(), "keys are unique");
}

#[test]
fn every_strategy_has_a_preset_of_its_own_key_and_strategy() {
    for &s in Strategy::ALL {
        let preset = presets::builtin(s.key()).expect("a preset of the strategy's key");
        assert_eq!(preset.get().strategy, s, "the preset {} runs it", s.key());
    }
}

#[test]
fn a_descriptors_tuning_shows_every_field_of_its_schema_group_once() {
    for &s in Strategy::ALL {
        let d = s.descriptor();
        let mut shown: Vec<String> = d.tuning.iter().flat_map(TuningPart::paths).collect();
        shown.sort();
        let mut group: Vec<String> = schema::entries()
            .iter()
            .map(Entry::path)
            .filter(|p| p.starts_with(&format!("{}.", d.schema_group)))
            .collect();
        group.sort();
        assert_eq!(shown, group, "{}'s panel shows its schema group", d.label);
    }
}

#[test]
fn knobs_captions_and_drive_terms_read_rows_of_the_strategys_own_group() {
    for &s in Strategy::ALL {
        let d = s.descriptor();
        let prefix = format!("{}.", d.schema_group);
        let rows = d
            .knobs
            .iter()
            .map(|k| k.row)
            .chain(d.caption.iter().map(|c| c.row))
            .chain(d.drive_terms.iter().filter_map(|t| match t {
                DriveTerm::Value { row, .. } => Some(*row),
                DriveTerm::Pfc { .. } => None,
            }));
        for row in rows {
            assert!(
                row.path().starts_with(&prefix),
                "{}: {} is outside {}",
                d.label,
                row.path(),
                d.schema_group
            );
            assert!(
                schema::find(&row.path()).is_some(),
                "{} is a schema row",
                row.path()
            );
        }
        let defaults = Scenario::default();
        for k in d.knobs {
            let (min, max) = k.range(defaults.simulation.sample_time_s);
            let value = k.row.number(&defaults).expect("a knob is a number");
            assert!(
                0.0 < min && min < max,
                "{}: {} searched over a range",
                d.label,
                k.row.path()
            );
            assert!(value.is_finite(), "{} has a default", k.row.path());
        }
    }
}

#[test]
fn a_choices_options_are_values_its_row_accepts() {
    for &s in Strategy::ALL {
        for part in s.descriptor().tuning {
            let TuningPart::Choice(c) = part else {
                continue;
            };
            for (value, text) in c.options {
                let mut scenario = Scenario::default();
                (c.row.assign)(&mut scenario, value).expect("the row takes the option");
                assert_eq!(&c.selected_text(&scenario), text, "{value} reads back");
            }
        }
    }
}

#[test]
fn the_generated_module_names_are_distinct_c_identifiers() {
    let mut names: Vec<&str> = Strategy::ALL
        .iter()
        .map(|s| s.descriptor().codegen_name)
        .collect();
    for n in &names {
        assert!(
            n.starts_with(|c: char| c.is_ascii_alphabetic())
                && n.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'),
            "{n} is a C identifier"
        );
    }
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), Strategy::ALL.len(), "one module name each");
}
