//! `foresight collect`: generate the functional training motions, execute them on the
//! simulated arm and write a dataset file (`.fsd`, see the README's "Dataset format").
//! Deterministic for a seed, whatever the number of threads.

use crate::progress::Bars;
use record::RecordError;
use sim::{Mode, Profile, SimError};
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Robot time to generate (minutes); the paper uses 45.
    #[arg(long, default_value_t = 45.0)]
    minutes: f64,
    /// Seed of the motion generator and the sensor noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output dataset file.
    #[arg(long, default_value = "data/train.fsd")]
    out: PathBuf,
    /// Plant profile: a built-in name (baxter) or a profile TOML file (default: baxter).
    #[arg(long)]
    profile: Option<String>,
    /// Inner controller: position, position_w_id or torque.
    #[arg(long, default_value = "position_w_id")]
    mode: String,
    /// Payload at the gripper (kg).
    #[arg(long, default_value_t = 0.0)]
    payload: f64,
}

#[derive(Debug, thiserror::Error)]
pub enum CollectError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error("--mode `{0}` is not one of position, position_w_id, torque")]
    Mode(String),
}

/// `--profile`: a built-in name (`baxter`) or a profile TOML file; default `baxter`.
pub fn load_profile(spec: &Option<String>) -> Result<Profile, SimError> {
    Profile::resolve(spec.as_deref().unwrap_or("baxter"))
}

pub fn run(args: &Args) -> Result<(), CollectError> {
    let mode = Mode::from_name(&args.mode).ok_or_else(|| CollectError::Mode(args.mode.clone()))?;
    let profile = load_profile(&args.profile)?;
    let start = Instant::now();
    let bars = Bars::new();
    let bar = bars.counter("collect", 0);
    record::check_target(&args.out)?;
    let data = sim::dataset(
        &profile,
        args.minutes,
        args.seed,
        mode,
        args.payload,
        |done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        },
    )?;
    bar.finish();
    data.save(&args.out)?;
    let robot_minutes: f64 = data
        .records
        .iter()
        .map(|r| r.desired.duration())
        .sum::<f64>()
        / 60.0;
    println!(
        "wrote {} trajectories ({robot_minutes:.1} min of desired motion) to {} in {:.1} s",
        data.records.len(),
        args.out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
