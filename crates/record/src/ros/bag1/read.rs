//! ROS 1 bag v2.0 reader: connections from the index section (or, for unindexed or
//! truncated bags, from a scan of the chunks), then a linear walk over the chunks.

use std::borrow::Cow;
use std::collections::HashMap;
use std::io::Read;
use std::ops::Range;
use std::path::{Path, PathBuf};

use super::record::{op, read_record, Header, Record, RecordError, MAGIC};
use crate::ros::error::{Encoding, RosError};
use crate::ros::source::{Bytes, RawRef, Registry, MAX_DECOMPRESSED};

/// An open `.bag` file.
pub(crate) struct Bag1 {
    path: PathBuf,
    bytes: Bytes,
    /// ROS 1 connection id → registry index.
    conn_map: HashMap<u32, usize>,
    /// Byte range holding the chunk records.
    chunks: Range<usize>,
}

impl Bag1 {
    pub fn open(path: &Path, reg: &mut Registry) -> Result<Self, RosError> {
        let bytes = Bytes::map(path)?;
        let mut bag = Self {
            path: path.to_path_buf(),
            bytes,
            conn_map: HashMap::new(),
            chunks: 0..0,
        };
        bag.read_header()?;
        bag.read_connections(reg)?;
        Ok(bag)
    }

    /// Check the magic and the bag header record; set the chunk range.
    fn read_header(&mut self) -> Result<(), RosError> {
        let buf = &*self.bytes;
        if !buf.starts_with(MAGIC) {
            if MAGIC.starts_with(buf) {
                return Err(self.truncated(buf.len(), "file magic"));
            }
            let path = self.path.clone();
            return Err(if buf.starts_with(b"#ROSBAG V") {
                let version = String::from_utf8_lossy(&buf[..buf.len().min(MAGIC.len())])
                    .trim()
                    .to_string();
                RosError::Unsupported {
                    path,
                    detail: format!("{version} (only V2.0 is read)"),
                }
            } else {
                RosError::UnknownFormat {
                    path,
                    detail: "no #ROSBAG V2.0 magic".into(),
                }
            });
        }
        let (rec, after) = match read_record(buf, MAGIC.len()) {
            Ok(Some(r)) => r,
            Ok(None) => return Err(self.truncated(buf.len(), "bag header record")),
            Err(e) => return Err(self.record_error(e, 0)),
        };
        if rec.op() != Some(op::BAG_HEADER) {
            return Err(self.corrupt(
                rec.offset,
                "bag header",
                "first record is not a bag header".into(),
            ));
        }
        let index_pos = rec
            .header
            .u64(b"index_pos")
            .ok_or_else(|| self.corrupt(rec.offset, "bag header", "missing index_pos".into()))?;
        // index_pos 0 (never finalised) or past the end (truncated): unindexed.
        let end = usize::try_from(index_pos)
            .ok()
            .filter(|&p| p >= after && p < buf.len())
            .unwrap_or(buf.len());
        self.chunks = after..end;
        Ok(())
    }

    /// Register every connection: from the index section if it reads cleanly, else
    /// by scanning the chunks (stopping quietly at damage; iteration reports it).
    fn read_connections(&mut self, reg: &mut Registry) -> Result<(), RosError> {
        let buf: &[u8] = &self.bytes;
        let mut found = Vec::new();
        if self.chunks.end < buf.len() {
            let mut pos = self.chunks.end;
            while let Ok(Some((rec, next))) = read_record(buf, pos) {
                if rec.op() == Some(op::CONNECTION) {
                    match connection(&self.path, &rec) {
                        Ok(c) => found.push(c),
                        Err(_) => {
                            found.clear();
                            break;
                        }
                    }
                }
                pos = next;
            }
        }
        if found.is_empty() {
            let mut pos = self.chunks.start;
            while let Ok(Some((rec, next))) = read_record(&buf[..self.chunks.end], pos) {
                match rec.op() {
                    Some(op::CONNECTION) => found.push(connection(&self.path, &rec)?),
                    Some(op::CHUNK) => match self.decompress(&rec) {
                        Ok(data) => {
                            let mut cpos = 0;
                            while let Ok(Some((inner, cnext))) = read_record(&data, cpos) {
                                if inner.op() == Some(op::CONNECTION) {
                                    found.push(connection(&self.path, &inner)?);
                                }
                                cpos = cnext;
                            }
                        }
                        Err(_) => break,
                    },
                    _ => {}
                }
                pos = next;
            }
        }
        for c in found {
            let index = reg.intern(
                &c.topic,
                &c.type_name,
                Some(Encoding::Ros1),
                Some(&c.definition),
            );
            self.conn_map.insert(c.id, index);
        }
        Ok(())
    }

