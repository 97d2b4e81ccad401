//! What every storage backend shares: the connection registry and the borrowed raw
//! message handed from a backend to the decoder.

use std::collections::HashMap;
use std::fs::File;
use std::ops::Deref;
use std::path::Path;
use std::sync::Arc;

use super::defs;
use super::error::{Encoding, RosError};
use super::msgs::{MsgKind, StateLayout};

/// One (topic, type) pair of the log, merged over ROS 1 connections, MCAP channels
/// and sqlite topic rows of all files.
#[derive(Debug, Clone)]
pub(crate) struct Conn {
    pub topic: Arc<str>,
    /// Type name as stored (`pkg/Type` in ROS 1, `pkg/msg/Type` in ROS 2).
    pub type_name: String,
    /// `None` for a serialization this module does not read (e.g. JSON in MCAP).
    pub encoding: Option<Encoding>,
    pub kind: Option<MsgKind>,
    /// Controller-state layout from the stored definition; `None` = unknown, guess.
    pub layout: Option<StateLayout>,
}

impl Conn {
    /// Decodable by this module?
    pub fn supported(&self) -> bool {
        self.encoding.is_some() && self.kind.is_some()
    }
}

/// Interns connections by (topic, type) so split files share indices.
#[derive(Debug, Default)]
pub(crate) struct Registry {
    pub conns: Vec<Conn>,
    by_key: HashMap<(Arc<str>, String), usize>,
}

impl Registry {
    /// Index of the connection for `topic`/`type_name`, added if new.
    /// `definition` is the stored message definition text, if any.
    pub fn intern(
        &mut self,
        topic: &str,
        type_name: &str,
        encoding: Option<Encoding>,
        definition: Option<&str>,
    ) -> usize {
        let kind = MsgKind::from_type_name(type_name);
        let layout = match kind {
            Some(MsgKind::JointTrajectoryControllerState) if encoding == Some(Encoding::Ros1) => {
                Some(StateLayout::Classic)
            }
            Some(MsgKind::JointTrajectoryControllerState) => {
                definition.and_then(defs::state_layout)
            }
            _ => None,
        };
        let key = (Arc::<str>::from(topic), type_name.to_string());
        if let Some(&i) = self.by_key.get(&key) {
            let c = &mut self.conns[i];
            c.layout = c.layout.or(layout);
            return i;
        }
        let i = self.conns.len();
        self.conns.push(Conn {
            topic: key.0.clone(),
            type_name: key.1.clone(),
            encoding,
            kind,
            layout,
        });
        self.by_key.insert(key, i);
        i
    }
}

/// A message body borrowed from a backend, not yet decoded.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RawRef<'b> {
    /// Index into [`Registry::conns`].
    pub conn: usize,
    /// Log (receive) time, ns since the Unix epoch.
    pub log_time_ns: u64,
    pub data: &'b [u8],
}

/// File bytes: memory-mapped, or owned after whole-file decompression.
pub(crate) enum Bytes {
    Map(memmap2::Mmap),
    Owned(Vec<u8>),
}

impl Deref for Bytes {
    type Target = [u8];
    fn deref(&self) -> &[u8] {
        match self {
            Self::Map(m) => m,
            Self::Owned(v) => v,
        }
    }
}

impl Bytes {
    /// Map `path` read-only. An empty file gives an empty owned buffer.
    pub fn map(path: &Path) -> Result<Self, RosError> {
        let file = File::open(path).map_err(|e| RosError::io(path, e))?;
        let len = file.metadata().map_err(|e| RosError::io(path, e))?.len();
        if len == 0 {
            return Ok(Self::Owned(Vec::new()));
        }
        // SAFETY: the map is read-only and only read through `&[u8]` slices. As with
        // every mmap reader, the file must not be truncated by another process while
        // the `Log` is open (that would raise SIGBUS); bags are not edited in place.
        let map = unsafe { memmap2::Mmap::map(&file) }.map_err(|e| RosError::io(path, e))?;
        Ok(Self::Map(map))
    }
}

/// Largest decompressed message or chunk accepted (bytes): guards against
/// decompression bombs and corrupt size fields.
pub(crate) const MAX_DECOMPRESSED: u64 = 1 << 31;

/// Decompress a zstd frame (rosbag2 message- or file-level compression).
pub(crate) fn unzstd(data: &[u8]) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let mut out = Vec::new();
    zstd::stream::read::Decoder::new(data)?
        .take(MAX_DECOMPRESSED + 1)
        .read_to_end(&mut out)?;
    if out.len() as u64 > MAX_DECOMPRESSED {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "decompressed size over limit",
        ));
    }
    Ok(out)
}
