//! What one executed trajectory leaves behind, and the dataset of many.

use crate::goal_blend::GoalBlend;
use robot::JointLimit;
use serde::{Deserialize, Serialize};
use traj::Trajectory;

/// One executed trajectory, sampled at the command rate (20 Hz for Baxter).
///
/// `desired` has T samples; `command` as many, or more by a command tail
/// ([`crate::GoalBlend::tail_s`]: learned commands that go on past the desired end). `achieved`
/// starts at the same instant and runs on past the desired end while the arm settles, so it has
/// at least as many samples as `command`; its first T rows are aligned with `desired`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Recording {
    /// What the arm was asked to do: θd, θ̇d, θ̈d.
    pub desired: Trajectory,
    /// What was sent to the inner controller (equal to `desired` for the plain baseline).
    pub command: Trajectory,
    /// What the sensors reported: θa, θ̇a, and θ̈a from a cubic spline through θ̇a.
    pub achieved: Trajectory,
    /// Payload at the gripper (kg); 0 for none.
    pub payload_kg: f64,
    /// Maximum joint speed the trajectory was parameterised for (rad/s).
    pub speed: f64,
    /// Time after the desired end until the arm settled at the final point (s).
    pub extra_s: f64,
}

/// Where a dataset came from: enough to reproduce it and to refuse a mismatched one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DatasetMeta {
    /// Format version of the dataset file.
    pub version: u32,
    /// Robot name, e.g. `baxter_left`.
    pub robot: String,
    /// Sample period of every recording (s).
    pub dt: f64,
    /// Joint names, in column order.
    pub joints: Vec<String>,
    /// The robot's limits, one per joint in column order (copied into every model trained on
    /// the data, so feed-forward knows them without the robot model).
    pub limits: Vec<JointLimit>,
    /// Name of the plant profile the data was simulated with (or `real` for robot logs).
    pub profile: String,
    /// Seed of the trajectory generator and the plant noise.
    pub seed: u64,
    /// Inner controller mode the data was recorded with, e.g. `position_w_id`.
    pub mode: String,
    /// How feed-forward commands for this arm end ([`GoalBlend`], from the plant profile;
    /// robot logs get the default). Left out of the file when it is the default.
    #[serde(default, skip_serializing_if = "GoalBlend::is_default")]
    pub goal_blend: GoalBlend,
}

/// Many recordings from one robot, one profile and one seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Dataset {
    /// Provenance.
    pub meta: DatasetMeta,
    /// The executed trajectories, in generation order.
    pub records: Vec<Recording>,
}
