//! A strategy is in every place the architecture chapter's "Recipe: add a strategy" names that
//! the compiler does not enforce: its drive filters under its key, its schema rows, its preset,
//! the manual's table of fields and the help texts that list strategies. Each place is read from
//! the program itself, and a made-up strategy shows that each check reports what is missing.

use std::path::Path;

use clap::CommandFactory as _;
use pfc_workbench::cli::Cli;
use pfc_workbench::engine::control::filter::{DriveFilter, FilterConfig, FilterPlace};
use pfc_workbench::engine::control::strategy::{FiltersConfig, Strategy};
use pfc_workbench::engine::scenario::{presets, schema};

/// What the places the strategy recipe names hold, each read from the program itself: the
/// schema's paths, the key each strategy's drive filters are written under, each preset with the
/// strategy it runs, the manual's table of fields, and the help texts that list strategies.
struct Places {
    schema_paths: Vec<String>,
    filters_keys: Vec<String>,
    presets: Vec<(String, String)>,
    docs_table: String,
    help: Vec<(String, String)>,
}

/// The arguments whose help lists the strategies (or the presets, a strategy's among them).
const LISTING_ARGS: [(&str, &str); 8] = [
    ("simulate", "scenario"),
    ("preset", "name"),
    ("report", "strategies"),
    ("shapers", "strategy"),
    ("map", "strategies"),
    ("autotune", "strategy"),
    ("stability", "strategies"),
    ("codegen", "strategy"),
];

fn places() -> Places {
    let filter = DriveFilter {
        place: FilterPlace::CurrentSetpoint,
        filter: FilterConfig::LowPass {
            frequency_hz: 300.0,
            damping_ratio: 0.7,
        },
    };
    // The key each strategy's filters are written under, if they read back.
    let filters_keys = Strategy::ALL
        .iter()
        .filter_map(|&s| {
            let mut filters = FiltersConfig::default();
            filters.of_mut(s).push(filter.clone());
            let text = ron::to_string(&filters).expect("plain data");
            let back: FiltersConfig = ron::from_str(&text).ok()?;
            let key = text.strip_prefix('(')?.split(':').next()?;
            (back == filters).then(|| key.to_owned())
        })
        .collect();
    let presets = presets::keys()
        .into_iter()
        .map(|k| {
            let runs = presets::builtin(&k)
                .expect("a preset checks")
                .get()
                .strategy;
            (k, runs.key().to_owned())
        })
        .collect();
    let command = Cli::command();
    let help = LISTING_ARGS
        .iter()
        .map(|(sub, arg)| {
            let text = command
                .find_subcommand(sub)
                .and_then(|c| c.get_arguments().find(|a| a.get_id() == *arg))
                .and_then(|a| a.get_help())
                .map(ToString::to_string)
                .unwrap_or_default();
            (format!("{sub} --help ({arg})"), text)
        })
        .collect();
    Places {
        schema_paths: schema::entries().iter().map(schema::Entry::path).collect(),
        filters_keys,
        presets,
        docs_table: std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scenario-format.md"),
        )
        .expect("the scenario chapter"),
        help,
    }
}

/// Where the strategy of `key`, whose tuning lies under `schema_group`, is missing from
/// `places`, in words.
fn missing(places: &Places, key: &str, schema_group: &str) -> Vec<String> {
    let mut out = Vec::new();
    if !places.filters_keys.iter().any(|k| k == key) {
        out.push(format!(
            "no strategy's drive filters are written under {key}"
        ));
    }
    let filters_path = format!("tuning.filters.{key}");
    let group: Vec<&String> = places
        .schema_paths
        .iter()
        .filter(|p| p.starts_with(&format!("{schema_group}.")))
        .collect();
    if group.is_empty() {
        out.push(format!("no schema row under {schema_group}"));
    }
    if !places.schema_paths.contains(&filters_path) {
        out.push(format!("no schema row {filters_path}"));
    }
    if !places
        .presets
        .iter()
        .any(|(k, runs)| k == key && runs == key)
    {
        out.push(format!("no preset {key} that runs it"));
    }
    for path in group.into_iter().chain([&filters_path]) {
        if !places.docs_table.contains(&format!("| `{path}` |")) {
            out.push(format!("docs/scenario-format.md has no row {path}"));
        }
    }
    for (what, text) in &places.help {
        let names = text
            .split(|c: char| !c.is_ascii_alphanumeric() && c != '_')
            .any(|word| word == key);
        if !names {
            out.push(format!("{what} does not name {key}"));
        }
    }
    out
}

#[test]
fn every_strategy_is_in_every_place_the_recipe_names() {
    let places = places();
    for &s in Strategy::ALL {
        let d = s.descriptor();
        let gaps = missing(&places, d.key, d.schema_group);
        assert!(gaps.is_empty(), "{}: {}", d.label, gaps.join("; "));
    }
}

#[test]
fn a_strategy_missing_from_the_recipes_places_is_reported() {
    let gaps = missing(&places(), "ghost_pfc", "tuning.ghost");
    for gap in [
        "no strategy's drive filters are written under ghost_pfc",
        "no schema row under tuning.ghost",
        "no schema row tuning.filters.ghost_pfc",
        "no preset ghost_pfc that runs it",
        "docs/scenario-format.md has no row tuning.filters.ghost_pfc",
        "map --help (strategies) does not name ghost_pfc",
        "preset --help (name) does not name ghost_pfc",
    ] {
        assert!(gaps.iter().any(|g| g == gap), "{gap} is reported: {gaps:?}");
    }
    assert_eq!(
        gaps.iter().filter(|g| g.contains("--help")).count(),
        LISTING_ARGS.len(),
        "every help text is read: {gaps:?}"
    );
}
