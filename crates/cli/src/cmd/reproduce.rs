//! `foresight reproduce`: the whole paper on a simulated arm (the built-in Baxter by default),
//! in one command.
//!
//! Stages, each shown with a progress bar (plain progress lines when stderr is not a terminal):
//! 1. calibrate: the baseline protocol on the plant alone (`calibration.json`), so the report
//!    says how hard the simulated arm is before any model is judged;
//! 2. collect: the functional training motions (training seed domain) through the plant;
//! 3. train: every method (FIN first, FC, RNN, DWH, FIN-DWH with the FIN frozen) with each of
//!    `--training-seeds` seeds, and the FIN-unfrozen ablation with the first, one model per core,
//!    each single-threaded and deterministic;
//! 4. evaluate: each inverse model's correction lead and goal blend tuned on the last training
//!    motions (`eval::tune_and_save`), then
//!    every experiment on held-out motions (evaluation seed domain) and the report;
//! 5. with `--extended`, the studies too long for the 10-minute budget: lookahead k = 1, 2, 5,
//!    10 (DWH and FIN-DWH trained for each k > 1 with every training seed; k = 1 rows are the
//!    main run's models) and the training-mix
//!    study (FIN-DWH trained on three mixes of motion kinds, scored on the kinds suite).
//!
//! The same seed gives the same dataset, weights and report numbers (runtimes aside).

use crate::progress::{Bar, Bars};
use eval::calibrate::{run as calibrate, CalibrateOptions};
use eval::Job;
use eval::{EvalError, Scale, Setup};
use record::RecordError;
use sim::{Mode, SimError};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Smaller data and fewer epochs: a smoke test in about a minute.
    #[arg(long)]
    quick: bool,
    /// Seed of the training data, the weights and the held-out evaluation.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Where the report goes (REPORT.md, results.json, figures, calibration.json); default
    /// `report` for Baxter, `report-quick` with --quick (so the committed full report stays),
    /// and `report-<profile>` / `report-<profile>-quick` for other profiles.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Where the dataset and the trained models go (default `data/reproduce`, with the same
    /// suffix as the report folder).
    #[arg(long)]
    work: Option<PathBuf>,
    /// Worker threads (default: every core); candle's matmul stays single-threaded.
    #[arg(long)]
    threads: Option<usize>,
    #[command(flatten)]
    profile: super::plant::PlantArg,
    /// Robot time of training data (minutes); default 45, or 10 with --quick.
    #[arg(long)]
    minutes: Option<f64>,
    /// How many training seeds each learned method gets (seed, seed + 1, …); the tables show
    /// the mean over them and their spread. Default 3, or 2 with --quick.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=10))]
    training_seeds: Option<u64>,
    /// Also run the long studies: lookahead k = 1, 2, 5, 10 and the training-mix study (each
    /// retrains models; their wall times are printed and listed in BENCHMARKS.md).
    #[arg(long)]
    extended: bool,
}

/// The lookaheads of the extended study (the paper's 1, and the issue's 2, 5, 10).
const LOOKAHEADS: [usize; 4] = [1, 2, 5, 10];

/// The training mixes of the extended study, as `foresight collect --kinds` takes them.
const MIXES: [&str; 3] = [
    "functional=1",
    "functional=0.6,sines=0.1,long=0.1,holds=0.1,line=0.1",
    "functional=0.2,sines=0.2,long=0.2,holds=0.2,line=0.2",
];

