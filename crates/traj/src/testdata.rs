//! Test-only access to the scipy reference vectors (`tests/fixtures/scipy/signal_vectors.json` at
//! the repository root, generated with scipy 1.17.1 by `tests/fixtures/regenerate.py`).

const VECTORS: &str = include_str!("../../../tests/fixtures/scipy/signal_vectors.json");

pub fn vectors() -> serde_json::Value {
    serde_json::from_str(VECTORS).expect("valid JSON")
}

/// The numbers of the array `case[key]`.
pub fn f64s(case: &serde_json::Value, key: &str) -> Vec<f64> {
    case[key]
        .as_array()
        .unwrap_or_else(|| panic!("test vectors: `{key}` is not an array"))
        .iter()
        .map(|v| v.as_f64().expect("test vectors: a number"))
        .collect()
}

/// Where the project's data folder sits beside the repository (`<repo root>/../shared`, which
/// the fixture was copied from), its copy must be the same; a bare clone checks nothing here.
#[test]
fn the_fixture_equals_the_data_folder_copy_when_present() {
    let folder = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared");
    if !folder.is_dir() {
        return;
    }
    let path = folder.join("testdata/signal_vectors.json");
    let theirs = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    assert!(
        theirs == VECTORS,
        "tests/fixtures/scipy/signal_vectors.json differs from {}",
        path.display()
    );
}
