//! ROS 1 serialization (hand-written: no crate implements it; see [`super`]): little endian,
//! packed (no alignment), strings and
//! sequences as a `u32` count then the bytes/elements (strings without NUL),
//! `time` = `u32 secs, u32 nsecs`, `duration` = `i32 secs, i32 nsecs`,
//! `Header` = `u32 seq, time stamp, string frame_id`. No trailing bytes allowed.

use super::{sec_i32, wire_len, DResult, EResult, EncodeError, WireRead, WireWrite};
use crate::ros::error::{DecodeError, DecodeErrorKind, Encoding};
use crate::ros::time::{Duration, Header, Time};

/// Reads a ROS 1 message body from a borrowed buffer.
pub(crate) struct Ros1Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> Ros1Reader<'a> {
    pub(crate) fn new(buf: &'a [u8]) -> Self {
        Self { buf, pos: 0 }
    }

    fn left(&self) -> usize {
        self.buf.len().saturating_sub(self.pos)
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
                self.pos,
                DecodeErrorKind::Truncated { need: n, have },
            )),
        }
    }

    fn array<const N: usize>(&mut self, field: &'static str) -> DResult<[u8; N]> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(field, N)?);
        Ok(a)
    }
}

fn err(field: &'static str, offset: usize, kind: DecodeErrorKind) -> DecodeError {
    DecodeError::new(Encoding::Ros1, field, offset, kind)
}

impl WireRead for Ros1Reader<'_> {
    fn u32(&mut self, field: &'static str) -> DResult<u32> {
        Ok(u32::from_le_bytes(self.array(field)?))
    }

    fn i32(&mut self, field: &'static str) -> DResult<i32> {
        Ok(i32::from_le_bytes(self.array(field)?))
    }

    fn f64(&mut self, field: &'static str) -> DResult<f64> {
        Ok(f64::from_le_bytes(self.array(field)?))
    }

    fn string(&mut self, field: &'static str) -> DResult<String> {
        let len = self.u32(field)? as usize;
        let start = self.pos;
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
        String::from_utf8(bytes.to_vec()).map_err(|_| err(field, start, DecodeErrorKind::BadString))
    }

    fn seq_len(&mut self, field: &'static str, min_elem: usize) -> DResult<usize> {
        let n = self.u32(field)? as usize;
        if n.saturating_mul(min_elem) > self.left() {
            return Err(err(
                field,
                self.pos,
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
        let bytes = self.take(field, n * 8)?;
        Ok(bytes
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap_or_default()))
            .collect())
    }

    fn time(&mut self, field: &'static str) -> DResult<Time> {
        let sec = self.u32(field)?;
        let nsec = self.u32(field)?;
        Ok(Time::from_parts(sec.into(), nsec.into()))
    }

    fn duration(&mut self, field: &'static str) -> DResult<Duration> {
        let sec = self.i32(field)?;
        let nsec = self.i32(field)?;
        Ok(Duration::from_parts(sec.into(), nsec.into()))
    }

    fn header(&mut self) -> DResult<Header> {
        let seq = self.u32("seq").map_err(|e| e.within("header"))?;
        let stamp = self.time("stamp").map_err(|e| e.within("header"))?;
        let frame_id = self.string("frame_id").map_err(|e| e.within("header"))?;
        Ok(Header {
            seq,
            stamp,
            frame_id,
        })
    }

    fn finish(&self) -> DResult<()> {
        match self.left() {
            0 => Ok(()),
            count => Err(err("", self.pos, DecodeErrorKind::TrailingBytes { count })),
        }
    }
}

/// Writes a ROS 1 message body into a buffer.
pub(crate) struct Ros1Writer<'a> {
    buf: &'a mut Vec<u8>,
}

impl<'a> Ros1Writer<'a> {
    pub(crate) fn new(buf: &'a mut Vec<u8>) -> Self {
        Self { buf }
    }
}

impl WireWrite for Ros1Writer<'_> {
    fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    fn i32(&mut self, v: i32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    fn f64(&mut self, v: f64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    fn string(&mut self, field: &str, v: &str) -> EResult<()> {
        self.u32(wire_len(field, v.len())?);
        self.buf.extend_from_slice(v.as_bytes());
        Ok(())
    }

    fn seq_len(&mut self, field: &str, n: usize) -> EResult<()> {
        self.u32(wire_len(field, n)?);
        Ok(())
    }

    fn f64_seq(&mut self, field: &str, v: &[f64]) -> EResult<()> {
        self.seq_len(field, v.len())?;
        v.iter()
            .for_each(|x| self.buf.extend_from_slice(&x.to_le_bytes()));
        Ok(())
    }

    fn time(&mut self, field: &str, t: Time) -> EResult<()> {
        let sec = u32::try_from(t.sec)
            .map_err(|_| EncodeError::new(field, format!("{} s does not fit uint32", t.sec)))?;
        self.u32(sec);
        self.u32(t.nanosec);
        Ok(())
    }

    fn duration(&mut self, field: &str, d: Duration) -> EResult<()> {
        self.i32(sec_i32(field, d.sec)?);
        self.i32(d.nanosec as i32);
        Ok(())
    }

    fn header(&mut self, h: &Header) -> EResult<()> {
        self.u32(h.seq);
        self.time("header.stamp", h.stamp)?;
        self.string("header.frame_id", &h.frame_id)
    }
}
