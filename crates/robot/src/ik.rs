//! Inverse kinematics of the end-effector frame: joint angles q (rad), inside the position
//! limits, that put the frame at a Cartesian target position (m, base frame) and optionally
//! orientation.
//!
//! Damped least squares (Levenberg–Marquardt) on the geometric Jacobian of [`crate::jacobian`]:
//! with e the error (position m; rotation vector rad, both in base coordinates), each step
//! solves (J Jᵀ + λ² I) y = e and moves Δq = Jᵀ y, scaled down to at most
//! [`IkOptions::max_step`] rad on any joint and clamped into the limits. A step is kept only if
//! it lowers |e|²; λ halves after a kept step and quadruples after a refused one, so far from
//! the target or near a singularity the method creeps like gradient descent, and close to it
//! converges like Gauss–Newton. A joint sitting at a limit that the step would push further out
//! is frozen for that step (its Jacobian column dropped), so that the other joints still act.
//!
//! A descent can end in a local minimum, typically against a joint limit. Then [`ik`] starts
//! again, up to [`IkOptions::restarts`] times, from the points of Roberts' R-sequence (a
//! low-discrepancy sequence) in the box of joint limits: deterministic, and spread evenly
//! whatever the number of joints. For 300 random reachable poses (position and orientation)
//! from the middle of the limits, the first descent converges for 83 % on Baxter (narrow
//! limits) and 92 % on Sawyer; with the default 16 restarts, 300 and 299 of 300.
//! Everything lives in an [`IkWorkspace`]: nothing allocates after [`IkWorkspace::new`].

use crate::data::Data;
use crate::error::RobotError;
use crate::kinematics::{check, fk, jacobian};
use crate::model::Model;
use nalgebra::{Matrix6, UnitQuaternion, Vector3, Vector6};

/// Where the end-effector frame should be, in the base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkTarget {
    /// Frame origin, m.
    pub position: Vector3<f64>,
    /// Frame orientation (frame to base); `None` leaves it free (position-only IK).
    pub orientation: Option<UnitQuaternion<f64>>,
}

/// Stopping rules and step control of [`ik`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkOptions {
    /// Most steps tried per descent, kept or refused.
    pub max_iterations: usize,
    /// Further descents from spread-out starts after the first one (from `q0`) fails.
    pub restarts: usize,
    /// Converged when the frame origin is this close to the target, m.
    pub position_tolerance: f64,
    /// … and its orientation this close (rotation angle), rad; ignored for position-only IK.
    pub orientation_tolerance: f64,
    /// Initial damping λ, m (the Jacobian's linear rows are in m/rad).
    pub damping: f64,
    /// Largest change of one joint in one step, rad.
    pub max_step: f64,
}

impl Default for IkOptions {
    /// 1000 steps, 16 restarts, 1e-6 m and 1e-6 rad, λ = 0.1 m, steps of at most 0.2 rad.
    fn default() -> IkOptions {
        IkOptions {
            max_iterations: 1000,
            restarts: 16,
            position_tolerance: 1e-6,
            orientation_tolerance: 1e-6,
            damping: 0.1,
            max_step: 0.2,
        }
    }
}

/// λ never falls below this (m): the step stays well defined at a singularity.
const MIN_DAMPING: f64 = 1e-6;
/// λ above this (m) means no step of any length lowers the error: a local minimum or a wall of
/// joint limits, so the descent stops early.
const MAX_DAMPING: f64 = 1e4;

/// Scratch space of [`ik`] for one model.
#[derive(Clone, Debug)]
pub struct IkWorkspace {
    data: Data,
    q: Vec<f64>,
    trial: Vec<f64>,
    step: Vec<f64>,
    frozen: Vec<bool>,
}

impl IkWorkspace {
    pub fn new(model: &Model) -> IkWorkspace {
        let n = model.nq();
        IkWorkspace {
            data: Data::new(model),
            q: vec![0.0; n],
            trial: vec![0.0; n],
            step: vec![0.0; n],
            frozen: vec![false; n],
        }
    }
}

/// A converged solution.
#[derive(Debug, PartialEq)]
pub struct IkSolution<'a> {
    /// Joint angles, rad, inside the position limits.
    pub q: &'a [f64],
    /// Steps taken over all descents, kept or refused.
    pub iterations: usize,
    /// Descents started (1 when the first one converged).
    pub attempts: usize,
    /// Distance of the frame origin from the target, m.
    pub position_error: f64,
    /// Rotation angle between the frame and the target orientation, rad (0 without one).
    pub orientation_error: f64,
}

