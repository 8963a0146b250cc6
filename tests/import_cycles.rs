//! Inside a folder, anywhere in `src/`, the files are layers: no two of them use each other,
//! directly or around a circle (a subfolder standing for its files, a folder's `mod.rs` its
//! root). The uses are read from the code's paths (`use …`, `crate::…`, `super::…`), resolved to
//! the file that defines what they name; a method called on a value defined in another file is
//! not seen.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

#[path = "common/sources.rs"]
mod source_files;

use source_files::rust_files;

/// A token of Rust source, comments, strings and character literals left out: a word
/// (identifier or keyword), the path separator `::`, or another character.
#[derive(Clone, Debug, PartialEq)]
enum Token {
    Word(String),
    Separator,
    Punct(char),
}

/// The end (exclusive) of the raw string starting at `i` (`r"…"`, `r#"…"#`, `br"…"`), if one
/// starts there.
fn raw_string_end(chars: &[char], i: usize) -> Option<usize> {
    let mut j = i + usize::from(chars.get(i) == Some(&'b'));
    if chars.get(j) != Some(&'r') {
        return None;
    }
    j += 1;
    let hashes = chars[j..].iter().take_while(|c| **c == '#').count();
    j += hashes;
    if chars.get(j) != Some(&'"') {
        return None;
    }
    let closing: Vec<char> = std::iter::once('"')
        .chain(std::iter::repeat_n('#', hashes))
        .collect();
    (j + 1..chars.len())
        .find(|&k| chars[k..].starts_with(&closing))
        .map(|k| k + closing.len())
}

/// The end (exclusive) of the comment, string or character literal starting at `i`, if one
/// starts there (a lifetime `'a` is none).
fn skipped_end(chars: &[char], i: usize) -> Option<usize> {
    let at = |k: usize| chars.get(k).copied();
    match (at(i), at(i + 1)) {
        (Some('/'), Some('/')) => Some(
            (i..chars.len())
                .find(|&k| chars[k] == '\n')
                .unwrap_or(chars.len()),
        ),
        (Some('/'), Some('*')) => {
            let mut depth = 0;
            let mut k = i;
            while k + 1 < chars.len() {
                match (chars[k], chars[k + 1]) {
                    ('/', '*') => (depth, k) = (depth + 1, k + 2),
                    ('*', '/') => (depth, k) = (depth - 1, k + 2),
                    _ => k += 1,
                }
                if depth == 0 {
                    return Some(k);
                }
            }
            Some(chars.len())
        }
        (Some('"'), _) | (Some('b'), Some('"')) => {
            let mut k = i + if at(i) == Some('b') { 2 } else { 1 };
            while k < chars.len() && chars[k] != '"' {
                k += if chars[k] == '\\' { 2 } else { 1 };
            }
            Some(k + 1)
        }
        (Some('\''), Some('\\')) => Some(
            (i + 3..chars.len())
                .find(|&k| chars[k] == '\'')
                .map_or(chars.len(), |k| k + 1),
        ),
        (Some('\''), Some(_)) if at(i + 2) == Some('\'') => Some(i + 3),
        (Some('b'), Some('\'')) => skipped_end(chars, i + 1),
        (Some('r' | 'b'), _) => raw_string_end(chars, i),
        _ => None,
    }
}

/// The tokens of `text`, each with its line.
fn tokens(text: &str) -> Vec<(Token, usize)> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    while i < chars.len() {
        let c = chars[i];
        if let Some(end) = skipped_end(&chars, i) {
            line += chars[i..end.min(chars.len())]
                .iter()
                .filter(|c| **c == '\n')
                .count();
            i = end;
        } else if c.is_alphanumeric() || c == '_' {
            let end = (i..chars.len())
                .find(|&k| !(chars[k].is_alphanumeric() || chars[k] == '_'))
                .unwrap_or(chars.len());
            out.push((Token::Word(chars[i..end].iter().collect()), line));
            i = end;
        } else if c == ':' && chars.get(i + 1) == Some(&':') {
            out.push((Token::Separator, line));
            i += 2;
        } else {
            if c == '\n' {
                line += 1;
            } else if !c.is_whitespace() {
                out.push((Token::Punct(c), line));
            }
            i += 1;
        }
    }
    out
}

/// A path a file names: its segments as written, its line, and whether it is an import of a
/// `pub use` (a re-export) or of a `use` (`Some(name)`, the name it brings into scope).
struct Named {
    segments: Vec<String>,
    line: usize,
    imported_as: Option<String>,
    public: bool,
    /// The inline modules (`mod tests { … }`) the path is written in.
    inline: Vec<String>,
}

