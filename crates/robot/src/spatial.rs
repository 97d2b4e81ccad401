//! Spatial algebra for rigid bodies (Featherstone's notation, Pinocchio's conventions).
//!
//! A [`Pose`] is a child frame expressed in its parent: `p_parent = rot * p_child + pos`.
//! A [`Motion`] is a spatial velocity or acceleration `(ω, v)` at a frame's origin, in that
//! frame's coordinates (rad/s and m/s, or their rates); a [`Force`] is a wrench `(n, f)` about
//! the origin (N m and N). 6-vectors and 6×6 matrices are ordered `[linear; angular]`.

use nalgebra::{
    Isometry3, Matrix3, Matrix6, Rotation3, Translation3, UnitQuaternion, Vector3, Vector6,
};

/// Rigid transform of a child frame in its parent frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Pose {
    pub rot: Matrix3<f64>,
    pub pos: Vector3<f64>,
}

impl Pose {
    pub const IDENTITY: Pose = Pose {
        rot: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        pos: Vector3::new(0.0, 0.0, 0.0),
    };

    /// URDF origin: translation `xyz` (m) and fixed-axis roll-pitch-yaw `rpy` (rad),
    /// i.e. `rot = Rz(yaw) Ry(pitch) Rx(roll)`.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
        Pose {
            rot: *Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).matrix(),
            pos: Vector3::from(xyz),
        }
    }

    /// The inverse of [`Pose::from_xyz_rpy`]: translation (m) and roll-pitch-yaw (rad) of this
    /// pose, for writing it back into a description (see [`rpy_of`]).
    pub fn to_xyz_rpy(self) -> ([f64; 3], [f64; 3]) {
        (self.pos.into(), rpy_of(&self.rot))
    }

    /// The parent's frame in the child's: `self.inverse().compose(&self)` is the identity.
    pub fn inverse(&self) -> Pose {
        let rot = self.rot.transpose();
        Pose {
            rot,
            pos: -(rot * self.pos),
        }
    }

    /// `self * child`: the pose of `child`'s frame in `self`'s parent.
    pub fn compose(&self, child: &Pose) -> Pose {
        Pose {
            rot: self.rot * child.rot,
            pos: self.rot * child.pos + self.pos,
        }
    }

    pub fn to_isometry(self) -> Isometry3<f64> {
        let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.rot));
        Isometry3::from_parts(Translation3::from(self.pos), rot)
    }

    /// A motion given in the parent frame, re-expressed in the child frame.
    pub fn motion_to_child(&self, m: &Motion) -> Motion {
        Motion {
            ang: self.rot.tr_mul(&m.ang),
            lin: self.rot.tr_mul(&(m.lin - self.pos.cross(&m.ang))),
        }
    }

    /// A force given in the child frame, re-expressed in the parent frame.
    pub fn force_to_parent(&self, f: &Force) -> Force {
        let lin = self.rot * f.lin;
        Force {
            ang: self.rot * f.ang + self.pos.cross(&lin),
            lin,
        }
    }

    /// A symmetric 6×6 inertia-like matrix `I` given in the child frame, re-expressed in the
    /// parent frame: `Xᵀ I X` with `X` the motion transform parent → child. Block form
    /// (`I = [A B; Bᵀ C]`, `T = [pos]×`, primes = rotated by `rot`): `A' | B' − A'T |
    /// C' + TB' + (TB')ᵀ − TA'T`, cheaper than two 6×6 products.
    pub fn inertia_to_parent(&self, i: &Matrix6<f64>) -> Matrix6<f64> {
        let r = &self.rot;
        let rotate = |row: usize, col: usize| r * i.fixed_view::<3, 3>(row, col) * r.transpose();
        let (a, b, c) = (rotate(0, 0), rotate(0, 3), rotate(3, 3));
        let t = self.pos.cross_matrix();
        let at = a * t;
        let tb = t * b;
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&a);
        let b_p = b - at;
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&b_p);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&b_p.transpose());
        out.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(c + tb + tb.transpose() - t * at));
        out
    }
}

/// URDF's fixed-axis roll-pitch-yaw `[roll, pitch, yaw]` (rad) of a rotation matrix `r`, so
/// that `Rz(yaw) Ry(pitch) Rx(roll)` (what [`Pose::from_xyz_rpy`] builds) gives `r` back to
/// rounding, gimbal lock included. Pitch is in [−π/2, π/2], roll and yaw in [−π, π].
///
/// Near pitch = ±π/2 the first column of `r` (which alone fixes yaw) shrinks to `cos(pitch)`,
/// so yaw read from it carries an error of about ε / cos(pitch): 1e-7 rad at 1e-9 from the
/// lock, and at the lock yaw is arbitrary (taken as what `atan2` gives for the zero column).
/// Roll is therefore not read on its own but solved from `Rz(yaw)ᵀ r = Ry(pitch) Rx(roll)`
/// with the yaw found, whose entries are O(1); the error of yaw then only turns the rotation
/// about the (nearly aligned) x and z axes from one angle to the other, and the matrix is
/// reproduced to a few ε whatever the pitch. Pitch comes from `atan2` of the two parts of that
/// column rather than from `asin`, which loses half the digits next to ±1.
pub(crate) fn rpy_of(r: &Matrix3<f64>) -> [f64; 3] {
    let pitch = (-r[(2, 0)]).atan2(r[(0, 0)].hypot(r[(1, 0)]));
    let yaw = r[(1, 0)].atan2(r[(0, 0)]);
    let (sy, cy) = yaw.sin_cos();
    // Row 1 of Rz(yaw)ᵀ r is (0, cos roll, −sin roll).
    let roll = (sy * r[(0, 2)] - cy * r[(1, 2)]).atan2(cy * r[(1, 1)] - sy * r[(0, 1)]);
    [roll, pitch, yaw]
}

