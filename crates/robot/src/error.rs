//! Typed errors of model loading and of the algorithms. Every variant names the file, link,
//! joint or field at fault, and the offending value where there is one.

use std::path::PathBuf;

/// Everything that can go wrong while building a [`crate::Model`] or calling an algorithm.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    #[error("cannot read {}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// A description error ([`RobotError`] of the builder) in the file `path`.
    #[error("{}: {source}", path.display())]
    InFile {
        path: PathBuf,
        source: Box<RobotError>,
    },
    #[error("malformed URDF in {origin}: {message}")]
    Urdf { origin: String, message: String },
    #[error("malformed robot file {origin}: {message}")]
    Spec { origin: String, message: String },
    #[error("link `{0}` is defined twice")]
    DuplicateLink(String),
    #[error("joint `{0}` is defined twice")]
    DuplicateJoint(String),
    #[error("joint `{joint}` names link `{link}` as its {role}, but there is no such link")]
    UnknownLink {
        joint: String,
        link: String,
        role: &'static str,
    },
    #[error("{role} link `{link}` is not in the robot")]
    MissingLink { role: &'static str, link: String },
    #[error("link `{link}` is the child of two joints, `{first}` and `{second}`: the robot is not a tree")]
    Branching {
        link: String,
        first: String,
        second: String,
    },
    #[error(
        "no chain from base `{base}` to tip `{tip}`: walking up from the tip ends at `{root}`"
    )]
    BrokenChain {
        base: String,
        tip: String,
        root: String,
    },
    #[error("joint `{joint}` on the chain has type `{kind}`; only revolute, continuous and fixed joints are supported")]
    UnsupportedJoint { joint: String, kind: String },
    #[error("chain from `{base}` to `{tip}` has no revolute or continuous joint")]
    NoJoints { base: String, tip: String },
    #[error("{field} of {owner} is not finite ({value})")]
    NonFinite {
        owner: String,
        field: &'static str,
        value: f64,
    },
    #[error("mass of {owner} is {mass} kg; it must be positive")]
    Mass { owner: String, mass: f64 },
    #[error("inertia of {owner} is not physically valid: {reason}")]
    Inertia { owner: String, reason: String },
    #[error("axis of joint `{joint}` has zero length")]
    ZeroAxis { joint: String },
    #[error("joint `{joint}` has lower limit {lower} above upper limit {upper}")]
    Limit {
        joint: String,
        lower: f64,
        upper: f64,
    },
    #[error("{what} has length {got}, expected {expected}")]
    Dimension {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("{what}[{index}] is not finite ({value})")]
    NonFiniteInput {
        what: &'static str,
        index: usize,
        value: f64,
    },
    #[error("body index {index} is out of range: the model has {nq} bodies")]
    BodyIndex { index: usize, nq: usize },
    #[error("the links form a closed loop through `{link}`: a robot description must be a tree")]
    Loop { link: String },
    #[error("{field} limit of joint `{joint}` is {value}; it must not be negative")]
    NegativeLimit {
        joint: String,
        field: &'static str,
        value: f64,
    },
    #[error("{field} of {owner} is {value:e} {unit}, outside the physical range ±{max:e} {unit}")]
    OutOfRange {
        owner: String,
        field: &'static str,
        value: f64,
        max: f64,
        unit: &'static str,
    },
    #[error("{origin} nests XML elements more than {limit} deep (line {line}); a URDF needs fewer than 10 levels")]
    TooDeep {
        origin: String,
        limit: usize,
        line: usize,
    },
    #[error("{} is larger than {limit} bytes, the most a URDF may have", path.display())]
    TooLarge { path: PathBuf, limit: u64 },
    #[error("no built-in robot `{name}`; the built-in robots are {known}")]
    UnknownBuiltIn { name: String, known: String },
    #[error("{what} is {value}; {rule}")]
    InvalidOption {
        what: &'static str,
        value: f64,
        rule: &'static str,
    },
    #[error("inverse kinematics did not converge ({attempts} starts, {iterations} steps): the end effector came no closer than {position_error:.3e} m and {orientation_error:.3e} rad to the target (out of reach, or beyond the joint limits?)")]
    IkNotConverged {
        attempts: usize,
        iterations: usize,
        position_error: f64,
        orientation_error: f64,
    },
}
