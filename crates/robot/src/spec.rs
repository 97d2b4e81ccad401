//! Foresight's own robot description: a URDF-like list of links and joints, read from TOML.
//!
//! The built-in arms are stored in this format (`models/baxter_left.toml`,
//! `models/sawyer_right.toml`), and the URDF loader translates a URDF into it, so one builder
//! makes every [`crate::Model`].
//! Units: m, rad, kg, kg m², rad/s, N m, rad/s². `rpy` is URDF's fixed-axis roll-pitch-yaw.

use serde::{Deserialize, Serialize};

/// A robot: a tree of links joined by joints, and the chain to extract from it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    pub name: String,
    /// Fixed base link of the chain.
    pub base: String,
    /// Last link of the chain; its frame is the end-effector frame.
    pub tip: String,
    #[serde(rename = "link")]
    pub links: Vec<LinkSpec>,
    #[serde(rename = "joint")]
    pub joints: Vec<JointSpec>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    pub name: String,
    /// Absent: a massless link.
    #[serde(default)]
    pub inertial: Option<InertialSpec>,
}

/// URDF `<inertial>`: mass, COM frame in the link frame, tensor about the COM in that frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InertialSpec {
    pub mass: f64,
    #[serde(default)]
    pub xyz: [f64; 3],
    #[serde(default)]
    pub rpy: [f64; 3],
    /// `[ixx, ixy, ixz, iyy, iyz, izz]`
    pub inertia: [f64; 6],
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointKind {
    Revolute,
    /// A revolute joint without position limits.
    Continuous,
    Fixed,
    Prismatic,
    Floating,
    Planar,
    Spherical,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    pub name: String,
    #[serde(rename = "type")]
    pub kind: JointKind,
    pub parent: String,
    pub child: String,
    /// Joint frame in the parent link frame.
    #[serde(default)]
    pub xyz: [f64; 3],
    #[serde(default)]
    pub rpy: [f64; 3],
    /// Rotation axis in the joint frame (URDF's default is x).
    #[serde(default = "default_axis")]
    pub axis: [f64; 3],
    #[serde(default)]
    pub limit: Option<LimitSpec>,
}

/// rad, rad, rad/s, N m, rad/s². A continuous joint ignores `lower` and `upper`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitSpec {
    #[serde(default)]
    pub lower: f64,
    #[serde(default)]
    pub upper: f64,
    #[serde(default)]
    pub velocity: f64,
    #[serde(default)]
    pub effort: f64,
    /// Where the robot's documentation gives one (URDF only from version 1.2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration: Option<f64>,
}

fn default_axis() -> [f64; 3] {
    [1.0, 0.0, 0.0]
}

impl RobotSpec {
    /// Parses the TOML form; `origin` names the source in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<RobotSpec, crate::RobotError> {
        toml::from_str(text).map_err(|e| crate::RobotError::Spec {
            origin: origin.to_string(),
            message: e.to_string(),
        })
    }
}
