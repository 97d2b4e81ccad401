//! Moves with holds: from a start through one or two intermediate points to a goal (drawn as
//! the functional generator draws its start, goal and waypoints), each leg a joint-space
//! minimum-jerk move as fast as the bounds allow, with the arm standing still for 0.5–1.5 s at
//! every intermediate point.

use rand::Rng;

use super::check::{caps, minjerk_duration};
use crate::error::TrajError;
use crate::generator::{Generator, Sample};
use crate::minjerk::{concat, hold, min_jerk_move};

/// Length of one hold (s).
const HOLD_S: std::ops::Range<f64> = 0.5..1.5;

/// One draw at maximum joint speed `speed` (rad/s).
pub(super) fn draw<R: Rng>(
    gen: &mut Generator<'_>,
    rng: &mut R,
    speed: f64,
) -> Result<Option<Sample>, TrajError> {
    let holds = 1 + rng.random_range(0..2usize);
    let start = gen.draw_around(rng, None, 0.0);
    let goal = gen.draw_around(rng, Some(&start), gen.config().reach * speed);
    let mut path = vec![start];
    for k in 1..=holds {
        let f = k as f64 / (holds + 1) as f64;
        let centre: Vec<f64> = (path[0].iter().zip(&goal))
            .map(|(a, b)| a + f * (b - a))
            .collect();
        path.push(gen.draw_around(rng, Some(&centre), gen.config().detour));
    }
    path.push(goal);
    for q in &path {
        if !gen.pose_ok(q)? {
            return Ok(None);
        }
    }
    let cfg = gen.config().timing.clone();
    let caps = caps(gen, speed);
    let joints = gen.model().joint_names().to_vec();
    let mut traj = None;
    for (k, leg) in path.windows(2).enumerate() {
        let duration = minjerk_duration(&leg[0], &leg[1], &caps, cfg.acc_max).max(cfg.dt);
        let mv = min_jerk_move(joints.clone(), &leg[0], &leg[1], duration, cfg.dt)?;
        let mut next = match traj {
            None => mv,
            Some(t) => concat(&t, &mv)?,
        };
        if k < holds {
            let steps = (rng.random_range(HOLD_S) / cfg.dt).round();
            let still = hold(joints.clone(), &leg[1], steps * cfg.dt, cfg.dt)?;
            next = concat(&next, &still)?;
        }
        traj = Some(next);
    }
    Ok(traj.map(|traj| Sample {
        traj,
        speed,
        via: holds,
    }))
}
