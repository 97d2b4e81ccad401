//! `foresight simulate`: run a desired trajectory (and optionally learned commands) on a
//! simulated arm, write what it did, and print the paper's metrics: the check before a real arm.

use eval::EvalError;
use record::RecordError;
use sim::SimError;
use std::path::PathBuf;
use traj::csv::CsvError;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    profile: super::plant::PlantArg,
    /// Desired trajectory CSV (`t,<joint>_pos…,<joint>_vel…,<joint>_acc…`).
    #[arg(long = "in")]
    input: PathBuf,
    /// Commands to send instead of the desired trajectory (e.g. from `foresight feedforward`).
    #[arg(long)]
    commands: Option<PathBuf>,
    /// Payload at the gripper (kg).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    payload: f64,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output CSV: one row per achieved sample with the desired, command and achieved
    /// position, velocity and acceleration of every joint (the dataset export's layout).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the metrics as one JSON object.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Eval(#[from] EvalError),
    #[error(transparent)]
    Csv(#[from] CsvError),
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error("--out {0} is an input file")]
    OutIsInput(PathBuf),
}

pub fn run(args: &Args) -> Result<(), SimulateError> {
    if let Some(out) = &args.out {
        if Some(out) == Some(&args.input) || args.commands.as_ref() == Some(out) {
            return Err(SimulateError::OutIsInput(out.clone()));
        }
        record::check_target(out)?;
    }
    let profile = args.profile.load()?;
    let desired = traj::csv::read(&args.input)?.traj;
    let commands = args
        .commands
        .as_deref()
        .map(traj::csv::read)
        .transpose()?
        .map(|c| c.traj);
    let run = eval::simulate(
        &profile,
        &desired,
        commands.as_ref(),
        args.payload,
        args.seed,
    )?;
    if let Some(out) = &args.out {
        let r = &run.recording;
        record::write_atomic_with(out, |w| {
            record::write_samples(w, &r.desired.joints, r.desired.dt, std::slice::from_ref(r))
        })?;
    }
    let m = run.metrics;
    if args.json {
        let v = serde_json::json!({
            "profile": profile.name,
            "payload_kg": args.payload,
            "commands": args.commands.is_some(),
            "samples": run.recording.achieved.len(),
            "metrics": m,
        });
        println!("{v}");
    } else {
        let sent = if args.commands.is_some() {
            "commands"
        } else {
            "desired trajectory (baseline)"
        };
        println!(
            "profile `{}`, {sent}, payload {} kg: joint position {:.4} rad, joint velocity \
             {:.4} rad/s, end effector {:.3} cm, extra time {:.2} s",
            profile.name, args.payload, m.pos_rad, m.vel_rad_s, m.eef_cm, m.extra_s
        );
        if let Some(out) = &args.out {
            println!("wrote {}", out.display());
        }
    }
    Ok(())
}
