//! Sawyer's joint trajectory action server interpolation (Intera SDK `minjerk.py`, the
//! default `interpolation='minjerk'`), and minimum-jerk moves as trajectory builders.
//!
//! The server fits every supplied channel and joint *separately* through its knot values
//! (command points `dt` apart) with one quintic per segment:
//! - the acceleration is zero at every knot;
//! - the velocity at the first and last knot is zero; at an inner knot it is the mean of the
//!   two adjacent segment slopes when their product is at least 1e-10 (the same sign), else 0;
//! - each segment starts with the previous segment's end velocity;
//! - velocity and acceleration channels (sent only in `position_w_id`) go through the same
//!   scheme with their final value forced to 0.
//!
//! Before time 0 the first point is held, after the end the last; a one-point goal gets the
//! current position prepended, as on Baxter (`crate::jtas`). Channels not supplied come out as
//! zeros.
//!
//! The quintic from (p₀, v₀, a₀ = 0) to (p₁, v₁, a₁ = 0) over T is the minimum-jerk segment
//! of Hoff & Arbib; rest to rest it is p₀ + h (10τ³ − 15τ⁴ + 6τ⁵), τ = t/T, h = p₁ − p₀.

use crate::error::{check_finite, check_positive, check_state_len, TrajError};
use crate::piecewise::{Piecewise, Segment};
use crate::Trajectory;
use nalgebra::DMatrix;

/// Quintic coefficients c₀…c₅ (in seconds) from (p₀, v₀, 0) to (p₁, v₁, 0) over `t` s.
fn quintic(p0: f64, v0: f64, p1: f64, v1: f64, t: f64) -> [f64; 6] {
    let a = (p1 - (p0 + v0 * t)) / (t * t * t);
    let b = (v1 - v0) / (t * t);
    [
        p0,
        v0,
        0.0,
        10.0 * a - 4.0 * b,
        (-15.0 * a + 7.0 * b) / t,
        (6.0 * a - 3.0 * b) / (t * t),
    ]
}

/// Value, first and second derivative of the quintic `c` at `t` s into the segment.
fn eval(c: &[f64; 6], t: f64) -> [f64; 3] {
    let p = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
    let v = c[1] + t * (2.0 * c[2] + t * (3.0 * c[3] + t * (4.0 * c[4] + t * 5.0 * c[5])));
    let a = 2.0 * c[2] + t * (6.0 * c[3] + t * (12.0 * c[4] + t * 20.0 * c[5]));
    [p, v, a]
}

/// The segments through equally spaced knot values `p` (at least two), `dt` s apart.
fn segments(p: &[f64], dt: f64) -> Vec<[f64; 6]> {
    let n = p.len() - 1;
    let mut v = 0.0;
    (0..n)
        .map(|i| {
            let gv = if i + 1 == n {
                0.0
            } else {
                let (s0, s1) = ((p[i + 1] - p[i]) / dt, (p[i + 2] - p[i + 1]) / dt);
                if s0 * s1 >= 1e-10 {
                    0.5 * (s0 + s1)
                } else {
                    0.0
                }
            };
            let c = quintic(p[i], v, p[i + 1], gv, dt);
            v = gv;
            c
        })
        .collect()
}

/// Minimum-jerk interpolation of one command trajectory ([`crate::piecewise`] does the rest).
pub type MinJerk = Piecewise<Quintic>;

/// One quintic segment: its coefficients c₀…c₅ in seconds.
#[derive(Clone, Debug)]
pub struct Quintic([f64; 6]);

impl Segment for Quintic {
    fn fit(p: &[f64], dt: f64) -> Vec<Self> {
        segments(p, dt).into_iter().map(Quintic).collect()
    }

    fn at(&self, s: f64, _dt: f64) -> f64 {
        eval(&self.0, s)[0]
    }
}

