//! [`open`], the [`Log`] handle, topic listing and the decoded-message iterator.

use std::cell::OnceCell;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::bag1::Bag1;
use super::codec::decode;
use super::error::{Encoding, RosError};
use super::msgs::{MsgKind, RosMessage, RosMsg, StateLayout};
use super::rosbag2::{self, McapFile, SqliteFile, Storage};
use super::source::{Conn, Registry};
use super::storage::{FileIter, FileStore, Stats};

/// What kind of log was opened.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogFormat {
    /// ROS 1 `.bag` (format 2.0).
    Ros1Bag,
    /// ROS 2 rosbag2: a folder, a single `.mcap` or a single `.db3` file.
    Rosbag2(Storage),
}

/// One topic of a log, as listed by [`Log::list`].
#[derive(Clone, Debug, PartialEq)]
pub struct TopicInfo {
    pub topic: String,
    /// Type name as stored: `pkg/Type` (ROS 1) or `pkg/msg/Type` (ROS 2).
    pub msg_type: String,
    /// `Some` if this module decodes the type.
    pub kind: Option<MsgKind>,
    /// Controller-state layout when known from the stored definition.
    pub layout: Option<StateLayout>,
    pub count: u64,
    /// Log time of the first and last message (ns since the Unix epoch).
    pub first_ns: Option<u64>,
    pub last_ns: Option<u64>,
    /// Mean message rate over the log times (Hz): `(count - 1) / (last - first)`;
    /// `None` with fewer than two messages or a zero time span.
    pub rate_hz: Option<f64>,
}

/// One decoded message.
#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    pub topic: Arc<str>,
    /// Log (receive) time, ns since the Unix epoch. The message's own acquisition
    /// time is `msg.header().stamp`.
    pub log_time_ns: u64,
    pub msg: RosMsg,
}

impl Message {
    pub fn new(topic: &str, log_time_ns: u64, msg: impl Into<RosMsg>) -> Self {
        Self {
            topic: topic.into(),
            log_time_ns,
            msg: msg.into(),
        }
    }
}

impl<T: RosMessage> From<T> for RosMsg {
    fn from(m: T) -> Self {
        m.into_msg()
    }
}

/// A typed message with its log time (from [`Log::read`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Stamped<T> {
    /// Log (receive) time, ns since the Unix epoch.
    pub log_time_ns: u64,
    pub msg: T,
}

/// An open robot log. Storage files are memory-mapped; nothing is decoded until
/// [`messages`](Self::messages) or [`read`](Self::read) is iterated.
pub struct Log {
    path: PathBuf,
    format: LogFormat,
    reg: Registry,
    files: Vec<FileStore>,
    topics: OnceCell<Vec<TopicInfo>>,
}

/// Open a ROS 1 `.bag`, a ROS 2 `.mcap` / `.db3` file, or a rosbag2 folder
/// (or its `metadata.yaml`). The format is detected from the content.
pub fn open(path: impl AsRef<Path>) -> Result<Log, RosError> {
    let mut path = path.as_ref().to_path_buf();
    if path.file_name().is_some_and(|n| n == "metadata.yaml") {
        path.pop();
    }
    let meta = fs::metadata(&path).map_err(|e| RosError::io(&path, e))?;
    let mut reg = Registry::default();
    let (format, files) = if meta.is_dir() {
        let (storage, files) = rosbag2::open_dir(&path, &mut reg)?;
        (LogFormat::Rosbag2(storage), files)
    } else {
        let head = read_head(&path)?;
        if head.starts_with(b"#ROSBAG") {
            (
                LogFormat::Ros1Bag,
                vec![FileStore::Bag1(Bag1::open(&path, &mut reg)?)],
            )
        } else if head.starts_with(b"SQLite format 3\0") {
            (
                LogFormat::Rosbag2(Storage::Sqlite3),
                vec![FileStore::Sqlite(SqliteFile::open(&path, &mut reg, false)?)],
            )
        } else if head.starts_with(&mcap::MAGIC[..head.len().min(8)]) && !head.is_empty() {
            (
                LogFormat::Rosbag2(Storage::Mcap),
                vec![FileStore::Mcap(McapFile::open(
                    &path, &mut reg, false, false,
                )?)],
            )
        } else if head.starts_with(&[0x28, 0xb5, 0x2f, 0xfd])
            && path.to_string_lossy().ends_with(".mcap.zstd")
        {
            (
                LogFormat::Rosbag2(Storage::Mcap),
                vec![FileStore::Mcap(McapFile::open(
                    &path, &mut reg, true, false,
                )?)],
            )
        } else {
            let detail = if head.is_empty() {
                "empty file"
            } else {
                "not a .bag, .mcap or .db3 file"
            };
            return Err(RosError::UnknownFormat {
                path,
                detail: detail.into(),
            });
        }
    };
    Ok(Log {
        path,
        format,
        reg,
        files,
        topics: OnceCell::new(),
    })
}