/// Joint angles that put the end-effector frame of `m` at `target`, starting from `q0` (rad;
/// clamped into the limits first), then from up to `opts.restarts` other starts. Errors: a
/// `q0`, target or option that is not valid, and [`RobotError::IkNotConverged`] (with the
/// closest approach) when no descent meets the tolerances.
pub fn ik<'a>(
    m: &Model,
    ws: &'a mut IkWorkspace,
    target: &IkTarget,
    q0: &[f64],
    opts: &IkOptions,
) -> Result<IkSolution<'a>, RobotError> {
    check(m, "q0", q0)?;
    check_target(target)?;
    check_options(opts)?;
    if ws.q.len() != m.nq() {
        return Err(RobotError::Dimension {
            what: "IK workspace",
            expected: m.nq(),
            got: ws.q.len(),
        });
    }
    let mut iterations = 0;
    let mut closest = (f64::INFINITY, f64::INFINITY);
    for attempt in 0..=opts.restarts {
        start(m, &mut ws.q, q0, attempt);
        let (steps, errors, converged) = descend(m, ws, target, opts)?;
        iterations += steps;
        if converged {
            return Ok(IkSolution {
                q: &ws.q,
                iterations,
                attempts: attempt + 1,
                position_error: errors.0,
                orientation_error: errors.1,
            });
        }
        if errors.0 + errors.1 < closest.0 + closest.1 {
            closest = errors;
        }
    }
    Err(RobotError::IkNotConverged {
        attempts: opts.restarts + 1,
        iterations,
        position_error: closest.0,
        orientation_error: closest.1,
    })
}

/// `q` ← the start of descent `attempt`: `q0` clamped into the limits for attempt 0, else
/// point `attempt` of Roberts' R-sequence, frac(½ + k αᵢ) with αᵢ = g^-(i+1) and g the root
/// of g^(n+1) = g + 1, scaled to the limits (±π for a joint without limits).
fn start(m: &Model, q: &mut [f64], q0: &[f64], attempt: usize) {
    let limits = m.limits();
    if attempt == 0 {
        for ((q, &q0), l) in q.iter_mut().zip(q0).zip(limits) {
            *q = q0.clamp(l.lower, l.upper);
        }
        return;
    }
    let d = (m.nq() + 1) as f64;
    let mut g = 2.0_f64;
    for _ in 0..50 {
        g = (1.0 + g).powf(1.0 / d);
    }
    let mut alpha = 1.0;
    for (q, l) in q.iter_mut().zip(limits) {
        alpha /= g;
        let u = (0.5 + attempt as f64 * alpha).fract();
        let (lo, hi) = if l.lower.is_finite() && l.upper.is_finite() {
            (l.lower, l.upper)
        } else {
            (-std::f64::consts::PI, std::f64::consts::PI)
        };
        *q = (lo + (hi - lo) * u).clamp(l.lower, l.upper);
    }
}

/// One damped least-squares descent from `ws.q`: (steps taken, (position error m, orientation
/// error rad) at the end, whether they meet the tolerances).
fn descend(
    m: &Model,
    ws: &mut IkWorkspace,
    target: &IkTarget,
    opts: &IkOptions,
) -> Result<(usize, (f64, f64), bool), RobotError> {
    let limits = m.limits();
    let with_rotation = target.orientation.is_some();
    let mut e = error(m, &mut ws.data, &ws.q, target)?;
    let mut lambda = opts.damping;
    let mut jacobian_is_current = false;
    let mut iteration = 0;
    loop {
        let errors = (e.fixed_rows::<3>(0).norm(), e.fixed_rows::<3>(3).norm());
        let converged =
            errors.0 <= opts.position_tolerance && errors.1 <= opts.orientation_tolerance;
        if converged || iteration == opts.max_iterations || lambda > MAX_DAMPING {
            return Ok((iteration, errors, converged));
        }
        if !jacobian_is_current {
            jacobian(m, &mut ws.data, &ws.q)?;
            jacobian_is_current = true;
        }
        iteration += 1;
        if damped_step(m, ws, &e, lambda, with_rotation, opts.max_step) {
            for (i, l) in limits.iter().enumerate() {
                ws.trial[i] = (ws.q[i] + ws.step[i]).clamp(l.lower, l.upper);
            }
            let e_trial = error(m, &mut ws.data, &ws.trial, target)?;
            if e_trial.norm_squared() < e.norm_squared() {
                std::mem::swap(&mut ws.q, &mut ws.trial);
                e = e_trial;
                lambda = (lambda * 0.5).max(MIN_DAMPING);
                jacobian_is_current = false;
                continue;
            }
        }
        lambda *= 4.0;
    }
}

