//! Shared test helpers.
#![allow(dead_code)]

pub mod json;
pub mod synth;

use std::path::PathBuf;

pub fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/ros")
}

/// `tests/fixtures/ros/expected.json`, written by `make_fixtures.py make`.
pub fn expected() -> serde_json::Value {
    let text = std::fs::read_to_string(fixtures().join("expected.json"))
        .expect("run tests/fixtures/ros/make_fixtures.py make");
    serde_json::from_str(&text).expect("expected.json")
}

/// Relative difference check for derived floats (sums, rates).
pub fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-300)
}