/// The leaves of the use tree at `*pos` under `prefix`: each path and the name it binds.
fn use_tree(
    t: &[(Token, usize)],
    pos: &mut usize,
    prefix: &[String],
    out: &mut Vec<(Vec<String>, String)>,
) {
    let mut path = prefix.to_vec();
    while let Some((token, _)) = t.get(*pos) {
        match token {
            Token::Word(w) if w != "as" => path.push(w.clone()),
            Token::Separator => {}
            Token::Punct('{') => {
                *pos += 1;
                while let Some((token, _)) = t.get(*pos) {
                    match token {
                        Token::Punct('}') => break,
                        Token::Punct(',') => *pos += 1,
                        Token::Word(_) | Token::Separator | Token::Punct('{' | '*') => {
                            use_tree(t, pos, &path, out);
                        }
                        Token::Punct(_) => break,
                    }
                }
                *pos += 1;
                return;
            }
            Token::Punct('*') => {
                *pos += 1;
                out.push((path, "*".to_owned()));
                return;
            }
            _ => break,
        }
        *pos += 1;
    }
    if path.len() > 1 && path.last().is_some_and(|s| s == "self") {
        path.pop();
    }
    let mut name = path.last().cloned().unwrap_or_default();
    if let (Some((Token::Word(w), _)), Some((Token::Word(alias), _))) =
        (t.get(*pos), t.get(*pos + 1))
        && w == "as"
    {
        name.clone_from(alias);
        *pos += 2;
    }
    out.push((path, name));
}

/// Whether the `use` at `k` is public (`pub use`, `pub(crate) use`, …).
fn is_public(t: &[(Token, usize)], k: usize) -> bool {
    let word = |i: usize| matches!(t.get(i), Some((Token::Word(w), _)) if w == "pub");
    if k >= 1 && word(k - 1) {
        return true;
    }
    k >= 2
        && t[k - 1].0 == Token::Punct(')')
        && (0..k - 1)
            .rev()
            .take(6)
            .find(|&i| t[i].0 == Token::Punct('('))
            .is_some_and(|i| i >= 1 && word(i - 1))
}

/// Every path `text` names through `use` or as `crate::…`, `super::…`, `self::…` in code.
fn named_paths(text: &str) -> Vec<Named> {
    let t = tokens(text);
    let mut out = Vec::new();
    let (mut depth, mut inline): (usize, Vec<(String, usize)>) = (0, Vec::new());
    let mut k = 0;
    while k < t.len() {
        let word = |i: usize| match t.get(i) {
            Some((Token::Word(w), _)) => Some(w.as_str()),
            _ => None,
        };
        match &t[k].0 {
            Token::Punct('{') => {
                depth += 1;
                if k >= 2 && word(k - 2) == Some("mod") {
                    inline.push((word(k - 1).unwrap_or_default().to_owned(), depth));
                }
            }
            Token::Punct('}') => {
                if inline.last().is_some_and(|(_, d)| *d == depth) {
                    inline.pop();
                }
                depth = depth.saturating_sub(1);
            }
            Token::Word(w) if w == "use" => {
                let (line, public) = (t[k].1, is_public(&t, k));
                let mut pos = k + 1;
                let mut leaves = Vec::new();
                use_tree(&t, &mut pos, &[], &mut leaves);
                for (segments, name) in leaves {
                    out.push(Named {
                        segments,
                        line,
                        imported_as: Some(name),
                        public,
                        inline: inline.iter().map(|(n, _)| n.clone()).collect(),
                    });
                }
                k = pos;
                continue;
            }
            Token::Word(w)
                if matches!(w.as_str(), "crate" | "super" | "self")
                    && t.get(k + 1).is_some_and(|(n, _)| *n == Token::Separator)
                    && !(k >= 1
                        && (t[k - 1].0 == Token::Separator || word(k - 1) == Some("in"))) =>
            {
                let mut segments = vec![w.clone()];
                let mut pos = k + 1;
                while let (Some((Token::Separator, _)), Some(next)) = (t.get(pos), word(pos + 1)) {
                    segments.push(next.to_owned());
                    pos += 2;
                }
                out.push(Named {
                    segments,
                    line: t[k].1,
                    imported_as: None,
                    public: false,
                    inline: inline.iter().map(|(n, _)| n.clone()).collect(),
                });
                k = pos;
                continue;
            }
            _ => {}
        }
        k += 1;
    }
    out
}

/// A source file of the crate: its path under the root, its module path (`lib.rs` the crate's
/// root, `a/mod.rs` and `a.rs` the module `a`) and the paths it names.
struct Source {
    file: String,
    module: Vec<String>,
    named: Vec<Named>,
}

