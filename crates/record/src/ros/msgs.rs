//! The decoded message types, the [`RosMsg`] sum type and the [`MsgKind`] tag.
//!
//! Units follow the ROS conventions: positions in rad (revolute) or m (prismatic),
//! velocities in rad/s or m/s, accelerations in rad/s² or m/s², efforts in N·m or N.
//! Per-joint arrays are parallel to the message's own name list; the joint order may
//! change from one message to the next, so always look joints up by name
//! ([`JointState::index_of`], [`JointTrajectory::index_of`]).

use super::time::{Duration, Header, Time};

/// `sensor_msgs/JointState`: measured joint state at `header.stamp`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointState {
    pub header: Header,
    /// Joint names; `position`, `velocity` and `effort` are parallel to it or empty.
    pub name: Vec<String>,
    /// Joint positions (rad or m).
    pub position: Vec<f64>,
    /// Joint velocities (rad/s or m/s); often empty.
    pub velocity: Vec<f64>,
    /// Joint efforts (N·m or N); often empty.
    pub effort: Vec<f64>,
}

impl JointState {
    /// Index of `joint` in [`name`](Self::name) (and so in the value arrays).
    pub fn index_of(&self, joint: &str) -> Option<usize> {
        self.name.iter().position(|n| n == joint)
    }
}

/// `trajectory_msgs/JointTrajectoryPoint`: one waypoint, values parallel to the
/// trajectory's `joint_names`; each array may be empty.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointTrajectoryPoint {
    /// Positions (rad or m).
    pub positions: Vec<f64>,
    /// Velocities (rad/s or m/s).
    pub velocities: Vec<f64>,
    /// Accelerations (rad/s² or m/s²).
    pub accelerations: Vec<f64>,
    /// Efforts (N·m or N).
    pub effort: Vec<f64>,
    /// Time of this point relative to the trajectory start (`header.stamp`).
    pub time_from_start: Duration,
}

/// `trajectory_msgs/JointTrajectory`: a commanded trajectory.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointTrajectory {
    /// `stamp` is the trajectory start time; zero means "start now".
    pub header: Header,
    pub joint_names: Vec<String>,
    pub points: Vec<JointTrajectoryPoint>,
}

impl JointTrajectory {
    /// Index of `joint` in [`joint_names`](Self::joint_names) (and so in each point).
    pub fn index_of(&self, joint: &str) -> Option<usize> {
        self.joint_names.iter().position(|n| n == joint)
    }
}

/// `control_msgs/JointTolerance` as in ROS 1 (noetic): no `effort` field.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointTolerance {
    pub name: String,
    /// Position tolerance (rad or m); 0 = default, -1 = no limit.
    pub position: f64,
    /// Velocity tolerance (rad/s or m/s).
    pub velocity: f64,
    /// Acceleration tolerance (rad/s² or m/s²).
    pub acceleration: f64,
}

/// `actionlib_msgs/GoalID`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct GoalId {
    pub stamp: Time,
    pub id: String,
}

/// `control_msgs/FollowJointTrajectoryGoal` (ROS 1).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FollowJointTrajectoryGoal {
    pub trajectory: JointTrajectory,
    pub path_tolerance: Vec<JointTolerance>,
    pub goal_tolerance: Vec<JointTolerance>,
    /// Extra time allowed after the last point to reach `goal_tolerance`.
    pub goal_time_tolerance: Duration,
}

/// `control_msgs/FollowJointTrajectoryActionGoal` (ROS 1 actionlib goal topic).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FollowJointTrajectoryActionGoal {
    pub header: Header,
    pub goal_id: GoalId,
    pub goal: FollowJointTrajectoryGoal,
}

/// `geometry_msgs/Transform`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Transform {
    /// Translation x, y, z (m).
    pub translation: [f64; 3],
    /// Rotation quaternion x, y, z, w.
    pub rotation: [f64; 4],
}

