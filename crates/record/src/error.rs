//! The error type of the `record` crate: every variant names the file or record, the field and
//! the value at fault.

use std::path::PathBuf;
use thiserror::Error;

/// Everything that can go wrong while reading or writing recordings and datasets.
#[derive(Debug, Error)]
pub enum RecordError {
    /// A file could not be read, written or renamed.
    #[error("cannot {action} {}: {source}", path.display())]
    Io {
        action: &'static str,
        path: PathBuf,
        source: std::io::Error,
    },
    /// The target of a write exists and is not a regular file (a FIFO, a device, a directory).
    #[error("refusing to write {}: it exists and is {kind}, not a regular file", path.display())]
    NotRegular { path: PathBuf, kind: &'static str },
    /// A dataset (or, through `record::tensors`, a model) file is malformed.
    #[error("{}: field `{field}`: {message}", path.display())]
    Format {
        path: PathBuf,
        field: String,
        message: String,
    },
    /// A file is a Foresight file of another kind, or not one at all.
    #[error("{}: {found}, expected {expected}", path.display())]
    WrongKind {
        path: PathBuf,
        found: String,
        expected: &'static str,
    },
    /// A dataset file has a version this build cannot read.
    #[error("dataset {}: format version {found}, this build reads version {supported}", path.display())]
    Version {
        path: PathBuf,
        found: String,
        supported: u32,
    },
    /// A dataset is inconsistent or non-finite (on writing, or after reading).
    #[error("dataset: record {record}, {field}: {message}")]
    Content {
        record: usize,
        field: String,
        message: String,
    },
}
