//! Message body codecs: CDR (ROS 2) and ROS 1 serialization.
//!
//! Hand-written because no crate decodes these bodies correctly and safely: `cdr` 0.2.4 is
//! correct but sizes and zeroes its buffer from an untrusted length before reading (one
//! flipped byte: 2 GB, 7 s), `rosbags-rs` 0.3.4 aligns from the start of the buffer instead
//! of after the encapsulation header (so `float64`s come out of the wrong bytes),
//! `ros2_message` aligns `float64` to 4 and panics on `duration`, and no crate does ROS 1
//! serialization. Measurements: BENCHMARKS.md, "ROS log crates".
//!
//! Both wire formats are driven through the same two traits, [`WireRead`] and
//! [`WireWrite`], so each message layout is written once in [`decode`] / [`encode`].
//! The readers never index out of bounds and check every length against the bytes
//! left before allocating, so corrupt input yields a [`DecodeError`], never a panic
//! or a huge allocation.

mod cdr;
mod decode;
mod encode;
mod ros1;

pub(crate) use decode::decode;
pub(crate) use encode::encode;

use super::error::DecodeError;
use super::time::{Duration, Header, Time};

pub(crate) type DResult<T> = Result<T, DecodeError>;

/// A value that does not fit the wire format (e.g. a ROS 2 time beyond `i32` seconds).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct EncodeError {
    pub field: String,
    pub detail: String,
}

impl EncodeError {
    pub(crate) fn new(field: &str, detail: impl Into<String>) -> Self {
        Self {
            field: field.to_string(),
            detail: detail.into(),
        }
    }

    pub(crate) fn within(mut self, parent: &str) -> Self {
        self.field = format!("{parent}.{}", self.field);
        self
    }
}

pub(crate) type EResult<T> = Result<T, EncodeError>;

/// Reads primitive fields of one message body. `field` names are used in errors only.
pub(crate) trait WireRead {
    fn u32(&mut self, field: &'static str) -> DResult<u32>;
    fn i32(&mut self, field: &'static str) -> DResult<i32>;
    fn f64(&mut self, field: &'static str) -> DResult<f64>;
    fn string(&mut self, field: &'static str) -> DResult<String>;
    /// Sequence length, checked against the bytes left (`min_elem` bytes per element).
    fn seq_len(&mut self, field: &'static str, min_elem: usize) -> DResult<usize>;
    fn f64_seq(&mut self, field: &'static str) -> DResult<Vec<f64>>;
    fn time(&mut self, field: &'static str) -> DResult<Time>;
    fn duration(&mut self, field: &'static str) -> DResult<Duration>;
    /// `std_msgs/Header` (ROS 1 has `seq`, ROS 2 not).
    fn header(&mut self) -> DResult<Header>;
    /// Fails if more bytes are left than the format's trailing padding allows.
    fn finish(&self) -> DResult<()>;

    fn string_seq(&mut self, field: &'static str) -> DResult<Vec<String>> {
        let n = self.seq_len(field, 4)?;
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            out.push(self.string("").map_err(|e| e.within_index(field, i))?);
        }
        Ok(out)
    }
}

/// Writes primitive fields of one message body.
pub(crate) trait WireWrite {
    fn u32(&mut self, v: u32);
    fn i32(&mut self, v: i32);
    fn f64(&mut self, v: f64);
    fn string(&mut self, field: &str, v: &str) -> EResult<()>;
    fn seq_len(&mut self, field: &str, n: usize) -> EResult<()>;
    fn f64_seq(&mut self, field: &str, v: &[f64]) -> EResult<()>;
    fn time(&mut self, field: &str, t: Time) -> EResult<()>;
    fn duration(&mut self, field: &str, d: Duration) -> EResult<()>;
    fn header(&mut self, h: &Header) -> EResult<()>;

    fn string_seq(&mut self, field: &str, v: &[String]) -> EResult<()> {
        self.seq_len(field, v.len())?;
        v.iter().try_for_each(|s| self.string(field, s))
    }
}

/// u32 length of a string or sequence, or an error naming the field.
pub(crate) fn wire_len(field: &str, n: usize) -> EResult<u32> {
    u32::try_from(n).map_err(|_| EncodeError::new(field, format!("length {n} exceeds u32")))
}

/// Seconds as `i32` (ROS 2 `sec`, ROS 1 `duration`), or an error naming the field.
pub(crate) fn sec_i32(field: &str, sec: i64) -> EResult<i32> {
    i32::try_from(sec).map_err(|_| EncodeError::new(field, format!("{sec} s does not fit int32")))
}

#[cfg(test)]
mod tests;