    /// Decompressed payload of a chunk record.
    fn decompress<'a>(&self, rec: &Record<'a>) -> Result<Cow<'a, [u8]>, RosError> {
        let corrupt = |detail: String| self.corrupt(rec.offset, "chunk", detail);
        let compression = rec
            .header
            .str(b"compression")
            .ok_or_else(|| corrupt("missing compression".into()))?;
        let size = rec
            .header
            .u32(b"size")
            .ok_or_else(|| corrupt("missing size".into()))? as usize;
        let limited = |r: &mut dyn Read| -> Result<Vec<u8>, RosError> {
            let mut out = Vec::with_capacity(size.min(64 << 20));
            r.take((size as u64 + 1).min(MAX_DECOMPRESSED))
                .read_to_end(&mut out)
                .map_err(|e| corrupt(format!("{compression} decompression failed: {e}")))?;
            Ok(out)
        };
        let data: Cow<'a, [u8]> = match compression {
            "none" => Cow::Borrowed(rec.data),
            "lz4" => {
                let mut dec =
                    lz4::Decoder::new(rec.data).map_err(|e| corrupt(format!("lz4: {e}")))?;
                Cow::Owned(limited(&mut dec)?)
            }
            "bz2" => Cow::Owned(limited(&mut bzip2::read::BzDecoder::new(rec.data))?),
            other => {
                return Err(RosError::Unsupported {
                    path: self.path.clone(),
                    detail: format!("chunk compression {other:?} at byte {}", rec.offset),
                })
            }
        };
        if data.len() != size {
            return Err(corrupt(format!(
                "chunk holds {} bytes, header says {size}",
                data.len()
            )));
        }
        Ok(data)
    }

    pub fn iter(&self) -> Bag1Iter<'_> {
        Bag1Iter {
            bag: self,
            pos: self.chunks.start,
            chunk: None,
            done: false,
        }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    fn truncated(&self, offset: usize, what: &str) -> RosError {
        RosError::Truncated {
            path: self.path.clone(),
            offset: offset as u64,
            what: what.to_string(),
        }
    }

    fn corrupt(&self, offset: usize, what: &'static str, detail: String) -> RosError {
        RosError::Corrupt {
            path: self.path.clone(),
            offset: offset as u64,
            what,
            detail,
        }
    }

    /// Map a record-layer error; `base` is the file offset of the parsed buffer.
    fn record_error(&self, e: RecordError, base: usize) -> RosError {
        match e {
            RecordError::Truncated { offset, what } => self.truncated(base + offset, what),
            RecordError::Corrupt { offset, detail } => {
                self.corrupt(base + offset, "record", detail)
            }
        }
    }
}

/// A connection record: `conn`, `topic` in the record header; `type`,
/// `message_definition` in the connection header stored as its data.
struct ConnRecord {
    id: u32,
    topic: String,
    type_name: String,
    definition: String,
}

fn connection(path: &Path, rec: &Record<'_>) -> Result<ConnRecord, RosError> {
    let bad = |detail: &str| RosError::Corrupt {
        path: path.to_path_buf(),
        offset: rec.offset as u64,
        what: "connection record",
        detail: detail.to_string(),
    };
    let id = rec.header.u32(b"conn").ok_or_else(|| bad("missing conn"))?;
    let topic = rec
        .header
        .str(b"topic")
        .ok_or_else(|| bad("missing topic"))?;
    let inner = Header::parse(rec.data).map_err(|e| bad(&e))?;
    let type_name = inner.str(b"type").ok_or_else(|| bad("missing type"))?;
    let definition = inner.str(b"message_definition").unwrap_or_default();
    Ok(ConnRecord {
        id,
        topic: topic.into(),
        type_name: type_name.into(),
        definition: definition.into(),
    })
}