/// `rot * R(axis, angle)`: `rot` followed by a rotation of `angle` (rad) about the unit vector
/// `axis`. Coordinate axes (the common case, e.g. every Baxter joint turns about local z) take
/// a shortcut that only mixes two columns; other axes use Rodrigues' formula.
pub(crate) fn rotated_about(rot: &Matrix3<f64>, axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let mix = |i: usize, j: usize, s: f64| {
        let mut r = *rot;
        let (ci, cj) = (rot.column(i), rot.column(j));
        r.set_column(i, &(ci * c + cj * s));
        r.set_column(j, &(cj * c - ci * s));
        r
    };
    match (axis.x, axis.y, axis.z) {
        (x, 0.0, 0.0) if x.abs() == 1.0 => mix(1, 2, s * x),
        (0.0, y, 0.0) if y.abs() == 1.0 => mix(2, 0, s * y),
        (0.0, 0.0, z) if z.abs() == 1.0 => mix(0, 1, s * z),
        _ => {
            let k = axis.cross_matrix();
            rot * (Matrix3::from_diagonal_element(c) + k * s + axis * axis.transpose() * (1.0 - c))
        }
    }
}

/// Spatial velocity or acceleration: angular part `ang`, linear part `lin` at the origin.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Motion {
    pub ang: Vector3<f64>,
    pub lin: Vector3<f64>,
}

impl Motion {
    pub fn zero() -> Motion {
        Motion::default()
    }

    /// Motion of a revolute joint: rate `rate` about `axis`.
    pub fn revolute(axis: &Vector3<f64>, rate: f64) -> Motion {
        Motion {
            ang: axis * rate,
            lin: Vector3::zeros(),
        }
    }

    pub fn add(&self, o: &Motion) -> Motion {
        Motion {
            ang: self.ang + o.ang,
            lin: self.lin + o.lin,
        }
    }

    /// Motion cross product `self × m`.
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion {
            ang: self.ang.cross(&m.ang),
            lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
        }
    }

    /// Dual cross product `self ×* f`.
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
            lin: self.ang.cross(&f.lin),
        }
    }

    /// Power `self · f` (W when a velocity meets a force).
    pub fn dot(&self, f: &Force) -> f64 {
        self.ang.dot(&f.ang) + self.lin.dot(&f.lin)
    }

    pub fn to_vector(self) -> Vector6<f64> {
        Vector6::new(
            self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z,
        )
    }
}

/// Spatial force (wrench): moment `ang` about the origin, force `lin`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Force {
    pub ang: Vector3<f64>,
    pub lin: Vector3<f64>,
}

impl Force {
    pub fn zero() -> Force {
        Force::default()
    }

    pub fn add(&self, o: &Force) -> Force {
        Force {
            ang: self.ang + o.ang,
            lin: self.lin + o.lin,
        }
    }

    pub fn to_vector(self) -> Vector6<f64> {
        Vector6::new(
            self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z,
        )
    }

    pub fn from_vector(v: &Vector6<f64>) -> Force {
        Force {
            lin: Vector3::new(v[0], v[1], v[2]),
            ang: Vector3::new(v[3], v[4], v[5]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Largest entry of `a − b`.
    fn gap(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
        (a - b).amax()
    }

    fn matrix(rpy: [f64; 3]) -> Matrix3<f64> {
        Pose::from_xyz_rpy([0.0; 3], rpy).rot
    }

    /// At and within 1e-9 rad of gimbal lock (pitch = ±π/2), where nalgebra's `euler_angles`
    /// (pitch by `asin`, roll and yaw read one by one) rebuilds the matrix only to about 1e-9,
    /// the angles found rebuild it to rounding (measured: at most 2.3e-16 per entry).
    #[test]
    fn rpy_round_trips_through_gimbal_lock() {
        let half_pi = std::f64::consts::FRAC_PI_2;
        let mut worst: f64 = 0.0;
        for pitch in [half_pi, -half_pi] {
            for offset in [0.0, 1e-9, -1e-9, 1e-12, -1e-6] {
                for (roll, yaw) in [(0.0, 0.0), (0.3, -1.2), (-2.9, 3.1), (1.7, 0.4)] {
                    let rot = matrix([roll, pitch + offset, yaw]);
                    let rpy = rpy_of(&rot);
                    worst = worst.max(gap(&matrix(rpy), &rot));
                    assert!(rpy[1].abs() <= half_pi, "{rpy:?}");
                }
            }
        }
        assert!(worst < 1e-15, "worst entry error {worst:e}");
    }

    /// Away from the lock the angles themselves come back, not only the matrix.
    #[test]
    fn rpy_inverts_from_xyz_rpy() {
        for rpy in [
            [0.1, 0.2, 0.3],
            [-3.0, 1.5, 2.0],
            [2.5, -0.7, -3.1],
            [0.0; 3],
        ] {
            let got = rpy_of(&matrix(rpy));
            for (g, w) in got.iter().zip(&rpy) {
                assert!((g - w).abs() < 1e-14, "{got:?} vs {rpy:?}");
            }
        }
    }

    #[test]
    fn inverse_composes_to_identity() {
        let p = Pose::from_xyz_rpy([0.1, -0.2, 0.3], [0.4, -1.1, 2.0]);
        let i = p.inverse().compose(&p);
        assert!(gap(&i.rot, &Matrix3::identity()) < 1e-15);
        assert!(i.pos.amax() < 1e-15);
    }
}
