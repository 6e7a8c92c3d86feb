//! The measured loops in the repository's `data/` (data/README.md: the
//! materials, the columns, where the data come from). Shared by the tests
//! and, through `#[path]`, by the fit benchmark.

use ja_fit::{load_csv, LoadOptions, Loop};
use std::path::PathBuf;

/// The repository's folder of measured loops.
pub fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../data")
}

/// The loops of `file` in `data/`; panics with a message saying which file
/// is missing or wrong.
pub fn measured_loops(file: &str) -> Vec<Loop> {
    let path = data_dir().join(file);
    assert!(
        path.is_file(),
        "measured data {} is missing: it belongs to the repository (data/README.md lists the files)",
        path.display()
    );
    load_csv(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}
