//! ROS 2 rosbag2 storage: folders with `metadata.yaml`, single `.mcap` files
//! (read with the `mcap` crate) and `.db3` sqlite3 files (read with `rusqlite`),
//! plus the MCAP writer.

mod mcap_read;
mod mcap_records;
mod mcap_write;
mod metadata;
mod sqlite_read;

pub(crate) use mcap_read::{McapFile, McapIter};
pub use mcap_write::write_mcap;
pub use metadata::Storage;
pub(crate) use sqlite_read::{SqliteFile, SqliteIter};

use std::path::Path;

use super::error::RosError;
use super::source::Registry;
use super::storage::FileStore;
use metadata::Compression;

/// Open every storage file of a rosbag2 folder, in recording order.
pub(crate) fn open_dir(
    dir: &Path,
    reg: &mut Registry,
) -> Result<(Storage, Vec<FileStore>), RosError> {
    let meta = metadata::read(dir)?;
    let message_zstd = meta.compression == Compression::Message;
    let mut files = Vec::with_capacity(meta.files.len());
    for path in &meta.files {
        let file_zstd =
            meta.compression == Compression::File || path.extension().is_some_and(|e| e == "zstd");
        files.push(match meta.storage {
            Storage::Mcap => FileStore::Mcap(McapFile::open(path, reg, file_zstd, message_zstd)?),
            Storage::Sqlite3 if file_zstd => {
                return Err(RosError::Unsupported {
                    path: path.clone(),
                    detail: "file-compressed .db3 (decompress it first)".into(),
                })
            }
            Storage::Sqlite3 => FileStore::Sqlite(SqliteFile::open(path, reg, message_zstd)?),
        });
    }
    Ok((meta.storage, files))
}
