//! Baxter's joint trajectory action server interpolation (`bezier.py`, SDK 1.1+).
//!
//! The server receives command points (here 20 Hz, rows of a [`crate::Trajectory`]) and streams
//! interpolated points to the joint controllers at its own rate (100 Hz on Baxter; the plant
//! may sample at 1 kHz or more). The interpolation, as `bezier.py` does it:
//! - every supplied channel (positions always; velocities, accelerations only when the goal
//!   carries them) and every joint is fitted *separately* by a cubic Bezier spline through all
//!   its knot values, so the interpolated velocity is not the derivative of the position curve;
//! - the spline's inner Bezier points come from de Boor points with "natural" ends (zero
//!   second derivative in the segment parameter at both ends), so with four or more knots the
//!   curve is C2 (details, and `bezier.py`'s quirks for two or three knots, at
//!   `bezier_segments`);
//! - the segment parameter is `(time since segment start) / (segment duration)`;
//! - the final point's velocity and acceleration are forced to 0;
//! - a one-point goal gets the current position prepended (keeping the goal's velocity and
//!   acceleration on the new first point).
//!
//! Knot `i` is row `i` of the command at time `i * dt`; a one-point goal is reached at `dt`
//! after the prepended current position. Before time 0 the first point is held; after the end
//! the last point is held.
//!
//! Channels that are not supplied come out as **zeros**: Baxter then publishes points with
//! positions only, so the robot's inverse-dynamics feed-forward (`position_w_id`) receives no
//! velocity or acceleration. That is the faithful behaviour; a plant that wants a velocity
//! reference anyway must derive it itself.
//!
//! Because all knots are equally spaced, with four or more knots the position curve equals the
//! natural cubic spline through the knots in time, which the tests use as an independent check.

use crate::piecewise::{Piecewise, Segment};

/// Which command channels the server receives besides positions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Channels {
    /// Velocities (rad/s) are sent and interpolated.
    pub velocities: bool,
    /// Accelerations (rad/s²) are sent and interpolated.
    pub accelerations: bool,
}

impl Channels {
    /// Positions only (Baxter `position` mode use, or a goal without velocities).
    pub const POSITIONS: Self = Self {
        velocities: false,
        accelerations: false,
    };
    /// Positions, velocities and accelerations (the `position_w_id` feed-forward use).
    pub const ALL: Self = Self {
        velocities: true,
        accelerations: true,
    };
}

/// Bezier interpolation of one command trajectory ([`crate::piecewise`] does the rest).
pub type Interpolator = Piecewise<Bezier>;

/// One cubic Bezier segment: its four control points.
#[derive(Clone, Debug)]
pub struct Bezier([f64; 4]);

impl Segment for Bezier {
    fn fit(p: &[f64], _dt: f64) -> Vec<Self> {
        bezier_segments(p).into_iter().map(Bezier).collect()
    }

    /// The segment parameter is `s / dt`.
    fn at(&self, s: f64, dt: f64) -> f64 {
        let b = bernstein(s / dt);
        let p = &self.0;
        b[0] * p[0] + b[1] * p[1] + b[2] * p[2] + b[3] * p[3]
    }
}

/// The cubic Bernstein basis at segment parameter `u ∈ [0, 1]`.
fn bernstein(u: f64) -> [f64; 4] {
    let v = 1.0 - u;
    [v * v * v, 3.0 * v * v * u, 3.0 * v * u * u, u * u * u]
}

