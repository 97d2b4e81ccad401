//! `foresight plan`: the paper's functional training motions for an arm, as trajectory CSV
//! files a real robot can execute (and `plan.json`, their summary).

use record::RecordError;
use sim::SimError;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    profile: super::plant::PlantArg,
    /// Robot time of motions to plan (minutes); the paper uses 45.
    #[arg(long, default_value_t = 45.0)]
    minutes: f64,
    /// Seed of the motion generator (the same seed gives the motions `collect` runs).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output folder: `motion_0000.csv`, … and `plan.json`.
    #[arg(long)]
    out: PathBuf,
    /// Also write the motions as `JointTrajectory` messages into a ROS bag, for replay on the
    /// arm: `.mcap` (ROS 2) or `.bag` (ROS 1), on the arm's command topic.
    #[arg(long)]
    bag: Option<PathBuf>,
    /// Pause between motions in the bag (s).
    #[arg(long, default_value_t = 1.0)]
    pause: f64,
}

#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error("--minutes {0} must be positive and at most 600")]
    Minutes(f64),
    #[error(transparent)]
    Ros(#[from] record::ros::RosError),
}

pub fn run(args: &Args) -> Result<(), PlanError> {
    if !(args.minutes > 0.0 && args.minutes <= 600.0) {
        return Err(PlanError::Minutes(args.minutes));
    }
    let profile = args.profile.load()?;
    let plan = sim::plan(&profile, args.minutes, args.seed)?;
    plan.save(&args.out)?;
    if let Some(bag) = &args.bag {
        let ros1 = record::ros::is_ros1_path(bag)?;
        let topics = record::ros::LogTopics::for_robot(&plan.summary.robot, ros1);
        let trajs: Vec<traj::Trajectory> = plan.motions.iter().map(|m| m.traj.clone()).collect();
        record::ros::write_plan(
            bag,
            &topics,
            &trajs,
            record::ros::DEFAULT_START_NS,
            args.pause,
        )?;
        println!(
            "wrote {} JointTrajectory messages on {} to {}",
            trajs.len(),
            topics.commands,
            bag.display()
        );
    }
    let s = &plan.summary;
    let speeds: Vec<String> = s
        .speeds
        .iter()
        .map(|(v, n)| format!("{n} at {v} rad/s"))
        .collect();
    println!(
        "planned {} motions for {} ({:.1} min; {}), within the limits with a {:.0} % margin, \
         into {}",
        s.count,
        s.robot,
        s.total_s / 60.0,
        speeds.join(", "),
        100.0 * s.limit_margin,
        args.out.display()
    );
    Ok(())
}
