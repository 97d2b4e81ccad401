//! Training: data preparation, the epoch loop with Adam, early stopping on a held-out set of
//! trajectories, per-epoch checkpoints, the loss-curve CSV and progress reports.
//!
//! In three steps: [`prepare`] (pairs, split, standardisation, initial weights, FIN features),
//! [`resume`] (the checkpoint of an interrupted run, when asked for and it matches) and [`fit`]
//! (the epoch loop); [`train`] runs them in order, training FIN-DWH's FIN first when needed.
//!
//! - Loss: MSE in standardised units, plus `l2·Σ w²` over all trainable tensors (see
//!   [`crate::optim`]). The logged losses are the MSE alone.
//! - `batch` counts points for FC and FIN and whole trajectories for RNN, DWH and FIN-DWH (each
//!   sequence starts from rest; see [`crate::batch`]). RNN training back-propagates through
//!   whole trajectories.
//! - The validation split is by trajectory ([`crate::data::split`]); the weights of the epoch
//!   with the lowest validation MSE are kept, and training stops after `patience` epochs
//!   without improvement or after `epochs`.
//! - FIN-DWH: the FIN is trained first (or given) and frozen; its features are computed once
//!   per trajectory. `train_fin` (an ablation only) trains it jointly instead.
//! - Fine-tuning ([`finetune`], [`prepare_finetune`]): the run starts from a trained model of
//!   the same architecture, robot, joints and dt instead of the seeded random weights. Its
//!   standardisation is kept, not refitted on the new data: the weights were learned for that
//!   input and output scaling, so refitting would move every input the network sees before
//!   the first step (and the init would no longer predict what it predicted). A FIN-DWH's FIN
//!   stays as it is in the initial model, frozen (unless `train_fin`). The split, shuffles
//!   and so the result still follow `seed`; the model file records the initial file's
//!   SHA-256 in its options ([`TrainConfig::init_sha256`]).
//! - Determinism: weights come from a ChaCha8 stream seeded by `seed`, and each epoch's shuffle
//!   from a stream seeded by (`seed`, epoch). Every kernel runs on the calling thread except
//!   candle's matmul, whose thread count follows `RAYON_NUM_THREADS` (candle has no other
//!   knob; see [`crate::threads`]); the gemm it calls splits work over output blocks only, so
//!   results do not depend on that count (tested). [`train`] shares no state between calls,
//!   so several models train side by side on separate threads.
//! - The LTI coefficients are unconstrained (as in dynoNet). A non-finite loss stops training
//!   with [`LearnError::Diverged`]; the kept weights' count of unstable filter pairs is recorded
//!   in [`TrainInfo::unstable_lti_pairs`].
//! - Files next to `out`: `<out>.ckpt` (checkpoint after every epoch; resuming a finished run
//!   with a larger `epochs` continues it, unless early stopping had ended it) and
//!   `<out stem>.loss.csv` (`epoch,train_mse,val_mse,seconds`, rewritten atomically each epoch).
//!   All three paths are checked before the first epoch. The library prints nothing: progress
//!   goes to [`RunOptions::progress`].

use crate::batch::{Batch, Seq, Set};
use crate::checkpoint::{Checkpoint, State};
use crate::config::TrainConfig;
use crate::data::{self, Direction, Pairs};
use crate::error::LearnError;
use crate::init::init;
use crate::nets::Graph;
use crate::optim::Adam;
use candle_core::{DType, Tensor};
use deploy::arch::FIN_PREFIX;
use deploy::{Arch, ModelFile, Norm, Param, Params, RobotInfo, TrainInfo};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use record::Dataset;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// One epoch's report to a progress callback.
#[derive(Clone, Debug, PartialEq)]
pub struct Epoch {
    /// The model being trained.
    pub arch: Arch,
    /// Epochs completed so far (this one included).
    pub done: usize,
    /// The epoch cap.
    pub epochs: usize,
    /// Mean training MSE of this epoch (standardised units).
    pub train_mse: f64,
    /// Validation MSE of this epoch.
    pub val_mse: f64,
    /// Lowest validation MSE so far.
    pub best_val: f64,
    /// Whether early stopping ends the run after this epoch.
    pub stopped: bool,
}

/// A progress callback, called after every epoch from the training thread.
pub type ProgressFn = Arc<dyn Fn(&Epoch) + Send + Sync>;

