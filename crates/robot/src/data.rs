//! Per-thread scratch space of the algorithms. Everything of size O(n) is allocated once in
//! [`Data::new`]; the algorithms only overwrite it, so the hot loop never allocates. The one
//! O(n²) part, the mass matrix, is allocated by the first [`crate::crba`] call instead, so that
//! a `Data` for a long chain stays small unless M is asked for (10,000 joints: 800 MB).

use crate::inertia::Inertia;
use crate::model::{FrameId, Model};
use crate::spatial::{Force, Motion, Pose};
use nalgebra::{DMatrix, Isometry3, Matrix6, Matrix6xX, Vector6};

/// Workspace for one [`Model`]. Results are read through the algorithms' return values and
/// [`Data::frame`].
#[derive(Clone, Debug)]
pub struct Data {
    /// Body `i` in body `i - 1` (or the base) at the last q.
    pub(crate) joint_pose: Vec<Pose>,
    /// Body `i` in the base at the last q (set by [`crate::fk`]).
    pub(crate) body_pose: Vec<Pose>,
    pub(crate) frames: Vec<Isometry3<f64>>,
    /// Spatial velocity, acceleration and force of each body, in its own frame.
    pub(crate) vel: Vec<Motion>,
    pub(crate) acc: Vec<Motion>,
    pub(crate) force: Vec<Force>,
    /// Joint torques (N m) of rnea / gravity / nle.
    pub(crate) tau: Vec<f64>,
    /// Joint accelerations (rad/s²) of aba.
    pub(crate) ddq: Vec<f64>,
    /// n × n after the first crba call, 0 × 0 before.
    pub(crate) mass: DMatrix<f64>,
    pub(crate) jacobian: Matrix6xX<f64>,
    /// Composite rigid-body inertias (crba).
    pub(crate) composite: Vec<Inertia>,
    /// Articulated-body inertias, bias forces, `U = I_A S`, `1 / (Sᵀ U)`, `τ - Sᵀ p_A` (aba).
    pub(crate) art_inertia: Vec<Matrix6<f64>>,
    pub(crate) art_bias: Vec<Vector6<f64>>,
    pub(crate) u: Vec<Vector6<f64>>,
    pub(crate) d_inv: Vec<f64>,
    pub(crate) u_torque: Vec<f64>,
}

impl Data {
    pub fn new(model: &Model) -> Data {
        let n = model.nq();
        Data {
            joint_pose: vec![Pose::IDENTITY; n],
            body_pose: vec![Pose::IDENTITY; n],
            frames: vec![Isometry3::identity(); model.frame_count()],
            vel: vec![Motion::zero(); n],
            acc: vec![Motion::zero(); n],
            force: vec![Force::zero(); n],
            tau: vec![0.0; n],
            ddq: vec![0.0; n],
            mass: DMatrix::zeros(0, 0),
            jacobian: Matrix6xX::zeros(n),
            composite: vec![Inertia::zero(); n],
            art_inertia: vec![Matrix6::zeros(); n],
            art_bias: vec![Vector6::zeros(); n],
            u: vec![Vector6::zeros(); n],
            d_inv: vec![0.0; n],
            u_torque: vec![0.0; n],
        }
    }

    /// Pose of frame `id` in the base frame (m), as of the last [`crate::fk`] call.
    /// Panics if `id` is not a frame of the model this `Data` was made for.
    pub fn frame(&self, id: FrameId) -> &Isometry3<f64> {
        &self.frames[id]
    }
}
