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

#[path = "../../../tests/shared/mod.rs"]
mod shared;

/// Where the project's data folder is present, its copy must equal the fixture.
#[test]
fn the_fixture_equals_the_data_folder_copy_when_present() {
    let fixture = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/fixtures/scipy/signal_vectors.json");
    shared::matches_upstream_if_present(&fixture, "testdata/signal_vectors.json");
}
