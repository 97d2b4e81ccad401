//! Shared helpers of the integration tests: the repository's fixtures and the Pinocchio vectors.
#![allow(dead_code)]

use serde_json::Value;
use std::path::PathBuf;

/// SplitMix64: a few lines of deterministic randomness, so the tests need no RNG crate.
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `<repo root>/tests/fixtures`: the reference data the repository carries (see its README.md).
pub fn fixtures_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures")
}

/// `tests/fixtures/<rel>`.
pub fn fixture(rel: &str) -> PathBuf {
    fixtures_dir().join(rel)
}

/// The official baxter.urdf (BSD, `tests/fixtures/robots/baxter_common_LICENSE`).
pub fn baxter_urdf() -> PathBuf {
    fixture("robots/baxter.urdf")
}

pub fn read_fixture(rel: &str) -> Vec<u8> {
    let path = fixture(rel);
    std::fs::read(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

/// The official sawyer.urdf (Apache-2.0, `tests/fixtures/robots/sawyer_LICENSE`).
pub fn sawyer_urdf() -> PathBuf {
    fixture("robots/sawyer.urdf")
}

/// The Pinocchio 4.1.0 vectors of `arm` (`baxter` or `sawyer`).
pub fn pinocchio_vectors(arm: &str) -> Value {
    serde_json::from_slice(&read_fixture(&format!("pinocchio/{arm}_vectors.json")))
        .expect("vectors parse")
}

#[path = "../../../../tests/shared/mod.rs"]
mod shared;

/// Where the project's data folder is present, its file `upstream` must equal the fixture `rel`.
pub fn matches_upstream_if_present(rel: &str, upstream: &str) {
    shared::matches_upstream_if_present(&fixture(rel), upstream);
}

pub fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

pub fn rows_of(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().expect("array").iter().map(vec_of).collect()
}

/// Asserts |got - want| <= tol * max(1, max |want|) entrywise.
pub fn assert_close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let scale = want.iter().fold(1e-300_f64, |s, w| s.max(w.abs()));
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= tol * scale,
            "{what}[{i}]: got {g:.15e}, want {w:.15e} (scale {scale:e})"
        );
    }
}

/// Every case of the vector file: the zero configuration, then the 20 seeded samples.
pub fn cases(vectors: &Value) -> Vec<&Value> {
    std::iter::once(&vectors["zero_configuration"])
        .chain(vectors["samples"].as_array().expect("samples"))
        .collect()
}
