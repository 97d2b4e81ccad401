//! MCAP storage files, read with the `mcap` crate: channels from the summary section
//! (or a linear scan when the file has none, e.g. an unfinished recording), messages
//! from a front-to-back record walk (chunks decompressed one at a time).

use std::borrow::Cow;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

use mcap::read::Summary;
use mcap::records::Record;
use mcap::McapError;

use super::mcap_records::Records;

use crate::ros::error::{Encoding, RosError};
use crate::ros::source::{unzstd, Bytes, RawRef, Registry};

/// One open `.mcap` file.
pub(crate) struct McapFile {
    path: PathBuf,
    bytes: Bytes,
    /// Channel id → registry index.
    chan_map: HashMap<u16, usize>,
    /// rosbag2 message-mode compression: each body is a zstd frame.
    message_zstd: bool,
}

/// A channel as found in the file.
struct ChannelInfo {
    id: u16,
    topic: String,
    message_encoding: String,
    schema_name: String,
    schema_text: Option<String>,
}

impl McapFile {
    /// Open `path`; `file_zstd` = the whole file is one zstd frame.
    pub fn open(
        path: &Path,
        reg: &mut Registry,
        file_zstd: bool,
        message_zstd: bool,
    ) -> Result<Self, RosError> {
        let mut bytes = Bytes::map(path)?;
        if file_zstd {
            let data = unzstd(&bytes).map_err(|e| corrupt(path, 0, "zstd file", e.to_string()))?;
            bytes = Bytes::Owned(data);
        }
        if !bytes.starts_with(mcap::MAGIC) {
            if mcap::MAGIC.starts_with(&bytes) {
                return Err(RosError::Truncated {
                    path: path.into(),
                    offset: bytes.len() as u64,
                    what: "MCAP magic".into(),
                });
            }
            return Err(RosError::UnknownFormat {
                path: path.into(),
                detail: "no MCAP magic".into(),
            });
        }
        let channels = match Summary::read(&bytes) {
            Ok(Some(summary)) if !summary.channels.is_empty() => from_summary(&summary),
            _ => scan_channels(&bytes),
        };
        let mut chan_map = HashMap::new();
        for c in channels {
            let encoding = match c.message_encoding.as_str() {
                "cdr" => Some(Encoding::Cdr),
                "ros1" => Some(Encoding::Ros1),
                _ => None,
            };
            chan_map.insert(
                c.id,
                reg.intern(&c.topic, &c.schema_name, encoding, c.schema_text.as_deref()),
            );
        }
        Ok(Self {
            path: path.into(),
            bytes,
            chan_map,
            message_zstd,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn iter(&self) -> Result<McapIter<'_>, RosError> {
        Ok(McapIter {
            file: self,
            records: Records::new(&self.bytes),
            body: None,
            done: false,
        })
    }

    /// Per registry index: (count, first log time ns, last log time ns).
    pub fn stats(&self, out: &mut HashMap<usize, (u64, u64, u64)>) -> Result<(), RosError> {
        let mut it = self.iter()?;
        while let Some(item) = it.next_header() {
            let (conn, t) = item?;
            let e = out.entry(conn).or_insert((0, t, t));
            e.0 += 1;
            e.1 = e.1.min(t);
            e.2 = e.2.max(t);
        }
        Ok(())
    }

    fn mcap_error(&self, e: McapError) -> RosError {
        match e {
            McapError::UnexpectedEof => RosError::Truncated {
                path: self.path.clone(),
                offset: self.bytes.len() as u64,
                what: "MCAP record".into(),
            },
            source => RosError::Mcap {
                path: self.path.clone(),
                source,
            },
        }
    }
}

fn corrupt(path: &Path, offset: u64, what: &'static str, detail: String) -> RosError {
    RosError::Corrupt {
        path: path.into(),
        offset,
        what,
        detail,
    }
}

fn from_summary(summary: &Summary) -> Vec<ChannelInfo> {
    summary
        .channels
        .values()
        .map(|c| ChannelInfo {
            id: c.id,
            topic: c.topic.clone(),
            message_encoding: c.message_encoding.clone(),
            schema_name: c
                .schema
                .as_ref()
                .map(|s| s.name.clone())
                .unwrap_or_default(),
            schema_text: c
                .schema
                .as_ref()
                .and_then(|s| String::from_utf8(s.data.to_vec()).ok()),
        })
        .collect()
}

/// Schemas and channels from a front-to-back walk, stopping quietly at damage.
fn scan_channels(bytes: &[u8]) -> Vec<ChannelInfo> {
    let records = Records::new(bytes);
    let mut schemas: HashMap<u16, (String, Option<String>)> = HashMap::new();
    let mut out = Vec::new();
    for rec in records {
        match rec {
            Ok(Record::Schema { header, data }) => {
                schemas.insert(
                    header.id,
                    (header.name, String::from_utf8(data.into_owned()).ok()),
                );
            }
            Ok(Record::Channel(c)) => {
                let (schema_name, schema_text) =
                    schemas.get(&c.schema_id).cloned().unwrap_or_default();
                out.push(ChannelInfo {
                    id: c.id,
                    topic: c.topic,
                    message_encoding: c.message_encoding,
                    schema_name,
                    schema_text,
                });
            }
            Ok(Record::DataEnd(_)) | Err(_) => break,
            Ok(_) => {}
        }
    }
    out
}

/// (registry index, log time ns, body) of one message record.
type OwnedMessage = (usize, u64, Cow<'static, [u8]>);

/// Walks the messages of one [`McapFile`] in file order (lending iterator).
pub(crate) struct McapIter<'a> {
    file: &'a McapFile,
    records: Records<'a>,
    /// Body of the message last returned.
    body: Option<Cow<'static, [u8]>>,
    done: bool,
}

impl<'a> McapIter<'a> {
    /// Next message's registry index and log time, without touching its body.
    fn next_header(&mut self) -> Option<Result<(usize, u64), RosError>> {
        self.next_message().map(|r| r.map(|(conn, t, _)| (conn, t)))
    }

    /// Next message record (registry index, log time ns, body); ends at the data end
    /// record (the summary section holds no messages).
    fn next_message(&mut self) -> Option<Result<OwnedMessage, RosError>> {
        while !self.done {
            let (header, data) = match self.records.next() {
                Some(Ok(Record::Message { header, data })) => (header, data),
                Some(Ok(Record::DataEnd(_) | Record::Footer(_))) | None => break,
                Some(Ok(_)) => continue,
                Some(Err(e)) => {
                    self.done = true;
                    return Some(Err(self.file.mcap_error(e)));
                }
            };
            let id = header.channel_id;
            return match self.file.chan_map.get(&id) {
                Some(&conn) => Some(Ok((conn, header.log_time, data))),
                None => {
                    self.done = true;
                    Some(Err(corrupt(
                        &self.file.path,
                        0,
                        "MCAP message",
                        format!("channel {id} was never defined"),
                    )))
                }
            };
        }
        self.done = true;
        None
    }

    /// Next message whose registry index is `wanted`, body decompressed if needed.
    pub fn next_raw(&mut self, wanted: &[bool]) -> Option<Result<RawRef<'_>, RosError>> {
        loop {
            let (conn, t, data) = match self.next_message()? {
                Ok(m) => m,
                Err(e) => return Some(Err(e)),
            };
            if !wanted.get(conn).copied().unwrap_or(false) {
                continue;
            }
            let data = if self.file.message_zstd {
                match unzstd(&data) {
                    Ok(v) => Cow::Owned(v),
                    Err(e) => {
                        return Some(Err(corrupt(
                            &self.file.path,
                            0,
                            "zstd message",
                            format!("at t={t} ns: {e}"),
                        )))
                    }
                }
            } else {
                data
            };
            let body = self.body.insert(data);
            return Some(Ok(RawRef {
                conn,
                log_time_ns: t,
                data: body,
            }));
        }
    }
}