/// Bezier points of every segment through the knot values `p` (at least two), computed as
/// `bezier.py` does: de Boor points `d[0..=N+2]` for `N` segments, with `d[0] = p[0]`,
/// `d[N+2] = p[N]`, the inner ones from the (1, 4, 1) system and the natural end rule
/// `d[1] = (2 p[0] + d[2]) / 3`, `d[N+1] = (d[N] + 2 p[N]) / 3`.
///
/// For `N ≥ 3` this is exactly the natural cubic spline in the segment parameter. For `N ≤ 2`
/// `bezier.py` solves a reduced system that ignores the last point (`d[2] = (6 p[1] − p[0]) / 4`),
/// and for `N = 1` its end rule then overwrites `d[2]`; both quirks are kept, so a one-point
/// goal follows the same curve as on the robot (not a straight line, and, since the weights
/// of `(6 p[1] − p[0]) / 4` sum to 5/4, not translation invariant). Commands of four or more
/// points, like every 20 Hz trajectory here, never meet these cases.
fn bezier_segments(p: &[f64]) -> Vec<[f64; 4]> {
    let n = p.len() - 1;
    let mut d = vec![0.0; n + 3];
    if n > 2 {
        // Thomas algorithm on the (1, 4, 1) system for d[2..=n].
        let mut diag = vec![4.0; n - 1];
        let mut rhs: Vec<f64> = (1..n).map(|i| 6.0 * p[i]).collect();
        rhs[0] -= p[0];
        rhs[n - 2] -= p[n];
        for i in 1..n - 1 {
            let w = 1.0 / diag[i - 1];
            diag[i] -= w;
            rhs[i] -= w * rhs[i - 1];
        }
        d[n] = rhs[n - 2] / diag[n - 2];
        for i in (0..n - 2).rev() {
            d[i + 2] = (rhs[i] - d[i + 3]) / diag[i];
        }
    } else {
        d[2] = (6.0 * p[1] - p[0]) / 4.0;
    }
    d[0] = p[0];
    d[n + 2] = p[n];
    d[1] = (2.0 * p[0] + d[2]) / 3.0;
    d[n + 1] = (d[n] + 2.0 * p[n]) / 3.0;
    (0..n)
        .map(|i| {
            let (a, b) = (d[i + 1], d[i + 2]);
            let (b1, b2) = if i == 0 {
                (a, 0.5 * (a + b))
            } else if i == n - 1 {
                (0.5 * (a + b), b)
            } else {
                ((2.0 * a + b) / 3.0, (a + 2.0 * b) / 3.0)
            };
            [p[i], b1, b2, p[i + 1]]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::TrajError;
    use crate::spline::{Boundary, CubicSpline};
    use crate::Trajectory;
    use nalgebra::DMatrix;

    fn command(len: usize) -> Trajectory {
        let mut t = Trajectory::zeros(0.05, vec!["a".into(), "b".into()], len);
        for i in 0..len {
            let x = i as f64 * 0.05;
            t.pos[(i, 0)] = (3.0 * x).sin();
            t.pos[(i, 1)] = 0.2 * x * x - 0.1 * (i % 3) as f64;
            t.vel[(i, 0)] = 3.0 * (3.0 * x).cos();
            t.vel[(i, 1)] = 0.4 * x;
            t.acc[(i, 0)] = -9.0 * (3.0 * x).sin();
            t.acc[(i, 1)] = 0.4 + 0.05 * i as f64;
        }
        t
    }

    fn at(ip: &Interpolator, t: f64) -> [Vec<f64>; 3] {
        let n = ip.dof();
        let (mut p, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        ip.sample(t, &mut p, &mut v, &mut a).unwrap();
        [p, v, a]
    }

    #[test]
    fn hits_knots_and_zeroes_final_derivatives() {
        let cmd = command(12);
        let ip = Interpolator::new(&cmd, Channels::ALL, &[0.0, 0.0]).unwrap();
        assert!((ip.end_time() - 0.55).abs() < 1e-12);
        for i in 0..12 {
            let [p, v, a] = at(&ip, i as f64 * 0.05);
            for j in 0..2 {
                assert!((p[j] - cmd.pos[(i, j)]).abs() < 1e-12);
                let (ve, ae) = if i == 11 {
                    (0.0, 0.0)
                } else {
                    (cmd.vel[(i, j)], cmd.acc[(i, j)])
                };
                assert!((v[j] - ve).abs() < 1e-12 && (a[j] - ae).abs() < 1e-12);
            }
        }
        // Held after the end and before the start.
        let [p, v, a] = at(&ip, 3.0);
        assert!((p[0] - cmd.pos[(11, 0)]).abs() < 1e-12 && v[0] == 0.0 && a[0] == 0.0);
        assert!((at(&ip, -1.0)[0][1] - cmd.pos[(0, 1)]).abs() < 1e-12);
    }

    #[test]
    fn position_curve_is_the_natural_spline_and_c2() {
        let cmd = command(9);
        let ip = Interpolator::new(&cmd, Channels::POSITIONS, &[0.0, 0.0]).unwrap();
        let x: Vec<f64> = (0..9).map(|i| i as f64 * 0.05).collect();
        for j in 0..2 {
            let y: Vec<f64> = cmd.pos.column(j).iter().copied().collect();
            let s = CubicSpline::new(&x, &y, Boundary::Natural, Boundary::Natural).unwrap();
            for k in 0..=400 {
                let t = 0.4 * k as f64 / 400.0;
                assert!(
                    (at(&ip, t)[0][j] - s.eval(t)).abs() < 1e-12,
                    "joint {j} t {t}"
                );
            }
        }
        // Finite differences: one-sided second differences agree across interior knots, and
        // the second derivative vanishes at both ends (natural).
        let h = 1e-4;
        let f = |t: f64| at(&ip, t)[0][0];
        for k in 1..8 {
            let t = k as f64 * 0.05;
            let left = (f(t) - 2.0 * f(t - h) + f(t - 2.0 * h)) / (h * h);
            let right = (f(t) - 2.0 * f(t + h) + f(t + 2.0 * h)) / (h * h);
            let slope_l = (f(t) - f(t - h)) / h;
            let slope_r = (f(t + h) - f(t)) / h;
            assert!(
                (left - right).abs() < 0.05 * (1.0 + left.abs()),
                "knot {k}: {left} vs {right}"
            );
            assert!((slope_l - slope_r).abs() < 1e-2, "knot {k}");
        }
        let end = 0.4;
        assert!(((f(end) - 2.0 * f(end - h) + f(end - 2.0 * h)) / (h * h)).abs() < 0.05);
        // Unsupplied channels are zeros.
        let [_, v, a] = at(&ip, 0.13);
        assert_eq!((v, a), (vec![0.0; 2], vec![0.0; 2]));
    }

    #[test]
    fn one_point_goal_prepends_current_position() {
        let mut cmd = Trajectory::zeros(0.05, vec!["a".into()], 1);
        cmd.pos[(0, 0)] = 1.0;
        cmd.vel[(0, 0)] = 0.5;
        let ip = Interpolator::new(&cmd, Channels::ALL, &[0.2]).unwrap();
        assert!((ip.end_time() - 0.05).abs() < 1e-15);
        let [p0, v0, _] = at(&ip, 0.0);
        assert_eq!((p0[0], v0[0]), (0.2, 0.5));
        let [p1, v1, _] = at(&ip, 0.05);
        assert_eq!((p1[0], v1[0]), (1.0, 0.0));
        // bezier.py's two-knot curve: d[2] = (6·1.0 − 0.2)/4 = 1.45, Bezier points
        // [0.2, 1.85/3, 13.4/18, 1.0]; not the straight line (0.6 at mid-segment), and not even
        // translation invariant, since (6 p[1] − p[0]) / 4 has weights summing to 5/4.
        let mid = (0.2 + 1.85 + 13.4 / 6.0 + 1.0) / 8.0;
        assert!((at(&ip, 0.025)[0][0] - mid).abs() < 1e-12);
    }

    #[test]
    fn three_knot_goal_keeps_bezier_py_quirk() {
        // bezier.py with knots 0, 1, 2 gives Bezier points [0, 1/2, 1, 1] and
        // [1, 5/3, 11/6, 2] (its reduced system ignores the last knot): mid-segment values
        // 0.6875 and 1.6875, and a kink at the middle knot (slopes 0 vs 2 in the parameter).
        let mut cmd = Trajectory::zeros(0.05, vec!["a".into()], 3);
        for i in 0..3 {
            cmd.pos[(i, 0)] = i as f64;
        }
        let ip = Interpolator::new(&cmd, Channels::POSITIONS, &[0.0]).unwrap();
        assert!((at(&ip, 0.025)[0][0] - 0.6875).abs() < 1e-12);
        assert!((at(&ip, 0.075)[0][0] - 1.6875).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_input() {
        let empty = Trajectory::zeros(0.05, vec!["a".into()], 0);
        assert!(matches!(
            Interpolator::new(&empty, Channels::ALL, &[0.0]),
            Err(TrajError::TooShort { .. })
        ));
        let mut cmd = command(5);
        assert!(matches!(
            Interpolator::new(&cmd, Channels::ALL, &[0.0]),
            Err(TrajError::Dimension { .. })
        ));
        cmd.vel[(2, 1)] = f64::NAN;
        assert!(matches!(
            Interpolator::new(&cmd, Channels::ALL, &[0.0, 0.0]),
            Err(TrajError::NonFiniteSample {
                what: "trajectory vel",
                sample: 2,
                ..
            })
        ));
        cmd.vel = DMatrix::zeros(4, 2);
        assert!(matches!(
            Interpolator::new(&cmd, Channels::ALL, &[0.0, 0.0]),
            Err(TrajError::Dimension { .. })
        ));
        let ip = Interpolator::new(&command(5), Channels::ALL, &[0.0, 0.0]).unwrap();
        let mut short = [0.0];
        let mut ok = [0.0; 2];
        assert!(ip
            .sample(0.1, &mut short, &mut ok.clone(), &mut ok)
            .is_err());
        assert!(ip
            .sample(f64::NAN, &mut ok.clone(), &mut ok.clone(), &mut ok)
            .is_err());
    }
}
