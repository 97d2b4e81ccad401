//! A hardened front-to-back record walker over an MCAP file, chunks flattened.
//!
//! The `mcap` crate frames the top-level records (`LinearReader`, with a record length
//! limit) and parses every record body (`parse_record`); chunk payloads are
//! decompressed and split into records here. Reason: in mcap 0.26 the chunk path of
//! `ChunkFlattener` / `MessageStream` trusts inner record lengths: one corrupt length
//! either allocates that many bytes up front (process abort) or underflows
//! `compressed_remaining` (panic), both found by `tests/fuzz.rs`.

use std::io::Read;

use mcap::read::parse_record;
use mcap::records::Record;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use mcap::{McapError, McapResult};

use crate::ros::source::MAX_DECOMPRESSED;

/// Opcode (1 byte) + record length (8 bytes).
const RECORD_PREFIX: usize = 9;
const OP_CHUNK: u8 = 0x06;

pub(crate) struct Records<'a> {
    buf: &'a [u8],
    reader: LinearReader,
    /// Decompressed payload of the chunk being walked, and the next position in it.
    chunk: Option<(Vec<u8>, usize)>,
}

impl<'a> Records<'a> {
    pub fn new(buf: &'a [u8]) -> Self {
        let options = LinearReaderOptions::default()
            .with_emit_chunks(true)
            .with_record_length_limit(buf.len());
        Self {
            buf,
            reader: LinearReader::new_with_options(options),
            chunk: None,
        }
    }

    /// Next record inside the current chunk, if any is left.
    fn next_in_chunk(&mut self) -> Option<McapResult<Record<'static>>> {
        let (data, pos) = self.chunk.as_mut()?;
        if *pos >= data.len() {
            self.chunk = None;
            return None;
        }
        let rest = &data[*pos..];
        let Some(prefix) = rest.get(..RECORD_PREFIX) else {
            self.chunk = None;
            return Some(Err(McapError::UnexpectedEoc));
        };
        let op = prefix[0];
        let len = u64::from_le_bytes(prefix[1..].try_into().unwrap_or_default());
        let body = usize::try_from(len)
            .ok()
            .and_then(|n| rest.get(RECORD_PREFIX..RECORD_PREFIX.checked_add(n)?));
        let Some(body) = body else {
            self.chunk = None;
            return Some(Err(McapError::UnexpectedEoc));
        };
        *pos += RECORD_PREFIX + body.len();
        Some(parse_record(op, body).map(Record::into_owned))
    }
}

impl Iterator for Records<'_> {
    type Item = McapResult<Record<'static>>;

    fn next(&mut self) -> Option<Self::Item> {
        if let Some(rec) = self.next_in_chunk() {
            return Some(rec);
        }
        while let Some(event) = self.reader.next_event() {
            match event {
                Ok(LinearReadEvent::ReadRequest(need)) => {
                    let n = need.min(self.buf.len());
                    self.reader.insert(n).copy_from_slice(&self.buf[..n]);
                    self.reader.notify_read(n);
                    self.buf = &self.buf[n..];
                }
                Ok(LinearReadEvent::Record {
                    data,
                    opcode: OP_CHUNK,
                }) => {
                    let payload = match parse_record(OP_CHUNK, data) {
                        Ok(Record::Chunk { header, data }) => {
                            decompress(&header.compression, header.uncompressed_size, &data)
                        }
                        Ok(_) => Err(McapError::BadIndex),
                        Err(e) => Err(e),
                    };
                    match payload {
                        Ok(p) => {
                            self.chunk = Some((p, 0));
                            match self.next_in_chunk() {
                                Some(rec) => return Some(rec),
                                None => continue,
                            }
                        }
                        Err(e) => return Some(Err(e)),
                    }
                }
                Ok(LinearReadEvent::Record { data, opcode }) => {
                    return Some(parse_record(opcode, data).map(Record::into_owned));
                }
                Err(e) => return Some(Err(e)),
            }
        }
        None
    }
}

/// Chunk payload, checked to be exactly `size` bytes (capped at [`MAX_DECOMPRESSED`]).
fn decompress(compression: &str, size: u64, data: &[u8]) -> McapResult<Vec<u8>> {
    if size > MAX_DECOMPRESSED {
        return Err(McapError::DecompressionError(format!(
            "chunk claims {size} bytes"
        )));
    }
    let read = |r: &mut dyn Read| -> McapResult<Vec<u8>> {
        let mut out = Vec::with_capacity((size as usize).min(64 << 20));
        r.take(size + 1)
            .read_to_end(&mut out)
            .map_err(|e| McapError::DecompressionError(e.to_string()))?;
        Ok(out)
    };
    let out = match compression {
        "" => data.to_vec(),
        "zstd" => read(&mut zstd::stream::read::Decoder::new(data).map_err(McapError::Io)?)?,
        "lz4" => read(&mut lz4::Decoder::new(data).map_err(McapError::Io)?)?,
        other => return Err(McapError::UnsupportedCompression(other.to_string())),
    };
    if out.len() as u64 != size {
        return Err(McapError::DecompressionError(format!(
            "chunk holds {} bytes, header says {size}",
            out.len()
        )));
    }
    Ok(out)
}
