//! ROS 1 bag v2.0 writer: uncompressed chunks, index data after each chunk, and an
//! index section (connections + chunk infos) so `rosbag`/`rosbags` read it indexed.
//!
//! The bag header at the start of the file holds the index position, known only at the
//! end, and [`crate::write_atomic_with`] streams forward only: the records after the header
//! are spooled to an anonymous temporary file (unlinked, gone when dropped; memory stays
//! flat) and copied behind the header once every message has encoded.

use std::borrow::Borrow;
use std::collections::BTreeMap;
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use super::record::{op, put_field, put_record, time_bytes, MAGIC};
use crate::ros::codec::encode;
use crate::ros::defs;
use crate::ros::error::{Encoding, RosError};
use crate::ros::log::Message;
use crate::ros::msgs::{MsgKind, RosMsg, StateLayout};
use crate::ros::output::write_file;

/// Uncompressed chunk size that triggers a new chunk (bytes), as `rosbag record`.
const CHUNK_THRESHOLD: usize = 768 * 1024;
/// The bag header record is padded to this size (bytes) so it can be rewritten.
const BAG_HEADER_LEN: usize = 4096;

/// Write `messages` to a new ROS 1 bag at `path` (overwritten if it exists).
///
/// Each topic gets one connection with the canonical ROS 1 type name, md5sum and
/// full message definition. Messages are stored in the order given; log times are
/// ns since the Unix epoch and must fit ROS 1 `time` (u32 seconds). The
/// controller state must use the classic layout (ROS 1 has no other). Nothing is left at
/// `path` if a message fails to encode.
pub fn write_bag1<I>(path: impl AsRef<Path>, messages: I) -> Result<(), RosError>
where
    I: IntoIterator,
    I::Item: Borrow<Message>,
{
    let path = path.as_ref();
    let io = |e| RosError::io(path, e);
    let spool = tempfile::tempfile().map_err(io)?;
    let mut w = BagWriter::new(path, BufWriter::new(spool));
    for m in messages {
        w.add(m.borrow())?;
    }
    let (header, spool) = w.finish().map_err(io)?;
    let mut spool = spool.into_inner().map_err(|e| io(e.into_error()))?;
    write_file(path, |out| {
        let mut copy = |out: &mut dyn Write| -> std::io::Result<()> {
            spool.seek(SeekFrom::Start(0))?;
            out.write_all(MAGIC)?;
            out.write_all(&header)?;
            std::io::copy(&mut spool, out)?;
            Ok(())
        };
        copy(out).map_err(io)
    })
}

struct ConnInfo {
    id: u32,
    topic: String,
    kind: MsgKind,
}

#[derive(Default)]
struct ChunkInfo {
    pos: u64,
    start_ns: u64,
    end_ns: u64,
    /// Connection id → message count.
    counts: BTreeMap<u32, u32>,
}

/// Writes the records that follow the bag header to `out`; [`BagWriter::finish`] returns the
/// header record that goes before them.
struct BagWriter<W: Write> {
    path: PathBuf,
    out: W,
    /// File offset of the next record (the magic and the bag header come first).
    pos: u64,
    conns: Vec<ConnInfo>,
    by_topic: BTreeMap<String, usize>,
    chunk: Vec<u8>,
    /// Connection id → (time ns, offset in chunk) of the open chunk's messages.
    chunk_index: BTreeMap<u32, Vec<(u64, u32)>>,
    chunk_info: ChunkInfo,
    chunks: Vec<ChunkInfo>,
    body: Vec<u8>,
}

impl<W: Write> BagWriter<W> {
    fn new(path: &Path, out: W) -> Self {
        Self {
            path: path.to_path_buf(),
            out,
            pos: (MAGIC.len() + BAG_HEADER_LEN) as u64,
            conns: Vec::new(),
            by_topic: BTreeMap::new(),
            chunk: Vec::new(),
            chunk_index: BTreeMap::new(),
            chunk_info: ChunkInfo::default(),
            chunks: Vec::new(),
            body: Vec::new(),
        }
    }

    fn write_error(&self, topic: &str, field: &str, detail: String) -> RosError {
        RosError::Write {
            path: self.path.clone(),
            topic: topic.into(),
            field: field.into(),
            detail,
        }
    }

    /// Connection of `topic`, created (and its record put in the chunk) on first use.
    fn connection(&mut self, topic: &str, msg: &RosMsg) -> Result<u32, RosError> {
        if let RosMsg::JointTrajectoryControllerState(s) = msg {
            if s.layout() == StateLayout::Jazzy {
                return Err(self.write_error(
                    topic,
                    "jazzy",
                    "ROS 1 has only the classic controller-state layout".into(),
                ));
            }
        }
        if let Some(&i) = self.by_topic.get(topic) {
            let c = &self.conns[i];
            if c.kind != msg.kind() {
                let detail = format!(
                    "topic already has type {}, got {}",
                    c.kind.ros1_name(),
                    msg.kind().ros1_name()
                );
                return Err(self.write_error(topic, "type", detail));
            }
            return Ok(c.id);
        }
        let id = self.conns.len() as u32;
        let c = ConnInfo {
            id,
            topic: topic.to_string(),
            kind: msg.kind(),
        };
        put_connection(&mut self.chunk, &c);
        self.by_topic.insert(topic.to_string(), self.conns.len());
        self.conns.push(c);
        Ok(id)
    }

