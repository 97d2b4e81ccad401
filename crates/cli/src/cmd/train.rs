//! `foresight train`: trains one model on a dataset file and writes it as safetensors, with a
//! loss-curve CSV (`<out stem>.loss.csv`) and a per-epoch checkpoint (`<out>.ckpt`) beside it.
//! Options default to the paper's learning rate and minibatch (`--quick`: a short smoke run;
//! `--fast`: a budgeted run with a higher lr for the sequence models);
//! any of them can be overridden. FIN-DWH takes a trained `--fin`, or trains one first
//! (`<out stem>.fin.safetensors`).
//!
//! `--init` fine-tunes a trained model of the same architecture, robot, joints and dt instead
//! (e.g. on a few minutes collected with a payload: `foresight train --model fin-dwh --data
//! payload.fsd --init model.safetensors --out tuned.safetensors`): its weights, standardisation
//! and (FIN-DWH) frozen FIN are the start, the options default to `TrainConfig::finetune`, and
//! the written file records the initial file's SHA-256.
//!
//! `--init` with `--payload-head` fits a payload head to the data instead (deploy::payload:
//! a linear correction on the payload's own torques, fitted by least squares, the network
//! unchanged), for logs recorded with a payload the initial model was trained without;
//! `--refine` refines that head from logs of its own commands (`foresight collect --model`).