/// First 16 bytes of a file (fewer if it is shorter).
fn read_head(path: &Path) -> Result<Vec<u8>, RosError> {
    use std::io::Read;
    let mut head = Vec::with_capacity(16);
    fs::File::open(path)
        .and_then(|f| f.take(16).read_to_end(&mut head))
        .map_err(|e| RosError::io(path, e))?;
    Ok(head)
}

impl Log {
    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn format(&self) -> LogFormat {
        self.format
    }

    /// Storage files in recording order (one for a single file, several for a split bag).
    pub fn files(&self) -> Vec<&Path> {
        self.files.iter().map(FileStore::path).collect()
    }

    /// Every topic with its type, message count and rate, sorted by topic name.
    /// Reads all record headers once (no message is decoded); the result is cached.
    /// Fails on a damaged file; [`messages`](Self::messages) still yields what is readable.
    pub fn list(&self) -> Result<&[TopicInfo], RosError> {
        if let Some(t) = self.topics.get() {
            return Ok(t);
        }
        let mut stats = Stats::new();
        for f in &self.files {
            f.stats(self.reg.conns.len(), &mut stats)?;
        }
        let mut out: Vec<TopicInfo> = Vec::new();
        for (i, c) in self.reg.conns.iter().enumerate() {
            let (count, first, last) = stats.get(&i).copied().unwrap_or((0, 0, 0));
            let (first_ns, last_ns) = if count > 0 {
                (Some(first), Some(last))
            } else {
                (None, None)
            };
            out.push(TopicInfo {
                topic: c.topic.to_string(),
                msg_type: c.type_name.clone(),
                kind: c.kind.filter(|_| c.supported()),
                layout: c.layout,
                count,
                first_ns,
                last_ns,
                rate_hz: (count >= 2 && last > first)
                    .then(|| (count - 1) as f64 / ((last - first) as f64 * 1e-9)),
            });
        }
        out.sort_by(|a, b| (&a.topic, &a.msg_type).cmp(&(&b.topic, &b.msg_type)));
        Ok(self.topics.get_or_init(|| out))
    }

    /// Registry indices of `topic`, or `TopicNotFound`.
    fn topic_conns(&self, topic: &str) -> Result<Vec<usize>, RosError> {
        let found: Vec<usize> = (0..self.reg.conns.len())
            .filter(|&i| &*self.reg.conns[i].topic == topic)
            .collect();
        if found.is_empty() {
            let mut available: Vec<String> =
                self.reg.conns.iter().map(|c| c.topic.to_string()).collect();
            available.sort();
            available.dedup();
            return Err(RosError::TopicNotFound {
                path: self.path.clone(),
                topic: topic.into(),
                available,
            });
        }
        Ok(found)
    }

