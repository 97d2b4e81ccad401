//! Read and write robot logs: ROS 1 bags and ROS 2 rosbag2 (MCAP, sqlite3).
//!
//! # Reading
//! ```no_run
//! use record::ros::{self, JointState};
//! let log = ros::open("run_42/")?;                 // .bag, .mcap, .db3 or rosbag2 folder
//! for t in log.list()? {
//!     println!("{} {} {} msgs {:?} Hz", t.topic, t.msg_type, t.count, t.rate_hz);
//! }
//! let states = log.read::<JointState>("/joint_states")?;   // typed, strict
//! for m in log.messages(&["/joint_states", "/arm_controller/command"])? {
//!     let m = m?;                                   // Message { topic, log_time_ns, msg }
//!     println!("{} {:?}", m.log_time_ns, m.msg.kind());
//! }
//! # Ok::<(), ros::RosError>(())
//! ```
//!
//! Decoded types: `sensor_msgs/JointState`, `trajectory_msgs/JointTrajectory`,
//! `control_msgs/FollowJointTrajectoryActionGoal` (ROS 1) and
//! `control_msgs/JointTrajectoryControllerState` in its classic (ROS 1, humble) and
//! jazzy layouts. Other topics are listed but not decoded.
//!
//! # Writing
//! [`write_mcap`] (ROS 2, CDR, zstd chunks) and [`write_bag1`] (ROS 1, uncompressed
//! chunks) embed the full message definitions (and ROS 1 md5sums), so `ros2 bag`,
//! `rosbag` and Python `rosbags` read them. Both write through [`crate::write_atomic_with`].
//! [`write_execution_log`] writes what a real arm's recorder holds for executed trajectories
//! (commands, JointState, controller state), [`write_plan`] planned motions to replay.
//!
//! # What is hand-written and why
//! * Containers: MCAP uses the `mcap` crate (Foxglove's official one, kept current,
//!   hardened against corrupt lengths); `.db3` uses `rusqlite`. The ROS 1 bag format
//!   is hand-written (`bag1`): the `rosbag` crate panics on truncated or unindexed bags
//!   (`&data[start..index_pos]` with `index_pos = 0`) and cannot write.
//! * Message bodies (`codec`): hand-written. `cdr` 0.2.4 decodes these types
//!   correctly but sizes its buffer from the untrusted string length before reading
//!   (one flipped byte can allocate and zero up to 4 GiB) and is unmaintained;
//!   `rosbags-rs` aligns CDR fields from the start of the buffer instead of after the
//!   4-byte encapsulation header, so every `float64` after an odd 4-byte offset is
//!   read from the wrong bytes, and it decodes none of these types; `ros2_message`
//!   aligns `float64` to 4 and panics on any `duration`. No crate does ROS 1
//!   serialization. See BENCHMARKS.md, "ROS log crates", for the measurements.
//!
//! # Robustness
//! No input bytes make this module panic: every length is checked against the bytes
//! present before use or allocation, decompression output is capped, and damage is
//! reported as a [`RosError`] naming the file, topic, log time and field.

mod arm_log;
mod bag1;
mod codec;
mod defs;
mod error;
pub mod interp;
mod log;
mod msgs;
mod output;
mod rosbag2;
mod source;
mod storage;
mod time;

pub use arm_log::{
    is_ros1_path, write_execution_log, write_plan, Executed, LogTopics, DEFAULT_START_NS,
    LOG_DELAY_NS,
};
pub use bag1::write_bag1;
pub use error::{DecodeError, DecodeErrorKind, Encoding, RosError};
pub use log::{open, Log, LogFormat, Message, Messages, Stamped, TopicInfo};
pub use msgs::{
    ControllerStateJazzy, FollowJointTrajectoryActionGoal, FollowJointTrajectoryGoal, GoalId,
    JointState, JointTolerance, JointTrajectory, JointTrajectoryControllerState,
    JointTrajectoryPoint, MsgKind, MultiDofJointTrajectoryPoint, RosMessage, RosMsg, StateLayout,
    Transform, Twist,
};
pub use rosbag2::{write_mcap, Storage};
pub use time::{Duration, Header, Time};