/// `geometry_msgs/Twist`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Twist {
    /// Linear part x, y, z (m/s, or m/s² as an acceleration).
    pub linear: [f64; 3],
    /// Angular part x, y, z (rad/s, or rad/s² as an acceleration).
    pub angular: [f64; 3],
}

/// `trajectory_msgs/MultiDOFJointTrajectoryPoint`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MultiDofJointTrajectoryPoint {
    pub transforms: Vec<Transform>,
    pub velocities: Vec<Twist>,
    pub accelerations: Vec<Twist>,
    pub time_from_start: Duration,
}

/// Which field list a `control_msgs/JointTrajectoryControllerState` uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StateLayout {
    /// ROS 1 and ROS 2 up to humble (control_msgs ≤ 4): `desired, actual, error`.
    Classic,
    /// ROS 2 jazzy and later (control_msgs ≥ 5): `reference, feedback, error, output,
    /// desired, actual` and the `multi_dof_*` fields.
    Jazzy,
}

/// The extra fields of the jazzy layout of `JointTrajectoryControllerState`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ControllerStateJazzy {
    /// Set point (replaces the deprecated `desired`).
    pub reference: JointTrajectoryPoint,
    /// Measured value (replaces the deprecated `actual`).
    pub feedback: JointTrajectoryPoint,
    /// Controller output (command sent to the hardware).
    pub output: JointTrajectoryPoint,
    pub multi_dof_joint_names: Vec<String>,
    pub multi_dof_reference: MultiDofJointTrajectoryPoint,
    pub multi_dof_feedback: MultiDofJointTrajectoryPoint,
    pub multi_dof_error: MultiDofJointTrajectoryPoint,
    pub multi_dof_output: MultiDofJointTrajectoryPoint,
    pub multi_dof_desired: MultiDofJointTrajectoryPoint,
    pub multi_dof_actual: MultiDofJointTrajectoryPoint,
}

/// `control_msgs/JointTrajectoryControllerState` in either layout.
/// Points are parallel to `joint_names`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointTrajectoryControllerState {
    pub header: Header,
    pub joint_names: Vec<String>,
    /// Classic: the set point. Jazzy: deprecated, often empty (see [`Self::setpoint`]).
    pub desired: JointTrajectoryPoint,
    /// Classic: the measurement. Jazzy: deprecated, often empty (see [`Self::measured`]).
    pub actual: JointTrajectoryPoint,
    /// Set point minus measurement (angles may be wrapped).
    pub error: JointTrajectoryPoint,
    /// `Some` for the jazzy layout, `None` for the classic one.
    pub jazzy: Option<Box<ControllerStateJazzy>>,
}

impl JointTrajectoryControllerState {
    pub fn layout(&self) -> StateLayout {
        if self.jazzy.is_some() {
            StateLayout::Jazzy
        } else {
            StateLayout::Classic
        }
    }

    /// The set point whatever the layout: `reference` (jazzy) or `desired` (classic).
    pub fn setpoint(&self) -> &JointTrajectoryPoint {
        self.jazzy.as_ref().map_or(&self.desired, |j| &j.reference)
    }

    /// The measurement whatever the layout: `feedback` (jazzy) or `actual` (classic).
    pub fn measured(&self) -> &JointTrajectoryPoint {
        self.jazzy.as_ref().map_or(&self.actual, |j| &j.feedback)
    }

    /// Index of `joint` in [`joint_names`](Self::joint_names).
    pub fn index_of(&self, joint: &str) -> Option<usize> {
        self.joint_names.iter().position(|n| n == joint)
    }
}

/// The message types this module decodes and encodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MsgKind {
    JointState,
    JointTrajectory,
    /// ROS 1 only (ROS 2 actions do not publish goals on a topic).
    FollowJointTrajectoryActionGoal,
    JointTrajectoryControllerState,
}

impl MsgKind {
    pub const ALL: [MsgKind; 4] = [
        Self::JointState,
        Self::JointTrajectory,
        Self::FollowJointTrajectoryActionGoal,
        Self::JointTrajectoryControllerState,
    ];