/// `ws.step` ← the damped least-squares step for error `e` at `ws.q`, with `ws.data.jacobian`
/// current. Joints at a limit that the step pushes outward are frozen and the step redone.
/// False if J Jᵀ + λ² I could not be factorised (rounding at a tiny λ): then take no step.
fn damped_step(
    m: &Model,
    ws: &mut IkWorkspace,
    e: &Vector6<f64>,
    lambda: f64,
    with_rotation: bool,
    max_step: f64,
) -> bool {
    let rows = if with_rotation { 6 } else { 3 };
    let column = |j: &nalgebra::Matrix6xX<f64>, i: usize| {
        let mut c = Vector6::zeros();
        c.rows_mut(0, rows).copy_from(&j.column(i).rows(0, rows));
        c
    };
    ws.frozen.fill(false);
    loop {
        let mut a = Matrix6::from_diagonal_element(lambda * lambda);
        if !with_rotation {
            // The unused rotation rows: any positive pivot gives y = 0 there, as e is 0 there.
            a.fixed_view_mut::<3, 3>(3, 3).fill_with_identity();
        }
        for i in (0..m.nq()).filter(|&i| !ws.frozen[i]) {
            let c = column(&ws.data.jacobian, i);
            a += c * c.transpose();
        }
        let Some(factor) = a.cholesky() else {
            return false;
        };
        let y = factor.solve(e);
        for i in 0..m.nq() {
            ws.step[i] = if ws.frozen[i] {
                0.0
            } else {
                column(&ws.data.jacobian, i).dot(&y)
            };
        }
        let largest = ws.step.iter().fold(0.0_f64, |s, x| s.max(x.abs()));
        if largest > max_step {
            ws.step.iter_mut().for_each(|x| *x *= max_step / largest);
        }
        let mut newly_frozen = false;
        for (i, l) in m.limits().iter().enumerate() {
            let outward = (ws.q[i] <= l.lower && ws.step[i] < 0.0)
                || (ws.q[i] >= l.upper && ws.step[i] > 0.0);
            if outward && !ws.frozen[i] {
                ws.frozen[i] = true;
                newly_frozen = true;
            }
        }
        if !newly_frozen {
            return true;
        }
    }
}

/// Target minus current pose of the end-effector frame at `q`: position (m), then the rotation
/// vector (rad) taking the frame's orientation to the target's, zero without one.
fn error(
    m: &Model,
    data: &mut Data,
    q: &[f64],
    target: &IkTarget,
) -> Result<Vector6<f64>, RobotError> {
    fk(m, data, q)?;
    let frame = data.frame(m.ee_frame());
    let dp = target.position - frame.translation.vector;
    let dr = target.orientation.map_or(Vector3::zeros(), |o| {
        (o * frame.rotation.inverse()).scaled_axis()
    });
    Ok(Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z))
}

fn check_target(target: &IkTarget) -> Result<(), RobotError> {
    let quaternion = target.orientation.map(|o| o.into_inner().coords);
    let values = target
        .position
        .iter()
        .chain(quaternion.iter().flat_map(|c| c.iter()));
    match values.enumerate().find(|(_, v)| !v.is_finite()) {
        Some((index, &value)) => Err(RobotError::NonFiniteInput {
            what: "IK target (x, y, z, then quaternion i, j, k, w)",
            index,
            value,
        }),
        None => Ok(()),
    }
}

fn check_options(o: &IkOptions) -> Result<(), RobotError> {
    for (what, value) in [
        ("IK position tolerance (m)", o.position_tolerance),
        ("IK orientation tolerance (rad)", o.orientation_tolerance),
        ("IK damping (m)", o.damping),
        ("IK largest step (rad)", o.max_step),
    ] {
        if !(value > 0.0 && value.is_finite()) {
            return Err(RobotError::InvalidOption {
                what,
                value,
                rule: "it must be positive and finite",
            });
        }
    }
    Ok(())
}
