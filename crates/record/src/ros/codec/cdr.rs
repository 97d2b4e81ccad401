//! OMG CDR (XCDR1, "plain CDR") as used by ROS 2 rmw implementations and rosbag2.
//! Hand-written (see [`super`]): the crates either allocate from untrusted lengths or align
//! wrongly.
//!
//! Layout: a 4-byte encapsulation header (`00 01` little endian / `00 00` big endian,
//! then 2 option bytes), then the fields. Each primitive is aligned to its own size
//! relative to the byte after the header. Strings are `u32` length *including* the
//! NUL terminator, the bytes, then NUL. Sequences are a `u32` count then the elements;
//! an empty sequence adds no alignment padding (as Python `rosbags` does).
//! Up to 3 trailing padding bytes after the last field are accepted.

use super::{sec_i32, wire_len, DResult, EResult, WireRead, WireWrite};
use crate::ros::error::{DecodeError, DecodeErrorKind, Encoding};
use crate::ros::time::{Duration, Header, Time};

const HEADER_LEN: usize = 4;

/// Reads a CDR body from a borrowed buffer.
pub(crate) struct CdrReader<'a> {
    /// Bytes after the encapsulation header.
    buf: &'a [u8],
    pos: usize,
    little: bool,
}

impl<'a> CdrReader<'a> {
    pub(crate) fn new(data: &'a [u8]) -> DResult<Self> {
        if data.len() < HEADER_LEN {
            return Err(err(
                "encapsulation",
                0,
                DecodeErrorKind::Truncated {
                    need: HEADER_LEN,
                    have: data.len(),
                },
            ));
        }
        let little = match [data[0], data[1]] {
            [0, 1] => true,
            [0, 0] => false,
            bytes => {
                return Err(err(
                    "encapsulation",
                    0,
                    DecodeErrorKind::BadEncapsulation { bytes },
                ))
            }
        };
        Ok(Self {
            buf: &data[HEADER_LEN..],
            pos: 0,
            little,
        })
    }

    fn left(&self) -> usize {
        self.buf.len().saturating_sub(self.pos)
    }

    /// Skip padding so the next read is aligned to `n` (a power of two).
    fn align(&mut self, n: usize) {
        self.pos = (self.pos + n - 1) & !(n - 1);
    }

    fn take(&mut self, field: &'static str, n: usize) -> DResult<&'a [u8]> {
        let have = self.left();
        let end = self.pos.checked_add(n).filter(|_| n <= have);
        match end.and_then(|end| self.buf.get(self.pos..end)) {
            Some(s) => {
                self.pos += n;
                Ok(s)
            }
            None => Err(err(
                field,
                self.pos + HEADER_LEN,
                DecodeErrorKind::Truncated { need: n, have },
            )),
        }
    }

    fn array<const N: usize>(&mut self, field: &'static str) -> DResult<[u8; N]> {
        self.align(N);
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(field, N)?);
        Ok(a)
    }
}

fn err(field: &'static str, offset: usize, kind: DecodeErrorKind) -> DecodeError {
    DecodeError::new(Encoding::Cdr, field, offset, kind)
}

