//! The immutable robot description used by every algorithm: a serial chain of revolute joints
//! with fixed placements, lumped body inertias, named frames, limits, gravity and payload.
//!
//! Body `i` is the rigid group moved by joint `i`: the joint's child link plus every link
//! attached to it by fixed joints (and by joints off the chain, locked at 0), merged into one
//! inertia in the frame of joint `i`. Joint `i`'s parent is body `i - 1`, or the base for `i = 0`.

use crate::error::RobotError;
use crate::inertia::{Inertia, Payload};
use crate::spatial::Pose;
use crate::warning::LoadWarning;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Index of a named frame of a [`Model`].
pub type FrameId = usize;

/// Joint limits: position (rad; ±∞ for a continuous joint), speed (rad/s), torque (N m), and
/// acceleration (rad/s²) where the robot's documentation gives one (URDF only from 1.2).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointLimit {
    #[serde(with = "unbounded::lower")]
    pub lower: f64,
    #[serde(with = "unbounded::upper")]
    pub upper: f64,
    pub velocity: f64,
    pub effort: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration: Option<f64>,
}

/// Serde for a position bound that may be infinite (a continuous joint): JSON has no
/// infinity, so an unbounded side is written as `null` and read back as ±∞.
pub(crate) mod unbounded {
    use serde::Serializer;

    pub fn write<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_some(v)
        } else {
            s.serialize_none()
        }
    }

    pub mod lower {
        pub use super::write as serialize;
        use serde::{Deserialize, Deserializer};
        /// `null` is −∞.
        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
            Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NEG_INFINITY))
        }
    }

    pub mod upper {
        pub use super::write as serialize;
        use serde::{Deserialize, Deserializer};
        /// `null` is +∞.
        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
            Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
        }
    }
}

/// A frame rigidly attached to a body (or to the base when `body` is `None`).
#[derive(Clone, Debug)]
pub(crate) struct Frame {
    pub name: String,
    pub body: Option<usize>,
    /// Frame in its body's frame.
    pub placement: Pose,
}

/// Serial-chain robot model. Build once, share freely; per-call scratch lives in [`crate::Data`].
#[derive(Clone, Debug)]
pub struct Model {
    pub(crate) name: String,
    pub(crate) joint_names: Vec<String>,
    pub(crate) limits: Vec<JointLimit>,
    /// Joint frame at q = 0 in the parent body's frame.
    pub(crate) placements: Vec<Pose>,
    /// Unit rotation axis in the joint frame.
    pub(crate) axes: Vec<Vector3<f64>>,
    /// Bodies as described, without payload.
    pub(crate) bodies: Vec<Inertia>,
    /// Bodies the algorithms use: `bodies` with the payload merged into the last one.
    pub(crate) inertias: Vec<Inertia>,
    pub(crate) frames: Vec<Frame>,
    pub(crate) ee: FrameId,
    pub(crate) gravity: Vector3<f64>,
    pub(crate) payload: Option<Payload>,
    /// What the description did that loaded but deserves a look.
    pub(crate) warnings: Vec<LoadWarning>,
}

/// How errors name the body moved by `joint`.
pub(crate) fn body_owner(joint: &str) -> String {
    format!("the body moved by joint `{joint}`")
}

/// Standard gravity used by default, m/s², along base −z.
pub const DEFAULT_GRAVITY: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

impl Model {
    /// Number of joints (= degrees of freedom).
    pub fn nq(&self) -> usize {
        self.joint_names.len()
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// Joint names, base to tip.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    pub fn limits(&self) -> &[JointLimit] {
        &self.limits
    }

    /// Gravity in the base frame, m/s².
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    pub fn set_gravity(&mut self, g: Vector3<f64>) {
        self.gravity = g;
    }

    /// What loading the description found worth a warning (e.g. a vendor's placeholder
    /// inertia), in the order found; empty for a clean description.
    pub fn warnings(&self) -> &[LoadWarning] {
        &self.warnings
    }

    /// The load at the end-effector frame, if any.
    pub fn payload(&self) -> Option<&Payload> {
        self.payload.as_ref()
    }

    /// Attaches (or with `None` removes) a load, given in the end-effector frame. It is merged
    /// into the last body for every algorithm.
    pub fn set_payload(&mut self, p: Option<Payload>) {
        self.payload = p;
        self.refresh(self.nq() - 1);
    }

    /// Body `i` as described (payload not included), in the frame of joint `i`.
    /// Panics if `i >= nq()`.
    pub fn body(&self, i: usize) -> &Inertia {
        &self.bodies[i]
    }

    /// Replaces body `i` (e.g. to perturb an internal model). The body must have positive mass,
    /// a physically valid inertia and a positive moment about its joint axis.
    pub fn set_body(&mut self, i: usize, b: Inertia) -> Result<(), RobotError> {
        if i >= self.nq() {
            return Err(RobotError::BodyIndex {
                index: i,
                nq: self.nq(),
            });
        }
        let owner = body_owner(&self.joint_names[i]);
        b.validate(&owner)?;
        b.validate_body(&owner, &self.axes[i])?;
        self.bodies[i] = b;
        self.refresh(i);
        Ok(())
    }

    /// The frame named `name` (a link name of the description), if it exists.
    pub fn frame_id(&self, name: &str) -> Option<FrameId> {
        self.frames.iter().position(|f| f.name == name)
    }

    /// Name of frame `id`. Panics if `id` is not a frame of this model.
    pub fn frame_name(&self, id: FrameId) -> &str {
        &self.frames[id].name
    }

    /// Number of named frames; ids are `0..frame_count()`.
    pub fn frame_count(&self) -> usize {
        self.frames.len()
    }

    /// The end-effector frame: the tip link of the chain.
    pub fn ee_frame(&self) -> FrameId {
        self.ee
    }

    /// Recomputes the algorithms' copy of body `i`.
    fn refresh(&mut self, i: usize) {
        let last = self.nq() - 1;
        self.inertias[i] = match (&self.payload, i == last) {
            (Some(p), true) => {
                let at = &self.frames[self.ee].placement;
                self.bodies[i].combined(&p.transformed(at))
            }
            _ => self.bodies[i],
        };
    }
}
