//! The one cross-check against the project's data folder beside the repository
//! (`<repo root>/../shared`), which the fixtures in `tests/fixtures/` were copied from.
//! Included by the tests that carry such fixtures with `#[path]`. A bare clone has no such
//! folder: then the check says so on stderr and passes, since the fixtures are the reference.

use std::path::{Path, PathBuf};

/// The data folder beside the repository, or `None` (said on stderr) when it is absent.
fn folder() -> Option<PathBuf> {
    let f = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared");
    if f.is_dir() {
        Some(f)
    } else {
        eprintln!(
            "note: no ../shared beside the repository; the cross-check of the fixtures against \
             it is skipped (the fixtures in tests/fixtures/ are the reference)"
        );
        None
    }
}

/// Where the data folder is present, its file `upstream` must equal `fixture` byte for byte.
pub fn matches_upstream_if_present(fixture: &Path, upstream: &str) {
    let Some(folder) = folder() else {
        return;
    };
    let path = folder.join(upstream);
    let theirs =
        std::fs::read(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let ours =
        std::fs::read(fixture).unwrap_or_else(|e| panic!("cannot read {}: {e}", fixture.display()));
    assert!(
        ours == theirs,
        "{} differs from {}: refresh the fixture (tests/fixtures/README.md)",
        fixture.display(),
        path.display()
    );
}
