//! `foresight tune`: set a model's deployment settings, its correction lead
//! (`deploy::advance_correction`, the time by which feed-forward sends the learned correction
//! early) and its goal blend (`record::GoalBlend`, how the commands end).
//!
//! With `--data`, both are tuned on a simulated arm (`--profile`, with `--payload` kg at the
//! gripper) with the last training motions of the dataset (`eval::tune_and_save`): first the
//! lead (0 to 2 samples in quarter samples, the lowest mean joint position error kept), then,
//! with it, the goal blend (the arm's rule and the candidates of `eval::BlendPlan`; a candidate
//! replaces the arm's rule only if it tracks within 1 % of it and settles significantly sooner
//! on the same motions, `eval::tune_blend`). With `--set`, the lead
//! is given in seconds, for an engineer who has tried leads on the real arm, and the blend is
//! left as it is. The model is rewritten atomically, in place unless `--out` names another
//! file.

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
pub enum TuneCmdError {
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

pub fn run(args: &Args) -> Result<(), TuneCmdError> {
    let mut model = ModelFile::load(&args.model)?;
    if !model.arch.is_inverse() {
        return Err(TuneCmdError::Forward {
            path: args.model.clone(),
            arch: model.arch,
        });
    }
    let out = args.out.clone().unwrap_or_else(|| args.model.clone());
    let before = (model.lead_s, model.robot.goal_blend.clone());
    if let Some(value) = args.set {
        deploy::check_lead(value).map_err(|why| TuneCmdError::BadLead { value, why })?;
        model.lead_s = value;
        model.save(&out)?;
    } else if let Some(data) = &args.data {
        let profile = args.profile.load()?;
        let sim = sim::Simulator::new(&profile, args.payload)?;
        let data = record::Dataset::load(data)?;
        let bars = Bars::new();
        let bar = bars.counter("tune", 0);
        let progress = |stage: &str, done: usize, total: usize| {
            bar.set_progress(done, total);
            bar.set_message(stage.to_string());
        };
        let setup = Setup {
            profile: &profile,
            seed: args.seed,
            progress: &progress,
        };
        let key = model.arch.to_string();
        let row = eval::tune_and_save(&setup, &sim, &mut model, &data, &key, &out)?;
        bar.finish_with_message("tune: done");
        println!(
            "profile `{}`, payload {} kg: mean joint position error per lead on the last {} training motions",
            profile.name,
            args.payload,
            eval::LEAD_MOTIONS.min(data.records.len())
        );
        for [lead, pos] in &row.lead_curve {
            let kept = if *lead == row.lead_s { "  (kept)" } else { "" };
            println!("  {:6.1} ms  {pos:.4} rad{kept}", lead * 1e3);
        }
        println!(
            "with that lead, per goal blend (D: the final deceleration; the first is the model's) on the last {}:",
            eval::BLEND_MOTIONS.min(data.records.len())
        );
        let rules: Vec<String> = row.blend_curve.iter().map(|p| p.rule.to_string()).collect();
        let width = rules.iter().map(|r| r.chars().count()).max().unwrap_or(0);
        for (p, rule) in row.blend_curve.iter().zip(&rules) {
            let kept = if p.rule == row.goal_blend {
                "  (kept)"
            } else {
                ""
            };
            println!(
                "  {rule:width$}  {:.4} rad  {:.3} s extra{kept}",
                p.pos, p.extra_s
            );
        }
    }
    println!(
        "lead {:.1} ms (was {:.1} ms), goal blend {} (was {}); wrote {}",
        model.lead_s * 1e3,
        before.0 * 1e3,
        model.robot.goal_blend,
        before.1,
        out.display()
    );
    Ok(())
}
