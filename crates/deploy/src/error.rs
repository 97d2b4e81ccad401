//! Typed errors of the deployment crate.

use crate::arch::Arch;
use std::path::PathBuf;

/// Everything that can go wrong while loading or running a model.
#[derive(Debug, thiserror::Error)]
pub enum DeployError {
    /// Reading or writing the file failed, or it is not a model file (the message says what
    /// it is).
    #[error(transparent)]
    Record(#[from] record::RecordError),
    /// The Savitzky–Golay filter or the trajectory check refused its input.
    #[error("trajectory: {0}")]
    Traj(#[from] traj::TrajError),
    /// A model file is malformed.
    #[error("{}: {what}", path.display())]
    BadFile {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        what: String,
    },
    /// A model file has a format version this build cannot read.
    #[error(
        "{}: model file format version {found}, this build reads version {supported}; \
         retrain the model with this build",
        path.display()
    )]
    Version {
        /// The file.
        path: PathBuf,
        /// The version found.
        found: String,
        /// The version this build reads.
        supported: u32,
    },
    /// A tensor the architecture needs is missing or has the wrong shape.
    #[error("parameter `{name}`: {what}")]
    Param {
        /// Tensor name, e.g. `branch1.G1.b_coeff`.
        name: String,
        /// What is wrong.
        what: String,
    },
    /// The input cannot feed this model.
    #[error("data: {0}")]
    Data(String),
    /// A value that must be finite is not.
    #[error("non-finite value in {what} at row {row}, column {col}")]
    NonFinite {
        /// Which signal.
        what: String,
        /// Time step.
        row: usize,
        /// Channel.
        col: usize,
    },
    /// Feed-forward was asked of a forward model, whose outputs are predictions, not commands.
    #[error(
        "a `{arch}` model is a forward model (it predicts where the arm will go); feed-forward \
         needs an inverse model (fc, rnn, dwh or fin_dwh)"
    )]
    ForwardModel {
        /// The model's architecture.
        arch: Arch,
    },
    /// The stream was asked of a model whose commands need the whole trajectory (a payload
    /// head, [`crate::payload`]): use batch feed-forward.
    #[error(
        "the model has a payload head, whose features need the whole trajectory: use \
         feed-forward on the trajectory (batch), not the stream"
    )]
    NotStreamable,
    /// A command that is not to be clamped (raw output) lies outside its joint's limits.
    #[error(
        "{what} of joint `{joint}` at sample {row} is {value}, outside its limits [{lo}, {hi}]"
    )]
    OutsideLimits {
        /// Joint name.
        joint: String,
        /// Sample (time step).
        row: usize,
        /// `position` (rad), `velocity` (rad/s) or `acceleration` (rad/s²).
        what: &'static str,
        /// The value.
        value: f64,
        /// The bounds that applied there (a velocity's upper bound is 0 where the position
        /// sits on its upper bound, and likewise below).
        lo: f64,
        hi: f64,
    },
}