use deploy::{Arch, DeployError, ModelFile};
use learn::{Epoch, LearnError, RunOptions, TrainConfig};
use record::{Dataset, RecordError};
use std::path::PathBuf;
use std::sync::Arc;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Architecture: fc, rnn, dwh, fin or fin-dwh.
    #[arg(long)]
    model: Arch,
    /// Training dataset (from `foresight collect`).
    #[arg(long)]
    data: PathBuf,
    /// Output model file (.safetensors).
    #[arg(long)]
    out: PathBuf,
    /// FIN-DWH: the trained FIN to freeze inside (default: train one first).
    #[arg(long)]
    fin: Option<PathBuf>,
    /// Fine-tune this trained model (.safetensors) of the same --model, robot, joints and dt
    /// instead of starting from random weights: its standardisation and (FIN-DWH) frozen FIN
    /// are kept, and the options default to the fine-tune preset (a tenth of --fast's lr, at
    /// most 100 epochs for sequence models, patience 10). The output records its SHA-256.
    #[arg(long, conflicts_with = "fin")]
    init: Option<PathBuf>,
    /// Short run: few epochs at 10× the learning rate.
    #[arg(long)]
    quick: bool,
    /// Budgeted run: sequence models at lr 3e-3 decaying to 3e-5, DWH and FIN-DWH in
    /// minibatches of 8, with early stopping (see TrainConfig::fast).
    #[arg(long, conflicts_with = "quick")]
    fast: bool,
    /// Maximum epochs.
    #[arg(long)]
    epochs: Option<usize>,
    /// Adam learning rate.
    #[arg(long)]
    lr: Option<f64>,
    /// Cosine decay of the learning rate down to this value at the last epoch (default: the
    /// preset's; `--fast` decays, the paper's preset keeps the rate constant).
    #[arg(long)]
    lr_final: Option<f64>,
    /// Minibatch: points (fc, fin) or trajectories (rnn, dwh, fin-dwh).
    #[arg(long)]
    batch: Option<usize>,
    /// L2 regularisation weight (loss = MSE + l2·Σw²).
    #[arg(long)]
    l2: Option<f64>,
    /// Fraction of trajectories held out for validation.
    #[arg(long)]
    val_frac: Option<f64>,
    /// Epochs without improvement before early stopping.
    #[arg(long)]
    patience: Option<usize>,
    /// Seed of initialisation, split and shuffling (the same default as `reproduce`).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Seconds of each recording's settle tail to train on, the command held at its end
    /// (0: the paper's windows, which end with the desired trajectory).
    #[arg(long)]
    tail: Option<f64>,
    /// FIN-DWH ablation: train the FIN jointly instead of freezing it.
    #[arg(long)]
    train_fin: bool,
    /// Worker threads (default: every core); candle's matmul stays single-threaded.
    #[arg(long)]
    threads: Option<usize>,
    /// Future desired points in the input window (the paper's 1; see deploy::window).
    #[arg(long)]
    lookahead: Option<usize>,
    /// FIN-DWH: FIN predictions its DWH reads, the FIN run on the windows from t to t + s − 1
    /// inside the lookahead window (the paper's 1; at most --lookahead).
    #[arg(long)]
    fin_steps: Option<usize>,
    /// Continue from the checkpoint `<out>.ckpt` when it exists.
    #[arg(long)]
    resume: bool,
    /// With --init: instead of training, fit a payload head to --data (logs recorded with a
    /// payload the --init model was trained without) by least squares, and write --init with
    /// it (deploy::payload). The network is unchanged; the head needs the arm's dynamics, from
    /// the built-in arm the data names, or from --urdf.
    #[arg(long, requires = "init")]
    payload_head: bool,
    /// --payload-head: the arm's URDF, when the data's robot is not built in (with --base
    /// and --tip).
    #[arg(long, requires_all = ["payload_head", "base", "tip"])]
    urdf: Option<PathBuf>,
    /// Base link of the chain in --urdf.
    #[arg(long)]
    base: Option<String>,
    /// Tip link of the chain in --urdf.
    #[arg(long)]
    tip: Option<String>,
    /// --payload-head: the payload's centre of mass in the end-effector frame (m), `x,y,z`.
    #[arg(long, requires = "payload_head", value_delimiter = ',',
          default_values_t = [0.0, 0.0, 0.0])]
    payload_com: Vec<f64>,
    /// --payload-head: radius (m) of the solid sphere the payload's inertia is taken from.
    #[arg(long, requires = "payload_head", default_value_t = 0.0)]
    payload_radius: f64,
    /// --payload-head: refine --init's head instead of fitting one, from --data: logs of the
    /// arm with the payload running --init's own feed-forward (`foresight collect --model`).
    /// The tracking error a lead ahead is projected onto the head's features (learn::payload).
    #[arg(long, requires = "payload_head", conflicts_with_all = ["urdf", "payload_com", "payload_radius"])]
    refine: bool,
    /// --refine: share of the projection taken per round (0 < γ ≤ 1).
    #[arg(long, requires = "refine", default_value_t = learn::Refine::default().gain)]
    refine_gain: f64,
    /// --refine: lead of the tracking error over the features (samples).
    #[arg(long, requires = "refine", default_value_t = learn::Refine::default().lead)]
    refine_lead: usize,
    /// No progress output.
    #[arg(long)]
    quiet: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum TrainCmdError {
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error(transparent)]
    Deploy(#[from] DeployError),
    #[error(transparent)]
    Learn(#[from] LearnError),
    #[error("--{option} applies to fin-dwh only; --model is {model}")]
    NotFinDwh { option: &'static str, model: Arch },
    #[error("{}: {source}", path.display())]
    InData {
        path: PathBuf,
        #[source]
        source: LearnError,
    },
    #[error("--out {0} is the dataset given with --data")]
    OutIsInput(PathBuf),
    #[error("--init {}: {source}", path.display())]
    InInit {
        path: PathBuf,
        #[source]
        source: LearnError,
    },
    #[error("--out {0} is the model given with --init")]
    OutIsInit(PathBuf),
    #[error(transparent)]
    Robot(#[from] robot::RobotError),
    #[error(
        "--payload-head: the data's robot `{0}` is not built in; give its chain with --urdf, \
         --base and --tip"
    )]
    NoArm(String),
    #[error("--payload-head: the arm's joints {arm:?} are not the data's {data:?}")]
    ArmJoints { arm: Vec<String>, data: Vec<String> },
    #[error("--payload-com {0:?} m: need three finite values")]
    BadCom(Vec<f64>),
    #[error("--payload-radius {0} m: need a finite value ≥ 0")]
    BadRadius(f64),
}

/// The arm for `--payload-head`: `--urdf`'s chain, or the built-in arm the data names.
fn head_arm(args: &Args, data: &Dataset) -> Result<robot::Model, TrainCmdError> {
    let arm = match (&args.urdf, &args.base, &args.tip) {
        (Some(urdf), Some(base), Some(tip)) => robot::Model::from_urdf_file(urdf, base, tip)?,
        _ => robot::Model::built_in(&data.meta.robot)
            .ok_or_else(|| TrainCmdError::NoArm(data.meta.robot.clone()))?,
    };
    if arm.joint_names() != data.meta.joints.as_slice() {
        return Err(TrainCmdError::ArmJoints {
            arm: arm.joint_names().to_vec(),
            data: data.meta.joints.clone(),
        });
    }
    Ok(arm)
}

/// `--payload-head`: fits the head to `data` for `init` (or refines `init`'s, `--refine`) and
/// writes it to `--out`.
fn payload_head(args: &Args, data: &Dataset, init: &ModelFile) -> Result<(), TrainCmdError> {
    if init.arch != args.model {
        return Err(TrainCmdError::InInit {
            path: args.init.clone().unwrap_or_default(),
            source: LearnError::InitMismatch {
                field: "architecture",
                init: init.arch.to_string(),
                what: "the requested model",
                want: args.model.to_string(),
            },
        });
    }
    let fit = if args.refine {
        let step = learn::Refine {
            gain: args.refine_gain,
            lead: args.refine_lead,
        };
        learn::refine_payload_head(init, data, &step)
    } else {
        let com: [f64; 3] = match args.payload_com.as_slice() {
            [x, y, z] if [x, y, z].iter().all(|v| v.is_finite()) => [*x, *y, *z],
            other => return Err(TrainCmdError::BadCom(other.to_vec())),
        };
        let radius = args.payload_radius;
        if !(radius.is_finite() && radius >= 0.0) {
            return Err(TrainCmdError::BadRadius(radius));
        }
        let arm = head_arm(args, data)?.spec();
        learn::fit_payload_head(init, data, &learn::HeadPlan { arm, com, radius })
    };
    let fit = fit.map_err(|e| match e {
        LearnError::InitMismatch { .. } | LearnError::Deploy(_) | LearnError::NoPayloadHead => {
            TrainCmdError::InInit {
                path: args.init.clone().unwrap_or_default(),
                source: e,
            }
        }
        e => in_data(args, e),
    })?;
    fit.model.save(&args.out)?;
    let (what, residual) = if args.refine {
        ("refined payload head", "tracking error RMS (a lead ahead)")
    } else {
        ("payload head", "position residual RMS")
    };
    println!(
        "{what}: {} joints × {} features from {} logged points; {residual} {:.4} → {:.4} rad \
         -> {}",
        init.joints.len(),
        deploy::payload::FEATURES,
        fit.points,
        fit.rms[0],
        fit.rms[1],
        args.out.display()
    );
    Ok(())
}

/// What is wrong with the data or the options is named with the dataset's file.
fn in_data(args: &Args, e: LearnError) -> TrainCmdError {
    match e {
        LearnError::Data(_) | LearnError::NonFinite { .. } | LearnError::Config(_) => {
            TrainCmdError::InData {
                path: args.data.clone(),
                source: e,
            }
        }
        e => TrainCmdError::Learn(e),
    }
}

pub fn run(args: &Args) -> Result<(), TrainCmdError> {
    if args.model != Arch::FinDwh {
        for (set, option) in [
            (args.fin.is_some(), "fin"),
            (args.train_fin, "train-fin"),
            (args.fin_steps.is_some(), "fin-steps"),
        ] {
            if set {
                return Err(TrainCmdError::NotFinDwh {
                    option,
                    model: args.model,
                });
            }
        }
    }
    if args.out == args.data {
        return Err(TrainCmdError::OutIsInput(args.out.clone()));
    }
    if args.init.as_ref() == Some(&args.out) {
        return Err(TrainCmdError::OutIsInit(args.out.clone()));
    }
    learn::threads::configure(args.threads);
    learn::train::check_outputs(&args.out)?;
    let data = Dataset::load(&args.data)?;
    let fin = args.fin.as_deref().map(ModelFile::load).transpose()?;
    let init = args.init.as_deref().map(ModelFile::load).transpose()?;
    if let (true, Some(init)) = (args.payload_head, &init) {
        return payload_head(args, &data, init);
    }
    let base = if args.quick {
        TrainConfig::quick(args.model)
    } else if args.fast {
        TrainConfig::fast(args.model)
    } else if init.is_some() {
        TrainConfig::finetune(args.model)
    } else {
        TrainConfig::paper(args.model)
    };
    let cfg = TrainConfig {
        epochs: args.epochs.unwrap_or(base.epochs),
        lr: args.lr.unwrap_or(base.lr),
        lr_final: args.lr_final.or(base.lr_final),
        batch: args.batch.unwrap_or(base.batch),
        l2: args.l2.unwrap_or(base.l2),
        val_frac: args.val_frac.unwrap_or(base.val_frac),
        patience: args.patience.unwrap_or(base.patience),
        seed: args.seed,
        train_fin: args.train_fin,
        tail_s: args.tail.unwrap_or(base.tail_s),
        // A fine-tune continues its model's window unless told otherwise.
        lookahead: args
            .lookahead
            .or(init.as_ref().map(|m| m.lookahead))
            .unwrap_or(base.lookahead),
        fin_steps: args
            .fin_steps
            .or(init.as_ref().map(|m| m.fin_steps))
            .unwrap_or(base.fin_steps),
        init_sha256: None,
    };
    let bar = crate::progress::Bars::new().epochs(args.model.name(), cfg.epochs as u64);
    if args.quiet {
        bar.hide();
    }
    let shown = bar.clone();
    let opts = RunOptions {
        progress: Some(Arc::new(move |e: &Epoch| {
            shown.set_prefix(e.arch.name());
            shown.set_length(e.epochs as u64);
            shown.set_position(e.done as u64);
            shown.set_message(format!(
                "train {:.3e} val {:.3e} best {:.3e}",
                e.train_mse, e.val_mse, e.best_val
            ));
        })),
        resume: args.resume,
    };
    let start = std::time::Instant::now();
    let trained = match (&init, &args.init) {
        (Some(m), Some(path)) => learn::finetune(args.model, &data, &cfg, m, &args.out, &opts)
            .map_err(|e| match e {
                // What does not fit is named with the initial model's file.
                LearnError::InitMismatch { .. } => TrainCmdError::InInit {
                    path: path.clone(),
                    source: e,
                },
                e => in_data(args, e),
            }),
        _ => learn::train(args.model, &data, &cfg, fin.as_ref(), &args.out, &opts)
            .map_err(|e| in_data(args, e)),
    };
    let m = trained?;
    bar.finish();
    let Some(info) = m.train.as_ref() else {
        unreachable!("learn::train records its provenance")
    };
    let lti = if m.arch.is_sequence() && m.arch != Arch::Rnn {
        format!(", {} unstable LTI pairs", info.unstable_lti_pairs)
    } else {
        String::new()
    };
    let from = args.init.as_ref().map_or(String::new(), |p| {
        format!(", fine-tuned from {}", p.display())
    });
    println!(
        "{}: {} parameters, {} epochs, best validation MSE {:.4e} (epoch {}){lti}{from}, {:.1} s -> {}",
        m.arch,
        m.params.count(),
        info.epochs,
        info.best_val_loss,
        info.best_epoch,
        start.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(())
}
