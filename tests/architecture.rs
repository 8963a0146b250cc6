//! The engine's folders are layers (see `src/engine/mod.rs`): a file may use its own folder and
//! the layers below it, never a layer above or beside it, so the engine has no import cycle and
//! no GUI crate. And a strategy is in every place the architecture chapter's "Recipe: add a
//! strategy" names that the compiler does not enforce.

use std::path::{Path, PathBuf};

use clap::CommandFactory as _;
use pfc_workbench::cli::Cli;
use pfc_workbench::engine::control::filter::{DriveFilter, FilterConfig, FilterPlace};
use pfc_workbench::engine::control::strategy::{FiltersConfig, Strategy};
use pfc_workbench::engine::scenario::{presets, schema};

/// Each folder of `src/engine` with its layer; `error.rs` is the bottom layer.
const LAYERS: [(&str, u8); 9] = [
    ("error", 0),
    ("model", 1),
    ("control", 2),
    ("run", 3),
    ("scenario", 4),
    ("linear", 5),
    ("studies", 6),
    ("identification", 6),
    ("export", 6),
];

fn layer(folder: &str) -> Option<u8> {
    LAYERS.iter().find(|(f, _)| *f == folder).map(|(_, l)| *l)
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let entries = std::fs::read_dir(dir).expect("the engine's folder is readable");
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The engine folders a line of code names through `crate::engine::<folder>`.
fn named_folders(code: &str) -> Vec<String> {
    code.match_indices("crate::engine::")
        .map(|(i, m)| {
            code[i + m.len()..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect()
        })
        .collect()
}

/// Every use of an engine folder from a layer that may not use it: `(file, line, folder)`.
fn violations(root: &Path) -> Vec<String> {
    let mut files = Vec::new();
    rust_files(root, &mut files);
    files.sort();
    let mut out = Vec::new();
    for file in files {
        let relative = file.strip_prefix(root).expect("under the root");
        let own = relative
            .components()
            .next()
            .and_then(|c| c.as_os_str().to_str())
            .map(|c| c.trim_end_matches(".rs"))
            .unwrap_or_default();
        let Some(own_layer) = layer(own) else {
            continue; // mod.rs of the engine itself
        };
        let text = std::fs::read_to_string(&file).expect("readable source");
        for (n, line) in text.lines().enumerate() {
            let code = line.trim_start();
            if code.starts_with("//") {
                continue;
            }
            for folder in named_folders(code) {
                let allowed = folder == own || layer(&folder).is_some_and(|l| l < own_layer);
                if !allowed {
                    out.push(format!(
                        "{}:{}: the {own} layer uses {folder}",
                        relative.display(),
                        n + 1
                    ));
                }
            }
        }
    }
    out
}

#[test]
fn every_engine_file_uses_only_its_own_folder_and_the_layers_below() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/engine");
    let found = violations(&root);
    assert!(found.is_empty(), "layer violations:\n{}", found.join("\n"));
}

#[test]
fn a_use_of_a_higher_layer_is_reported() {
    let dir = tempfile::tempdir().expect("temporary folder");
    let model = dir.path().join("model");
    std::fs::create_dir(&model).expect("folder");
    std::fs::write(
        model.join("plant.rs"),
        "use crate::engine::error::ScenarioError;\nuse crate::engine::scenario::Scenario;\n// crate::engine::studies in a comment is fine\n",
    )
    .expect("written");
    let found = violations(dir.path());
    assert_eq!(
        found,
        vec!["plant.rs:2: the model layer uses scenario".replace("plant.rs", "model/plant.rs")],
        "the upward use is found, the comment is not"
    );
}

#[test]
fn the_engine_names_no_front_end_and_no_gui_crate() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/engine");
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    for file in files {
        let text = std::fs::read_to_string(&file).expect("readable source");
        for crate_name in [
            "egui",
            "eframe",
            "egui_plot",
            "rfd",
            "crate::gui",
            "crate::cli",
            "crate::report",
        ] {
            assert!(
                !text.contains(&format!("{crate_name}::"))
                    && !text.contains(&format!("{crate_name};")),
                "{} names {crate_name}",
                file.display()
            );
        }
    }
}

/// The type names a Rust file declares (`struct`, `enum`, `trait`, `union`, a `type` alias at
/// item level), with their lines: `(name, line)`. Associated types (`type Output = …;` inside an
/// `impl` or a trait, indented) are not declarations of a name of the engine's.
fn declared_types(text: &str) -> Vec<(String, usize)> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let code = line.trim_start();
        if code.starts_with("//") {
            continue;
        }
        let indented = line.len() != code.len();
        let mut words = code.split_whitespace().peekable();
        // Visibility: `pub`, `pub(crate)`, `pub(super)`, `pub(in …)`.
        if words.peek().is_some_and(|w| w.starts_with("pub")) {
            words.next();
        }
        let Some(keyword) = words.next() else {
            continue;
        };
        let is_type = matches!(keyword, "struct" | "enum" | "trait" | "union")
            || (keyword == "type" && !indented);
        if !is_type {
            continue;
        }
        let Some(name) = words.next() else {
            continue;
        };
        let name: String = name
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        if name.starts_with(|c: char| c.is_ascii_uppercase()) {
            out.push((name, n + 1));
        }
    }
    out
}

/// Every type name that two engine files (or two places in one) declare: `name: file:line, …`.
fn duplicate_type_names(root: &Path) -> Vec<String> {
    let mut files = Vec::new();
    rust_files(root, &mut files);
    files.sort();
    let mut seen: std::collections::BTreeMap<String, Vec<String>> = Default::default();
    for file in files {
        let text = std::fs::read_to_string(&file).expect("readable source");
        let relative = file.strip_prefix(root).expect("under the root");
        for (name, line) in declared_types(&text) {
            seen.entry(name)
                .or_default()
                .push(format!("{}:{line}", relative.display()));
        }
    }
    seen.into_iter()
        .filter(|(_, places)| places.len() > 1)
        .map(|(name, places)| format!("{name}: {}", places.join(", ")))
        .collect()
}

#[test]
fn every_type_name_in_the_engine_names_one_thing() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/engine");
    let found = duplicate_type_names(&root);
    assert!(
        found.is_empty(),
        "type names declared more than once in the engine:\n{}",
        found.join("\n")
    );
}

#[test]
fn a_type_name_declared_twice_is_reported_and_an_associated_type_is_not() {
    let dir = tempfile::tempdir().expect("temporary folder");
    std::fs::write(
        dir.path().join("a.rs"),
        "pub struct Setup;\nimpl Iterator for X {\n    type Item = u8;\n}\n",
    )
    .expect("written");
    std::fs::write(
        dir.path().join("b.rs"),
        "pub(crate) enum Setup { A }\ntrait T {\n    type Item;\n}\n// struct Comment\n",
    )
    .expect("written");
    assert_eq!(
        duplicate_type_names(dir.path()),
        vec!["Setup: a.rs:1, b.rs:1".to_owned()],
        "the two declarations of Setup are found; the associated types and the comment are not"
    );
}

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
