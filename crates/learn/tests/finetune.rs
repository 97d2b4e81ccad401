//! Fine-tuning a trained model: it starts exactly where the initial model ended, keeps its
//! standardisation and frozen FIN, records the initial file's SHA-256, is deterministic, and
//! refuses an initial model of another architecture, joints or dt.

mod common;

use common::{cfg, QUIET};

use deploy::{Arch, ModelFile};
use learn::{finetune, prepare, prepare_finetune, train, LearnError, RunOptions, TrainConfig};
use sha2::{Digest, Sha256};
use std::path::Path;

/// A FIN and a FIN-DWH over it, trained on `ds` into `dir` (`fd.safetensors`).
fn fin_dwh(ds: &record::Dataset, dir: &Path) -> ModelFile {
    let fin = train(
        Arch::Fin,
        ds,
        &cfg(Arch::Fin, 2),
        None,
        &dir.join("fin.safetensors"),
        &QUIET,
    )
    .unwrap();
    let out = dir.join("fd.safetensors");
    train(
        Arch::FinDwh,
        ds,
        &cfg(Arch::FinDwh, 3),
        Some(&fin),
        &out,
        &QUIET,
    )
    .unwrap()
}

#[test]
fn a_finetune_starts_at_the_initial_models_validation_loss() {
    let ds = common::dataset(12);
    let dir = tempfile::tempdir().unwrap();
    let fd = fin_dwh(&ds, dir.path());
    let dwh = train(
        Arch::Dwh,
        &ds,
        &cfg(Arch::Dwh, 3),
        None,
        &dir.path().join("dwh.safetensors"),
        &QUIET,
    )
    .unwrap();
    for (arch, m) in [(Arch::FinDwh, &fd), (Arch::Dwh, &dwh)] {
        // Same data and seed: same split; the kept standardisation is the one fitted on that
        // split and the weights are the kept ones, so the loss before any step is the loss the
        // initial run recorded for them.
        let prep = prepare_finetune(arch, &ds, &cfg(arch, 3), m).unwrap();
        let start = prep.initial_val_loss().unwrap();
        assert_eq!(start, m.train.as_ref().unwrap().best_val_loss, "{arch}");
        assert_eq!(prep.base().norm, m.norm, "{arch}: standardisation kept");
        // A fresh run of the same options starts elsewhere (random weights).
        let fresh = prepare(arch, &ds, &cfg(arch, 3), m.fin.as_deref()).unwrap();
        assert_ne!(fresh.initial_val_loss().unwrap(), start, "{arch}");
    }
}

#[test]
fn a_finetune_is_deterministic_keeps_the_fin_and_records_its_init() {
    let ds = common::dataset(12);
    let dir = tempfile::tempdir().unwrap();
    let init = fin_dwh(&ds, dir.path());
    let init_bytes = std::fs::read(dir.path().join("fd.safetensors")).unwrap();
    let sha: String = Sha256::digest(&init_bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    let c = cfg(Arch::FinDwh, 3);
    let out = |k: &str| dir.path().join(format!("tuned{k}.safetensors"));
    let a = finetune(Arch::FinDwh, &ds, &c, &init, &out("a"), &QUIET).unwrap();
    finetune(Arch::FinDwh, &ds, &c, &init, &out("b"), &QUIET).unwrap();
    assert_eq!(
        std::fs::read(out("a")).unwrap(),
        std::fs::read(out("b")).unwrap(),
        "same seed, byte-identical files"
    );
    assert_eq!(ModelFile::load(&out("a")).unwrap(), a);
    let info = a.train.as_ref().unwrap();
    assert_eq!(info.config["init_sha256"], serde_json::json!(sha));
    assert_eq!(info.epochs, 3);
    assert_ne!(a.params, init.params, "the DWH part trained");
    assert_eq!(
        a.fin, init.fin,
        "the FIN stays frozen, as in the initial model"
    );
    assert_eq!(a.norm, init.norm, "standardisation kept");
    // A fresh run records no init at all (older files stay as they were).
    assert!(init
        .train
        .as_ref()
        .unwrap()
        .config
        .get("init_sha256")
        .is_none());
}

#[test]
fn an_initial_model_that_does_not_fit_is_refused_naming_what_differs() {
    let ds = common::dataset(6);
    let dir = tempfile::tempdir().unwrap();
    let dwh = train(
        Arch::Dwh,
        &ds,
        &cfg(Arch::Dwh, 1),
        None,
        &dir.path().join("dwh.safetensors"),
        &QUIET,
    )
    .unwrap();
    let refused = |arch: Arch, init: &ModelFile| {
        let out = dir.path().join("tuned.safetensors");
        match finetune(arch, &ds, &cfg(arch, 1), init, &out, &QUIET) {
            Err(LearnError::InitMismatch { field, .. }) => {
                assert!(!out.exists(), "nothing written");
                field
            }
            other => panic!("{arch}: expected InitMismatch, got {other:?}"),
        }
    };
    assert_eq!(refused(Arch::FinDwh, &dwh), "architecture");
    let mut other_joints = dwh.clone();
    other_joints.joints[3] = "elbow".into();
    assert_eq!(refused(Arch::Dwh, &other_joints), "joints");
    let mut other_dt = dwh.clone();
    other_dt.dt *= 2.0;
    assert_eq!(refused(Arch::Dwh, &other_dt), "dt");
    let e = finetune(
        Arch::FinDwh,
        &ds,
        &cfg(Arch::FinDwh, 1),
        &dwh,
        &dir.path().join("t.safetensors"),
        &QUIET,
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "initial model: architecture is dwh, but the requested model is fin_dwh"
    );
}

#[test]
fn a_finetune_does_not_resume_a_fresh_runs_checkpoint_and_a_fresh_run_takes_no_init() {
    let ds = common::dataset(6);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("dwh.safetensors");
    let dwh = train(Arch::Dwh, &ds, &cfg(Arch::Dwh, 1), None, &out, &QUIET).unwrap();
    let resume = RunOptions {
        resume: true,
        ..RunOptions::default()
    };
    let e = finetune(Arch::Dwh, &ds, &cfg(Arch::Dwh, 2), &dwh, &out, &resume).unwrap_err();
    assert!(matches!(e, LearnError::ResumeMismatch { .. }), "{e}");
    assert!(e.to_string().contains("init_sha256: \"none\" → \""), "{e}");
    let by_hand = TrainConfig {
        init_sha256: Some("00".into()),
        ..cfg(Arch::Dwh, 1)
    };
    let e = train(Arch::Dwh, &ds, &by_hand, None, &out, &QUIET).unwrap_err();
    assert!(matches!(e, LearnError::Config(_)), "{e}");
}
