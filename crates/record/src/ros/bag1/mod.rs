//! ROS 1 bag format v2.0 (`.bag`): reader and writer.
//!
//! Hand-written: the `rosbag` crate (0.6) panics on truncated or unindexed bags and
//! cannot write (see BENCHMARKS.md, "ROS log crates"); the record format is small.

mod read;
mod record;
mod write;

pub(crate) use read::{Bag1, Bag1Iter};
pub use write::write_bag1;
