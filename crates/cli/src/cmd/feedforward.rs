//! `foresight feedforward`: desired trajectory CSV in, feed-forward command CSV out.
//!
//! The CSV format is `traj::csv` (both directions; the input's time base is kept). In the
//! output, `_pos`/`_vel`/`_acc` are the commands θf, θ̇f, θ̈f. The learned correction is
//! advanced by the model's lead (`deploy::advance_correction`, set by `foresight tune`), and
//! commands are smoothed
//! (Savitzky–Golay, window 21, order 3: the paper's smoothing, with cubic end fits), blended
//! onto the goal over the model's goal blend (the arm's, from its profile), given the
//! acceleration matching the velocity command (`deploy::match_acceleration`), and checked
//! against the joint limits recorded in the model file (or `--urdf`'s). An output in which
//! more than `--max-clamp` of the values had to be clamped is refused unless `--allow-clamp`
//! is given. `--raw` skips the lead, the filter, the goal blend, the matching acceleration
//! (`_acc` is then θ̈d) and the clamping, and says so; a raw command outside the joint limits is refused,
//! since nothing Foresight writes for a robot leaves them.

use deploy::{feedforward, feedforward_raw, DeployError, ModelFile, Net};
use record::RecordError;
use robot::JointLimit;
use std::path::PathBuf;
use traj::csv::CsvError;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Trained inverse model (.safetensors).
    #[arg(long)]
    model: PathBuf,
    /// Desired trajectory CSV.
    #[arg(long = "in")]
    input: PathBuf,
    /// Output command CSV.
    #[arg(long)]
    out: PathBuf,
    /// Joint limits from this URDF instead of the model file's (with --base and --tip).
    #[arg(long, requires_all = ["base", "tip"])]
    urdf: Option<PathBuf>,
    /// Base link of the chain in --urdf.
    #[arg(long)]
    base: Option<String>,
    /// Tip link of the chain in --urdf.
    #[arg(long)]
    tip: Option<String>,
    /// Raw model output: no lead, no Savitzky–Golay filter, no goal blend, no matching
    /// acceleration, no clamping (a value outside the joint limits is refused).
    #[arg(long)]
    raw: bool,
    /// Write the output even when more than --max-clamp of the values were clamped.
    #[arg(long)]
    allow_clamp: bool,
    /// Largest fraction of clamped values accepted without --allow-clamp.
    #[arg(long, default_value_t = 0.01)]
    max_clamp: f64,
}

#[derive(Debug, thiserror::Error)]
pub enum FeedforwardCmdError {
    #[error(transparent)]
    Deploy(#[from] DeployError),
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error(transparent)]
    Csv(#[from] CsvError),
    #[error(transparent)]
    Robot(#[from] robot::RobotError),
    #[error("--out {0} is the input file")]
    OutIsInput(PathBuf),
    #[error("the URDF chain's joints {urdf:?} are not the model's {model:?}")]
    Joints {
        model: Vec<String>,
        urdf: Vec<String>,
    },
    #[error(
        "{clamped} of {values} command values ({:.1} %) had to be clamped to the joint limits; \
         the commands would not be what the model learned. Nothing written; pass --allow-clamp \
         to write them anyway",
        100.0 * *clamped as f64 / *values as f64
    )]
    Clamped { clamped: usize, values: usize },
}

/// The limits to apply: `--urdf`'s chain, or the model file's.
fn limits(args: &Args, model: &ModelFile) -> Result<Vec<JointLimit>, FeedforwardCmdError> {
    let (Some(urdf), Some(base), Some(tip)) = (&args.urdf, &args.base, &args.tip) else {
        return Ok(model.robot.limits.clone());
    };
    let arm = robot::Model::from_urdf_file(urdf, base, tip)?;
    if arm.joint_names() != model.joints.as_slice() {
        return Err(FeedforwardCmdError::Joints {
            model: model.joints.clone(),
            urdf: arm.joint_names().to_vec(),
        });
    }
    Ok(arm.limits().to_vec())
}

pub fn run(args: &Args) -> Result<(), FeedforwardCmdError> {
    if args.out == args.input {
        return Err(FeedforwardCmdError::OutIsInput(args.out.clone()));
    }
    record::check_target(&args.out)?;
    let model = ModelFile::load(&args.model)?;
    let unstable = model.unstable_lti_pairs();
    if unstable > 0 {
        eprintln!(
            "WARNING: {}: {unstable} LTI filter pair(s) have a pole on or outside the unit \
             circle; the commands can grow along a long trajectory. Check the output, or retrain.",
            args.model.display()
        );
    }
    let net = Net::new(&model)?;
    let desired = traj::csv::read(&args.input)?;
    let cmd = if args.raw {
        eprintln!(
            "feedforward: --raw: no lead, no Savitzky-Golay filter, no goal blend, no matching \
             acceleration and no clamping; a value outside the joint limits is refused"
        );
        feedforward_raw(&net, &desired.traj, &limits(args, &model)?)?
    } else {
        let (cmd, report) = feedforward(&net, &desired.traj, &limits(args, &model)?)?;
        eprintln!(
            "feedforward: Savitzky-Golay window {}, order {}; {} values clamped to joint limits",
            report.filter_window,
            deploy::SAVGOL_ORDER,
            report.total()
        );
        for (j, name) in report.joints.iter().enumerate() {
            let (p, v, a) = (
                report.pos_clamped[j],
                report.vel_clamped[j],
                report.acc_clamped[j],
            );
            if p + v + a > 0 {
                eprintln!("  {name}: {p} positions, {v} velocities, {a} accelerations clamped");
            }
        }
        let tail = cmd.len() - desired.traj.len();
        if tail > 0 {
            eprintln!(
                "feedforward: the model's command tail: {tail} commands past the desired end, \
                 taking the learned correction away at the goal"
            );
        }
        if report.fraction(cmd.len()) > args.max_clamp && !args.allow_clamp {
            return Err(FeedforwardCmdError::Clamped {
                clamped: report.total(),
                values: 3 * cmd.len() * cmd.dof(),
            });
        }
        cmd
    };
    record::write_atomic_with(&args.out, |w| traj::csv::write(w, &cmd, desired.t0))?;
    println!(
        "wrote {} commands for {} joints to {}",
        cmd.len(),
        cmd.dof(),
        args.out.display()
    );
    Ok(())
}
