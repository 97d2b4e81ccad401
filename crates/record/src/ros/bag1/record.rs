//! ROS 1 bag v2.0 record layer: `u32 header_len, header, u32 data_len, data`, where the
//! header is a list of `u32 field_len, name=value` fields. Pure slicing, no panics.

use std::fmt;

/// Record opcodes (the `op` header field).
pub(crate) mod op {
    pub const MESSAGE_DATA: u8 = 0x02;
    pub const BAG_HEADER: u8 = 0x03;
    pub const INDEX_DATA: u8 = 0x04;
    pub const CHUNK: u8 = 0x05;
    pub const CHUNK_INFO: u8 = 0x06;
    pub const CONNECTION: u8 = 0x07;
}

pub(crate) const MAGIC: &[u8] = b"#ROSBAG V2.0\n";

/// Why a record could not be read; `offset` is relative to the buffer parsed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum RecordError {
    /// The buffer ends inside the record.
    Truncated { offset: usize, what: &'static str },
    /// A length or field is malformed.
    Corrupt { offset: usize, detail: String },
}

impl fmt::Display for RecordError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Truncated { offset, what } => write!(f, "truncated {what} at byte {offset}"),
            Self::Corrupt { offset, detail } => {
                write!(f, "corrupt record at byte {offset}: {detail}")
            }
        }
    }
}

/// One record, borrowed from the buffer.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Record<'a> {
    /// Offset of the record's first byte in the parsed buffer.
    pub offset: usize,
    pub header: Header<'a>,
    pub data: &'a [u8],
}

impl Record<'_> {
    pub fn op(&self) -> Option<u8> {
        self.header.get(b"op").and_then(|v| v.first().copied())
    }
}

fn read_u32(buf: &[u8], pos: usize) -> Option<u32> {
    let b = buf.get(pos..pos.checked_add(4)?)?;
    Some(u32::from_le_bytes(b.try_into().ok()?))
}

/// Read the record starting at `pos`; `Ok(None)` at the end of the buffer.
/// Returns the record and the position just after it.
pub(crate) fn read_record(
    buf: &[u8],
    pos: usize,
) -> Result<Option<(Record<'_>, usize)>, RecordError> {
    if pos >= buf.len() {
        return Ok(None);
    }
    let truncated = |what| RecordError::Truncated { offset: pos, what };
    let hlen = read_u32(buf, pos).ok_or(truncated("record header length"))? as usize;
    let hstart = pos + 4;
    let header = buf
        .get(hstart..hstart.saturating_add(hlen))
        .ok_or(truncated("record header"))?;
    let dpos = hstart + hlen;
    let dlen = read_u32(buf, dpos).ok_or(truncated("record data length"))? as usize;
    let dstart = dpos + 4;
    let data = buf
        .get(dstart..dstart.saturating_add(dlen))
        .ok_or(truncated("record data"))?;
    let header = Header::parse(header).map_err(|detail| RecordError::Corrupt {
        offset: pos,
        detail,
    })?;
    Ok(Some((
        Record {
            offset: pos,
            header,
            data,
        },
        dstart + dlen,
    )))
}

/// The `name=value` fields of a record header (or of a connection header).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Header<'a> {
    raw: &'a [u8],
}

impl<'a> Header<'a> {
    /// Validate the field framing once so lookups can't fail later.
    pub fn parse(raw: &'a [u8]) -> Result<Self, String> {
        let mut pos = 0;
        while pos < raw.len() {
            let len = read_u32(raw, pos).ok_or("header field length cut off")? as usize;
            let field = raw
                .get(pos + 4..(pos + 4).saturating_add(len))
                .ok_or("header field overruns header")?;
            if !field.contains(&b'=') {
                return Err("header field without '='".into());
            }
            pos += 4 + len;
        }
        Ok(Self { raw })
    }

    fn fields(&self) -> impl Iterator<Item = (&'a [u8], &'a [u8])> + '_ {
        let raw = self.raw;
        let mut pos = 0;
        std::iter::from_fn(move || {
            let len = read_u32(raw, pos)? as usize;
            let field = raw.get(pos + 4..(pos + 4).saturating_add(len))?;
            pos += 4 + len;
            let eq = field.iter().position(|&b| b == b'=')?;
            Some((&field[..eq], &field[eq + 1..]))
        })
    }

    /// Value of the first field called `name`.
    pub fn get(&self, name: &[u8]) -> Option<&'a [u8]> {
        self.fields().find(|(n, _)| *n == name).map(|(_, v)| v)
    }

    pub fn u32(&self, name: &[u8]) -> Option<u32> {
        let v = self.get(name)?;
        Some(u32::from_le_bytes(v.try_into().ok()?))
    }

    pub fn u64(&self, name: &[u8]) -> Option<u64> {
        let v = self.get(name)?;
        Some(u64::from_le_bytes(v.try_into().ok()?))
    }

    /// A ROS 1 `time` field (`u32 sec, u32 nsec`) as ns since the epoch.
    pub fn time_ns(&self, name: &[u8]) -> Option<u64> {
        let v = self.get(name)?;
        let sec = u32::from_le_bytes(v.get(0..4)?.try_into().ok()?);
        let nsec = u32::from_le_bytes(v.get(4..8)?.try_into().ok()?);
        (v.len() == 8).then(|| u64::from(sec) * 1_000_000_000 + u64::from(nsec))
    }

    pub fn str(&self, name: &[u8]) -> Option<&'a str> {
        std::str::from_utf8(self.get(name)?).ok()
    }
}

/// Append one `name=value` header field.
pub(crate) fn put_field(out: &mut Vec<u8>, name: &str, value: &[u8]) {
    let len = (name.len() + 1 + value.len()) as u32;
    out.extend_from_slice(&len.to_le_bytes());
    out.extend_from_slice(name.as_bytes());
    out.push(b'=');
    out.extend_from_slice(value);
}

/// Append a whole record built from header fields and data.
pub(crate) fn put_record(out: &mut Vec<u8>, header: &[u8], data: &[u8]) {
    out.extend_from_slice(&(header.len() as u32).to_le_bytes());
    out.extend_from_slice(header);
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    out.extend_from_slice(data);
}

/// ns since the epoch as a ROS 1 `time` (`u32 sec, u32 nsec`), if it fits.
pub(crate) fn time_bytes(ns: u64) -> Option<[u8; 8]> {
    let sec = u32::try_from(ns / 1_000_000_000).ok()?;
    let nsec = (ns % 1_000_000_000) as u32;
    let mut b = [0u8; 8];
    b[..4].copy_from_slice(&sec.to_le_bytes());
    b[4..].copy_from_slice(&nsec.to_le_bytes());
    Some(b)
}