/// How a run reports and restarts.
#[derive(Clone, Default)]
pub struct RunOptions {
    /// Called after every epoch (the CLI draws its bar from it).
    pub progress: Option<ProgressFn>,
    /// Continue from `<out>.ckpt` when it exists (its options must match, except `epochs`).
    pub resume: bool,
}

impl std::fmt::Debug for RunOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunOptions")
            .field("progress", &self.progress.is_some())
            .field("resume", &self.resume)
            .finish()
    }
}

/// `out` with its extension replaced by `ext` (e.g. `m.safetensors` → `m.loss.csv`).
pub fn sibling(out: &Path, ext: &str) -> PathBuf {
    out.with_extension(ext)
}

fn checkpoint_path(out: &Path) -> PathBuf {
    let mut s = out.as_os_str().to_os_string();
    s.push(".ckpt");
    PathBuf::from(s)
}

/// Standardised f32 sequences, consuming the physical pairs (standardised in place).
fn standardise(pairs: Vec<Pairs>, norm: &Norm) -> Vec<Seq> {
    let (ni, no) = (norm.in_mean.len(), norm.out_mean.len());
    pairs
        .into_iter()
        .map(|mut p| {
            p.x.chunks_exact_mut(ni).for_each(|r| norm.input(r));
            p.y.chunks_exact_mut(no).for_each(|r| norm.output(r));
            Seq {
                x: p.x.iter().map(|&v| v as f32).collect(),
                y: p.y.iter().map(|&v| v as f32).collect(),
                len: p.len,
            }
        })
        .collect()
}

/// FIN-DWH with a frozen FIN: replaces each input by concat(input, FIN(input)).
fn augment(net: &Graph, seqs: &mut [Seq], ni: usize) -> Result<usize, LearnError> {
    let mut width = ni;
    for q in seqs.iter_mut() {
        let x = Tensor::from_slice(&q.x, (1, q.len, ni), &candle_core::Device::Cpu)?;
        let xa = net.augment(&x)?;
        width = xa.dim(2)?;
        q.x = xa.flatten_all()?.to_vec1::<f32>()?;
    }
    Ok(width)
}

/// Mean squared error over the real rows of a batch (a scalar tensor).
fn mse(pred: &Tensor, b: &Batch, no: usize) -> candle_core::Result<Tensor> {
    let d = (pred - &b.y)?.sqr()?;
    let d = match &b.mask {
        Some(m) => d.broadcast_mul(m)?,
        None => d,
    };
    d.sum_all()? / (b.rows * no) as f64
}

/// Everything a run needs, prepared once by [`prepare`].
pub struct Prepared {
    arch: Arch,
    cfg: TrainConfig,
    /// Initial weights, standardisation, robot and (FIN-DWH) the FIN.
    base: ModelFile,
    train: Set,
    val: Set,
    /// Inputs are already augmented by the frozen FIN.
    augmented: bool,
    train_fin: bool,
    sha: String,
}

impl Prepared {
    /// The model as it starts (initial weights), with its standardisation.
    pub fn base(&self) -> &ModelFile {
        &self.base
    }

    /// Validation MSE (standardised units) of the starting weights, before any step. For a
    /// fine-tune of a model on the data and seed it was trained with, this is that model's
    /// `best_val_loss` (same split, same standardisation, same weights).
    pub fn initial_val_loss(&self) -> Result<f64, LearnError> {
        self.evaluate(&Graph::new(&self.base, DType::F32, self.train_fin)?)
    }

    fn predict(&self, net: &Graph, x: &Tensor) -> candle_core::Result<Tensor> {
        if self.augmented {
            net.forward_augmented(x)
        } else {
            net.forward(x)
        }
    }

    /// One pass over the training set; the mean training MSE.
    fn epoch(
        &self,
        net: &Graph,
        adam: &mut Adam,
        vars: &[candle_core::Var],
        epoch: usize,
    ) -> Result<f64, LearnError> {
        let mut order: Vec<usize> = (0..self.train.units()).collect();
        let mut rng = ChaCha8Rng::seed_from_u64(
            self.cfg.seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ epoch as u64,
        );
        order.shuffle(&mut rng);
        let (mut sum, mut rows) = (0.0, 0usize);
        for idx in order.chunks(self.cfg.batch) {
            let b = self.train.batch(idx)?;
            let loss = mse(&self.predict(net, &b.x)?, &b, self.train.no)?;
            let grads = loss.backward()?;
            adam.step(vars, &grads, self.cfg.l2)?;
            sum += loss.to_dtype(DType::F64)?.to_scalar::<f64>()? * b.rows as f64;
            rows += b.rows;
        }
        Ok(sum / rows.max(1) as f64)
    }

