//! Time stamps, durations and `std_msgs/Header`.

/// A point in time: seconds + nanoseconds since the Unix epoch
/// (ROS 1 `time`, ROS 2 `builtin_interfaces/Time`). `nanosec` is always < 1e9.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Time {
    /// Whole seconds (s).
    pub sec: i64,
    /// Nanoseconds past `sec` (ns), `0..1_000_000_000`.
    pub nanosec: u32,
}

/// A signed span of time (ROS 1 `duration`, ROS 2 `builtin_interfaces/Duration`),
/// normalised so that `nanosec` is always < 1e9 (a ROS 1 duration with negative
/// `nsecs` is folded into `sec`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Duration {
    /// Whole seconds (s), may be negative.
    pub sec: i64,
    /// Nanoseconds added to `sec` (ns), `0..1_000_000_000`.
    pub nanosec: u32,
}

const NS_PER_S: i64 = 1_000_000_000;

macro_rules! impl_ns {
    ($t:ty) => {
        impl $t {
            /// From a total count of nanoseconds.
            pub fn from_nanos(ns: i64) -> Self {
                Self {
                    sec: ns.div_euclid(NS_PER_S),
                    nanosec: ns.rem_euclid(NS_PER_S) as u32,
                }
            }

            /// From seconds and a possibly out-of-range (even negative) nanosecond part.
            pub fn from_parts(sec: i64, nanosec: i64) -> Self {
                let carry = nanosec.div_euclid(NS_PER_S);
                Self {
                    sec: sec.saturating_add(carry),
                    nanosec: nanosec.rem_euclid(NS_PER_S) as u32,
                }
            }

            /// Total nanoseconds (ns), saturating at the `i64` range (±292 years).
            pub fn as_nanos(&self) -> i64 {
                self.sec
                    .saturating_mul(NS_PER_S)
                    .saturating_add(i64::from(self.nanosec))
            }

            /// Total seconds as a float (s).
            pub fn as_secs_f64(&self) -> f64 {
                self.sec as f64 + f64::from(self.nanosec) * 1e-9
            }
        }
    };
}

impl_ns!(Time);
impl_ns!(Duration);

/// `std_msgs/Header`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Header {
    /// ROS 1 sequence number; always 0 for ROS 2 (the field was removed).
    pub seq: u32,
    /// Acquisition time of the data (usually not the log time).
    pub stamp: Time,
    /// Coordinate frame the data is expressed in.
    pub frame_id: String,
}
