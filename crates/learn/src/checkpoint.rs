//! Per-epoch training checkpoints, so an interrupted run resumes losing at most one epoch.
//!
//! A checkpoint is a safetensors file holding the current weights (`cur.<name>`), the best
//! weights so far (`best.<name>`), Adam's moments (`adam_m.<name>`, `adam_v.<name>`, f64) and,
//! in the one `foresight` metadata entry (`record::tensors`), `{"format":
//! "foresight-checkpoint", "version": 2, "state": State, "adam_t", "adam_lr"}`, so the same
//! run gives the same bytes. Shuffling draws from a stream seeded
//! by (seed, epoch), so a resumed run repeats the uninterrupted one exactly.

use crate::config::TrainConfig;
use crate::error::LearnError;
use crate::optim::Adam;
use deploy::Param;
use record::tensors::{self, Owned};
use safetensors::tensor::Dtype;
use serde::{Deserialize, Serialize};
use std::path::Path;

const FORMAT: &str = "foresight-checkpoint";
const VERSION: u64 = 2;

/// Progress of a run after some epochs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// Architecture name.
    pub arch: String,
    /// SHA-256 of the dataset.
    pub dataset_sha256: String,
    /// The run's options.
    pub config: TrainConfig,
    /// Epochs completed.
    pub epochs_done: usize,
    /// Epoch (0-based) with the lowest validation loss.
    pub best_epoch: usize,
    /// That loss.
    pub best_val: f64,
    /// Epochs since the validation loss last improved.
    pub bad_epochs: usize,
    /// [train MSE, validation MSE, seconds] of every completed epoch.
    pub history: Vec<[f64; 3]>,
    /// Whether early stopping has ended the run.
    pub stopped: bool,
}

/// Everything needed to continue a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint {
    /// Progress.
    pub state: State,
    /// Current weights.
    pub current: Vec<Param>,
    /// Best weights so far.
    pub best: Vec<Param>,
    /// Optimiser state, in the order of `current`.
    pub adam: Adam,
}

fn bad(path: &Path, what: impl Into<String>) -> LearnError {
    LearnError::BadFile {
        path: path.to_path_buf(),
        what: what.into(),
    }
}

impl Checkpoint {
    /// Writes the checkpoint atomically.
    pub fn save(&self, path: &Path) -> Result<(), LearnError> {
        let mut bufs: Vec<Owned> = Vec::new();
        for (tag, list) in [("cur", &self.current), ("best", &self.best)] {
            for p in list {
                let b = tensors::f32_bytes(&p.data);
                bufs.push((format!("{tag}.{}", p.name), Dtype::F32, p.shape.clone(), b));
            }
        }
        for (tag, moments) in [("adam_m", &self.adam.m), ("adam_v", &self.adam.v)] {
            for (p, m) in self.current.iter().zip(moments) {
                let b = tensors::f64_bytes(m);
                bufs.push((format!("{tag}.{}", p.name), Dtype::F64, p.shape.clone(), b));
            }
        }
        let header = serde_json::json!({
            "format": FORMAT,
            "version": VERSION,
            "state": &self.state,
            "adam_t": self.adam.t,
            "adam_lr": self.adam.lr,
        });
        let bytes = tensors::serialize(&bufs, &header).map_err(|e| bad(path, e))?;
        Ok(record::write_atomic(path, &bytes)?)
    }

    /// Reads a checkpoint; `names` gives the variable order of the run it belongs to.
    pub fn load(path: &Path, names: &[String]) -> Result<Checkpoint, LearnError> {
        let bytes = tensors::read(path, "a Foresight training checkpoint")?;
        let (st, header) = tensors::open(&bytes, path, FORMAT, "a Foresight training checkpoint")?;
        if header["version"].as_u64() != Some(VERSION) {
            return Err(bad(
                path,
                format!(
                    "checkpoint version {}, expected {VERSION}",
                    header["version"]
                ),
            ));
        }
        let state: State = serde_json::from_value(header["state"].clone())
            .map_err(|e| bad(path, format!("state: {e}")))?;
        let t = header["adam_t"]
            .as_u64()
            .ok_or_else(|| bad(path, "adam_t missing"))?;
        let lr = header["adam_lr"]
            .as_f64()
            .ok_or_else(|| bad(path, "adam_lr missing"))?;
        let tensor = |name: &str, dtype: Dtype| -> Result<(Vec<usize>, &[u8]), LearnError> {
            let v = st
                .tensor(name)
                .map_err(|_| bad(path, format!("tensor `{name}` missing")))?;
            if v.dtype() != dtype {
                return Err(bad(path, format!("tensor `{name}` is {:?}", v.dtype())));
            }
            Ok((v.shape().to_vec(), v.data()))
        };
        let f32s = |tag: &str| -> Result<Vec<Param>, LearnError> {
            names
                .iter()
                .map(|n| {
                    let (shape, b) = tensor(&format!("{tag}.{n}"), Dtype::F32)?;
                    Ok(Param {
                        name: n.clone(),
                        shape,
                        data: tensors::f32s(b),
                    })
                })
                .collect()
        };
        let f64s = |tag: &str| -> Result<Vec<Vec<f64>>, LearnError> {
            names
                .iter()
                .map(|n| {
                    let (_, b) = tensor(&format!("{tag}.{n}"), Dtype::F64)?;
                    Ok(tensors::f64s(b))
                })
                .collect()
        };
        Ok(Checkpoint {
            state,
            current: f32s("cur")?,
            best: f32s("best")?,
            adam: Adam {
                lr,
                t,
                m: f64s("adam_m")?,
                v: f64s("adam_v")?,
            },
        })
    }
}
