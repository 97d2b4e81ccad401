//! Long minimum-jerk moves: every joint travels 50–90 % of its shrunk range, all joints
//! starting and stopping together, as fast as the speed cap and acceleration bound allow.

use rand::Rng;

use super::check::{caps, minjerk_duration};
use crate::error::TrajError;
use crate::generator::{Generator, Sample};
use crate::minjerk::min_jerk_move;

/// Share of the shrunk range each joint travels.
const SHARE: std::ops::Range<f64> = 0.5..0.9;

/// One draw at maximum joint speed `speed` (rad/s).
pub(super) fn draw<R: Rng>(
    gen: &mut Generator<'_>,
    rng: &mut R,
    speed: f64,
) -> Result<Option<Sample>, TrajError> {
    let (lower, upper) = gen.shrunk_limits();
    let (mut start, mut goal) = (Vec::new(), Vec::new());
    for (lo, hi) in lower.iter().zip(upper) {
        let h = rng.random_range(SHARE) * (hi - lo);
        let a = rng.random_range(*lo..hi - h);
        let (a, b) = if rng.random_bool(0.5) {
            (a, a + h)
        } else {
            (a + h, a)
        };
        start.push(a);
        goal.push(b);
    }
    if !gen.pose_ok(&start)? || !gen.pose_ok(&goal)? {
        return Ok(None);
    }
    let cfg = gen.config().timing.clone();
    let duration = minjerk_duration(&start, &goal, &caps(gen, speed), cfg.acc_max);
    let joints = gen.model().joint_names().to_vec();
    let traj = min_jerk_move(joints, &start, &goal, duration, cfg.dt)?;
    Ok(Some(Sample {
        traj,
        speed,
        via: 0,
    }))
}
