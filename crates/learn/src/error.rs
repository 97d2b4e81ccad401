//! Typed errors of the training crate.

use std::path::PathBuf;

/// Everything that can go wrong while building data, training or checkpointing.
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    /// An error inside candle (shapes, dtypes, the custom op).
    #[error("tensor operation failed: {0}")]
    Candle(#[from] candle_core::Error),
    /// The model file or the inference side refused something.
    #[error(transparent)]
    Deploy(#[from] deploy::DeployError),
    /// Reading or writing a file failed, or a file is of the wrong kind.
    #[error(transparent)]
    Record(#[from] record::RecordError),
    /// A checkpoint file is malformed.
    #[error("{}: {what}", path.display())]
    BadFile {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        what: String,
    },
    /// A checkpoint belongs to another run.
    #[error("{}: {what}; delete it or train without --resume", path.display())]
    ResumeMismatch {
        /// The checkpoint.
        path: PathBuf,
        /// Which options differ, old → new.
        what: String,
    },
    /// The data cannot train this model.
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
    /// A fine-tune's initial model does not fit the run: another architecture, robot, joints
    /// or sample period than the one asked for or the data's.
    /// A payload head was to be refined on a model that has none.
    #[error("the model has no payload head to refine (fit one first)")]
    NoPayloadHead,
    #[error("initial model: {field} is {init}, but {what} is {want}")]
    InitMismatch {
        /// What differs: `architecture`, `robot`, `joints`, `dt` or `lookahead`.
        field: &'static str,
        /// The initial model's value.
        init: String,
        /// What it is compared with (`the requested model`, `the data`).
        what: &'static str,
        /// That value.
        want: String,
    },
    /// A training option is out of range.
    #[error("training option: {0}")]
    Config(String),
    /// Training diverged (loss became NaN or infinite).
    #[error("training diverged at epoch {epoch}: loss {loss}")]
    Diverged {
        /// Epoch (0-based).
        epoch: usize,
        /// The offending loss.
        loss: f64,
    },
}
