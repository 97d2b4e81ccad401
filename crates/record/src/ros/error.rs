//! Error types: [`RosError`] for everything the public API returns, and
//! [`DecodeError`] for a message body that does not decode.
//!
//! Every variant names the file; variants about messages also name the topic, the log
//! time (ns since the Unix epoch) and the field path (e.g. `points[2].positions`).

use std::fmt;
use std::path::PathBuf;

/// Errors returned by [`open`](super::open), [`Log`](super::Log) and the writers.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RosError {
    /// The file or folder could not be opened, read or written.
    #[error("{path}: {source}", path = .path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// Not a ROS 1 bag, MCAP file or rosbag2 folder.
    #[error("{path}: not a ROS log: {detail}", path = .path.display())]
    UnknownFormat { path: PathBuf, detail: String },

    /// The file ends inside a record (e.g. the recorder was killed).
    /// Messages before `offset` are still readable through the iterator.
    #[error("{path}: truncated at byte {offset}: {what}", path = .path.display())]
    Truncated {
        path: PathBuf,
        offset: u64,
        what: String,
    },

    /// A container record is malformed (bad length, bad header field, bad compression).
    #[error("{path}: corrupt {what} at byte {offset}: {detail}", path = .path.display())]
    Corrupt {
        path: PathBuf,
        offset: u64,
        what: &'static str,
        detail: String,
    },

    /// The MCAP reader or writer failed.
    #[error("{path}: MCAP: {source}", path = .path.display())]
    Mcap {
        path: PathBuf,
        #[source]
        source: mcap::McapError,
    },

    /// The rosbag2 sqlite3 storage failed.
    #[error("{path}: sqlite3: {source}", path = .path.display())]
    Sqlite {
        path: PathBuf,
        #[source]
        source: rusqlite::Error,
    },

    /// `metadata.yaml` of a rosbag2 folder is missing a field or malformed.
    #[error("{path}: metadata.yaml: {detail}", path = .path.display())]
    Metadata { path: PathBuf, detail: String },

    /// A format feature this module does not implement (e.g. XCDR2, file-compressed `.db3`).
    #[error("{path}: unsupported: {detail}", path = .path.display())]
    Unsupported { path: PathBuf, detail: String },

    /// The requested topic is not in the log.
    #[error("{path}: no topic {topic:?} (topics: {available})", path = .path.display(),
            available = .available.join(", "))]
    TopicNotFound {
        path: PathBuf,
        topic: String,
        available: Vec<String>,
    },

    /// The topic exists but holds no message.
    #[error("{path}: topic {topic:?} has no messages", path = .path.display())]
    EmptyTopic { path: PathBuf, topic: String },

    /// The topic holds another message type than the one asked for.
    #[error("{path}: topic {topic:?} has type {actual}, expected {expected}", path = .path.display())]
    WrongType {
        path: PathBuf,
        topic: String,
        expected: String,
        actual: String,
    },

    /// The topic's message type is not one this module decodes.
    #[error("{path}: topic {topic:?}: message type {msg_type} is not supported", path = .path.display())]
    UnsupportedType {
        path: PathBuf,
        topic: String,
        msg_type: String,
    },

    /// A message body failed to decode.
    #[error("{path}: topic {topic:?} at t={time_ns} ns: {source}", path = .path.display())]
    BadMessage {
        path: PathBuf,
        topic: String,
        /// Log (receive) time of the message, ns since the Unix epoch.
        time_ns: u64,
        #[source]
        source: Box<DecodeError>,
    },

    /// The output file could not be written (through [`crate::write_atomic_with`], so
    /// nothing half-written is left behind).
    #[error(transparent)]
    Output(#[from] crate::RecordError),

    /// A message could not be written (value out of range for the wire format, or a
    /// topic given two message types).
    #[error("{path}: topic {topic:?}: cannot write field {field}: {detail}", path = .path.display())]
    Write {
        path: PathBuf,
        topic: String,
        field: String,
        detail: String,
    },
}

impl RosError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }
}

/// Which wire encoding a message body uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// ROS 2: OMG CDR (XCDR1) with a 4-byte encapsulation header.
    Cdr,
    /// ROS 1 serialization (little endian, packed, u32 lengths).
    Ros1,
}

impl fmt::Display for Encoding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Cdr => "CDR",
            Self::Ros1 => "ROS 1 serialization",
        })
    }
}

/// Why a field did not decode.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum DecodeErrorKind {
    /// The body ends before the field: `need` bytes wanted, `have` left.
    Truncated { need: usize, have: usize },
    /// A string or sequence length larger than the rest of the body.
    BadLength { len: u64, have: usize },
    /// A string that is not UTF-8 or lacks its CDR NUL terminator.
    BadString,
    /// The CDR encapsulation header is not plain CDR (big or little endian).
    BadEncapsulation { bytes: [u8; 2] },
    /// Bytes left after the last field (more than CDR padding): wrong type or layout.
    TrailingBytes { count: usize },
}

impl fmt::Display for DecodeErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Truncated { need, have } => write!(f, "needs {need} bytes, {have} left"),
            Self::BadLength { len, have } => {
                write!(f, "length {len} exceeds the {have} bytes left")
            }
            Self::BadString => f.write_str("string is not NUL-terminated UTF-8"),
            Self::BadEncapsulation { bytes } => {
                write!(
                    f,
                    "unsupported CDR encapsulation {:02x} {:02x}",
                    bytes[0], bytes[1]
                )
            }
            Self::TrailingBytes { count } => {
                write!(
                    f,
                    "{count} bytes left after the last field (wrong type or layout?)"
                )
            }
        }
    }
}

/// A message body that failed to decode: where (field path, byte offset) and why.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("bad {encoding} in {msg_type} field {field} at byte {offset}: {kind}")]
pub struct DecodeError {
    pub encoding: Encoding,
    /// Message type being decoded, e.g. `sensor_msgs/msg/JointState`.
    pub msg_type: &'static str,
    /// Dotted field path, e.g. `points[2].time_from_start.sec`.
    pub field: String,
    /// Byte offset in the message body (CDR: including the 4-byte header).
    pub offset: usize,
    pub kind: DecodeErrorKind,
}

impl DecodeError {
    pub(crate) fn new(
        encoding: Encoding,
        field: &'static str,
        offset: usize,
        kind: DecodeErrorKind,
    ) -> Self {
        Self {
            encoding,
            msg_type: "",
            field: field.to_string(),
            offset,
            kind,
        }
    }

    /// Prefix the field path with the enclosing field (`parent.field`).
    pub(crate) fn within(mut self, parent: &str) -> Self {
        self.field = if self.field.is_empty() {
            parent.to_string()
        } else {
            format!("{parent}.{}", self.field)
        };
        self
    }

    /// Prefix the field path with a sequence element (`parent[i].field`).
    pub(crate) fn within_index(self, parent: &str, index: usize) -> Self {
        self.within(&format!("{parent}[{index}]"))
    }

    pub(crate) fn of_type(mut self, msg_type: &'static str) -> Self {
        self.msg_type = msg_type;
        self
    }
}
