//! Scenario files mangled: the presets' text truncated, with flipped characters, wrong types,
//! unknown and duplicated fields, huge numbers and NaN or infinity spellings. Reading never
//! panics, and every refusal names the line and column where the text is wrong or the field
//! whose value is.

use pfc_workbench::engine::error::ScenarioError;
use pfc_workbench::engine::scenario::presets::BUILTIN;
use pfc_workbench::engine::scenario::{Scenario, schema};
use proptest::prelude::*;

/// One change to a scenario's text; the numbers pick where (modulo the text's length).
#[derive(Clone, Debug)]
enum Mutation {
    /// Keep only the text before a character.
    Truncate(usize),
    /// Replace a character by another.
    Flip(usize, char),
    /// Replace the value after a `field:` by a value of another type, a huge number or a
    /// NaN or infinity spelling.
    Value(usize, &'static str),
    /// Insert an unknown field after a line.
    UnknownField(usize),
    /// Repeat a line holding a field.
    Duplicate(usize),
}

/// Values of the wrong type, out of every type's range, and the spellings of NaN and infinity.
const VALUES: [&str; 24] = [
    "\"text\"",
    "true",
    "[1, 2]",
    "(x: 1)",
    "Some(3)",
    "None",
    "()",
    "'c'",
    "Bogus",
    "-1",
    "256",
    "4294967296",
    "99999999999999999999999999",
    "1e999",
    "-1e999",
    "1e308",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "+inf",
    "Infinity",
    "0x10",
    "1_000",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<usize>().prop_map(Mutation::Truncate),
        (any::<usize>(), any::<char>()).prop_map(|(i, c)| Mutation::Flip(i, c)),
        (any::<usize>(), prop::sample::select(VALUES.to_vec()))
            .prop_map(|(i, v)| Mutation::Value(i, v)),
        any::<usize>().prop_map(Mutation::UnknownField),
        any::<usize>().prop_map(Mutation::Duplicate),
    ]
}

/// The `i`-th (modulo their number) item of `items`, if there is any.
fn nth<T: Copy>(items: &[T], i: usize) -> Option<T> {
    (!items.is_empty()).then(|| items[i % items.len()])
}

fn apply(text: &str, mutation: &Mutation) -> String {
    let chars: Vec<(usize, char)> = text.char_indices().collect();
    let lines: Vec<&str> = text.lines().collect();
    match *mutation {
        Mutation::Truncate(i) => {
            nth(&chars, i).map_or_else(String::new, |(at, _)| text[..at].to_owned())
        }
        Mutation::Flip(i, c) => nth(&chars, i).map_or_else(String::new, |(at, old)| {
            format!("{}{c}{}", &text[..at], &text[at + old.len_utf8()..])
        }),
        Mutation::Value(i, value) => {
            let fields: Vec<usize> = text.match_indices(": ").map(|(at, _)| at + 2).collect();
            let Some(at) = nth(&fields, i) else {
                return text.to_owned();
            };
            // The old value runs to the end of its line, less a trailing comma.
            let end = text[at..].find([',', '\n']).map_or(text.len(), |n| at + n);
            format!("{}{value}{}", &text[..at], &text[end..])
        }
        Mutation::UnknownField(i) => {
            let mut out: Vec<String> = lines.iter().map(|l| (*l).to_owned()).collect();
            if let Some(n) = nth(&(0..lines.len()).collect::<Vec<_>>(), i) {
                out.insert(n + 1, "    bogus_field: 1,".to_owned());
            }
            out.join("\n")
        }
        Mutation::Duplicate(i) => {
            let fields: Vec<usize> = (0..lines.len())
                .filter(|&n| lines[n].contains(": "))
                .collect();
            let mut out: Vec<String> = lines.iter().map(|l| (*l).to_owned()).collect();
            if let Some(n) = nth(&fields, i) {
                out.insert(n + 1, lines[n].to_owned());
            }
            out.join("\n")
        }
    }
}

/// The line of a parse message `L:C: …` or `L:C-L:C: …`.
fn line_of(message: &str) -> Option<usize> {
    let (line, rest) = message.split_once(':')?;
    let column: String = rest.chars().take_while(char::is_ascii_digit).collect();
    (!column.is_empty()).then_some(())?;
    line.parse().ok()
}

/// Why `error` is a good refusal of `text`, or what is wrong with it.
fn names_where(error: &ScenarioError, text: &str) -> Result<(), String> {
    match error {
        ScenarioError::Parse { message } => match line_of(message) {
            Some(line) if (1..=text.lines().count() + 1).contains(&line) => Ok(()),
            _ => Err(format!("a parse error without its line: {message}")),
        },
        ScenarioError::OutOfRange { field, .. } | ScenarioError::Inconsistent { field, .. } => {
            // A chain mass's field is named with its place: `plant.chain[0].mass_kg`.
            let chain_field = field.strip_prefix("plant.chain[").is_some_and(|rest| {
                rest.split_once("].")
                    .is_some_and(|(_, name)| schema::CHAIN_FIELDS.iter().any(|f| f.path == name))
            });
            let known = schema::entries().iter().any(|e| e.path() == *field)
                || field.starts_with("expected.")
                || chain_field;
            if known {
                Ok(())
            } else {
                Err(format!("names no schema field: {error}"))
            }
        }
        ScenarioError::Version { .. } => Ok(()),
        other => Err(format!("not a file's error: {other}")),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn a_mangled_preset_is_read_or_refused_with_its_line_or_field(
        preset in 0..BUILTIN.len(),
        mutations in prop::collection::vec(mutation(), 1..=3),
    ) {
        let mut text = BUILTIN[preset].1.to_owned();
        for m in &mutations {
            text = apply(&text, m);
        }
        if let Err(e) = Scenario::from_ron(&text) {
            let verdict = names_where(&e, &text);
            prop_assert!(verdict.is_ok(), "{}\n--- text ---\n{text}", verdict.unwrap_err());
        }
    }
}

#[test]
fn each_kind_of_damage_is_refused_with_its_line_or_field() {
    let text = BUILTIN[0].1;
    for (damage, expected) in [
        (
            Mutation::Truncate(text.chars().count() - 2),
            "Unexpected end",
        ),
        (Mutation::Value(3, "\"text\""), ":"),
        (Mutation::Value(3, "NaN"), "NaN is out of range"),
        (Mutation::Value(3, "1e999"), "inf is out of range"),
        (Mutation::UnknownField(3), "bogus_field"),
        (Mutation::Duplicate(3), "duplicate"),
    ] {
        let mangled = apply(text, &damage);
        let error = Scenario::from_ron(&mangled).expect_err("damaged text is refused");
        assert!(
            names_where(&error, &mangled).is_ok(),
            "{damage:?}: names where: {error}"
        );
        assert!(
            error.to_string().contains(expected),
            "{damage:?}: says what: {error}"
        );
    }
}
