//! Mutation fuzzing of the training checkpoint parser (`learn::checkpoint::Checkpoint::load`):
//! a mutated checkpoint file is refused with a typed error, or accepted with one current and one
//! best tensor and two Adam moment vectors per variable, each moment as long as its variable;
//! never a panic or a hang. The long run's counts are in BENCHMARKS.md ("Fuzzing").

#[path = "../../../tests/fuzz/mod.rs"]
mod fuzz;

use deploy::{Arch, Param};
use learn::checkpoint::{Checkpoint, State};
use learn::optim::Adam;
use learn::TrainConfig;

/// Keys and values of the checkpoint metadata that mutations splice in.
const TOKENS: [&str; 12] = [
    "foresight-checkpoint",
    "state",
    "adam_t",
    "adam_lr",
    "epochs_done",
    "history",
    "best_val",
    "config",
    "F64",
    "F32",
    "cur.net.0.weight",
    "adam_v.net.0.bias",
];

fn names() -> Vec<String> {
    vec!["net.0.weight".into(), "net.0.bias".into()]
}

/// A valid checkpoint of two small variables after three epochs.
fn checkpoint() -> Checkpoint {
    let mut rng = fuzz::Rng::new(3);
    let shapes = [vec![3, 4], vec![3]];
    let params = |rng: &mut fuzz::Rng| -> Vec<Param> {
        names()
            .into_iter()
            .zip(&shapes)
            .map(|(name, shape)| Param {
                name,
                shape: shape.clone(),
                data: (0..shape.iter().product())
                    .map(|_| rng.range(-1.0, 1.0) as f32)
                    .collect(),
            })
            .collect()
    };
    let (current, best) = (params(&mut rng), params(&mut rng));
    let moments = |rng: &mut fuzz::Rng| -> Vec<Vec<f64>> {
        current
            .iter()
            .map(|p| p.data.iter().map(|_| rng.range(0.0, 1e-3)).collect())
            .collect()
    };
    let (m, v) = (moments(&mut rng), moments(&mut rng));
    Checkpoint {
        state: State {
            arch: "fc".into(),
            dataset_sha256: "ab".repeat(32),
            config: TrainConfig::quick(Arch::Fc),
            epochs_done: 3,
            best_epoch: 1,
            best_val: 0.25,
            bad_epochs: 1,
            history: vec![[0.5, 0.4, 1.0], [0.3, 0.25, 1.1], [0.2, 0.3, 1.0]],
            stopped: false,
        },
        current,
        best,
        adam: Adam {
            lr: 1e-3,
            t: 30,
            m,
            v,
        },
    }
}

#[test]
fn mutated_checkpoints_never_panic_and_accepted_ones_are_consistent() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fuzz.ckpt");
    let original = checkpoint();
    original.save(&path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(Checkpoint::load(&path, &names()).unwrap(), original);
    let names = names();
    let s = fuzz::run(
        "checkpoint",
        3000,
        bytes.as_slice(),
        |rng, b| fuzz::mutate_safetensors(rng, b, &TOKENS),
        |b: &Vec<u8>| {
            std::fs::write(&path, b).unwrap();
            match Checkpoint::load(&path, &names) {
                Ok(c) => {
                    assert_eq!(c.current.len(), names.len());
                    assert_eq!(c.best.len(), names.len());
                    assert_eq!((c.adam.m.len(), c.adam.v.len()), (names.len(), names.len()));
                    for (k, p) in c.current.iter().enumerate() {
                        let len: usize = p.shape.iter().product();
                        assert_eq!(p.data.len(), len, "{}", p.name);
                        assert_eq!(
                            c.best[k].data.len(),
                            c.best[k].shape.iter().product::<usize>()
                        );
                        assert_eq!(c.adam.m[k].len(), len, "adam_m.{}", p.name);
                        assert_eq!(c.adam.v[k].len(), len, "adam_v.{}", p.name);
                    }
                    true
                }
                Err(e) => {
                    assert!(!e.to_string().is_empty());
                    false
                }
            }
        },
    );
    fuzz::assert_clean(&s);
}