    /// Mean MSE over the validation set, without training.
    fn evaluate(&self, net: &Graph) -> Result<f64, LearnError> {
        let set = &self.val;
        let chunk = if set.points { 4096 } else { 64 };
        let order: Vec<usize> = (0..set.units()).collect();
        let (mut sum, mut rows) = (0.0, 0usize);
        for idx in order.chunks(chunk) {
            let b = set.batch(idx)?;
            let loss = mse(&self.predict(net, &b.x)?.detach(), &b, set.no)?;
            sum += loss.to_dtype(DType::F64)?.to_scalar::<f64>()? * b.rows as f64;
            rows += b.rows;
        }
        Ok(sum / rows.max(1) as f64)
    }

    /// `base` with its trainable tensors replaced by `params` (`fin.`-prefixed ones go to its
    /// FIN).
    fn with_params(&self, params: &[Param]) -> Result<ModelFile, LearnError> {
        let mut all = Params {
            list: params.to_vec(),
        };
        let mut m = self.base.clone();
        let fp = all.take_prefixed(FIN_PREFIX);
        m.params = all.take(&m.specs())?;
        if let (Some(fin), false) = (m.fin.as_mut(), fp.list.is_empty()) {
            let mut fp = fp;
            fin.params = fp.take(&fin.specs())?;
        }
        Ok(m)
    }
}

fn write_csv(path: &Path, history: &[[f64; 3]]) -> Result<(), LearnError> {
    let mut s = String::from("epoch,train_mse,val_mse,seconds\n");
    for (e, [tr, va, dt]) in history.iter().enumerate() {
        s.push_str(&format!("{e},{tr:e},{va:e},{dt:.4}\n"));
    }
    Ok(record::write_atomic(path, s.as_bytes())?)
}

fn check_fin(fin: &ModelFile, data: &Dataset) -> Result<(), LearnError> {
    if fin.arch != Arch::Fin || fin.joints != data.meta.joints {
        return Err(LearnError::Config(format!(
            "the given FIN is a `{}` over {:?}; need a `fin` over {:?}",
            fin.arch, fin.joints, data.meta.joints
        )));
    }
    if (fin.dt - data.meta.dt).abs() > 1e-9 {
        return Err(LearnError::Config(format!(
            "the given FIN was trained at dt {} s, the data has {} s",
            fin.dt, data.meta.dt
        )));
    }
    Ok(())
}

/// Refuses an initial model for `arch` on `data` whose architecture, robot, joints or dt
/// differ, naming the first that does.
pub(crate) fn check_init(arch: Arch, init: &ModelFile, data: &Dataset) -> Result<(), LearnError> {
    let differs = |field, init: String, what, want: String| {
        Err(LearnError::InitMismatch {
            field,
            init,
            what,
            want,
        })
    };
    if init.arch != arch {
        return differs(
            "architecture",
            init.arch.to_string(),
            "the requested model",
            arch.to_string(),
        );
    }
    if init.robot.name != data.meta.robot {
        return differs(
            "robot",
            init.robot.name.clone(),
            "the data's",
            data.meta.robot.clone(),
        );
    }
    if init.joints != data.meta.joints {
        return differs(
            "joints",
            format!("{:?}", init.joints),
            "the data's",
            format!("{:?}", data.meta.joints),
        );
    }
    if (init.dt - data.meta.dt).abs() > 1e-9 {
        return differs(
            "dt",
            format!("{} s", init.dt),
            "the data's",
            format!("{} s", data.meta.dt),
        );
    }
    Ok(())
}