/// The library's source files under `root`; `main.rs` is the binary's root, another crate.
fn sources(root: &Path) -> Vec<Source> {
    let mut files = Vec::new();
    rust_files(root, &mut files);
    files.sort();
    files
        .iter()
        .filter_map(|path| {
            let relative = path.strip_prefix(root).expect("under the root");
            let mut module: Vec<String> = relative
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            let last = module.pop()?;
            match last.trim_end_matches(".rs") {
                "main" if module.is_empty() => return None,
                "lib" if module.is_empty() => {}
                "mod" => {}
                stem => module.push(stem.to_owned()),
            }
            let text = std::fs::read_to_string(path).expect("readable source");
            Some(Source {
                file: module_file_name(relative),
                module,
                named: named_paths(&text),
            })
        })
        .collect()
}

fn module_file_name(relative: &Path) -> String {
    relative.to_string_lossy().replace('\\', "/")
}

/// The absolute module path that `segments`, written in module `here`, names; `None` for
/// another crate's.
fn absolute(
    segments: &[String],
    here: &[String],
    modules: &BTreeMap<Vec<String>, usize>,
) -> Option<Vec<String>> {
    let mut path = here.to_vec();
    let mut rest = segments;
    match rest.first().map(String::as_str) {
        Some("crate") => {
            path.clear();
            rest = &rest[1..];
        }
        Some("self") => rest = &rest[1..],
        Some("super") => {
            while rest.first().is_some_and(|s| s == "super") {
                path.pop()?;
                rest = &rest[1..];
            }
        }
        // A relative path names a child module (else it is another crate's).
        Some(first) => {
            path.push(first.to_owned());
            if !modules.contains_key(&path) {
                return None;
            }
            path.pop();
        }
        None => return None,
    }
    path.extend(rest.iter().cloned());
    Some(path)
}

/// The file that defines what the absolute `path` names: the deepest module file on it, or,
/// where that file imports the name, the file the import takes it from (a re-export leads to
/// the child that defines the item). `None` for another crate's item.
fn defining_file(
    path: &[String],
    sources: &[Source],
    modules: &BTreeMap<Vec<String>, usize>,
) -> Option<usize> {
    let mut path = path.to_vec();
    for _ in 0..16 {
        let n = (0..=path.len())
            .rev()
            .find(|&n| modules.contains_key(&path[..n]))?;
        let file = modules[&path[..n]];
        let Some(name) = path.get(n) else {
            return Some(file);
        };
        let source = &sources[file];
        let Some(import) = source
            .named
            .iter()
            .find(|u| u.inline.is_empty() && u.imported_as.as_ref() == Some(name))
        else {
            return Some(file);
        };
        let target = absolute(&import.segments, &source.module, modules)?;
        path = target
            .into_iter()
            .chain(path[n + 1..].iter().cloned())
            .collect();
    }
    None
}

/// The uses between the parts of each module, file to file: for each module, `(from, to)`
/// between its own file and its children (each child standing for the files below it), with
/// the first place `file:line` that makes it. A module's own `pub use` of what its children
/// define is no use of them (it shows them).
fn module_uses(sources: &[Source]) -> BTreeMap<Vec<String>, BTreeMap<(usize, usize), String>> {
    let modules: BTreeMap<Vec<String>, usize> = sources
        .iter()
        .enumerate()
        .map(|(i, s)| (s.module.clone(), i))
        .collect();
    let mut uses: BTreeMap<Vec<String>, BTreeMap<(usize, usize), String>> = BTreeMap::new();
    for source in sources {
        for named in &source.named {
            let here: Vec<String> = source.module.iter().chain(&named.inline).cloned().collect();
            let Some(j) = absolute(&named.segments, &here, &modules)
                .and_then(|path| defining_file(&path, sources, &modules))
            else {
                continue;
            };
            let (from, to) = (&source.module, &sources[j].module);
            let common = from.iter().zip(to).take_while(|(a, b)| a == b).count();
            let shown = named.public && named.imported_as.is_some();
            if (common == from.len() && (common == to.len() || shown)) || common > to.len() {
                continue;
            }
            let part = |m: &Vec<String>| modules.get(&m[..(common + 1).min(m.len())]).copied();
            let (Some(a), Some(b)) = (part(from), part(to)) else {
                continue;
            };
            uses.entry(from[..common].to_vec())
                .or_default()
                .entry((a, b))
                .or_insert_with(|| format!("{}:{}", source.file, named.line));
        }
    }
    uses
}

