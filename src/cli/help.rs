//! The help texts that name what the engine lists: the built-in presets (a strategy's among
//! them, by its key), the strategies' keys and the suppressors' keys. They are built from the
//! engine's own lists ([`presets::BUILTIN`], [`Strategy::ALL`], [`Suppressor::all`]) when the
//! command line is built, so a new preset, strategy or shaper is in `--help` without an edit
//! here; clap's doc-comment help is static, so the arguments take these as `#[arg(help = ...)]`.
//! It writes text only; which values an argument accepts is its parser's.

use crate::engine::control::strategy::Strategy;
use crate::engine::scenario::presets;
use crate::engine::studies::Suppressor;

/// `items` in a sentence: `a, b or c` (`a, b, c` with `last` a comma).
fn listed(items: &[String], last: &str) -> String {
    match items.split_last() {
        Some((end, rest)) if !rest.is_empty() => format!("{}{last}{end}", rest.join(", ")),
        _ => items.join(""),
    }
}

/// The built-in presets, `default` first with the preset it names (`gloss` before it).
fn presets_listed(gloss: &str, last: &str) -> String {
    let mut names = vec![format!(
        "{} ({gloss}the {} preset)",
        presets::DEFAULT,
        presets::DEFAULT_PRESET
    )];
    names.extend(presets::keys());
    listed(&names, last)
}

/// A `SCENARIO` argument's help: a file, or any built-in preset.
pub(super) fn scenario() -> String {
    format!(
        "A scenario file (.ron) or a built-in preset: {}",
        presets_listed("the embedded default scenario, ", ", ")
    )
}

/// `preset NAME`'s help: any built-in preset.
pub(super) fn preset() -> String {
    format!("A built-in preset: {}", presets_listed("", " or "))
}

/// The strategies' keys, in [`Strategy::ALL`]'s order (`last` before the last).
fn strategies_listed(last: &str) -> String {
    let keys: Vec<String> = Strategy::ALL.iter().map(|s| s.key().to_owned()).collect();
    listed(&keys, last)
}

/// A strategies argument's help: `what`, the strategies' keys, and `default` in brackets.
pub(super) fn strategies(what: &str, default: &str) -> String {
    format!("{what}: {} ({default})", strategies_listed(", "))
}

/// A strategy argument's help: `what`, the strategies' keys, and `default` in brackets.
pub(super) fn strategy(what: &str, default: &str) -> String {
    format!("{what}: {} ({default})", strategies_listed(" or "))
}

/// The suppressors' keys, comma-separated; with `glossed`, the two moves without a shaper say
/// what they are (`none (bang-bang acceleration)`).
fn suppressors_listed(glossed: bool) -> String {
    let keys: Vec<String> = Suppressor::all()
        .into_iter()
        .map(|s| {
            let gloss = match s {
                Suppressor::None => " (bang-bang acceleration)",
                Suppressor::JerkTime => " (bang-bang jerk)",
                Suppressor::Shaper(_) => "",
            };
            format!("{}{}", s.key(), if glossed { gloss } else { "" })
        })
        .collect();
    listed(&keys, ", ")
}

/// `map --profiles`' help.
pub(super) fn profiles() -> String {
    format!(
        "The profiles, comma-separated: {} (default: none,jerk)",
        suppressors_listed(true)
    )
}

/// `autotune --suppressors`' help.
pub(super) fn suppressors() -> String {
    format!(
        "With `--move`: the suppressors to try, comma-separated: {} (default: all)",
        suppressors_listed(false)
    )
}
