//! Rigid-body inertia: mass (kg), centre of mass (m) and the 3×3 inertia tensor about the
//! centre of mass (kg m²), all in one body frame. Bodies, lumped fixed links and payloads
//! share this type.

use crate::error::RobotError;
use crate::spatial::{Force, Motion, Pose};
use nalgebra::{Matrix3, Matrix6, SymmetricEigen, Vector3};
use serde::{Deserialize, Serialize};

/// Inertia of one rigid body, expressed in a body frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Inertia {
    /// kg
    pub mass: f64,
    /// Centre of mass, m.
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, axes of the body frame, kg m².
    pub inertia: Matrix3<f64>,
}

/// A load held at the end effector: its inertia expressed in the end-effector frame.
pub type Payload = Inertia;

/// Relative slack of the strict checks (symmetry, triangle inequality, sign of a moment),
/// relative to the largest entry of the tensor: rounding only.
const TOLERANCE: f64 = 1e-9;

/// How far below zero a principal moment may lie, relative to the largest entry of the tensor,
/// and the tensor still count as positive semi-definite. URDFs print tensors with 5 to 8
/// significant digits, so a singular tensor (a thin rod, a placeholder) comes out of a file up
/// to about 1e-7 of its size below zero; a real error in sign is far larger.
const PSD_TOLERANCE: f64 = 1e-6;

impl Inertia {
    /// A body with no mass.
    pub fn zero() -> Inertia {
        Inertia {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }

    /// A point mass `mass` (kg) at `com` (m).
    pub fn point_mass(mass: f64, com: Vector3<f64>) -> Inertia {
        Inertia {
            mass,
            com,
            inertia: Matrix3::zeros(),
        }
    }

    /// Checks that the numbers are finite, the mass is non-negative and the tensor is
    /// symmetric, positive semi-definite and obeys the triangle inequality of principal moments.
    /// `owner` names the link or body in the error.
    pub fn validate(&self, owner: &str) -> Result<(), RobotError> {
        match self.plausibility(owner)? {
            None => Ok(()),
            Some(reason) => Err(RobotError::Inertia {
                owner: owner.to_string(),
                reason,
            }),
        }
    }

    /// The lenient check of a description's link, as Pinocchio loads it: errors for numbers that
    /// are not finite, a negative mass, an asymmetric tensor or one that is not positive
    /// semi-definite within [`PSD_TOLERANCE`]; `Ok(Some(reason))` for a tensor that passes but
    /// no rigid body could have (a moment slightly below zero, or the triangle inequality
    /// broken); `Ok(None)` for a physically valid one.
    pub(crate) fn plausibility(&self, owner: &str) -> Result<Option<String>, RobotError> {
        let non_finite = |field, value: f64| RobotError::NonFinite {
            owner: owner.to_string(),
            field,
            value,
        };
        if !self.mass.is_finite() {
            return Err(non_finite("mass", self.mass));
        }
        if let Some(c) = self.com.iter().find(|c| !c.is_finite()) {
            return Err(non_finite("centre of mass", *c));
        }
        if let Some(c) = self.inertia.iter().find(|c| !c.is_finite()) {
            return Err(non_finite("inertia", *c));
        }
        if self.mass < 0.0 {
            return Err(RobotError::Mass {
                owner: owner.to_string(),
                mass: self.mass,
            });
        }
        let invalid = |reason: String| RobotError::Inertia {
            owner: owner.to_string(),
            reason,
        };
        let scale = self.inertia.amax().max(f64::MIN_POSITIVE);
        if (self.inertia - self.inertia.transpose()).amax() > TOLERANCE * scale {
            return Err(invalid("the tensor is not symmetric".into()));
        }
        let mut moments = SymmetricEigen::new(self.inertia).eigenvalues;
        moments.as_mut_slice().sort_by(f64::total_cmp);
        if moments[0] < -PSD_TOLERANCE * scale {
            return Err(invalid(format!(
                "principal moment {:.3e} kg m² is negative (not positive semi-definite)",
                moments[0]
            )));
        }
        if moments[0] < -TOLERANCE * scale {
            return Ok(Some(format!(
                "principal moment {:.3e} kg m² is slightly negative",
                moments[0]
            )));
        }
        if moments[0] + moments[1] < moments[2] * (1.0 - TOLERANCE) - TOLERANCE * scale {
            return Ok(Some(format!(
                "principal moments {:.3e}, {:.3e}, {:.3e} kg m² break the triangle inequality",
                moments[0], moments[1], moments[2]
            )));
        }
        Ok(None)
    }

    /// Checks a body moved by a joint about the unit `axis` through the frame origin: the
    /// lenient check of [`Inertia::plausibility`], a positive mass, and a positive moment of
    /// inertia about the axis, so that neither M(q) nor ABA can be singular whatever the
    /// configuration.
    pub(crate) fn validate_body(&self, owner: &str, axis: &Vector3<f64>) -> Result<(), RobotError> {
        self.plausibility(owner)?;
        if self.mass <= 0.0 {
            return Err(RobotError::Mass {
                owner: owner.to_string(),
                mass: self.mass,
            });
        }
        let c = self.com;
        let about_origin = self.inertia
            + (Matrix3::from_diagonal_element(c.norm_squared()) - c * c.transpose()) * self.mass;
        let moment = axis.dot(&(about_origin * axis));
        if moment <= 0.0 {
            return Err(RobotError::Inertia {
                owner: owner.to_string(),
                reason: format!("its moment of inertia about the joint axis is {moment:e} kg m²"),
            });
        }
        Ok(())
    }

    /// The same body expressed in the parent frame of `pose`.
    pub(crate) fn transformed(&self, pose: &Pose) -> Inertia {
        Inertia {
            mass: self.mass,
            com: pose.rot * self.com + pose.pos,
            inertia: pose.rot * self.inertia * pose.rot.transpose(),
        }
    }

    /// Two bodies in the same frame, rigidly joined.
    pub(crate) fn combined(&self, other: &Inertia) -> Inertia {
        let mass = self.mass + other.mass;
        if mass <= 0.0 {
            return Inertia {
                inertia: self.inertia + other.inertia,
                ..Inertia::zero()
            };
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shift = |b: &Inertia| {
            let d = b.com - com;
            (Matrix3::from_diagonal_element(d.norm_squared()) - d * d.transpose()) * b.mass
        };
        Inertia {
            mass,
            com,
            inertia: self.inertia + other.inertia + shift(self) + shift(other),
        }
    }

    /// Momentum `I v` of the body moving with spatial velocity `v` (both in the body frame).
    pub(crate) fn apply(&self, v: &Motion) -> Force {
        let lin = (v.lin - self.com.cross(&v.ang)) * self.mass;
        Force {
            ang: self.inertia * v.ang + self.com.cross(&lin),
            lin,
        }
    }

    /// The 6×6 spatial inertia matrix, `[linear; angular]` order.
    pub(crate) fn matrix(&self) -> Matrix6<f64> {
        let c = self.com.cross_matrix() * self.mass;
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&Matrix3::from_diagonal_element(self.mass));
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&-c);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&c);
        m.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(self.inertia - c * self.com.cross_matrix()));
        m
    }
}