    /// Recognise a ROS 1 (`pkg/Type`) or ROS 2 (`pkg/msg/Type`) type name.
    pub fn from_type_name(name: &str) -> Option<Self> {
        let short = name.replacen("/msg/", "/", 1);
        Self::ALL.into_iter().find(|k| k.ros1_name() == short)
    }

    /// ROS 1 type name, e.g. `sensor_msgs/JointState`.
    pub fn ros1_name(self) -> &'static str {
        match self {
            Self::JointState => "sensor_msgs/JointState",
            Self::JointTrajectory => "trajectory_msgs/JointTrajectory",
            Self::FollowJointTrajectoryActionGoal => "control_msgs/FollowJointTrajectoryActionGoal",
            Self::JointTrajectoryControllerState => "control_msgs/JointTrajectoryControllerState",
        }
    }

    /// ROS 2 type name, e.g. `sensor_msgs/msg/JointState`.
    pub fn ros2_name(self) -> &'static str {
        match self {
            Self::JointState => "sensor_msgs/msg/JointState",
            Self::JointTrajectory => "trajectory_msgs/msg/JointTrajectory",
            Self::FollowJointTrajectoryActionGoal => {
                "control_msgs/msg/FollowJointTrajectoryActionGoal"
            }
            Self::JointTrajectoryControllerState => {
                "control_msgs/msg/JointTrajectoryControllerState"
            }
        }
    }
}

/// One decoded message of any supported type.
#[derive(Clone, Debug, PartialEq)]
pub enum RosMsg {
    JointState(JointState),
    JointTrajectory(JointTrajectory),
    FollowJointTrajectoryActionGoal(Box<FollowJointTrajectoryActionGoal>),
    JointTrajectoryControllerState(Box<JointTrajectoryControllerState>),
}

impl RosMsg {
    pub fn kind(&self) -> MsgKind {
        match self {
            Self::JointState(_) => MsgKind::JointState,
            Self::JointTrajectory(_) => MsgKind::JointTrajectory,
            Self::FollowJointTrajectoryActionGoal(_) => MsgKind::FollowJointTrajectoryActionGoal,
            Self::JointTrajectoryControllerState(_) => MsgKind::JointTrajectoryControllerState,
        }
    }

    /// The message header.
    pub fn header(&self) -> &Header {
        match self {
            Self::JointState(m) => &m.header,
            Self::JointTrajectory(m) => &m.header,
            Self::FollowJointTrajectoryActionGoal(m) => &m.header,
            Self::JointTrajectoryControllerState(m) => &m.header,
        }
    }
}

/// A concrete message type that can be pulled out of a [`RosMsg`]
/// (used by [`Log::read`](super::Log::read)).
pub trait RosMessage: Sized {
    const KIND: MsgKind;
    fn from_msg(msg: RosMsg) -> Option<Self>;
    fn into_msg(self) -> RosMsg;
}

macro_rules! impl_ros_message {
    ($t:ident, boxed) => {
        impl RosMessage for $t {
            const KIND: MsgKind = MsgKind::$t;
            fn from_msg(msg: RosMsg) -> Option<Self> {
                if let RosMsg::$t(m) = msg {
                    Some(*m)
                } else {
                    None
                }
            }
            fn into_msg(self) -> RosMsg {
                RosMsg::$t(Box::new(self))
            }
        }
    };
    ($t:ident) => {
        impl RosMessage for $t {
            const KIND: MsgKind = MsgKind::$t;
            fn from_msg(msg: RosMsg) -> Option<Self> {
                if let RosMsg::$t(m) = msg {
                    Some(m)
                } else {
                    None
                }
            }
            fn into_msg(self) -> RosMsg {
                RosMsg::$t(self)
            }
        }
    };
}

impl_ros_message!(JointState);
impl_ros_message!(JointTrajectory);
impl_ros_message!(FollowJointTrajectoryActionGoal, boxed);
impl_ros_message!(JointTrajectoryControllerState, boxed);
