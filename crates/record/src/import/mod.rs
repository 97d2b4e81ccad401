//! Robot logs into datasets: [`import`] turns a ROS bag or a CSV file into a
//! [`Dataset`] for one arm, with `profile = "real"`.
//!
//! # Sources
//! - **Commands plus feedback**: `trajectory_msgs/JointTrajectory` on a topic, or the ROS 1
//!   trajectory action's goal topic (`control_msgs/FollowJointTrajectoryActionGoal`, as Baxter
//!   and Sawyer log it), with `sensor_msgs/JointState` feedback.
//! - **A JointTrajectoryController state topic** (`control_msgs/JointTrajectoryControllerState`,
//!   classic or jazzy layout): the reference and the feedback on one topic. With a command
//!   topic as well, the commands cut the recordings and give the desired trajectory.
//! - **CSV**: the sample table of [`Dataset::export_csv`](crate::Dataset::export_csv) (see
//!   [`csv`] for the layout).
//!
//! # How a log becomes recordings
//! - **Joints** are picked by name, in the arm's order, from messages that carry more joints
//!   in any order. A message that carries none of the arm's joints is another publisher's
//!   (a gripper on `/joint_states`) and is skipped; one that carries some but not all is an
//!   error naming the joint, the topic and the time.
//! - **Time** is `header.stamp` (a zero trajectory stamp means "start on receipt": the log
//!   time); [`ImportOptions::log_time`] uses the log (receive) time of every message instead.
//! - **One recording per command trajectory**, on the arm's grid `t_k = start + k dt`
//!   (`dt = 1 / record_hz`) from its first point. The desired trajectory is the commanded one
//!   sampled on that grid ([`crate::ros::interp`]); the command is the same (a log holds only
//!   what was sent). Feedback is resampled onto the grid by linear interpolation between the
//!   two messages around each grid time, whatever rate it was logged at (100 Hz to 1 kHz); the
//!   velocity is the message's where every message carries one, else the cubic-spline
//!   derivative of the resampled position; θ̈a is the cubic-spline derivative of θ̇a
//!   ([`traj::spline_derivative_columns`], as the simulator records it).
//! - **Settling**: the achieved trajectory runs on past the desired end until the arm has
//!   settled ([`SettleCriterion`], the simulator's criterion), the settle timeout passes, the next
//!   trajectory starts or the log ends. A trajectory that the next one cuts short before its
//!   desired end, or that the feedback does not cover, is skipped and listed in the
//!   [`ImportReport`].
//! - **Controller state alone**: a recording starts when the reference starts to move (the
//!   message before its first change, or the change itself where the reference jumps faster
//!   than the joint's speed limit allows, i.e. a new trajectory started elsewhere) and its
//!   desired part ends where the reference stops changing.
//!
//! # Bad logs
//! Non-monotonic stamps, a gap inside a recording longer than [`ImportOptions::max_gap_s`],
//! NaN, a wrong message type, an empty topic and a truncated file are typed errors
//! ([`ImportError`]) naming the file, the topic, the time and the field. Duplicated stamps (a
//! message republished) are dropped and counted. Nothing is written here; the caller saves
//! the returned dataset, atomically, only after the whole import succeeded.

mod assemble;
mod commands;
pub mod csv;
mod error;
mod feedback;
mod list;
mod segments;
mod select;
mod settle;
mod window;

pub use crate::settle::SettleCriterion;
pub use error::ImportError;
pub use list::{list, TopicSummary};
pub use select::Source;

use std::path::Path;

use robot::JointLimit;

use crate::goal_blend::GoalBlend;
use crate::recording::{Dataset, DatasetMeta};
use crate::DATASET_VERSION;

/// The arm a log is imported for.
#[derive(Clone, Debug, PartialEq)]
pub struct Arm {
    /// Robot name recorded in the dataset, e.g. `baxter_left`.
    pub robot: String,
    /// Joint names in the arm's (and the dataset's) column order.
    pub joints: Vec<String>,
    /// One limit per joint (copied into the dataset; the speed limits also tell a jump of
    /// the controller reference from motion).
    pub limits: Vec<JointLimit>,
    /// Command and recording rate (Hz); the dataset's sample period is `1 / record_hz`.
    pub record_hz: f64,
}

impl Arm {
    /// Sample period of the dataset (s).
    pub fn dt(&self) -> f64 {
        1.0 / self.record_hz
    }
}

