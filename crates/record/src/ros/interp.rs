//! Sampling a commanded trajectory between its points.
//!
//! A `JointTrajectory` gives waypoints at `time_from_start`; what the arm is asked to do in
//! between is the controller's interpolation. This module follows ros_control's
//! `joint_trajectory_controller` (ROS 1 and ROS 2), segment by segment, by the channels every
//! point carries:
//! - positions, velocities and accelerations: the quintic Hermite polynomial matching all
//!   three at both ends;
//! - positions and velocities: the cubic Hermite polynomial;
//! - positions only: ros_control would interpolate linearly, which leaves no usable velocity
//!   or acceleration; here the natural cubic spline through all points is used instead (C2,
//!   with its first and second derivatives as θ̇d and θ̈d). For equally spaced points that is
//!   the curve Baxter's trajectory action server runs ([`traj::jtas`]: its Bezier spline with
//!   natural ends equals the natural cubic spline in time).
//!
//! Every scheme passes through the points, so on points spaced at the command period (what
//! Foresight writes, and what Baxter's 20 Hz goals carry) the samples on that grid are the
//! points themselves, bit for bit. Before the first point the first is held; after the last
//! the last position is held with zero velocity and acceleration.

use nalgebra::DMatrix;
use traj::{Boundary, CubicSpline, TrajError};

/// A trajectory's points for a fixed joint order: knot times and per-knot rows.
#[derive(Clone, Debug, PartialEq)]
pub struct Knots {
    /// Knot times (ns from the trajectory start), strictly increasing.
    pub t_ns: Vec<i64>,
    /// Positions (rad), one row per knot, one column per joint.
    pub pos: DMatrix<f64>,
    /// Velocities (rad/s), when every knot carries them.
    pub vel: Option<DMatrix<f64>>,
    /// Accelerations (rad/s²), when every knot carries them (and velocities too).
    pub acc: Option<DMatrix<f64>>,
}

/// [`Knots`] ready to sample: per joint either Hermite segments or a natural spline.
#[derive(Clone, Debug)]
pub struct Interpolant {
    knots: Knots,
    /// Positions only: one natural cubic spline per joint (times in s).
    splines: Vec<CubicSpline>,
}

impl Interpolant {
    /// Prepare `knots` (at least one knot; times strictly increasing, values finite).
    pub fn new(knots: Knots) -> Result<Self, TrajError> {
        let m = knots.t_ns.len();
        if m == 0 || knots.pos.nrows() != m {
            return Err(TrajError::Dimension {
                what: "trajectory knots",
                expected: m.max(1),
                got: knots.pos.nrows(),
            });
        }
        let splines = if knots.vel.is_none() && m >= 2 {
            let x: Vec<f64> = knots.t_ns.iter().map(|&t| t as f64 * 1e-9).collect();
            (0..knots.pos.ncols())
                .map(|j| {
                    let y: Vec<f64> = knots.pos.column(j).iter().copied().collect();
                    CubicSpline::new(&x, &y, Boundary::Natural, Boundary::Natural)
                })
                .collect::<Result<_, _>>()?
        } else {
            Vec::new()
        };
        Ok(Self { knots, splines })
    }

    /// The knots.
    pub fn knots(&self) -> &Knots {
        &self.knots
    }

    /// Time of the last knot (ns from the start).
    pub fn end_ns(&self) -> i64 {
        *self.knots.t_ns.last().unwrap_or(&0)
    }

