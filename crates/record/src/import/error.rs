//! [`ImportError`]: why a log did not become a dataset. Every variant about a message names
//! the file, the topic, the time (ns since the Unix epoch, or s in a CSV) and the field.

use std::path::PathBuf;

use crate::ros::RosError;
use crate::RecordError;

/// Everything that can go wrong while importing a log.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ImportError {
    /// The log could not be opened or read, a message did not decode, a topic is missing,
    /// empty or of the wrong type, or the file is truncated.
    #[error(transparent)]
    Log(#[from] RosError),

    /// The dataset could not be built or written.
    #[error(transparent)]
    Dataset(#[from] RecordError),

    /// A message lacks one of the robot's joints (a message that carries none of them is
    /// taken to be another publisher's and skipped).
    #[error("{path}: topic {topic:?}{at}: joint {joint:?} is missing (the message has {found})",
            path = .path.display(), at = at(*.time_ns), found = .found.join(", "))]
    MissingJoint {
        path: PathBuf,
        topic: String,
        /// `None` when no message of the topic carried any of the robot's joints.
        time_ns: Option<i64>,
        joint: String,
        found: Vec<String>,
    },

    /// Time goes backwards on a topic.
    #[error("{path}: topic {topic:?} at t={time_ns} ns: {field} goes back {back_ns} ns \
             from the message before", path = .path.display())]
    NonMonotonic {
        path: PathBuf,
        topic: String,
        time_ns: i64,
        field: String,
        back_ns: i64,
    },

    /// A gap between two messages, inside a recording, longer than the allowed limit.
    #[error("{path}: topic {topic:?} at t={time_ns} ns: {field}: no message for {gap_s:.4} s \
             (limit {limit_s} s)", path = .path.display())]
    Gap {
        path: PathBuf,
        topic: String,
        time_ns: i64,
        field: String,
        gap_s: f64,
        limit_s: f64,
    },

    /// A NaN or infinite value.
    #[error("{path}: topic {topic:?} at t={time_ns} ns: {field} is {value}", path = .path.display())]
    NonFinite {
        path: PathBuf,
        topic: String,
        time_ns: i64,
        field: String,
        value: f64,
    },

    /// A message is inconsistent (array lengths, point times).
    #[error("{path}: topic {topic:?} at t={time_ns} ns: {field}: {detail}", path = .path.display())]
    BadField {
        path: PathBuf,
        topic: String,
        time_ns: i64,
        field: String,
        detail: String,
    },

    /// A recording's trajectories could not be built (its spline derivatives).
    #[error("trajectory {index} at t={time_ns} ns: {source}")]
    Recording {
        index: usize,
        time_ns: i64,
        #[source]
        source: traj::TrajError,
    },

    /// The log has no topic of a kind the import needs, or several where one must be chosen.
    #[error("{path}: {detail}", path = .path.display())]
    Topics { path: PathBuf, detail: String },

    /// A CSV file is malformed.
    #[error("{path}: line {line}, {field}: {detail}", path = .path.display())]
    Csv {
        path: PathBuf,
        line: usize,
        field: String,
        detail: String,
    },

    /// The options are unusable (a non-positive rate, joints without limits, ...).
    #[error("import option {option}: {detail}")]
    Option {
        option: &'static str,
        detail: String,
    },

    /// Nothing in the log became a recording; the reasons are listed.
    #[error("{path}: no recording could be cut from the log: {}", .reasons.join("; "),
            path = .path.display())]
    NoRecordings { path: PathBuf, reasons: Vec<String> },
}

fn at(time_ns: Option<i64>) -> String {
    time_ns.map_or_else(String::new, |t| format!(" at t={t} ns"))
}