    /// Iterate over the decoded messages of `topics` (all supported topics if empty),
    /// file by file in storage order (log-time order for recorded bags).
    ///
    /// Fails up front if a topic is missing or of an unsupported type. While iterating,
    /// a message that does not decode yields `Err(BadMessage)` and iteration goes on;
    /// a damaged container (e.g. `Truncated`) yields one error and moves to the next file.
    pub fn messages<S: AsRef<str>>(&self, topics: &[S]) -> Result<Messages<'_>, RosError> {
        let mut wanted = vec![false; self.reg.conns.len()];
        if topics.is_empty() {
            for (w, c) in wanted.iter_mut().zip(&self.reg.conns) {
                *w = c.supported();
            }
        }
        for topic in topics {
            for i in self.topic_conns(topic.as_ref())? {
                let c = &self.reg.conns[i];
                if !c.supported() {
                    return Err(RosError::UnsupportedType {
                        path: self.path.clone(),
                        topic: c.topic.to_string(),
                        msg_type: c.type_name.clone(),
                    });
                }
                wanted[i] = true;
            }
        }
        Ok(Messages {
            log: self,
            wanted,
            next_file: 0,
            current: None,
        })
    }

    /// All messages of one topic as type `T`, in storage order. Strict: the first
    /// error is returned. Errors: `TopicNotFound`, `WrongType` (topic holds another
    /// type), `UnsupportedType`, `EmptyTopic`, and any read or decode error.
    pub fn read<T: RosMessage>(&self, topic: &str) -> Result<Vec<Stamped<T>>, RosError> {
        for i in self.topic_conns(topic)? {
            let c = &self.reg.conns[i];
            if c.kind.is_some() && c.kind != Some(T::KIND) {
                let expected = if c.encoding == Some(Encoding::Ros1) {
                    T::KIND.ros1_name()
                } else {
                    T::KIND.ros2_name()
                };
                return Err(RosError::WrongType {
                    path: self.path.clone(),
                    topic: topic.into(),
                    expected: expected.into(),
                    actual: c.type_name.clone(),
                });
            }
        }
        let mut out = Vec::new();
        for m in self.messages(&[topic])? {
            let m = m?;
            if let Some(msg) = T::from_msg(m.msg) {
                out.push(Stamped {
                    log_time_ns: m.log_time_ns,
                    msg,
                });
            }
        }
        if out.is_empty() {
            return Err(RosError::EmptyTopic {
                path: self.path.clone(),
                topic: topic.into(),
            });
        }
        Ok(out)
    }
}

/// Iterator over decoded messages, from [`Log::messages`].
pub struct Messages<'a> {
    log: &'a Log,
    /// Per registry index: decode this connection?
    wanted: Vec<bool>,
    next_file: usize,
    current: Option<(&'a FileStore, FileIter<'a>)>,
}

impl Iterator for Messages<'_> {
    type Item = Result<Message, RosError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if self.current.is_none() {
                let file = self.log.files.get(self.next_file)?;
                self.next_file += 1;
                match file.iter() {
                    Ok(it) => self.current = Some((file, it)),
                    Err(e) => return Some(Err(e)),
                }
            }
            let (file, it) = self.current.as_mut()?;
            let file: &FileStore = file;
            match it.next_raw(&self.wanted) {
                None => self.current = None,
                Some(Err(e)) => {
                    self.current = None;
                    return Some(Err(e));
                }
                Some(Ok(raw)) => {
                    let conn: &Conn = self.log.reg.conns.get(raw.conn)?;
                    let (Some(kind), Some(encoding)) = (conn.kind, conn.encoding) else {
                        continue;
                    };
                    let msg = decode(kind, conn.layout, encoding, raw.data).map_err(|source| {
                        RosError::BadMessage {
                            path: file.path().to_path_buf(),
                            topic: conn.topic.to_string(),
                            time_ns: raw.log_time_ns,
                            source: Box::new(source),
                        }
                    });
                    return Some(msg.map(|msg| Message {
                        topic: conn.topic.clone(),
                        log_time_ns: raw.log_time_ns,
                        msg,
                    }));
                }
            }
        }
    }
}