/// A minimum-jerk rest-to-rest move from `start` to `goal` (rad) lasting `duration` s, sampled
/// every `dt` s (the last sample is exactly the goal; the duration is rounded up to whole
/// samples), with the analytic velocity and acceleration.
pub fn min_jerk_move(
    joints: Vec<String>,
    start: &[f64],
    goal: &[f64],
    duration: f64,
    dt: f64,
) -> Result<Trajectory, TrajError> {
    check_positive("move duration", duration)?;
    check_positive("move dt", dt)?;
    check_finite("move start", start)?;
    check_finite("move goal", goal)?;
    let n = joints.len();
    check_state_len(n, ["move start", "move goal"], [start, goal])?;
    let steps = (duration / dt - 1e-9).ceil().max(1.0) as usize;
    if steps > 10_000_000 {
        return Err(TrajError::OutOfRange {
            what: "move duration / dt",
            value: duration / dt,
            lower: 1.0,
            upper: 1e7,
        });
    }
    let t_total = steps as f64 * dt;
    let mut tr = Trajectory::zeros(dt, joints, steps + 1);
    for j in 0..n {
        let c = quintic(start[j], 0.0, goal[j], 0.0, t_total);
        for k in 0..=steps {
            let [p, v, a] = eval(&c, (k as f64 * dt).min(t_total));
            tr.pos[(k, j)] = p;
            tr.vel[(k, j)] = v;
            tr.acc[(k, j)] = a;
        }
        tr.pos[(steps, j)] = goal[j];
    }
    Ok(tr)
}

/// Holding `q` (rad) at rest for `duration` s, sampled every `dt` s.
pub fn hold(
    joints: Vec<String>,
    q: &[f64],
    duration: f64,
    dt: f64,
) -> Result<Trajectory, TrajError> {
    check_positive("hold dt", dt)?;
    check_finite("hold position", q)?;
    check_state_len(joints.len(), ["hold position"], [q])?;
    if !(duration.is_finite() && duration >= 0.0 && duration / dt <= 1e7) {
        return Err(TrajError::OutOfRange {
            what: "hold duration (s)",
            value: duration,
            lower: 0.0,
            upper: 1e7 * dt,
        });
    }
    let len = (duration / dt).round() as usize + 1;
    let n = joints.len();
    let mut tr = Trajectory::zeros(dt, joints, len);
    tr.pos = DMatrix::from_fn(len, n, |_, j| q[j]);
    Ok(tr)
}