/// How to read a log. `Default` reads the usual topics with Baxter's settle criterion.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportOptions {
    /// JointState topic (default: `/joint_states` if present, else the log's only
    /// JointState topic).
    pub joint_states: Option<String>,
    /// Command topic: JointTrajectory or (ROS 1) FollowJointTrajectoryActionGoal (default: the
    /// log's only topic of those types).
    pub commands: Option<String>,
    /// JointTrajectoryControllerState topic; when given, its feedback is used (default: used
    /// only when the log has no command topic).
    pub controller_state: Option<String>,
    /// Payload at the gripper during the log (kg).
    pub payload_kg: f64,
    /// Use the log (receive) time of every message instead of `header.stamp`.
    pub log_time: bool,
    /// Longest allowed gap between two feedback messages inside a recording (s).
    pub max_gap_s: f64,
    /// When the arm counts as settled after the desired end.
    pub settle: SettleCriterion,
    /// Inner controller mode the log was recorded in, stored in the dataset.
    pub mode: String,
    /// The arm's goal blend, stored in the dataset (default: Baxter's rule).
    pub goal_blend: GoalBlend,
}

impl Default for ImportOptions {
    fn default() -> Self {
        Self {
            joint_states: None,
            commands: None,
            controller_state: None,
            payload_kg: 0.0,
            log_time: false,
            max_gap_s: 0.1,
            settle: SettleCriterion::default(),
            mode: "position_w_id".into(),
            goal_blend: GoalBlend::default(),
        }
    }
}

/// A command trajectory that did not become a recording, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Skipped {
    /// Index of the trajectory (message on the command topic, motion of the controller
    /// state, or CSV recording id).
    pub index: usize,
    /// Its start (ns since the Unix epoch; s from the file's time base for a CSV).
    pub time_ns: i64,
    pub reason: String,
}

/// What an import read and left out.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportReport {
    /// The topics (or file) read.
    pub source: Source,
    /// Trajectories that did not become recordings.
    pub skipped: Vec<Skipped>,
    /// Feedback messages dropped because they repeat the previous message's stamp.
    pub duplicates: usize,
}

/// Import the log at `path` (a ROS 1 `.bag`, a rosbag2 `.mcap`/`.db3` file or folder, or a
/// `.csv` sample table) for `arm`. Returns the dataset (`profile = "real"`, seed 0) and what
/// was left out; fails if no recording could be made.
pub fn import(
    path: &Path,
    arm: &Arm,
    options: &ImportOptions,
) -> Result<(Dataset, ImportReport), ImportError> {
    check(arm, options)?;
    let (records, report) = if csv::is_csv(path) {
        csv::import(path, arm, options)?
    } else {
        let log = crate::ros::open(path)?;
        assemble::import_log(&log, arm, options)?
    };
    if records.is_empty() {
        let reasons = report
            .skipped
            .iter()
            .map(|s| format!("trajectory {} at {}: {}", s.index, s.time_ns, s.reason))
            .collect();
        return Err(ImportError::NoRecordings {
            path: path.to_path_buf(),
            reasons,
        });
    }
    let data = Dataset {
        meta: DatasetMeta {
            version: DATASET_VERSION,
            robot: arm.robot.clone(),
            dt: arm.dt(),
            joints: arm.joints.clone(),
            limits: arm.limits.clone(),
            profile: "real".into(),
            seed: 0,
            mode: options.mode.clone(),
            goal_blend: options.goal_blend.clone(),
        },
        records,
    };
    data.validate()?;
    Ok((data, report))
}

fn check(arm: &Arm, options: &ImportOptions) -> Result<(), ImportError> {
    let bad = |option, detail: String| Err(ImportError::Option { option, detail });
    if !(arm.record_hz.is_finite() && arm.record_hz > 0.0) {
        return bad(
            "record_hz",
            format!("is {}, must be positive", arm.record_hz),
        );
    }
    if arm.joints.is_empty() || arm.limits.len() != arm.joints.len() {
        return bad(
            "joints",
            format!(
                "{} joints with {} limits",
                arm.joints.len(),
                arm.limits.len()
            ),
        );
    }
    if !(options.max_gap_s.is_finite() && options.max_gap_s > 0.0) {
        return bad(
            "max_gap_s",
            format!("is {}, must be positive", options.max_gap_s),
        );
    }
    if !(options.payload_kg.is_finite() && options.payload_kg >= 0.0) {
        return bad(
            "payload_kg",
            format!("is {}, must be ≥ 0", options.payload_kg),
        );
    }
    settle::check(&options.settle)
}
