//! The joint-space trajectory sampled at a fixed step.

use nalgebra::DMatrix;
use robot::JointLimit;
use serde::{Deserialize, Serialize};

use crate::error::{check_positive, TrajError};

/// A joint-space trajectory sampled every `dt` seconds.
///
/// Row `t` of each matrix is the sample at time `t * dt`; column `j` is joint `joints[j]`.
/// All three matrices have the same shape (T, N).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// Sample period (s).
    pub dt: f64,
    /// Joint names, one per column.
    pub joints: Vec<String>,
    /// Positions θ (rad), shape (T, N).
    pub pos: DMatrix<f64>,
    /// Velocities θ̇ (rad/s), shape (T, N).
    pub vel: DMatrix<f64>,
    /// Accelerations θ̈ (rad/s²), shape (T, N).
    pub acc: DMatrix<f64>,
}

impl Trajectory {
    /// A trajectory of `len` samples, all zero, for the given joints.
    pub fn zeros(dt: f64, joints: Vec<String>, len: usize) -> Self {
        let n = joints.len();
        Self {
            dt,
            joints,
            pos: DMatrix::zeros(len, n),
            vel: DMatrix::zeros(len, n),
            acc: DMatrix::zeros(len, n),
        }
    }

    /// Number of samples T.
    pub fn len(&self) -> usize {
        self.pos.nrows()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of joints N.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// This trajectory followed by `extra` samples that repeat its last one: what a
    /// trajectory server that holds the final point sends on after the end. An empty
    /// trajectory stays empty.
    pub fn held(&self, extra: usize) -> Trajectory {
        let (t_len, n) = (self.len(), self.dof());
        if t_len == 0 {
            return self.clone();
        }
        let grow =
            |m: &DMatrix<f64>| DMatrix::from_fn(t_len + extra, n, |t, j| m[(t.min(t_len - 1), j)]);
        Trajectory {
            dt: self.dt,
            joints: self.joints.clone(),
            pos: grow(&self.pos),
            vel: grow(&self.vel),
            acc: grow(&self.acc),
        }
    }

    /// Duration from the first to the last sample (s).
    pub fn duration(&self) -> f64 {
        self.len().saturating_sub(1) as f64 * self.dt
    }

    /// Check that the trajectory is usable: `dt` positive, at least one sample, all three
    /// matrices (T, N) with N = number of joint names, and every value finite.
    pub fn validate(&self) -> Result<(), TrajError> {
        check_positive("trajectory dt", self.dt)?;
        if self.is_empty() {
            return Err(TrajError::TooShort {
                what: "trajectory samples",
                len: 0,
                min: 1,
            });
        }
        let (t, n) = (self.len(), self.dof());
        for (what, m) in [
            ("trajectory pos", &self.pos),
            ("trajectory vel", &self.vel),
            ("trajectory acc", &self.acc),
        ] {
            if m.ncols() != n {
                return Err(TrajError::Dimension {
                    what,
                    expected: n,
                    got: m.ncols(),
                });
            }
            if m.nrows() != t {
                return Err(TrajError::Dimension {
                    what,
                    expected: t,
                    got: m.nrows(),
                });
            }
            if let Some(k) = m.iter().position(|v| !v.is_finite()) {
                return Err(TrajError::NonFiniteSample {
                    what,
                    sample: k % t,
                    joint: self.joints[k / t].clone(),
                    value: m[k],
                });
            }
        }
        Ok(())
    }

    /// [`Trajectory::validate`], then check every sample against the joint position limits
    /// (rad) and speed limits (rad/s), one [`JointLimit`] per joint.
    pub fn check_limits(&self, limits: &[JointLimit]) -> Result<(), TrajError> {
        self.check_limits_within(limits, 0.0)
    }

    /// [`Trajectory::check_limits`] with a safety margin: positions at least `margin` of each
    /// finite range inside [lower, upper], speeds at most `(1 − margin)` of the limit, and
    /// accelerations at most `(1 − margin)` of the acceleration limit where there is one.
    pub fn check_limits_within(&self, limits: &[JointLimit], margin: f64) -> Result<(), TrajError> {
        self.validate()?;
        if !(0.0..0.5).contains(&margin) {
            return Err(TrajError::OutOfRange {
                what: "limit margin",
                value: margin,
                lower: 0.0,
                upper: 0.5,
            });
        }
        if limits.len() != self.dof() {
            return Err(TrajError::Dimension {
                what: "joint limits",
                expected: self.dof(),
                got: limits.len(),
            });
        }
        for (j, l) in limits.iter().enumerate() {
            let range = l.upper - l.lower;
            let inset = if range.is_finite() {
                margin * range
            } else {
                0.0
            };
            let (lower, upper) = (l.lower + inset, l.upper - inset);
            let vmax = (1.0 - margin) * l.velocity;
            for t in 0..self.len() {
                let (q, v, a) = (self.pos[(t, j)], self.vel[(t, j)], self.acc[(t, j)]);
                let fail = |quantity, value, lower, upper| TrajError::Limit {
                    quantity,
                    joint: self.joints[j].clone(),
                    sample: t,
                    value,
                    lower,
                    upper,
                };
                if q < lower || q > upper {
                    return Err(fail("position", q, lower, upper));
                }
                if v.abs() > vmax {
                    return Err(fail("velocity", v, -vmax, vmax));
                }
                if let Some(amax) = l.acceleration.map(|a| (1.0 - margin) * a) {
                    if a.abs() > amax {
                        return Err(fail("acceleration", a, -amax, amax));
                    }
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limit() -> JointLimit {
        JointLimit {
            lower: -1.0,
            upper: 1.0,
            velocity: 2.0,
            effort: 10.0,
            acceleration: None,
        }
    }

    #[test]
    fn held_repeats_the_last_sample() {
        let mut tr = Trajectory::zeros(0.05, vec!["a".into(), "b".into()], 3);
        for t in 0..3 {
            for j in 0..2 {
                tr.pos[(t, j)] = (t * 10 + j) as f64;
                tr.vel[(t, j)] = -((t * 10 + j) as f64);
                tr.acc[(t, j)] = 0.5 * (t + j) as f64;
            }
        }
        let h = tr.held(4);
        assert_eq!((h.len(), h.dof(), h.dt), (7, 2, 0.05));
        for t in 0..7 {
            for j in 0..2 {
                let s = t.min(2);
                assert_eq!(h.pos[(t, j)], tr.pos[(s, j)]);
                assert_eq!(h.vel[(t, j)], tr.vel[(s, j)]);
                assert_eq!(h.acc[(t, j)], tr.acc[(s, j)]);
            }
        }
        assert_eq!(tr.held(0), tr);
        assert!(Trajectory::zeros(0.05, vec!["a".into()], 0)
            .held(3)
            .is_empty());
    }

    #[test]
    fn validate_and_limits() {
        let mut t = Trajectory::zeros(0.05, vec!["a".into(), "b".into()], 4);
        assert!(t.validate().is_ok());
        assert!(t.check_limits(&[limit(), limit()]).is_ok());
        assert!(matches!(
            t.check_limits(&[limit()]),
            Err(TrajError::Dimension { .. })
        ));
        t.pos[(2, 1)] = 1.5;
        assert_eq!(
            t.check_limits(&[limit(), limit()]),
            Err(TrajError::Limit {
                quantity: "position",
                joint: "b".into(),
                sample: 2,
                value: 1.5,
                lower: -1.0,
                upper: 1.0
            })
        );
        t.pos[(2, 1)] = 0.0;
        t.vel[(3, 0)] = -2.5;
        assert!(matches!(
            t.check_limits(&[limit(), limit()]),
            Err(TrajError::Limit {
                quantity: "velocity",
                sample: 3,
                ..
            })
        ));
        t.acc[(0, 0)] = f64::NAN;
        match t.validate() {
            Err(TrajError::NonFiniteSample {
                what: "trajectory acc",
                sample: 0,
                joint,
                value,
            }) => assert!(joint == "a" && value.is_nan()),
            other => panic!("expected NonFiniteSample, got {other:?}"),
        }
        let empty = Trajectory::zeros(0.05, vec!["a".into()], 0);
        assert!(matches!(empty.validate(), Err(TrajError::TooShort { .. })));
        let mut wrong = Trajectory::zeros(0.05, vec!["a".into()], 3);
        wrong.joints.push("b".into());
        assert!(matches!(wrong.validate(), Err(TrajError::Dimension { .. })));
        let mut bad_dt = Trajectory::zeros(0.0, vec!["a".into()], 3);
        assert!(matches!(
            bad_dt.validate(),
            Err(TrajError::NonPositive { .. })
        ));
        bad_dt.dt = 0.05;
        bad_dt.vel = DMatrix::zeros(2, 1);
        assert!(matches!(
            bad_dt.validate(),
            Err(TrajError::Dimension { .. })
        ));
    }
}
