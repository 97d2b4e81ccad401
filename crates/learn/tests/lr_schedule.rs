//! The cosine learning-rate decay (`TrainConfig::lr_final`): its closed form, its range checks,
//! and that training applies it epoch by epoch.

mod common;

use common::{history, QUIET};
use deploy::Arch;
use learn::train::train;
use learn::{LearnError, TrainConfig};

fn cfg(epochs: usize, lr_final: Option<f64>) -> TrainConfig {
    TrainConfig {
        lr: 1e-2,
        lr_final,
        ..common::cfg(Arch::Dwh, epochs)
    }
}

#[test]
fn the_decay_starts_at_lr_ends_at_lr_final_and_follows_the_cosine() {
    let (lr, end) = (1e-2, 1e-4);
    let c = cfg(5, Some(end));
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b.abs().max(1.0);
    assert!(close(c.lr_at(0), lr));
    assert!(close(c.lr_at(4), end));
    // Half-way the cosine is 0: the arithmetic mean of the two ends.
    assert!(close(c.lr_at(2), 0.5 * (lr + end)));
    // A quarter of the way, cos(π/4) = √2/2.
    let quarter = end + (lr - end) * 0.5 * (1.0 + 0.5 * 2f64.sqrt());
    assert!(close(c.lr_at(1), quarter), "{} vs {quarter}", c.lr_at(1));
    // Past the cap (a resumed run) it stays at the end.
    assert!(close(c.lr_at(9), end));
    let rates: Vec<f64> = (0..5).map(|e| c.lr_at(e)).collect();
    assert!(rates.windows(2).all(|w| w[1] < w[0]), "{rates:?}");
    // Without a decay the rate is constant, and a one-epoch decay is just lr.
    assert!((0..7).all(|e| cfg(5, None).lr_at(e) == lr));
    assert_eq!(cfg(1, Some(end)).lr_at(0), lr);
}

#[test]
fn a_bad_lr_final_is_refused_by_name() {
    for bad in [2e-2, 0.0, -1e-4, f64::NAN, f64::INFINITY] {
        match cfg(5, Some(bad)).check() {
            Err(LearnError::Config(w)) => assert!(w.contains("lr_final"), "{bad}: {w}"),
            other => panic!("{bad}: {other:?}"),
        }
    }
    assert!(cfg(5, Some(1e-2)).check().is_ok());
}

#[test]
fn training_applies_the_rate_of_each_epoch_and_stores_the_decay() {
    let ds = common::dataset(6);
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (
        dir.path().join("constant.safetensors"),
        dir.path().join("decayed.safetensors"),
    );
    let constant = train(Arch::Dwh, &ds, &cfg(3, None), None, &a, &QUIET).unwrap();
    let decayed = train(Arch::Dwh, &ds, &cfg(3, Some(1e-5)), None, &b, &QUIET).unwrap();
    let (ca, cb) = (history(&a), history(&b));
    // The first epoch runs at lr in both; the decay changes the steps after it.
    assert_eq!(ca[0].0.to_bits(), cb[0].0.to_bits());
    assert_ne!(ca[2].0.to_bits(), cb[2].0.to_bits());
    assert_ne!(constant.params, decayed.params);
    let stored = |m: &deploy::ModelFile| m.train.as_ref().unwrap().config.clone();
    assert_eq!(stored(&decayed)["lr_final"], 1e-5);
    // A constant rate leaves the stored options as they were before the decay existed.
    assert!(stored(&constant).get("lr_final").is_none());
}
