//! Mutation fuzzing of the model file parser (`deploy::ModelFile::from_bytes`) on valid files of
//! every architecture with seeded weights: a mutated file is refused with a typed error, or
//! accepted as a model that passes `ModelFile::check`, builds a `Net`, runs one window to a
//! finite output or a typed error, and writes itself back; never a panic or a hang. The long
//! run's counts are in BENCHMARKS.md ("Fuzzing").

mod common;
#[path = "../../../tests/fuzz/mod.rs"]
mod fuzz;

use deploy::{Arch, DeployError, ModelFile, Net};
use std::path::Path;

/// Keys and values of the metadata that mutations splice in.
const TOKENS: [&str; 17] = [
    "fc",
    "rnn",
    "dwh",
    "fin",
    "fin_dwh",
    "inverse",
    "forward",
    "version",
    "kind",
    "joints",
    "limits",
    "null",
    "foresight-model",
    "foresight-dataset",
    "__metadata__",
    "dtype",
    "lead_s",
];

/// Valid files of each architecture over 2 joints, the inverse ones also with a correction
/// lead (so its key is in the metadata to be mutated).
fn seeds() -> Vec<Vec<u8>> {
    let limits = vec![common::limit(-1.5, 1.5, 2.0, Some(10.0)); 2];
    let mut rng = fuzz::Rng::new(12);
    let mut out = Vec::new();
    for arch in Arch::ALL {
        let m = common::model(arch, &limits, 0.3, &mut rng);
        if arch.is_inverse() {
            let led = ModelFile {
                lead_s: 0.0625,
                ..m.clone()
            };
            out.push(led.to_bytes().unwrap());
        }
        out.push(m.to_bytes().unwrap());
    }
    out
}

fn accepted_model_is_usable(m: &ModelFile) {
    m.check().expect("an accepted model passes its check");
    let n = m.joints.len();
    match Net::new(m) {
        Ok(net) => {
            let mut ws = net.workspace();
            net.reset(&mut ws);
            let win = vec![0.1; 6 * n];
            let mut y = vec![0.0; 2 * n];
            match net.step(&mut ws, &win, &mut y) {
                Ok(()) => assert!(y.iter().all(|v| v.is_finite()), "{y:?}"),
                Err(DeployError::NonFinite { .. }) => {}
                Err(e) => panic!("a step on a valid window failed: {e}"),
            }
            // Whole-trajectory feed-forward (lead, filter, blend, clamp): commands within the
            // limits with finite values, or a typed error.
            if m.arch.is_inverse() {
                let d = traj::Trajectory::zeros(m.dt, m.joints.clone(), 12);
                if let Ok((c, _)) = deploy::feedforward(&net, &d, &m.robot.limits) {
                    assert!(c.pos.iter().chain(c.vel.iter()).all(|v| v.is_finite()));
                    deploy::check_limits(&c, &m.robot.limits).expect("clamped commands");
                }
            }
        }
        Err(DeployError::Param { .. } | DeployError::Data(_)) => {}
        Err(e) => panic!("Net::new gave an unexpected error: {e}"),
    }
    let bytes = m.to_bytes().expect("an accepted model writes");
    ModelFile::from_bytes(&bytes, Path::new("again.safetensors")).expect("and reads back");
}

#[test]
fn mutated_model_files_never_panic_and_accepted_models_run() {
    let seeds = seeds();
    let path = Path::new("fuzz.safetensors");
    for s in &seeds {
        accepted_model_is_usable(&ModelFile::from_bytes(s, path).expect("a seed file loads"));
    }
    let s = fuzz::run(
        "model file",
        4000,
        seeds.as_slice(),
        |rng, seeds| {
            let seed = &seeds[rng.below(seeds.len())];
            fuzz::mutate_safetensors(rng, seed, &TOKENS)
        },
        |bytes: &Vec<u8>| match ModelFile::from_bytes(bytes, path) {
            Ok(m) => {
                accepted_model_is_usable(&m);
                true
            }
            Err(e) => {
                assert!(!e.to_string().is_empty());
                false
            }
        },
    );
    fuzz::assert_clean(&s);
}
