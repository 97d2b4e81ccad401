//! The paper's tracking metrics, shared by calibration and evaluation: one loop over a
//! recording ([`recording`]) that every table uses.
//!
//! Over the T desired points (20 Hz), with the first T achieved rows aligned to them:
//! - position error e = (1/T) Σ_t Σ_n |θd(t,n) − θa(t,n)| (rad),
//! - velocity error, the same on θ̇ (rad/s),
//! - end-effector error (1/T) Σ_t ‖p_d(t) − p_a(t)‖ with p the forward kinematics of the
//!   model's end-effector frame (`left_gripper` for Baxter), reported in cm,
//! - extra time: how long after the desired end the arm needed to settle (s), as the plant
//!   recorded it.

use crate::EvalError;
use nalgebra::DMatrix;
use record::Recording;
use robot::{Data, Model};
use traj::Trajectory;

fn check(desired: &Trajectory, achieved: &Trajectory) -> Result<(), EvalError> {
    let dim = |what, expected, got| {
        Err(EvalError::Metric {
            what,
            expected,
            got,
        })
    };
    if desired.is_empty() {
        return dim("desired samples", 1, 0);
    }
    if achieved.dof() != desired.dof() {
        return dim("achieved joints", desired.dof(), achieved.dof());
    }
    if achieved.len() < desired.len() {
        return dim(
            "achieved samples (at least the desired ones)",
            desired.len(),
            achieved.len(),
        );
    }
    Ok(())
}

fn summed_abs_error(d: &DMatrix<f64>, a: &DMatrix<f64>) -> f64 {
    let t = d.nrows();
    let total: f64 = (0..d.ncols())
        .map(|j| (0..t).map(|r| (d[(r, j)] - a[(r, j)]).abs()).sum::<f64>())
        .sum();
    total / t as f64
}

/// Mean over desired points of the joint-position error summed over joints (rad).
pub fn pos_error(desired: &Trajectory, achieved: &Trajectory) -> Result<f64, EvalError> {
    check(desired, achieved)?;
    Ok(summed_abs_error(&desired.pos, &achieved.pos))
}

/// Mean over desired points of the joint-velocity error summed over joints (rad/s).
pub fn vel_error(desired: &Trajectory, achieved: &Trajectory) -> Result<f64, EvalError> {
    check(desired, achieved)?;
    Ok(summed_abs_error(&desired.vel, &achieved.vel))
}

/// The velocity diagnostics only a simulator has, over the T desired points (rad/s, summed
/// over joints): [true vs desired, measured vs true]. `true_vel` is the plant's noise-free link
/// velocity at the recorded samples; the first is what the command really achieved, the second
/// the sensor's own error (the floor under [`vel_error`], which compares the measured estimate
/// with θ̇d as a real arm must).
pub fn true_vel_errors(
    desired: &Trajectory,
    achieved: &Trajectory,
    true_vel: &DMatrix<f64>,
) -> Result<[f64; 2], EvalError> {
    check(desired, achieved)?;
    if true_vel.ncols() != desired.dof() || true_vel.nrows() < desired.len() {
        return Err(EvalError::Metric {
            what: "true velocity rows × joints (at least the desired ones)",
            expected: desired.len() * desired.dof(),
            got: true_vel.nrows() * true_vel.ncols(),
        });
    }
    let rows = desired.len();
    let measured = achieved.vel.rows(0, rows).into_owned();
    Ok([
        summed_abs_error(&desired.vel, true_vel),
        summed_abs_error(&measured, true_vel),
    ])
}

/// Mean over desired points of the end-effector position distance (cm).
pub fn eef_error_cm(
    model: &Model,
    data: &mut Data,
    desired: &Trajectory,
    achieved: &Trajectory,
) -> Result<f64, EvalError> {
    check(desired, achieved)?;
    let n = desired.dof();
    let ee = model.ee_frame();
    let (mut qd, mut qa) = (vec![0.0; n], vec![0.0; n]);
    let mut total = 0.0;
    let robot = |source| EvalError::Robot {
        what: "end-effector error".into(),
        source,
    };
    for r in 0..desired.len() {
        for j in 0..n {
            qd[j] = desired.pos[(r, j)];
            qa[j] = achieved.pos[(r, j)];
        }
        robot::fk(model, data, &qd).map_err(robot)?;
        let pd = data.frame(ee).translation.vector;
        robot::fk(model, data, &qa).map_err(robot)?;
        let pa = data.frame(ee).translation.vector;
        total += (pd - pa).norm();
    }
    Ok(100.0 * total / desired.len() as f64)
}

/// The four metrics of one recording: [pos (rad), vel (rad/s), eef (cm), extra (s)].
pub fn recording(model: &Model, data: &mut Data, r: &Recording) -> Result<[f64; 4], EvalError> {
    Ok([
        pos_error(&r.desired, &r.achieved)?,
        vel_error(&r.desired, &r.achieved)?,
        eef_error_cm(model, data, &r.desired, &r.achieved)?,
        r.extra_s,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_of_hand_made_trajectories() {
        let j: Vec<String> = ["a", "b"].iter().map(|s| s.to_string()).collect();
        let mut d = Trajectory::zeros(0.05, j.clone(), 2);
        let mut a = Trajectory::zeros(0.05, j, 3);
        d.pos[(0, 0)] = 1.0;
        a.pos[(0, 0)] = 0.5; // |0.5|
        a.pos[(1, 1)] = -0.25; // |0.25|
        a.pos[(2, 1)] = 9.0; // beyond T: ignored
        d.vel[(1, 0)] = 2.0; // |2|
        assert!((pos_error(&d, &a).unwrap() - 0.375).abs() < 1e-15);
        assert!((vel_error(&d, &a).unwrap() - 1.0).abs() < 1e-15);
        let short = Trajectory::zeros(0.05, vec!["a".into(), "b".into()], 1);
        assert!(pos_error(&d, &short).is_err());
    }
}
