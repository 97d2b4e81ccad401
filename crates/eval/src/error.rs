//! The error type of the `eval` crate.
//!
//! Every variant names what was being evaluated or written (a method, a field path, a file) and
//! the offending value, so a failed `reproduce` run says exactly where it went wrong.

use std::path::PathBuf;
use thiserror::Error;

/// Errors from running experiments and writing the report.
#[derive(Debug, Error)]
pub enum EvalError {
    /// A number bound for the report is NaN or infinite; nothing is written.
    #[error("results: non-finite value {value} at `{field}`")]
    NonFinite { field: String, value: f64 },
    /// An experiment was asked to run on nothing, or with a meaningless option.
    #[error("{what}: invalid option {value}")]
    InvalidOption { what: &'static str, value: String },
    /// A summary statistic could not be formed (fewer than two values).
    #[error("statistics of {field}: {len} values, at least 2 needed")]
    Stats { field: String, len: usize },
    /// A metric's inputs do not fit (too few achieved samples, other joints).
    #[error("metric {what}: expected {expected}, got {got}")]
    Metric {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    /// An experiment needs a model that was not given.
    #[error("{experiment} needs the `{model}` model")]
    MissingModel {
        experiment: &'static str,
        model: &'static str,
    },
    /// Setting up the plant or its evaluation motions failed.
    #[error("{what}: {source}")]
    Plant {
        what: String,
        source: Box<sim::SimError>,
    },
    /// The plant failed while executing a trajectory.
    #[error("{method}, trajectory {index}: plant failed: {source}")]
    Sim {
        method: String,
        index: usize,
        source: Box<sim::SimError>,
    },
    /// A learned model failed to produce feed-forward commands.
    #[error("{method}, trajectory {index}: feed-forward failed: {source}")]
    Deploy {
        method: String,
        index: usize,
        source: Box<deploy::DeployError>,
    },
    /// A model file could not be written.
    #[error("model {path}: {source}")]
    Model {
        path: PathBuf,
        source: Box<deploy::DeployError>,
    },
    /// An ILC iteration's command failed deployment's limit check (a non-finite value).
    #[error("ILC iteration {iteration}: {source}")]
    Ilc {
        iteration: usize,
        source: Box<deploy::DeployError>,
    },
    /// Training a model failed.
    #[error("training {method}: {source}")]
    Learn {
        method: String,
        source: Box<learn::LearnError>,
    },
    /// The plant or its profile refused a call.
    #[error("plant: {0}")]
    Simulator(#[from] sim::SimError),
    /// A trajectory could not be generated or checked.
    #[error("trajectory: {0}")]
    Trajectory(#[from] traj::TrajError),
    /// Writing a file through the atomic writer failed.
    #[error(transparent)]
    Record(#[from] record::RecordError),
    /// Trajectory generation failed.
    #[error("generating {what}: {source}")]
    Traj {
        what: String,
        source: traj::TrajError,
    },
    /// Kinematics failed (e.g. a joint count that does not match the robot model).
    #[error("{what}: robot model: {source}")]
    Robot {
        what: String,
        source: robot::RobotError,
    },
    /// Drawing a figure failed.
    #[error("figure {path}: {message}")]
    Plot { path: PathBuf, message: String },
    /// The embedded font could not be registered with the plotting library.
    #[error("embedded font {name} could not be parsed")]
    Font { name: &'static str },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// Serialising the results failed.
    #[error("serialising {path}: {source}")]
    Json {
        path: PathBuf,
        source: serde_json::Error,
    },
}