/// Every import cycle between the parts of a module under `root` (the crate's `src`): the files
/// of a folder, a subfolder standing for its files, and the folder's `mod.rs` (or `folder.rs`).
/// Each cycle as its files and the places that close it.
fn import_cycles(root: &Path) -> Vec<String> {
    let sources = sources(root);
    let mut cycles = Vec::new();
    for uses in module_uses(&sources).values() {
        let reaches = |from: usize, to: usize| {
            let (mut seen, mut stack) = (BTreeSet::from([from]), vec![from]);
            while let Some(n) = stack.pop() {
                for &(a, b) in uses.keys() {
                    if a == n && seen.insert(b) {
                        stack.push(b);
                    }
                }
            }
            seen.contains(&to)
        };
        let nodes: BTreeSet<usize> = uses.keys().flat_map(|&(a, b)| [a, b]).collect();
        let mut done = BTreeSet::new();
        for &n in &nodes {
            if done.contains(&n) {
                continue;
            }
            let component: BTreeSet<usize> = nodes
                .iter()
                .copied()
                .filter(|&m| m == n || (reaches(n, m) && reaches(m, n)))
                .collect();
            done.extend(component.iter().copied());
            if component.len() < 2 {
                continue;
            }
            let files: Vec<&str> = component
                .iter()
                .map(|&i| sources[i].file.as_str())
                .collect();
            let places: Vec<String> = uses
                .iter()
                .filter(|((a, b), _)| component.contains(a) && component.contains(b))
                .map(|((_, b), place)| format!("{place} uses {}", sources[*b].file))
                .collect();
            cycles.push(format!("{} ({})", files.join(" ↔ "), places.join(", ")));
        }
    }
    cycles
}

#[test]
fn no_folder_of_the_crate_has_an_import_cycle() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let found = import_cycles(&root);
    assert!(
        found.is_empty(),
        "import cycles between the files of a folder:\n{}",
        found.join("\n")
    );
}

#[test]
fn an_import_cycle_between_the_files_of_a_folder_is_reported() {
    let dir = tempfile::tempdir().expect("temporary folder");
    let write = |file: &str, text: &str| {
        let path = dir.path().join(file);
        std::fs::create_dir_all(path.parent().expect("a folder")).expect("folder");
        std::fs::write(path, text).expect("written");
    };
    write(
        "lib.rs",
        "pub mod fit;\npub fn run() {\n    crate::fit::roof();\n}\n",
    );
    write(
        "fit/mod.rs",
        "//! The roof uses super::floor (a comment).\nmod floor;\nmod model;\nmod roof;\n\
         pub use floor::Floor;\npub use roof::roof;\n",
    );
    write(
        "fit/floor.rs",
        "pub struct Floor;\nconst NOTE: &str = \"use super::roof::roof;\";\n\
         #[cfg(test)]\nmod tests {\n    use super::*;\n}\n",
    );
    write(
        "fit/model.rs",
        "use super::{Floor, floor};\npub fn model() -> Floor {\n    floor::Floor\n}\n",
    );
    write(
        "fit/roof.rs",
        "use super::model::model;\npub fn roof() {\n    let _ = model();\n}\n",
    );
    assert_eq!(
        import_cycles(dir.path()),
        Vec::<String>::new(),
        "a folder's re-exports, a comment, a string and a test module's `super` make no cycle"
    );
    // The floor calls the roof through the folder's re-export: a cycle of three files.
    write(
        "fit/floor.rs",
        "pub struct Floor;\npub fn up() {\n    crate::fit::roof();\n}\n",
    );
    assert_eq!(
        import_cycles(dir.path()),
        vec![
            "fit/floor.rs ↔ fit/model.rs ↔ fit/roof.rs (fit/floor.rs:3 uses fit/roof.rs, \
             fit/model.rs:1 uses fit/floor.rs, fit/roof.rs:1 uses fit/model.rs)"
                .to_owned()
        ],
        "the floor's use of the roof through the re-export closes the cycle"
    );
    // A file in a subfolder stands for its folder: the model's part uses the roof back.
    write("fit/floor.rs", "pub struct Floor;\n");
    write("fit/model.rs", "mod part;\npub use part::model;\n");
    write(
        "fit/model/part.rs",
        "use super::super::Floor;\npub fn model() -> Floor {\n    \
         super::super::roof::roof();\n    Floor\n}\n",
    );
    assert_eq!(
        import_cycles(dir.path()),
        vec![
            "fit/model.rs ↔ fit/roof.rs (fit/model/part.rs:3 uses fit/roof.rs, \
             fit/roof.rs:1 uses fit/model.rs)"
                .to_owned()
        ],
        "the subfolder's file and the roof form a cycle"
    );
}
