//! The error type of the `sim` crate. Every variant names the file, field, joint or time at
//! fault and the value that was rejected, so a message is actionable without a backtrace.

use std::path::PathBuf;
use thiserror::Error;

/// Everything that can go wrong while loading a profile, executing a trajectory on the plant,
/// or collecting recordings.
#[derive(Debug, Error)]
pub enum SimError {
    /// A file could not be read, written or renamed.
    #[error("cannot {action} {}: {source}", path.display())]
    Io {
        action: &'static str,
        path: PathBuf,
        source: std::io::Error,
    },
    /// A profile file is not valid TOML for a profile (unknown key, wrong type, missing key),
    /// or a `--profile` names neither a built-in profile nor an existing file.
    #[error("profile {origin}: {message}")]
    ProfileParse { origin: String, message: String },
    /// A profile value is out of its physical range.
    #[error("profile {origin}: field `{field}` = {value} is invalid: {reason}")]
    ProfileValue {
        origin: String,
        field: String,
        value: f64,
        reason: &'static str,
    },
    /// A per-joint profile array has the wrong number of entries.
    #[error(
        "profile {origin}: field `{field}` has {got} entries, the robot has {expected} joints"
    )]
    ProfileJoints {
        origin: String,
        field: String,
        expected: usize,
        got: usize,
    },
    /// A trajectory has the wrong number of joints or inconsistent matrix shapes.
    #[error("{what}: expected {expected}, got {got}")]
    Dimension {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    /// A trajectory has no samples (or too few to interpolate).
    #[error("{what}: {len} samples given, at least {min} needed")]
    TooShort {
        what: &'static str,
        len: usize,
        min: usize,
    },
    /// A trajectory's sample period is not the profile's command period.
    #[error(
        "{what}: sample period {dt} s differs from the profile's command period {expected} s \
         (rates.record_hz)"
    )]
    Period {
        what: &'static str,
        dt: f64,
        expected: f64,
    },
    /// A trajectory or argument contains NaN or infinity.
    #[error("{what}: non-finite value {value} at sample {sample}, joint {joint}")]
    NonFinite {
        what: &'static str,
        sample: usize,
        joint: usize,
        value: f64,
    },
    /// A commanded position is outside the joint's range.
    #[error(
        "command sample {sample}: joint `{joint}` position {value} rad outside [{lower}, {upper}]"
    )]
    PositionLimit {
        sample: usize,
        joint: String,
        value: f64,
        lower: f64,
        upper: f64,
    },
    /// A commanded velocity exceeds the joint's velocity limit.
    #[error(
        "command sample {sample}: joint `{joint}` velocity {value} rad/s exceeds the limit {limit}"
    )]
    VelocityLimit {
        sample: usize,
        joint: String,
        value: f64,
        limit: f64,
    },
    /// A scalar argument is out of range (payload, speed, …).
    #[error("{what} = {value} is out of range [{lower}, {upper}]")]
    OutOfRange {
        what: &'static str,
        value: f64,
        lower: f64,
        upper: f64,
    },
    /// The joint names of a trajectory do not match the robot's.
    #[error("{what}: joint {index} is `{got}`, the robot's is `{expected}`")]
    JointName {
        what: &'static str,
        index: usize,
        expected: String,
        got: String,
    },
    /// The integrator blew up: a state became non-finite or implausibly fast.
    #[error("plant diverged at t = {time:.4} s on joint {joint} (state value {value})")]
    Diverged { time: f64, joint: usize, value: f64 },
    /// The rigid-body library rejected a call.
    #[error("robot model: {0}")]
    Robot(#[from] robot::RobotError),
    /// The trajectory library rejected a call.
    #[error("trajectory: {0}")]
    Traj(#[from] traj::TrajError),
    /// Writing a file failed (through the one atomic writer).
    #[error(transparent)]
    Record(#[from] record::RecordError),
}