/// Where a run's weights start.
#[derive(Clone, Copy)]
enum Start<'a> {
    /// Seeded random weights, standardisation fitted on the training split; FIN-DWH freezes
    /// the given FIN.
    Fresh { fin: Option<&'a ModelFile> },
    /// A trained model's weights, standardisation and (FIN-DWH) FIN.
    From(&'a ModelFile),
}

/// Checks that `out`, its checkpoint and its loss curve can be written, before any epoch.
pub fn check_outputs(out: &Path) -> Result<(), LearnError> {
    for p in [
        out.to_path_buf(),
        checkpoint_path(out),
        sibling(out, "loss.csv"),
    ] {
        record::check_target(&p)?;
    }
    Ok(())
}

/// Prepares a run of `arch` on `data`: training pairs (hindsight relabelled for inverse
/// models), the split by trajectory, standardisation fitted on the training split, initial
/// weights and, for FIN-DWH, the frozen `fin`'s features (`fin` is required for FIN-DWH and
/// ignored otherwise).
pub fn prepare(
    arch: Arch,
    data: &Dataset,
    cfg: &TrainConfig,
    fin: Option<&ModelFile>,
) -> Result<Prepared, LearnError> {
    if let Some(sha) = &cfg.init_sha256 {
        return Err(LearnError::Config(format!(
            "init_sha256 {sha} is set by fine-tuning (learn::finetune) only"
        )));
    }
    prepare_from(arch, data, cfg, Start::Fresh { fin })
}

/// Prepares a fine-tune of `init` (see the module docs) on `data`: as [`prepare`], but with
/// `init`'s weights, standardisation and FIN, and `cfg.init_sha256` set to the SHA-256 of
/// `init`'s file bytes. `init` must be an `arch` of the data's robot, joints and dt
/// ([`LearnError::InitMismatch`] names what differs).
pub fn prepare_finetune(
    arch: Arch,
    data: &Dataset,
    cfg: &TrainConfig,
    init: &ModelFile,
) -> Result<Prepared, LearnError> {
    check_init(arch, init, data)?;
    for (field, have, want) in [
        ("lookahead", init.lookahead, cfg.lookahead),
        ("fin_steps", init.fin_steps, cfg.fin_steps),
    ] {
        if have != want {
            return Err(LearnError::InitMismatch {
                field,
                init: have.to_string(),
                what: "the training options",
                want: want.to_string(),
            });
        }
    }
    let sha: String = Sha256::digest(init.to_bytes()?)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    let cfg = TrainConfig {
        init_sha256: Some(sha),
        ..cfg.clone()
    };
    prepare_from(arch, data, &cfg, Start::From(init))
}

fn prepare_from(
    arch: Arch,
    data: &Dataset,
    cfg: &TrainConfig,
    start: Start,
) -> Result<Prepared, LearnError> {
    cfg.check()?;
    if arch != Arch::FinDwh && cfg.fin_steps != 1 {
        return Err(LearnError::Config(format!(
            "fin_steps {} applies to fin_dwh only; the model is {arch}",
            cfg.fin_steps
        )));
    }
    data.validate()?;
    let n = data.meta.joints.len();
    if data.records.len() < 2 {
        return Err(LearnError::Data(format!(
            "{} recordings; need at least 2 (one for validation)",
            data.records.len()
        )));
    }
    let fin = match (arch, start) {
        (_, Start::From(init)) => init.fin.clone(),
        (Arch::FinDwh, Start::Fresh { fin: Some(f) }) => {
            check_fin(f, data)?;
            Some(Box::new(f.clone()))
        }
        (Arch::FinDwh, Start::Fresh { fin: None }) => {
            return Err(LearnError::Config(
                "FIN-DWH needs a trained FIN to freeze inside it".into(),
            ))
        }
        _ => None,
    };
    let dir = if arch.is_inverse() {
        Direction::Inverse
    } else {
        Direction::Forward
    };
    let tail = (cfg.tail_s / data.meta.dt).round() as usize;
    let mut pairs: Vec<Option<Pairs>> = data
        .records
        .iter()
        .enumerate()
        .map(|(i, r)| data::pairs(r, dir, cfg.lookahead, i, tail).map(Some))
        .collect::<Result<_, _>>()?;
    let (tr_idx, va_idx) = data::split(pairs.len(), cfg.val_frac, cfg.seed);
    let mut take =
        |idx: &[usize]| -> Vec<Pairs> { idx.iter().filter_map(|&i| pairs[i].take()).collect() };
    let (tr_pairs, va_pairs) = (take(&tr_idx), take(&va_idx));
    let (ni, no) = (deploy::window::width(n, cfg.lookahead), 2 * n);
    let (norm, params) = match start {
        Start::From(init) => (init.norm.clone(), init.params.clone()),
        Start::Fresh { .. } => {
            let xs: Vec<&[f64]> = tr_pairs.iter().map(|p| p.x.as_slice()).collect();
            let ys: Vec<&[f64]> = tr_pairs.iter().map(|p| p.y.as_slice()).collect();
            let specs = arch.specs_steps(n, cfg.lookahead, cfg.fin_steps);
            (Norm::fit(&xs, ni, &ys, no), init(&specs, cfg.seed))
        }
    };
    let base = ModelFile {
        arch,
        robot: RobotInfo {
            name: data.meta.robot.clone(),
            limits: data.meta.limits.clone(),
            goal_blend: data.meta.goal_blend.clone(),
            payload_head: None,
        },
        joints: data.meta.joints.clone(),
        dt: data.meta.dt,
        lookahead: cfg.lookahead,
        norm: norm.clone(),
        params,
        fin,
        fin_steps: cfg.fin_steps,
        lead_s: 0.0,
        train: None,
    };
    base.check()?;
    let train_fin = arch == Arch::FinDwh && cfg.train_fin;
    let mut tr_seqs = standardise(tr_pairs, &norm);
    let mut va_seqs = standardise(va_pairs, &norm);
    let augmented = arch == Arch::FinDwh && !train_fin;
    let width = if augmented {
        let net = Graph::new(&base, DType::F32, false)?;
        augment(&net, &mut va_seqs, ni)?;
        augment(&net, &mut tr_seqs, ni)?
    } else {
        ni
    };
    let points = !arch.is_sequence();
    Ok(Prepared {
        arch,
        cfg: cfg.clone(),
        train: Set::new(tr_seqs, width, no, points),
        val: Set::new(va_seqs, width, no, points),
        augmented,
        train_fin,
        sha: data::dataset_sha256(data),
        base,
    })
}

/// The checkpoint at `<out>.ckpt`, when it exists and belongs to this run (same
/// architecture, dataset and options except `epochs`); a mismatch is an error naming what
/// differs.
pub fn resume(prep: &Prepared, out: &Path) -> Result<Option<Checkpoint>, LearnError> {
    let path = checkpoint_path(out);
    if !path.exists() {
        return Ok(None);
    }
    let names: Vec<String> = Graph::new(&prep.base, DType::F32, prep.train_fin)?
        .vars()
        .iter()
        .map(|(n, _)| n.clone())
        .collect();
    let c = Checkpoint::load(&path, &names)?;
    let st = &c.state;
    let mut what = st.config.differences(&prep.cfg);
    if st.arch != prep.arch.name() {
        what.push(format!("architecture: {} → {}", st.arch, prep.arch));
    }
    if st.dataset_sha256 != prep.sha {
        what.push(format!(
            "dataset: sha256 {} → {}",
            &st.dataset_sha256[..12.min(st.dataset_sha256.len())],
            &prep.sha[..12]
        ));
    }
    if !what.is_empty() {
        return Err(LearnError::ResumeMismatch {
            path,
            what: format!("the checkpoint is for another run ({})", what.join(", ")),
        });
    }
    Ok(Some(c))
}

/// Runs the epoch loop from `start` (a checkpoint from [`resume`]) or from the initial weights,
/// and writes the best weights to `out`, with a checkpoint and the loss curve beside it.
pub fn fit(
    prep: &Prepared,
    start: Option<Checkpoint>,
    out: &Path,
    opts: &RunOptions,
) -> Result<ModelFile, LearnError> {
    check_outputs(out)?;
    let cfg = &prep.cfg;
    let ckpt_path = checkpoint_path(out);
    record::remove_stale_temporaries(&ckpt_path);
    let net = match &start {
        Some(c) => Graph::new(&prep.with_params(&c.current)?, DType::F32, prep.train_fin)?,
        None => Graph::new(&prep.base, DType::F32, prep.train_fin)?,
    };
    let vars: Vec<candle_core::Var> = net.vars().iter().map(|(_, v)| v.clone()).collect();
    let sizes: Vec<usize> = vars.iter().map(|v| v.elem_count()).collect();
    let (mut state, mut adam, mut best) = match start {
        Some(c) => (
            State {
                config: cfg.clone(),
                ..c.state
            },
            c.adam,
            c.best,
        ),
        None => (
            State {
                arch: prep.arch.name().into(),
                dataset_sha256: prep.sha.clone(),
                config: cfg.clone(),
                epochs_done: 0,
                best_epoch: 0,
                best_val: f64::INFINITY,
                bad_epochs: 0,
                history: Vec::new(),
                stopped: false,
            },
            Adam::new(&sizes, cfg.lr),
            net.export()?,
        ),
    };
    let csv = sibling(out, "loss.csv");
    while !state.stopped && state.epochs_done < cfg.epochs {
        let e = state.epochs_done;
        let t0 = Instant::now();
        adam.lr = cfg.lr_at(e);
        let tr = prep.epoch(&net, &mut adam, &vars, e)?;
        let va = prep.evaluate(&net)?;
        if !tr.is_finite() || !va.is_finite() {
            return Err(LearnError::Diverged {
                epoch: e,
                loss: if tr.is_finite() { va } else { tr },
            });
        }
        state.history.push([tr, va, t0.elapsed().as_secs_f64()]);
        if va < state.best_val {
            state.best_val = va;
            state.best_epoch = e;
            state.bad_epochs = 0;
            best = net.export()?;
        } else {
            state.bad_epochs += 1;
        }
        state.epochs_done += 1;
        state.stopped = state.bad_epochs >= cfg.patience;
        Checkpoint {
            state: state.clone(),
            current: net.export()?,
            best: best.clone(),
            adam: adam.clone(),
        }
        .save(&ckpt_path)?;
        write_csv(&csv, &state.history)?;
        if let Some(p) = &opts.progress {
            p(&Epoch {
                arch: prep.arch,
                done: state.epochs_done,
                epochs: cfg.epochs,
                train_mse: tr,
                val_mse: va,
                best_val: state.best_val,
                stopped: state.stopped,
            });
        }
    }
    let mut model = prep.with_params(&best)?;
    let unstable_lti_pairs = model.unstable_lti_pairs();
    model.train = Some(TrainInfo {
        config: cfg.to_json(),
        dataset_sha256: prep.sha.clone(),
        epochs: state.epochs_done,
        best_epoch: state.best_epoch,
        best_val_loss: state.best_val,
        train_fin: prep.train_fin,
        unstable_lti_pairs,
    });
    model.save(out)?;
    Ok(model)
}

/// Trains `arch` on `data` and writes the best weights to `out` (safetensors).
///
/// For FIN-DWH, `fin` is the trained FIN to freeze inside; without one a FIN is trained first
/// (with [`TrainConfig::paper`]`(Fin)`'s learning rate and batch, the widest window its
/// `cfg.fin_steps` runs leave room for, k − s + 1, and `cfg`'s other options) and saved as
/// `<out stem>.fin.safetensors`. Other architectures ignore `fin`.
pub fn train(
    arch: Arch,
    data: &Dataset,
    cfg: &TrainConfig,
    fin: Option<&ModelFile>,
    out: &Path,
    opts: &RunOptions,
) -> Result<ModelFile, LearnError> {
    cfg.check()?;
    check_outputs(out)?;
    let trained_fin;
    let fin = match (arch, fin) {
        (Arch::FinDwh, None) => {
            let fin_cfg = TrainConfig {
                lr: Arch::Fin.paper_lr(),
                batch: Arch::Fin.paper_batch(),
                train_fin: false,
                lookahead: cfg.lookahead + 1 - cfg.fin_steps,
                fin_steps: 1,
                ..cfg.clone()
            };
            let fin_out = sibling(out, "fin.safetensors");
            check_outputs(&fin_out)?;
            trained_fin = if opts.resume && fin_out.exists() {
                let f = ModelFile::load(&fin_out)?;
                check_fin(&f, data)?;
                f
            } else {
                train(Arch::Fin, data, &fin_cfg, None, &fin_out, opts)?
            };
            Some(&trained_fin)
        }
        (Arch::FinDwh, f) => f,
        _ => None,
    };
    let prep = prepare(arch, data, cfg, fin)?;
    resume_and_fit(&prep, out, opts)
}

/// Fine-tunes `init`, a trained `arch`, on `data` (see the module docs; [`prepare_finetune`]
/// says what must match) and writes the best weights to `out`, with the checkpoint and loss
/// curve beside it as [`train`] does. [`TrainConfig::finetune`] is the preset meant for it.
pub fn finetune(
    arch: Arch,
    data: &Dataset,
    cfg: &TrainConfig,
    init: &ModelFile,
    out: &Path,
    opts: &RunOptions,
) -> Result<ModelFile, LearnError> {
    check_outputs(out)?;
    let prep = prepare_finetune(arch, data, cfg, init)?;
    resume_and_fit(&prep, out, opts)
}

/// [`fit`] from the checkpoint at `out` when `opts.resume` asks for it and one exists.
fn resume_and_fit(prep: &Prepared, out: &Path, opts: &RunOptions) -> Result<ModelFile, LearnError> {
    let start = if opts.resume {
        resume(prep, out)?
    } else {
        None
    };
    fit(prep, start, out, opts)
}