#[derive(Debug, thiserror::Error)]
pub enum ReproduceError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error(transparent)]
    Eval(#[from] EvalError),
    #[error("extended study mix: {0}")]
    Mix(#[source] Box<dyn std::error::Error + Send + Sync>),
    #[error("cannot encode the calibration report: {0}")]
    Json(#[from] serde_json::Error),
    #[error("cannot create folder {path}: {source}")]
    Dir {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

pub fn run(args: &Args) -> Result<(), ReproduceError> {
    // candle is fastest single-threaded on these small tensors; parallelism comes from
    // training two models at once and from rayon over plant runs.
    learn::threads::configure(args.threads);
    let start = Instant::now();
    let bars = Bars::new();
    let profile = args.profile.load()?;
    // Baxter's full report is `report/`; every other run gets its own folder by default.
    let suffix = match (profile.name.as_str(), args.quick) {
        ("baxter", false) => String::new(),
        ("baxter", true) => "-quick".to_string(),
        (name, false) => format!("-{name}"),
        (name, true) => format!("-{name}-quick"),
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| format!("report{suffix}").into());
    let work = args
        .work
        .clone()
        .unwrap_or_else(|| format!("data/reproduce{suffix}").into());
    for dir in [&out, &work] {
        std::fs::create_dir_all(dir).map_err(|source| ReproduceError::Dir {
            path: dir.clone(),
            source,
        })?;
    }

    // 1. Calibrate.
    let opts = if args.quick {
        CalibrateOptions::quick()
    } else {
        CalibrateOptions::default()
    };
    let bar = bars.spinner("calibrate: baseline protocol on the plant");
    let report = calibrate(&profile, args.seed, &opts)?;
    bar.finish_with_message(format!(
        "calibrate: baseline {:.3} rad, {:.3} rad/s, {:.2} cm, {:.2} s",
        report.baseline.pos.mean,
        report.baseline.vel.mean,
        report.baseline.eef_cm.mean,
        report.baseline.extra_s.mean
    ));
    let text = serde_json::to_string_pretty(&report)?;
    record::write_atomic(&out.join("calibration.json"), text.as_bytes())?;

    // 2. Collect.
    let minutes = args.minutes.unwrap_or(if args.quick { 10.0 } else { 45.0 });
    let bar = bars.counter("collect", 0);
    let data = sim::dataset(
        &profile,
        minutes,
        args.seed,
        Mode::PositionWId,
        0.0,
        |done, total| {
            bar.set_progress(done, total);
        },
    )?;
    bar.finish_with_message(format!("collect: {} trajectories", data.records.len()));
    data.save(&work.join("train.fsd"))?;

    // 3. Train, one bar per model, fed by learn's per-epoch reports.
    let n_seeds = args
        .training_seeds
        .unwrap_or(if args.quick { 2 } else { 3 });
    let seeds: Vec<u64> = (0..n_seeds).map(|i| args.seed + i).collect();
    let lines: Arc<Mutex<HashMap<Job, Bar>>> = Arc::default();
    for job in eval::schedule::jobs(&seeds) {
        let label = format!("{} s{}", job.method.key(), job.seed);
        let bar = bars.epochs(&label, job.method.config(job.seed).epochs as u64);
        lines.lock().expect("bars").insert(job, bar);
    }
    let shown = lines.clone();
    let mut trained = eval::train_all(
        &data,
        &seeds,
        &work,
        Arc::new(move |job, e| {
            if let Some(bar) = shown.lock().expect("bars").get(&job) {
                bar.set_position(e.done as u64);
                bar.set_message(format!("val {:.3e} best {:.3e}", e.val_mse, e.best_val));
                if e.stopped || e.done == e.epochs {
                    bar.finish();
                }
            }
        }),
    )?;

    // 4. Evaluate and write the report.
    let scale = if args.quick {
        Scale::quick()
    } else {
        Scale::paper()
    };
    let bar = bars.counter("evaluate", 0);
    let progress = |stage: &str, done: usize, total: usize| {
        bar.set_progress(done, total);
        bar.set_message(format!("evaluate: {stage}"));
    };
    let setup = Setup {
        profile: &profile,
        seed: args.seed,
        progress: &progress,
    };
    let tuning = trained.tune(&setup, &data, &work)?;
    let (mut results, examples) = eval::run_all(&setup, &trained.per_seed(), &scale)?;
    results.tuning = Some(tuning);
    bar.finish_with_message("evaluate: done");

    // Payload adaptation: the primary FIN-DWH fine-tuned on 1, 2, 5, 10 minutes of 1.1 kg logs
    // (--quick: 1 and 2 minutes, 3 motions, a few epochs).
    let fin_dwh = trained
        .get(eval::Learned::FinDwh, args.seed)
        .ok_or(EvalError::MissingModel {
            experiment: "payload adaptation",
            model: "fin_dwh",
        })?;
    let mut plan = eval::AdaptationPlan::issue(args.seed);
    if args.quick {
        plan.minutes = vec![1.0, 2.0];
        plan.n_eval = 3;
        plan.finetune.epochs = 5;
    }
    let spin = bars.spinner("adapt: FIN-DWH fine-tuned on payload logs");
    results.adaptation = Some(eval::adaptation(&setup, fin_dwh, &plan, &work)?);
    spin.finish_with_message("adapt: done");
    let main_s = start.elapsed().as_secs_f64();
    // The main report first, so a long extended study that fails leaves it written.
    eval::write_report(&out, &results, Some(&examples))?;

    // 5. The extended studies.
    if args.extended {
        let t = Instant::now();
        let spin = bars.spinner("extended: lookahead study (k = 1, 2, 5, 10)");
        let shown = spin.clone();
        let on_epoch: eval::LookaheadEpoch = Arc::new(move |seed, k, m, e| {
            shown.set_message(format!(
                "extended: lookahead k = {k}, {} (seed {seed}) epoch {}/{}",
                m.key(),
                e.done,
                e.epochs
            ));
        });
        let rows = eval::lookahead_study(
            &setup,
            &data,
            &LOOKAHEADS,
            &trained,
            scale.n_main,
            &work,
            on_epoch,
        )?;
        results.lookahead = Some(rows);
        spin.finish_with_message(format!(
            "extended: lookahead study ({:.0} s)",
            t.elapsed().as_secs_f64()
        ));
        let t = Instant::now();
        let spin = bars.spinner("extended: training-mix study (3 mixes)");
        let mixes = MIXES
            .iter()
            .map(|m| m.parse())
            .collect::<Result<Vec<traj::Mix>, _>>()
            .map_err(|e| ReproduceError::Mix(Box::new(e)))?;
        let study = eval::MixStudy {
            mixes,
            minutes,
            train_seed: args.seed,
            n: scale.n_kinds,
            speed: scale.speed,
            config: eval::Learned::config,
        };
        results.mixes = Some(eval::mix_study(&setup, &study, &work)?);
        spin.finish_with_message(format!(
            "extended: training-mix study ({:.0} s)",
            t.elapsed().as_secs_f64()
        ));
        eval::write_report(&out, &results, Some(&examples))?;
    }

    if let (Some(b), Some(f)) = (
        results.methods.get("baseline"),
        results.methods.get("fin_dwh"),
    ) {
        let imp = f.improvement_pct.and_then(|i| i.pos).unwrap_or(0.0);
        println!(
            "joint position error per point: baseline {:.4} rad, FIN-DWH {:.4} rad (improvement {imp:+.0}%, positive = better)",
            b.pos.mean, f.pos.mean
        );
    }
    println!(
        "report: {} ({:.0} s; the main run without --extended's studies: {main_s:.0} s)",
        out.join(eval::REPORT_MD).display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