    fn add(&mut self, m: &Message) -> Result<(), RosError> {
        let topic = &*m.topic;
        let id = self.connection(topic, &m.msg)?;
        let time = time_bytes(m.log_time_ns).ok_or_else(|| {
            self.write_error(
                topic,
                "log_time_ns",
                format!("{} ns does not fit ROS 1 time", m.log_time_ns),
            )
        })?;
        encode(&m.msg, Encoding::Ros1, &mut self.body)
            .map_err(|e| self.write_error(topic, &e.field, e.detail))?;

        let offset = self.chunk.len() as u32;
        let mut header = Vec::with_capacity(40);
        put_field(&mut header, "op", &[op::MESSAGE_DATA]);
        put_field(&mut header, "conn", &id.to_le_bytes());
        put_field(&mut header, "time", &time);
        put_record(&mut self.chunk, &header, &self.body);

        let info = &mut self.chunk_info;
        if info.counts.is_empty() {
            info.start_ns = m.log_time_ns;
            info.end_ns = m.log_time_ns;
        }
        info.start_ns = info.start_ns.min(m.log_time_ns);
        info.end_ns = info.end_ns.max(m.log_time_ns);
        *info.counts.entry(id).or_default() += 1;
        self.chunk_index
            .entry(id)
            .or_default()
            .push((m.log_time_ns, offset));
        if self.chunk.len() >= CHUNK_THRESHOLD {
            self.flush_chunk()
                .map_err(|e| RosError::io(&self.path, e))?;
        }
        Ok(())
    }

    fn emit(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.out.write_all(bytes)?;
        self.pos += bytes.len() as u64;
        Ok(())
    }

    /// Write the open chunk record and its index data records.
    fn flush_chunk(&mut self) -> std::io::Result<()> {
        if self.chunk.is_empty() {
            return Ok(());
        }
        let mut info = std::mem::take(&mut self.chunk_info);
        info.pos = self.pos;
        let mut header = Vec::new();
        put_field(&mut header, "op", &[op::CHUNK]);
        put_field(&mut header, "compression", b"none");
        put_field(
            &mut header,
            "size",
            &(self.chunk.len() as u32).to_le_bytes(),
        );
        let mut rec = Vec::with_capacity(self.chunk.len() + 64);
        put_record(&mut rec, &header, &self.chunk);
        for (conn, entries) in std::mem::take(&mut self.chunk_index) {
            let mut header = Vec::new();
            put_field(&mut header, "op", &[op::INDEX_DATA]);
            put_field(&mut header, "ver", &1u32.to_le_bytes());
            put_field(&mut header, "conn", &conn.to_le_bytes());
            put_field(&mut header, "count", &(entries.len() as u32).to_le_bytes());
            let mut data = Vec::with_capacity(entries.len() * 12);
            for (t, off) in entries {
                data.extend_from_slice(&time_bytes(t).unwrap_or_default());
                data.extend_from_slice(&off.to_le_bytes());
            }
            put_record(&mut rec, &header, &data);
        }
        self.emit(&rec)?;
        self.chunk.clear();
        self.chunks.push(info);
        Ok(())
    }

    /// Write the index section; returns the bag header record and the writer.
    fn finish(mut self) -> std::io::Result<(Vec<u8>, W)> {
        self.flush_chunk()?;
        let index_pos = self.pos;
        let mut rec = Vec::new();
        for c in &self.conns {
            put_connection(&mut rec, c);
        }
        for info in &self.chunks {
            let mut header = Vec::new();
            put_field(&mut header, "op", &[op::CHUNK_INFO]);
            put_field(&mut header, "ver", &1u32.to_le_bytes());
            put_field(&mut header, "chunk_pos", &info.pos.to_le_bytes());
            put_field(
                &mut header,
                "start_time",
                &time_bytes(info.start_ns).unwrap_or_default(),
            );
            put_field(
                &mut header,
                "end_time",
                &time_bytes(info.end_ns).unwrap_or_default(),
            );
            put_field(
                &mut header,
                "count",
                &(info.counts.len() as u32).to_le_bytes(),
            );
            let data: Vec<u8> = info
                .counts
                .iter()
                .flat_map(|(c, n)| c.to_le_bytes().into_iter().chain(n.to_le_bytes()))
                .collect();
            put_record(&mut rec, &header, &data);
        }
        self.emit(&rec)?;
        self.out.flush()?;
        let header = bag_header(index_pos, self.conns.len() as u32, self.chunks.len() as u32);
        Ok((header, self.out))
    }
}

/// A connection record: header `op, conn, topic`; data = connection header with
/// `topic, type, md5sum, message_definition`.
fn put_connection(out: &mut Vec<u8>, c: &ConnInfo) {
    let (definition, md5) = defs::ros1(c.kind);
    let mut header = Vec::new();
    put_field(&mut header, "op", &[op::CONNECTION]);
    put_field(&mut header, "conn", &c.id.to_le_bytes());
    put_field(&mut header, "topic", c.topic.as_bytes());
    let mut data = Vec::new();
    put_field(&mut data, "topic", c.topic.as_bytes());
    put_field(&mut data, "type", c.kind.ros1_name().as_bytes());
    put_field(&mut data, "md5sum", md5.as_bytes());
    put_field(&mut data, "message_definition", definition.as_bytes());
    put_record(out, &header, &data);
}

/// The bag header record, padded with spaces to [`BAG_HEADER_LEN`] bytes.
fn bag_header(index_pos: u64, conn_count: u32, chunk_count: u32) -> Vec<u8> {
    let mut header = Vec::new();
    put_field(&mut header, "op", &[op::BAG_HEADER]);
    put_field(&mut header, "index_pos", &index_pos.to_le_bytes());
    put_field(&mut header, "conn_count", &conn_count.to_le_bytes());
    put_field(&mut header, "chunk_count", &chunk_count.to_le_bytes());
    let pad = vec![b' '; BAG_HEADER_LEN - 8 - header.len()];
    let mut rec = Vec::with_capacity(BAG_HEADER_LEN);
    put_record(&mut rec, &header, &pad);
    rec
}
