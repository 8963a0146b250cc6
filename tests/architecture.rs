//! The engine's folders are layers (see `src/engine/mod.rs`): a file may use its own folder and
//! the layers below it, never a layer above or beside it, so the engine has no import cycle and
//! no GUI crate; and no type name in the engine names two things. Inside a folder the files are
//! layers too: that is `tests/import_cycles.rs`.

use std::path::Path;

#[path = "common/sources.rs"]
mod sources;

use sources::rust_files;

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
