//! One storage file of a log, whatever its format, behind a single interface.

use std::collections::HashMap;
use std::path::Path;

use super::bag1::{Bag1, Bag1Iter};
use super::error::RosError;
use super::rosbag2::{McapFile, McapIter, SqliteFile, SqliteIter};
use super::source::RawRef;

pub(crate) enum FileStore {
    Bag1(Bag1),
    Mcap(McapFile),
    Sqlite(SqliteFile),
}

/// Per registry index: (message count, first log time ns, last log time ns).
pub(crate) type Stats = HashMap<usize, (u64, u64, u64)>;

impl FileStore {
    pub fn path(&self) -> &Path {
        match self {
            Self::Bag1(f) => f.path(),
            Self::Mcap(f) => f.path(),
            Self::Sqlite(f) => f.path(),
        }
    }

    pub fn iter(&self) -> Result<FileIter<'_>, RosError> {
        Ok(match self {
            Self::Bag1(f) => FileIter::Bag1(f.iter()),
            Self::Mcap(f) => FileIter::Mcap(Box::new(f.iter()?)),
            Self::Sqlite(f) => FileIter::Sqlite(f.iter()),
        })
    }

    /// Add this file's per-connection counts and log-time ranges to `out`
    /// (`n_conns` = registry size). Reads headers only, decodes nothing.
    pub fn stats(&self, n_conns: usize, out: &mut Stats) -> Result<(), RosError> {
        match self {
            Self::Mcap(f) => f.stats(out),
            Self::Sqlite(f) => f.stats(out),
            Self::Bag1(f) => {
                let all = vec![true; n_conns];
                let mut it = f.iter();
                while let Some(raw) = it.next_raw(&all) {
                    let raw = raw?;
                    let t = raw.log_time_ns;
                    let e = out.entry(raw.conn).or_insert((0, t, t));
                    e.0 += 1;
                    e.1 = e.1.min(t);
                    e.2 = e.2.max(t);
                }
                Ok(())
            }
        }
    }
}

/// Lending iterator over the raw messages of one file.
pub(crate) enum FileIter<'a> {
    Bag1(Bag1Iter<'a>),
    Mcap(Box<McapIter<'a>>),
    Sqlite(SqliteIter<'a>),
}

impl FileIter<'_> {
    /// Next message of a `wanted` connection (indexed by registry index).
    pub fn next_raw(&mut self, wanted: &[bool]) -> Option<Result<RawRef<'_>, RosError>> {
        match self {
            Self::Bag1(it) => it.next_raw(wanted),
            Self::Mcap(it) => it.next_raw(wanted),
            Self::Sqlite(it) => it.next_raw(wanted),
        }
    }
}
