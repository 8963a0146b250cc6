//! The crate's source files, for the tests that read the code itself (`tests/architecture.rs`,
//! `tests/import_cycles.rs`).

use std::path::{Path, PathBuf};

/// Every `.rs` file under `dir`, at any depth, appended to `out` in no particular order.
pub(crate) fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let entries = std::fs::read_dir(dir).expect("a source folder is readable");
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}
