//! `foresight collect`: generate the training motions (functional by default, or a mix of
//! motion kinds with `--kinds`), execute them on the simulated arm and write a dataset file
//! (`.fsd`, see the README's "Dataset format").
//! Deterministic for a seed, whatever the number of threads.

use crate::progress::Bars;
use record::RecordError;
use sim::{Mode, SimError};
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
    #[command(flatten)]
    profile: super::plant::PlantArg,
    /// Inner controller: position, position_w_id or torque.
    #[arg(long, default_value = "position_w_id")]
    mode: String,
    /// Payload at the gripper (kg).
    #[arg(long, default_value_t = 0.0)]
    payload: f64,
    /// Also write the log a real arm's recorder would hold: `.mcap` (ROS 2) or `.bag` (ROS 1)
    /// with JointState and a controller state at --bag-hz, and the commanded trajectories.
    #[arg(long)]
    bag: Option<PathBuf>,
    /// Sensor rate of the --bag log (Hz): divides the control rate, a multiple of the record
    /// rate (Baxter and Sawyer publish joint states at 100 Hz).
    #[arg(long, default_value_t = 100)]
    bag_hz: u32,
    /// Motion kinds and their shares of robot time, e.g. `functional=0.6,sines=0.1,long=0.1,
    /// holds=0.1,line=0.1` (kinds: functional, sines, long, holds, line, slow, fast).
    #[arg(long, default_value = "functional=1")]
    kinds: String,
    /// Send this model's feed-forward commands for each motion instead of the motion itself:
    /// the logs of a learned feed-forward running on the arm (for `train --payload-head
    /// --refine`).
    #[arg(long, conflicts_with = "bag")]
    model: Option<PathBuf>,
}

#[derive(Debug, thiserror::Error)]
pub enum CollectError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error(transparent)]
    Mode(#[from] UnknownMode),
    #[error(transparent)]
    Log(#[from] super::import::LogError),
    #[error("--kinds: {0}")]
    Kinds(#[from] traj::MixError),
    #[error("--model {}: {source}", path.display())]
    Model {
        path: PathBuf,
        source: deploy::DeployError,
    },
    #[error("--model {}: {source}", path.display())]
    Runs {
        path: PathBuf,
        source: Box<eval::EvalError>,
    },
    #[error(transparent)]
    Trajectory(#[from] traj::TrajError),
}

/// A `--mode` that names no inner controller.
#[derive(Debug, thiserror::Error)]
#[error("--mode `{0}` is not one of position, position_w_id, torque")]
pub struct UnknownMode(String);

/// `--mode`: the inner controller, by name.
pub fn parse_mode(name: &str) -> Result<Mode, UnknownMode> {
    Mode::from_name(name).ok_or_else(|| UnknownMode(name.to_string()))
}

pub fn run(args: &Args) -> Result<(), CollectError> {
    let mode = parse_mode(&args.mode)?;
    let mix: traj::Mix = args.kinds.parse()?;
    let profile = args.profile.load()?;
    let start = Instant::now();
    let bars = Bars::new();
    let bar = bars.counter("collect", 0);
    record::check_target(&args.out)?;
    let every = (args.bag.as_ref())
        .map(|bag| super::import::log_every(bag, &profile, args.bag_hz))
        .transpose()?;
    let progress = |done, total| {
        bar.set_progress(done, total);
    };
    let (minutes, seed, payload) = (args.minutes, args.seed, args.payload);
    let model = (args.model.as_deref())
        .map(|path| {
            let in_model = |source| CollectError::Model {
                path: path.to_path_buf(),
                source,
            };
            deploy::Net::new(&deploy::ModelFile::load(path).map_err(in_model)?).map_err(in_model)
        })
        .transpose()?;
    let (data, sensed) = match (every, &model) {
        (_, Some(net)) => {
            let arm = profile.model()?;
            let motions =
                traj::mixed_training_set(&arm, &profile.gen_config(), &mix, minutes, seed)?;
            let run = (mode, payload, seed);
            let data =
                eval::own_runs(&profile, net, &motions, run, progress).map_err(|source| {
                    CollectError::Runs {
                        path: args.model.clone().unwrap_or_default(),
                        source: Box::new(source),
                    }
                })?;
            (data, vec![])
        }
        (None, None) => (
            sim::mixed_dataset(&profile, &mix, minutes, seed, mode, payload, progress)?,
            vec![],
        ),
        (Some(n), None) => {
            sim::dataset_with_sensor(&profile, &mix, minutes, seed, mode, payload, n, progress)?
        }
    };
    bar.finish();
    data.save(&args.out)?;
    if let Some(bag) = &args.bag {
        let t = super::import::write_log(bag, &data, &sensed)?;
        let (js, cmd, st) = (&t.joint_states, &t.commands, &t.controller_state);
        println!(
            "wrote {}: JointState on {js}, commands on {cmd}, state on {st}",
            bag.display()
        );
    }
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
