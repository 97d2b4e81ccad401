//! Inverse dynamics (recursive Newton–Euler), its gravity and bias parts, and the joint-space
//! mass matrix (composite rigid-body algorithm). Body-frame formulation; gravity enters as a
//! base acceleration of −g.

use crate::data::Data;
use crate::error::RobotError;
use crate::kinematics::{check, joint_poses};
use crate::model::Model;
use crate::spatial::{Force, Motion};
use nalgebra::DMatrix;

/// Joint torques τ = M(q) a + C(q, v) v + g(q) (N m) for q (rad), v (rad/s), a (rad/s²).
pub fn rnea<'a>(
    m: &Model,
    d: &'a mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> Result<&'a [f64], RobotError> {
    check(m, "q", q)?;
    check(m, "v", v)?;
    check(m, "a", a)?;
    newton_euler(m, d, q, Some(v), Some(a));
    Ok(&d.tau)
}

/// Gravity torques g(q) (N m): what holds the arm still at q.
pub fn gravity<'a>(m: &Model, d: &'a mut Data, q: &[f64]) -> Result<&'a [f64], RobotError> {
    check(m, "q", q)?;
    newton_euler(m, d, q, None, None);
    Ok(&d.tau)
}

/// Nonlinear effects C(q, v) v + g(q) (N m).
pub fn nle<'a>(m: &Model, d: &'a mut Data, q: &[f64], v: &[f64]) -> Result<&'a [f64], RobotError> {
    check(m, "q", q)?;
    check(m, "v", v)?;
    newton_euler(m, d, q, Some(v), None);
    Ok(&d.tau)
}

/// RNEA into `d.tau`; `None` rates are zero. Inputs are checked by the callers.
fn newton_euler(m: &Model, d: &mut Data, q: &[f64], v: Option<&[f64]>, a: Option<&[f64]>) {
    let n = m.nq();
    joint_poses(m, d, q);
    let mut parent_vel = Motion::zero();
    let mut parent_acc = Motion {
        lin: -m.gravity,
        ..Motion::zero()
    };
    for i in 0..n {
        let x = &d.joint_pose[i];
        let s = &m.axes[i];
        let qd = v.map_or(0.0, |v| v[i]);
        let qdd = a.map_or(0.0, |a| a[i]);
        let joint_vel = Motion::revolute(s, qd);
        let vel = x.motion_to_child(&parent_vel).add(&joint_vel);
        let acc = x
            .motion_to_child(&parent_acc)
            .add(&Motion::revolute(s, qdd))
            .add(&vel.cross(&joint_vel));
        let body = &m.inertias[i];
        d.force[i] = body.apply(&acc).add(&vel.cross_force(&body.apply(&vel)));
        d.vel[i] = vel;
        d.acc[i] = acc;
        parent_vel = vel;
        parent_acc = acc;
    }
    for i in (0..n).rev() {
        let f = d.force[i];
        d.tau[i] = m.axes[i].dot(&f.ang);
        if i > 0 {
            d.force[i - 1] = d.force[i - 1].add(&d.joint_pose[i].force_to_parent(&f));
        }
    }
}

/// Joint-space mass matrix M(q) (kg m²), full and symmetric. The first call on a [`Data`]
/// allocates the n × n matrix; later calls do not allocate.
pub fn crba<'a>(m: &Model, d: &'a mut Data, q: &[f64]) -> Result<&'a DMatrix<f64>, RobotError> {
    check(m, "q", q)?;
    let n = m.nq();
    if d.mass.nrows() != n {
        d.mass = DMatrix::zeros(n, n);
    }
    joint_poses(m, d, q);
    d.composite.copy_from_slice(&m.inertias);
    for i in (1..n).rev() {
        let child = d.composite[i].transformed(&d.joint_pose[i]);
        d.composite[i - 1] = d.composite[i - 1].combined(&child);
    }
    for i in 0..n {
        let mut f: Force = d.composite[i].apply(&Motion::revolute(&m.axes[i], 1.0));
        d.mass[(i, i)] = m.axes[i].dot(&f.ang);
        for j in (0..i).rev() {
            f = d.joint_pose[j + 1].force_to_parent(&f);
            let mij = m.axes[j].dot(&f.ang);
            d.mass[(i, j)] = mij;
            d.mass[(j, i)] = mij;
        }
    }
    Ok(&d.mass)
}