    /// Position (rad), velocity (rad/s) and acceleration (rad/s²) of every joint at `t_ns`
    /// (ns from the trajectory start). Slices have one entry per joint.
    pub fn sample(&self, t_ns: i64, pos: &mut [f64], vel: &mut [f64], acc: &mut [f64]) {
        let k = &self.knots;
        let last = k.t_ns.len() - 1;
        let hold = |i: usize, pos: &mut [f64], vel: &mut [f64], acc: &mut [f64], moving: bool| {
            for j in 0..pos.len() {
                pos[j] = k.pos[(i, j)];
                vel[j] = if moving { value(&k.vel, i, j) } else { 0.0 };
                acc[j] = if moving { value(&k.acc, i, j) } else { 0.0 };
            }
        };
        if t_ns < k.t_ns[0] {
            return hold(0, pos, vel, acc, false);
        }
        if t_ns > k.t_ns[last] {
            return hold(last, pos, vel, acc, false);
        }
        let hit = k.t_ns.binary_search(&t_ns).ok();
        if !self.splines.is_empty() {
            let t = t_ns as f64 * 1e-9;
            for (j, s) in self.splines.iter().enumerate() {
                pos[j] = s.eval(t);
                vel[j] = s.derivative(t);
                acc[j] = s.second_derivative(t);
            }
            if let Some(i) = hit {
                // On a knot the position is the knot's, exactly.
                for (j, p) in pos.iter_mut().enumerate() {
                    *p = k.pos[(i, j)];
                }
            }
            return;
        }
        if let Some(i) = hit {
            return hold(i, pos, vel, acc, true);
        }
        // Segment i: t_ns[i] < t < t_ns[i + 1].
        let i = k.t_ns.partition_point(|&x| x < t_ns) - 1;
        let h = (k.t_ns[i + 1] - k.t_ns[i]) as f64 * 1e-9;
        let s = (t_ns - k.t_ns[i]) as f64 * 1e-9;
        for j in 0..pos.len() {
            let (p0, p1) = (k.pos[(i, j)], k.pos[(i + 1, j)]);
            let (v0, v1) = (value(&k.vel, i, j), value(&k.vel, i + 1, j));
            let c = match &k.acc {
                Some(a) => quintic(h, [p0, v0, a[(i, j)]], [p1, v1, a[(i + 1, j)]]),
                None => cubic(h, [p0, v0], [p1, v1]),
            };
            let [p, v, a] = eval_poly(&c, s);
            pos[j] = p;
            vel[j] = v;
            acc[j] = a;
        }
    }
}

fn value(m: &Option<DMatrix<f64>>, i: usize, j: usize) -> f64 {
    m.as_ref().map_or(0.0, |m| m[(i, j)])
}

/// Coefficients `c0..c5` of the quintic on `[0, h]` with position, velocity and acceleration
/// `a` at 0 and `b` at `h`.
fn quintic(h: f64, a: [f64; 3], b: [f64; 3]) -> [f64; 6] {
    let [p0, v0, a0] = a;
    let [p1, v1, a1] = b;
    let (h2, h3) = (h * h, h * h * h);
    [
        p0,
        v0,
        0.5 * a0,
        (20.0 * (p1 - p0) - (8.0 * v1 + 12.0 * v0) * h - (3.0 * a0 - a1) * h2) / (2.0 * h3),
        (30.0 * (p0 - p1) + (14.0 * v1 + 16.0 * v0) * h + (3.0 * a0 - 2.0 * a1) * h2)
            / (2.0 * h3 * h),
        (12.0 * (p1 - p0) - 6.0 * (v1 + v0) * h - (a0 - a1) * h2) / (2.0 * h3 * h2),
    ]
}

/// Coefficients of the cubic on `[0, h]` with position and velocity `a` at 0 and `b` at `h`.
fn cubic(h: f64, a: [f64; 2], b: [f64; 2]) -> [f64; 6] {
    let [p0, v0] = a;
    let [p1, v1] = b;
    [
        p0,
        v0,
        (3.0 * (p1 - p0) - (2.0 * v0 + v1) * h) / (h * h),
        (2.0 * (p0 - p1) + (v0 + v1) * h) / (h * h * h),
        0.0,
        0.0,
    ]
}