/// `a` followed by `b`, whose first sample must equal `a`'s last (it is not repeated).
pub fn concat(a: &Trajectory, b: &Trajectory) -> Result<Trajectory, TrajError> {
    a.validate()?;
    b.validate()?;
    if a.joints != b.joints || (a.dt - b.dt).abs() > 1e-12 {
        return Err(TrajError::Dimension {
            what: "concatenated trajectories (same joints and dt)",
            expected: a.dof(),
            got: b.dof(),
        });
    }
    let (la, lb, n) = (a.len(), b.len(), a.dof());
    let join = |x: &DMatrix<f64>, y: &DMatrix<f64>| {
        DMatrix::from_fn(la + lb - 1, n, |r, j| {
            if r < la {
                x[(r, j)]
            } else {
                y[(r - la + 1, j)]
            }
        })
    };
    Ok(Trajectory {
        dt: a.dt,
        joints: a.joints.clone(),
        pos: join(&a.pos, &b.pos),
        vel: join(&a.vel, &b.vel),
        acc: join(&a.acc, &b.acc),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::jtas::Channels;

    #[test]
    fn rest_to_rest_matches_the_analytic_minimum_jerk_profile() {
        // h (10τ³ − 15τ⁴ + 6τ⁵): at τ = 1/2 the position is halfway and the speed 15h/(8T);
        // the peak acceleration 10h/(√3 T²) is at τ = 1/2 − √3/6.
        let (h, t) = (0.8, 2.0);
        let tr = min_jerk_move(vec!["a".into()], &[0.1], &[0.1 + h], t, 0.01).unwrap();
        assert_eq!(tr.len(), 201);
        assert!((tr.pos[(100, 0)] - (0.1 + h / 2.0)).abs() < 1e-12);
        assert!((tr.vel[(100, 0)] - 15.0 * h / (8.0 * t)).abs() < 1e-12);
        let tau = 0.5 - 3f64.sqrt() / 6.0;
        let c = quintic(0.0, 0.0, h, 0.0, t);
        let [_, _, a] = eval(&c, tau * t);
        assert!((a - 10.0 * h / (3f64.sqrt() * t * t)).abs() < 1e-9);
        assert_eq!(tr.vel[(0, 0)], 0.0);
        assert!(tr.vel[(200, 0)].abs() < 1e-12 && tr.acc[(200, 0)].abs() < 1e-9);
        assert_eq!(tr.pos[(200, 0)], 0.1 + h);
    }

    #[test]
    fn quintics_meet_their_boundary_conditions() {
        let c = quintic(0.3, -0.4, 1.1, 0.7, 0.05);
        let [p0, v0, a0] = eval(&c, 0.0);
        let [p1, v1, a1] = eval(&c, 0.05);
        for (got, want) in [
            (p0, 0.3),
            (v0, -0.4),
            (a0, 0.0),
            (p1, 1.1),
            (v1, 0.7),
            (a1, 0.0),
        ] {
            assert!((got - want).abs() < 1e-9, "{got} vs {want}");
        }
    }

    #[test]
    fn server_velocities_follow_the_sign_rule_and_knots_are_hit() {
        let mut cmd = Trajectory::zeros(0.05, vec!["a".into()], 5);
        for (k, p) in [0.0, 0.1, 0.3, 0.2, 0.2].iter().enumerate() {
            cmd.pos[(k, 0)] = *p;
        }
        let m = MinJerk::new(&cmd, Channels::POSITIONS, &[0.0]).unwrap();
        let (mut p, mut v, mut a) = ([0.0], [0.0], [0.0]);
        for k in 0..5 {
            m.sample(k as f64 * 0.05, &mut p, &mut v, &mut a).unwrap();
            assert!((p[0] - cmd.pos[(k, 0)]).abs() < 1e-12, "knot {k}");
        }
        // Knot 1: slopes 2 and 4 (same sign) → 3 rad/s; knot 2: slopes 4 and −2 → 0.
        let seg = segments(&[0.0, 0.1, 0.3, 0.2, 0.2], 0.05);
        assert!((eval(&seg[0], 0.05)[1] - 3.0).abs() < 1e-9);
        assert!(eval(&seg[1], 0.05)[1].abs() < 1e-12);
        m.sample(-1.0, &mut p, &mut v, &mut a).unwrap();
        assert_eq!(p[0], 0.0);
        m.sample(9.0, &mut p, &mut v, &mut a).unwrap();
        assert!((p[0] - 0.2).abs() < 1e-12);
    }

    #[test]
    fn holds_and_concatenation() {
        let j = vec!["a".to_string(), "b".to_string()];
        let m = min_jerk_move(j.clone(), &[0.0, 1.0], &[0.5, 0.0], 1.0, 0.05).unwrap();
        let h = hold(j, &[0.5, 0.0], 0.5, 0.05).unwrap();
        assert_eq!(h.len(), 11);
        let c = concat(&m, &h).unwrap();
        assert_eq!(c.len(), m.len() + h.len() - 1);
        assert_eq!(c.pos[(c.len() - 1, 0)], 0.5);
        assert!(c.vel.iter().all(|v| v.is_finite()));
        assert!(min_jerk_move(vec!["a".into()], &[0.0], &[f64::NAN], 1.0, 0.05).is_err());
        assert!(hold(vec!["a".into()], &[0.0], 1e12, 0.05).is_err());
    }
}
