//! `foresight calibrate`: the paper's protocol on the simulated baseline alone, printed next
//! to the real robot's figures with the calibration checks (see CALIBRATION.md).

use eval::calibrate::{run as calibrate, CalibrateOptions};
use eval::EvalError;
use record::RecordError;
use sim::SimError;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    profile: super::plant::PlantArg,
    /// Seed of the evaluation motions (evaluation domain) and the sensor noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Run a quick subset (30 motions, 10 per sweep speed and payload).
    #[arg(long)]
    quick: bool,
    /// Also write the report as JSON to this file.
    #[arg(long)]
    json: Option<PathBuf>,
}

#[derive(Debug, thiserror::Error)]
pub enum CalibrateError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Eval(#[from] EvalError),
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error("cannot encode the report: {0}")]
    Json(#[from] serde_json::Error),
}

pub fn run(args: &Args) -> Result<(), CalibrateError> {
    let profile = args.profile.load()?;
    let opts = if args.quick {
        CalibrateOptions::quick()
    } else {
        CalibrateOptions::default()
    };
    let start = std::time::Instant::now();
    let report = calibrate(&profile, args.seed, &opts)?;
    println!(
        "profile `{}`, seed {}, {} motions at 1.0 rad/s",
        profile.name, args.seed, opts.n_eval
    );
    print!("{}", report.table());
    println!("({:.1} s)", start.elapsed().as_secs_f64());
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&report)?;
        record::write_atomic(path, text.as_bytes())?;
    }
    Ok(())
}