impl WireRead for CdrReader<'_> {
    fn u32(&mut self, field: &'static str) -> DResult<u32> {
        let b = self.array::<4>(field)?;
        Ok(if self.little {
            u32::from_le_bytes(b)
        } else {
            u32::from_be_bytes(b)
        })
    }

    fn i32(&mut self, field: &'static str) -> DResult<i32> {
        Ok(self.u32(field)? as i32)
    }

    fn f64(&mut self, field: &'static str) -> DResult<f64> {
        let b = self.array::<8>(field)?;
        Ok(if self.little {
            f64::from_le_bytes(b)
        } else {
            f64::from_be_bytes(b)
        })
    }

    fn string(&mut self, field: &'static str) -> DResult<String> {
        let len = self.u32(field)? as usize;
        let start = self.pos + HEADER_LEN;
        if len > self.left() {
            return Err(err(
                field,
                start,
                DecodeErrorKind::BadLength {
                    len: len as u64,
                    have: self.left(),
                },
            ));
        }
        let bytes = self.take(field, len)?;
        match bytes.split_last() {
            None => Ok(String::new()),
            Some((0, text)) => String::from_utf8(text.to_vec())
                .map_err(|_| err(field, start, DecodeErrorKind::BadString)),
            Some(_) => Err(err(field, start, DecodeErrorKind::BadString)),
        }
    }

    fn seq_len(&mut self, field: &'static str, min_elem: usize) -> DResult<usize> {
        let n = self.u32(field)? as usize;
        if n.saturating_mul(min_elem) > self.left() {
            return Err(err(
                field,
                self.pos + HEADER_LEN,
                DecodeErrorKind::BadLength {
                    len: n as u64,
                    have: self.left(),
                },
            ));
        }
        Ok(n)
    }

    fn f64_seq(&mut self, field: &'static str) -> DResult<Vec<f64>> {
        let n = self.seq_len(field, 8)?;
        if n == 0 {
            return Ok(Vec::new());
        }
        self.align(8);
        let bytes = self.take(field, n * 8)?;
        let conv = if self.little {
            f64::from_le_bytes
        } else {
            f64::from_be_bytes
        };
        Ok(bytes
            .chunks_exact(8)
            .map(|c| conv(c.try_into().unwrap_or_default()))
            .collect())
    }

    fn time(&mut self, field: &'static str) -> DResult<Time> {
        let sec = self.i32(field)?;
        let nanosec = self.u32(field)?;
        Ok(Time::from_parts(sec.into(), nanosec.into()))
    }

    fn duration(&mut self, field: &'static str) -> DResult<Duration> {
        let sec = self.i32(field)?;
        let nanosec = self.u32(field)?;
        Ok(Duration::from_parts(sec.into(), nanosec.into()))
    }

    fn header(&mut self) -> DResult<Header> {
        let stamp = self.time("stamp").map_err(|e| e.within("header"))?;
        let frame_id = self.string("frame_id").map_err(|e| e.within("header"))?;
        Ok(Header {
            seq: 0,
            stamp,
            frame_id,
        })
    }

    fn finish(&self) -> DResult<()> {
        match self.left() {
            0..=3 => Ok(()),
            count => Err(err(
                "",
                self.pos + HEADER_LEN,
                DecodeErrorKind::TrailingBytes { count },
            )),
        }
    }
}

/// Writes a little-endian CDR body (with its encapsulation header) into a buffer.
pub(crate) struct CdrWriter<'a> {
    buf: &'a mut Vec<u8>,
    /// Index of the first byte after the encapsulation header.
    base: usize,
}

impl<'a> CdrWriter<'a> {
    pub(crate) fn new(buf: &'a mut Vec<u8>) -> Self {
        buf.extend_from_slice(&[0, 1, 0, 0]);
        let base = buf.len();
        Self { buf, base }
    }

    fn align(&mut self, n: usize) {
        let pos = self.buf.len() - self.base;
        let pad = (n - pos % n) % n;
        self.buf.resize(self.buf.len() + pad, 0);
    }
}

impl WireWrite for CdrWriter<'_> {
    fn u32(&mut self, v: u32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    fn i32(&mut self, v: i32) {
        self.u32(v as u32);
    }

    fn f64(&mut self, v: f64) {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    fn string(&mut self, field: &str, v: &str) -> EResult<()> {
        self.u32(wire_len(field, v.len() + 1)?);
        self.buf.extend_from_slice(v.as_bytes());
        self.buf.push(0);
        Ok(())
    }

    fn seq_len(&mut self, field: &str, n: usize) -> EResult<()> {
        self.u32(wire_len(field, n)?);
        Ok(())
    }

    fn f64_seq(&mut self, field: &str, v: &[f64]) -> EResult<()> {
        self.seq_len(field, v.len())?;
        if !v.is_empty() {
            self.align(8);
            v.iter()
                .for_each(|x| self.buf.extend_from_slice(&x.to_le_bytes()));
        }
        Ok(())
    }

    fn time(&mut self, field: &str, t: Time) -> EResult<()> {
        self.i32(sec_i32(field, t.sec)?);
        self.u32(t.nanosec);
        Ok(())
    }

    fn duration(&mut self, field: &str, d: Duration) -> EResult<()> {
        self.i32(sec_i32(field, d.sec)?);
        self.u32(d.nanosec);
        Ok(())
    }

    fn header(&mut self, h: &Header) -> EResult<()> {
        self.time("header.stamp", h.stamp)?;
        self.string("header.frame_id", &h.frame_id)
    }
}