/// Value, first and second derivative of `Σ c_i s^i` at `s`.
fn eval_poly(c: &[f64; 6], s: f64) -> [f64; 3] {
    let (mut p, mut v, mut a) = (0.0, 0.0, 0.0);
    for i in (0..6).rev() {
        a = a * s + v * 2.0;
        v = v * s + p;
        p = p * s + c[i];
    }
    [p, v, a]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn knots(t_ms: &[i64], rows: &[[f64; 3]], channels: usize) -> Knots {
        let m = t_ms.len();
        let col = |c: usize| DMatrix::from_fn(m, 1, |i, _| rows[i][c]);
        Knots {
            t_ns: t_ms.iter().map(|t| t * 1_000_000).collect(),
            pos: col(0),
            vel: (channels >= 2).then(|| col(1)),
            acc: (channels >= 3).then(|| col(2)),
        }
    }

    fn at(i: &Interpolant, t_ns: i64) -> [f64; 3] {
        let (mut p, mut v, mut a) = ([0.0], [0.0], [0.0]);
        i.sample(t_ns, &mut p, &mut v, &mut a);
        [p[0], v[0], a[0]]
    }

    /// A quintic through its own values, slopes and curvatures is reproduced exactly, and
    /// its derivatives match central finite differences of the position.
    #[test]
    fn quintic_reproduces_a_fifth_degree_polynomial() {
        let f = |t: f64| {
            0.3 - 0.5 * t + 0.8 * t * t - 1.1 * t.powi(3) + 0.7 * t.powi(4) - 0.2 * t.powi(5)
        };
        let df = |t: f64| -0.5 + 1.6 * t - 3.3 * t * t + 2.8 * t.powi(3) - t.powi(4);
        let ddf = |t: f64| 1.6 - 6.6 * t + 8.4 * t * t - 4.0 * t.powi(3);
        let ts = [0i64, 400, 1300];
        let rows: Vec<[f64; 3]> = ts
            .iter()
            .map(|&t| {
                let s = t as f64 * 1e-3;
                [f(s), df(s), ddf(s)]
            })
            .collect();
        let i = Interpolant::new(knots(&ts, &rows, 3)).unwrap();
        for t_ms in [0, 37, 250, 399, 400, 401, 777, 1299, 1300] {
            let t = t_ms as f64 * 1e-3;
            let [p, v, a] = at(&i, t_ms * 1_000_000);
            assert!((p - f(t)).abs() < 1e-12, "{t_ms}: {p} vs {}", f(t));
            assert!((v - df(t)).abs() < 1e-10, "{t_ms}: {v} vs {}", df(t));
            assert!((a - ddf(t)).abs() < 1e-8, "{t_ms}: {a} vs {}", ddf(t));
        }
        // Inside a segment, the velocity is the finite difference of the position.
        let h = 1000; // 1 µs
        let t = 600_000_000;
        let fd = (at(&i, t + h)[0] - at(&i, t - h)[0]) / (2.0 * h as f64 * 1e-9);
        assert!((fd - at(&i, t)[1]).abs() < 1e-6);
    }

    #[test]
    fn cubic_hermite_reproduces_a_cubic_and_knots_are_exact() {
        let f = |t: f64| 1.0 + 0.2 * t - 0.9 * t * t + 0.4 * t.powi(3);
        let df = |t: f64| 0.2 - 1.8 * t + 1.2 * t * t;
        let ts = [0i64, 50, 100, 150];
        let rows: Vec<[f64; 3]> = ts
            .iter()
            .map(|&t| [f(t as f64 * 1e-3), df(t as f64 * 1e-3), 0.0])
            .collect();
        let i = Interpolant::new(knots(&ts, &rows, 2)).unwrap();
        for t_ms in [10, 75, 149] {
            let t = t_ms as f64 * 1e-3;
            let [p, v, a] = at(&i, t_ms * 1_000_000);
            assert!((p - f(t)).abs() < 1e-13 && (v - df(t)).abs() < 1e-11);
            assert!((a - (-1.8 + 2.4 * t)).abs() < 1e-9);
        }
        for (k, &t) in ts.iter().enumerate() {
            assert_eq!(at(&i, t * 1_000_000)[..2], rows[k][..2], "knot {k} exact");
        }
    }

    #[test]
    fn positions_only_use_the_natural_spline_and_hold_after_the_end() {
        // A line is its own natural spline: constant slope, zero curvature.
        let rows: Vec<[f64; 3]> = (0..5).map(|k| [0.1 * k as f64, 9.0, 9.0]).collect();
        let i = Interpolant::new(knots(&[0, 50, 100, 150, 200], &rows, 1)).unwrap();
        let [p, v, a] = at(&i, 125_000_000);
        assert!((p - 0.25).abs() < 1e-14 && (v - 2.0).abs() < 1e-12 && a.abs() < 1e-10);
        assert_eq!(at(&i, 200_000_000)[0], 0.4);
        assert_eq!(at(&i, 300_000_000), [0.4, 0.0, 0.0]);
        assert_eq!(at(&i, -5)[0], 0.0);
    }
}
