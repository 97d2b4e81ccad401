//! The options of one training run, stored in every model file it produces.

use crate::error::LearnError;
use deploy::Arch;
use serde::{Deserialize, Serialize};

/// Options of one training run (stored in the model file).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainConfig {
    /// Maximum number of epochs.
    pub epochs: usize,
    /// Adam step size (the first epoch's, when `lr_final` is set).
    pub lr: f64,
    /// Cosine learning-rate decay: the step size falls from `lr` at the first epoch to
    /// `lr_final` at the `epochs`-th ([`TrainConfig::lr_at`]); `None` keeps `lr` throughout
    /// (the paper's constant rate), and the key is then absent from the stored options.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lr_final: Option<f64>,
    /// Minibatch size: points (FC, FIN) or trajectories (RNN, DWH, FIN-DWH).
    pub batch: usize,
    /// L2 weight: the loss is MSE + l2·Σ w².
    pub l2: f64,
    /// Fraction of trajectories held out for validation.
    pub val_frac: f64,
    /// Epochs without a better validation loss before stopping.
    pub patience: usize,
    /// Seed of initialisation, split and shuffling.
    pub seed: u64,
    /// FIN-DWH ablation: train the FIN jointly instead of keeping it frozen.
    pub train_fin: bool,
    /// Seconds of each recording's settle tail trained on, the command held at its end
    /// (`learn::data`); 0 = the paper's windows, which end with the desired trajectory.
    #[serde(default)]
    pub tail_s: f64,
    /// Future desired points k in the input window (`deploy::window`); the paper's 1, which
    /// is left out of the stored options so they read as before.
    #[serde(
        default = "deploy::model_file::paper_one",
        skip_serializing_if = "deploy::model_file::is_paper_one"
    )]
    pub lookahead: usize,
    /// FIN-DWH only: FIN predictions its DWH reads (`deploy::ModelFile::fin_steps`; the FIN on
    /// the windows from t to t + s − 1); the paper's 1, left out of the stored options then.
    #[serde(
        default = "deploy::model_file::paper_one",
        skip_serializing_if = "deploy::model_file::is_paper_one"
    )]
    pub fin_steps: usize,
    /// Fine-tunes only: SHA-256 (hex) of the model file's bytes the run started from, so a
    /// fine-tuned file says it is one and which file it came from (`sha256sum` of that file).
    /// Set by [`crate::finetune`] from its initial model; a fresh run has none, and then the
    /// key is absent from the JSON, so older files and checkpoints read and write unchanged.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub init_sha256: Option<String>,
}

impl TrainConfig {
    /// The paper's learning rate and minibatch for `arch`, with this crate's stopping rule.
    pub fn paper(arch: Arch) -> TrainConfig {
        TrainConfig {
            epochs: if arch.is_sequence() { 400 } else { 60 },
            lr: arch.paper_lr(),
            lr_final: None,
            batch: arch.paper_batch(),
            l2: 1e-5,
            val_frac: 0.1,
            patience: if arch.is_sequence() { 30 } else { 8 },
            seed: 0,
            train_fin: false,
            tail_s: 0.0,
            lookahead: deploy::model_file::paper_one(),
            fin_steps: deploy::model_file::paper_one(),
            init_sha256: None,
        }
    }

    /// A budgeted run that converges on a 45-minute dataset in about a minute per model. FC
    /// and FIN are the paper's. The sequence models run at lr 3e-3 decayed by a cosine to 3e-5
    /// (instead of the paper's constant 1e-4/1.5e-4), with patience 15:
    /// - DWH and FIN-DWH take minibatches of 8 trajectories instead of the paper's 32, over 80
    ///   epochs: an epoch's cost is its points, so four times the Adam steps cost about the same;
    /// - the RNN keeps the paper's 48 over 100 epochs: its back-propagation through time is
    ///   sequential per minibatch, so a small batch makes its epochs four times as long.
    ///
    /// A deviation from the paper, for compute budgets; measured in BENCHMARKS.md (on the
    /// 45-minute Baxter set it tracks as well as the earlier constant-rate preset, batch 32/48
    /// and up to 400 epochs, in a third of the time).
    pub fn fast(arch: Arch) -> TrainConfig {
        let paper = TrainConfig::paper(arch);
        if !arch.is_sequence() {
            return paper;
        }
        let (epochs, batch) = match arch {
            Arch::Rnn => (100, paper.batch),
            _ => (80, 8),
        };
        TrainConfig {
            epochs,
            lr: 3e-3,
            lr_final: Some(3e-5),
            batch,
            patience: 15,
            ..paper
        }
    }