/// The chunk being walked: its payload and the next record position in it.
struct Chunk<'a> {
    data: Cow<'a, [u8]>,
    pos: usize,
    /// File offset of the chunk record (for errors).
    offset: usize,
}

/// Walks all messages of a [`Bag1`] in file order (lending: each message borrows
/// the iterator until the next call).
pub(crate) struct Bag1Iter<'a> {
    bag: &'a Bag1,
    pos: usize,
    chunk: Option<Chunk<'a>>,
    done: bool,
}

/// Where the next message's bytes are.
enum Found {
    InChunk(Range<usize>),
    TopLevel(Range<usize>),
}

impl<'a> Bag1Iter<'a> {
    /// Next message whose registry index is `wanted`.
    pub fn next_raw(&mut self, wanted: &[bool]) -> Option<Result<RawRef<'_>, RosError>> {
        if self.done {
            return None;
        }
        let (conn, time, found) = loop {
            match self.advance() {
                Ok(Some(x)) if wanted.get(x.0).copied().unwrap_or(false) => break x,
                Ok(Some(_)) => {}
                Ok(None) => {
                    self.done = true;
                    return None;
                }
                Err(e) => {
                    self.done = true;
                    return Some(Err(e));
                }
            }
        };
        let data = match found {
            Found::TopLevel(r) => &self.bag.bytes[r],
            Found::InChunk(r) => match &self.chunk {
                Some(c) => &c.data[r],
                None => return None,
            },
        };
        Some(Ok(RawRef {
            conn,
            log_time_ns: time,
            data,
        }))
    }

    /// Find the next message data record: (registry index, log time ns, location).
    fn advance(&mut self) -> Result<Option<(usize, u64, Found)>, RosError> {
        let bag = self.bag;
        loop {
            if let Some(chunk) = &mut self.chunk {
                match read_record(&chunk.data, chunk.pos) {
                    Ok(Some((rec, next))) => {
                        chunk.pos = next;
                        if rec.op() == Some(op::MESSAGE_DATA) {
                            let (conn, t) = message_header(bag, &rec, chunk.offset)?;
                            return Ok(Some((
                                conn,
                                t,
                                Found::InChunk(next - rec.data.len()..next),
                            )));
                        }
                        continue;
                    }
                    Ok(None) => self.chunk = None,
                    Err(e) => {
                        let offset = chunk.offset;
                        return Err(bag.corrupt(offset, "chunk", format!("inner record: {e}")));
                    }
                }
            }
            let buf = &bag.bytes[..bag.chunks.end];
            let Some((rec, next)) =
                read_record(buf, self.pos).map_err(|e| bag.record_error(e, 0))?
            else {
                return Ok(None);
            };
            self.pos = next;
            match rec.op() {
                Some(op::CHUNK) => {
                    let data = bag.decompress(&rec)?;
                    self.chunk = Some(Chunk {
                        data,
                        pos: 0,
                        offset: rec.offset,
                    });
                }
                Some(op::MESSAGE_DATA) => {
                    let (conn, t) = message_header(bag, &rec, rec.offset)?;
                    return Ok(Some((
                        conn,
                        t,
                        Found::TopLevel(next - rec.data.len()..next),
                    )));
                }
                _ => {}
            }
        }
    }
}

/// Registry index and log time (ns) of a message data record.
fn message_header(bag: &Bag1, rec: &Record<'_>, offset: usize) -> Result<(usize, u64), RosError> {
    let id = rec
        .header
        .u32(b"conn")
        .ok_or_else(|| bag.corrupt(offset, "message record", "missing conn".into()))?;
    let time = rec
        .header
        .time_ns(b"time")
        .ok_or_else(|| bag.corrupt(offset, "message record", "missing time".into()))?;
    let conn = *bag.conn_map.get(&id).ok_or_else(|| {
        bag.corrupt(
            offset,
            "message record",
            format!("message for unknown connection {id}"),
        )
    })?;
    Ok((conn, time))
}
