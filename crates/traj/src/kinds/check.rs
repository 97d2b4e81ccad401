//! The bounds every non-functional kind must meet, and the minimum-jerk timing they share.

use crate::error::TrajError;
use crate::generator::Generator;
use crate::Trajectory;

/// Peak speed of a rest-to-rest minimum-jerk move of travel h over T: 15 h / (8 T).
const MJ_PEAK_VEL: f64 = 15.0 / 8.0;
/// Peak acceleration of the same move: 10 h / (√3 T²).
const MJ_PEAK_ACC: f64 = 5.773_502_691_896_258;

/// The speed caps `min(speed, velocity limit)` of every joint (rad/s).
pub(super) fn caps(gen: &Generator<'_>, speed: f64) -> Vec<f64> {
    (gen.model().limits().iter())
        .map(|l| l.velocity.min(speed))
        .collect()
}

/// Shortest duration (s) of a joint-space minimum-jerk move from `a` to `b` (rad) that keeps
/// every joint within its speed cap (rad/s) and `acc_max` (rad/s²).
pub(super) fn minjerk_duration(a: &[f64], b: &[f64], caps: &[f64], acc_max: f64) -> f64 {
    (a.iter().zip(b).zip(caps))
        .map(|((a, b), cap)| {
            let h = (b - a).abs();
            (MJ_PEAK_VEL * h / cap).max((MJ_PEAK_ACC * h / acc_max).sqrt())
        })
        .fold(0.0, f64::max)
}

/// True when every sample of `traj` is inside the shrunk joint limits, within the speed caps
/// and the acceleration bound, and has the end effector in the workspace; and the first and last
/// samples are at rest.
pub(super) fn within_bounds(
    gen: &mut Generator<'_>,
    traj: &Trajectory,
    speed: f64,
) -> Result<bool, TrajError> {
    let caps = caps(gen, speed);
    let acc_max = gen.config().timing.acc_max;
    let (lower, upper) = gen.shrunk_limits();
    let (lower, upper) = (lower.to_vec(), upper.to_vec());
    let last = traj.len() - 1;
    for t in [0, last] {
        if traj.vel.row(t).amax() > 1e-9 || traj.acc.row(t).amax() > 1e-9 {
            return Ok(false);
        }
    }
    let mut q = vec![0.0; traj.dof()];
    for t in 0..traj.len() {
        for j in 0..q.len() {
            q[j] = traj.pos[(t, j)];
            if !(lower[j]..=upper[j]).contains(&q[j])
                || traj.vel[(t, j)].abs() > caps[j]
                || traj.acc[(t, j)].abs() > acc_max
            {
                return Ok(false);
            }
        }
        if !gen.pose_ok(&q)? {
            return Ok(false);
        }
    }
    Ok(true)
}
