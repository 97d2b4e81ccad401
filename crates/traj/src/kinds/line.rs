//! Cartesian straight lines: the end-effector frame origin moves on a segment of 0.15–0.4 m
//! in a random direction from the pose of a random start (drawn as the functional generator
//! draws one), with the minimum-jerk profile s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ along it.
//!
//! Position-only IK ([`robot::ik`]) solves the joint angles at [`KNOTS`] points equally spaced
//! along the segment, each descent starting from the previous solution (no restarts, so the arm
//! stays on one branch; a draw whose solutions jump by more than [`MAX_KNOT_STEP`] is refused).
//! A not-a-knot cubic spline per joint through them gives q(s), and
//! `q̇ = q'(s) ṡ`, `q̈ = q''(s) ṡ² + q'(s) s̈`, which vanish at both ends with ṡ and s̈. The
//! duration is the shortest (on whole steps) for which the speed caps and `acc_max` hold on a
//! fine grid, with a 0.1 % margin.

use nalgebra::Vector3;
use rand::Rng;
use robot::{IkOptions, IkTarget, IkWorkspace, RobotError};

use super::check::caps;
use crate::error::TrajError;
use crate::generator::{Generator, Sample};
use crate::spline::{Boundary, CubicSpline};
use crate::Trajectory;

/// IK solutions along the segment.
pub const KNOTS: usize = 33;
/// Largest change of one joint between neighbouring knots (rad).
pub const MAX_KNOT_STEP: f64 = 0.25;
/// Segment lengths (m).
const LENGTH_M: std::ops::Range<f64> = 0.15..0.4;
/// Grid of the peak search over τ.
const GRID: usize = 1024;

/// s, ds/dτ, d²s/dτ² of the minimum-jerk profile.
fn profile(tau: f64) -> [f64; 3] {
    let (u, w) = (tau, 1.0 - tau);
    [
        u * u * u * (10.0 - 15.0 * u + 6.0 * u * u),
        30.0 * u * u * w * w,
        60.0 * u * w * (w - u),
    ]
}

/// One draw at maximum joint speed `speed` (rad/s).
pub(super) fn draw<R: Rng>(
    gen: &mut Generator<'_>,
    ik: &mut IkWorkspace,
    rng: &mut R,
    speed: f64,
) -> Result<Option<Sample>, TrajError> {
    let start = gen.draw_around(rng, None, 0.0);
    if !gen.pose_ok(&start)? {
        return Ok(None);
    }
    let p0 = Vector3::from(gen.ee_position(&start)?);
    let dir = loop {
        let d = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0));
        if (0.1..=1.0).contains(&d.norm()) {
            break d.normalize();
        }
    };
    let p1 = p0 + rng.random_range(LENGTH_M) * dir;
    if let Some(ws) = gen.config().workspace {
        if !ws.contains([p1.x, p1.y, p1.z]) {
            return Ok(None);
        }
    }
    let Some(knots) = solve_knots(gen, ik, &start, p0, p1)? else {
        return Ok(None);
    };
    let s: Vec<f64> = (0..KNOTS).map(|k| k as f64 / (KNOTS - 1) as f64).collect();
    let splines = (0..start.len())
        .map(|j| {
            let y: Vec<f64> = knots.iter().map(|q| q[j]).collect();
            CubicSpline::new(&s, &y, Boundary::NotAKnot, Boundary::NotAKnot)
        })
        .collect::<Result<Vec<_>, _>>()?;
    // Joint velocity and acceleration at τ for a unit duration.
    let state = |sp: &CubicSpline, tau: f64| {
        let [s, ds, dds] = profile(tau);
        let (d1, d2) = (sp.derivative(s), sp.second_derivative(s));
        (sp.eval(s), d1 * ds, d2 * ds * ds + d1 * dds)
    };
    let caps = caps(gen, speed);
    let timing = gen.config().timing.clone();
    let (mut rv, mut ra) = (0.0_f64, 0.0_f64);
    for (sp, cap) in splines.iter().zip(&caps) {
        for g in 0..=GRID {
            let (_, v, a) = state(sp, g as f64 / GRID as f64);
            rv = rv.max(v.abs() / cap);
            ra = ra.max(a.abs() / timing.acc_max);
        }
    }
    let duration = rv.max(ra.sqrt()) * 1.001;
    let steps = (duration / timing.dt).ceil().max(2.0) as usize;
    let t = steps as f64 * timing.dt;
    let joints = gen.model().joint_names().to_vec();
    let mut traj = Trajectory::zeros(timing.dt, joints, steps + 1);
    for (j, sp) in splines.iter().enumerate() {
        for i in 0..=steps {
            let (q, v, a) = state(sp, i as f64 / steps as f64);
            traj.pos[(i, j)] = q;
            traj.vel[(i, j)] = v / t;
            traj.acc[(i, j)] = a / (t * t);
        }
    }
    Ok(Some(Sample {
        traj,
        speed,
        via: 0,
    }))
}

/// Joint angles at the knots from `p0` (reached at `start`) to `p1`, or `None` when IK fails
/// or jumps.
fn solve_knots(
    gen: &Generator<'_>,
    ik: &mut IkWorkspace,
    start: &[f64],
    p0: Vector3<f64>,
    p1: Vector3<f64>,
) -> Result<Option<Vec<Vec<f64>>>, TrajError> {
    let opts = IkOptions {
        restarts: 0,
        ..IkOptions::default()
    };
    let mut knots = vec![start.to_vec()];
    for k in 1..KNOTS {
        let target = IkTarget {
            position: p0 + (p1 - p0) * (k as f64 / (KNOTS - 1) as f64),
            orientation: None,
        };
        let prev = &knots[k - 1];
        let q = match robot::ik(gen.model(), ik, &target, prev, &opts) {
            Ok(sol) => sol.q.to_vec(),
            Err(RobotError::IkNotConverged { .. }) => return Ok(None),
            Err(e) => return Err(TrajError::Robot(e.to_string())),
        };
        if q.iter()
            .zip(prev)
            .any(|(a, b)| (a - b).abs() > MAX_KNOT_STEP)
        {
            return Ok(None);
        }
        knots.push(q);
    }
    Ok(Some(knots))
}
