//! The data contract of Foresight: what crosses from the arm (simulated or real) to training.
//!
//! - [`Recording`]: one executed trajectory, desired / command / achieved at the command rate;
//! - [`Dataset`] with its [`DatasetMeta`]: many recordings from one robot, stored as a `.fsd`
//!   file ([`fsd`]), a safetensors file any safetensors reader opens;
//! - [`write_atomic`] / [`write_atomic_with`]: the one writer every Foresight file goes
//!   through (temporary file in the target's folder, fsync, rename; never a half-written
//!   file, never a FIFO or device replaced);
//! - [`tensors`]: the safetensors helpers shared with the model file (`deploy`): one
//!   metadata entry (so equal contents give equal bytes), typed little-endian reads, and a
//!   file-kind check that names what a file is when it is not what was expected;
//! - [`ros`]: robot logs in and out: ROS 1 bags and ROS 2 rosbag2 (MCAP, sqlite3);
//! - [`import`]: a robot's log (ROS bag or CSV) into a dataset.

mod atomic;
mod error;
mod export;
pub mod fsd;
pub mod goal_blend;
pub mod import;
mod recording;
pub mod ros;
pub mod settle;
pub mod tensors;

pub use atomic::{check_target, remove_stale_temporaries, write_atomic, write_atomic_with};
pub use error::RecordError;
pub use export::write_samples;
pub use fsd::DATASET_VERSION;
pub use goal_blend::{BadGoalBlend, GoalBlend};
pub use recording::{Dataset, DatasetMeta, Recording};