    /// A short run for smoke tests and `--quick`: few epochs at a 10× learning rate.
    pub fn quick(arch: Arch) -> TrainConfig {
        TrainConfig {
            epochs: if arch.is_sequence() { 40 } else { 4 },
            lr: 10.0 * arch.paper_lr(),
            patience: 5,
            ..TrainConfig::paper(arch)
        }
    }

    /// Fine-tuning an already trained `arch` on a little new data (e.g. minutes recorded with
    /// a payload): the paper's batch and [`TrainConfig::fast`]'s L2 at a constant 3e-4 (a tenth
    /// of fast's first rate, so the first steps refine the initial weights instead of undoing
    /// them), with at most 100 epochs (sequence models; FC and FIN 20) and patience 10 (4): a
    /// few minutes of data make short epochs whose validation loss flattens early. FIN-DWH keeps
    /// its FIN frozen. Measured on the payload study (a 45-minute FIN-DWH of seed 1, 1–10
    /// minutes at 1.1 kg, 20 motions): lr 1e-3 (200 epochs) and 3e-3 (300 epochs) gave payload
    /// errors within 6 % of these (3e-3: 6 % lower after 10 minutes, 5 % higher after 1) and
    /// raised the no-payload error more.
    pub fn finetune(arch: Arch) -> TrainConfig {
        let fast = TrainConfig::fast(arch);
        TrainConfig {
            lr: fast.lr / 10.0,
            lr_final: None,
            batch: arch.paper_batch(),
            epochs: if arch.is_sequence() { 100 } else { 20 },
            patience: if arch.is_sequence() { 10 } else { 4 },
            ..fast
        }
    }

    /// The step size of epoch `e` (0-based): `lr` without decay, else
    /// `lr_final + (lr − lr_final)·(1 + cos(π·e/(epochs − 1)))/2`, which is `lr` at the first
    /// epoch and `lr_final` at the last. A resumed run with a larger `epochs` stretches the
    /// rest of the curve.
    pub fn lr_at(&self, e: usize) -> f64 {
        match self.lr_final {
            None => self.lr,
            Some(end) => {
                let x = e.min(self.epochs.saturating_sub(1)) as f64
                    / self.epochs.saturating_sub(1).max(1) as f64;
                end + (self.lr - end) * 0.5 * (1.0 + (std::f64::consts::PI * x).cos())
            }
        }
    }

    /// Checks every option's range.
    pub fn check(&self) -> Result<(), LearnError> {
        let bad = |w: String| Err(LearnError::Config(w));
        if self.epochs == 0 || self.batch == 0 {
            return bad(format!(
                "epochs {} and batch {} must be positive",
                self.epochs, self.batch
            ));
        }
        if !(self.lr.is_finite() && self.lr > 0.0) {
            return bad(format!("lr {} must be positive", self.lr));
        }
        if let Some(end) = self.lr_final {
            if !(end.is_finite() && end > 0.0 && end <= self.lr) {
                return bad(format!(
                    "lr_final {end} must be positive and at most lr {}",
                    self.lr
                ));
            }
        }
        if !(self.l2.is_finite() && self.l2 >= 0.0) {
            return bad(format!("l2 {} must be non-negative", self.l2));
        }
        if !(self.tail_s.is_finite() && (0.0..=60.0).contains(&self.tail_s)) {
            return bad(format!("tail_s {} s must be in [0, 60]", self.tail_s));
        }
        deploy::window::check_lookahead(self.lookahead).map_err(LearnError::Config)?;
        if !(1..=self.lookahead).contains(&self.fin_steps) {
            return bad(format!(
                "fin_steps {} must be 1 to the lookahead {}: the FIN's windows lie inside the \
                 model's",
                self.fin_steps, self.lookahead
            ));
        }
        if !(self.val_frac > 0.0 && self.val_frac < 1.0) {
            return bad(format!(
                "val_frac {} must be in (0, 1): early stopping needs held-out trajectories",
                self.val_frac
            ));
        }
        Ok(())
    }

    /// The options as JSON, for the model file's provenance.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("plain data serialises")
    }

    /// The options that differ between `self` and `other`, as `name: old → new` (`none` for
    /// an option one side leaves out, such as a fresh run's `init_sha256`), ignoring `epochs`
    /// (a resumed run may extend it).
    pub fn differences(&self, other: &TrainConfig) -> Vec<String> {
        let (a, b) = (self.to_json(), other.to_json());
        let (Some(a), Some(b)) = (a.as_object(), b.as_object()) else {
            return Vec::new();
        };
        let none = serde_json::Value::String("none".into());
        let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
        keys.into_iter()
            .filter(|k| k.as_str() != "epochs" && a.get(*k) != b.get(*k))
            .map(|k| {
                let (x, y) = (a.get(k).unwrap_or(&none), b.get(k).unwrap_or(&none));
                format!("{k}: {x} → {y}")
            })
            .collect()
    }
}
