//! `foresight lead`: set a model's correction lead (`deploy::advance_correction`), the time
//! by which feed-forward sends the learned correction early.
//!
//! With `--data`, the lead is tuned on a simulated arm (`--profile`, with `--payload` kg at the
//! gripper): each candidate, 0 to 2
//! samples in quarter samples, runs on the last 30 training motions of the dataset, and the one
//! with the lowest mean joint position error is kept (`eval::tune_lead`). With `--set`, the
//! lead is given in seconds, for an engineer who has tried leads on the real arm. The model is
//! rewritten atomically, in place unless `--out` names another file.

use crate::progress::Bars;
use deploy::{DeployError, ModelFile};
use eval::{EvalError, Setup};
use record::RecordError;
use sim::SimError;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
#[command(group = clap::ArgGroup::new("how").required(true).args(["data", "set"]))]
pub struct Args {
    /// Trained inverse model (.safetensors).
    #[arg(long)]
    model: PathBuf,
    /// Tune on the simulated arm with the last training motions of this dataset (.fsd).
    #[arg(long)]
    data: Option<PathBuf>,
    /// Set this lead (s) instead of tuning.
    #[arg(long, allow_negative_numbers = true)]
    set: Option<f64>,
    #[command(flatten)]
    profile: super::plant::PlantArg,
    /// Payload at the gripper while tuning (kg), for a model fine-tuned on payload logs.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    payload: f64,
    /// Seed of the plant noise while tuning.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Where the model goes (default: rewrite --model).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Debug, thiserror::Error)]
pub enum LeadCmdError {
    #[error(transparent)]
    Deploy(#[from] DeployError),
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Eval(#[from] EvalError),
    #[error("--set {value} s: {why}")]
    BadLead { value: f64, why: String },
    #[error("{path}: a {arch} model predicts the arm; only inverse models send commands")]
    Forward { path: PathBuf, arch: deploy::Arch },
}

pub fn run(args: &Args) -> Result<(), LeadCmdError> {
    let mut model = ModelFile::load(&args.model)?;
    if !model.arch.is_inverse() {
        return Err(LeadCmdError::Forward {
            path: args.model.clone(),
            arch: model.arch,
        });
    }
    let out = args.out.clone().unwrap_or_else(|| args.model.clone());
    let before = model.lead_s;
    if let Some(value) = args.set {
        deploy::check_lead(value).map_err(|why| LeadCmdError::BadLead { value, why })?;
        model.lead_s = value;
        model.save(&out)?;
    } else if let Some(data) = &args.data {
        let profile = args.profile.load()?;
        let sim = sim::Simulator::new(&profile, args.payload)?;
        let data = record::Dataset::load(data)?;
        let bars = Bars::new();
        let bar = bars.counter("lead", 0);
        let progress = |stage: &str, done: usize, total: usize| {
            bar.set_progress(done, total);
            bar.set_message(stage.to_string());
        };
        let setup = Setup {
            profile: &profile,
            seed: args.seed,
            progress: &progress,
        };
        let motions = eval::tuning_motions(&data);
        let key = model.arch.to_string();
        let row = eval::tune_and_save(&setup, &sim, &mut model, &motions, &key, &out)?;
        bar.finish_with_message("lead: tuned");
        println!(
            "profile `{}`, payload {} kg, {} training motions: mean joint position error per lead",
            profile.name,
            args.payload,
            motions.len()
        );
        for [lead, pos] in &row.curve {
            let kept = if *lead == row.lead_s { "  (kept)" } else { "" };
            println!("  {:6.1} ms  {pos:.4} rad{kept}", lead * 1e3);
        }
    }
    println!(
        "lead {:.1} ms (was {:.1} ms); wrote {}",
        model.lead_s * 1e3,
        before * 1e3,
        out.display()
    );
    Ok(())
}
