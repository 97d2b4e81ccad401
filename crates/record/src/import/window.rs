//! One recording cut from the feedback stream: the grid `t_k = start + k dt`, the feedback
//! (and the controller reference) resampled onto it as messages arrive, and the settle test
//! that ends it. Memory is one recording's grid rows, whatever the log's length or rate.

use nalgebra::DMatrix;
use traj::{spline_derivative_columns, TrajError, Trajectory};

use super::feedback::Sample;
use super::settle::unfinished;
use crate::recording::Recording;
use crate::settle::{Settle, SettleCriterion};

/// Where the desired trajectory of a recording comes from.
#[derive(Clone, Debug)]
pub(crate) enum Desired {
    /// The command, already sampled on the grid.
    Given(Trajectory),
    /// The controller reference carried by the feedback samples: `len` grid samples, ending
    /// at `target` (rad).
    Reference { len: usize, target: Vec<f64> },
}

/// What to cut: a recording from `start_ns` whose grid stops before `stop_ns`.
#[derive(Clone, Debug)]
pub(crate) struct Spec {
    /// Index of the trajectory in the log (for reports).
    pub index: usize,
    /// Time of the first grid sample (ns).
    pub start_ns: i64,
    /// The next trajectory's start (ns): grid samples from there on are not this one's.
    pub stop_ns: i64,
    pub desired: Desired,
}

/// What the last sample did to a window.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Step {
    /// Needs later samples.
    More,
    /// Complete; the extra time after the desired end (s).
    Done(f64),
    /// Cannot become a recording.
    Skip(String),
}

/// Feedback further apart than the limit around a grid time: (time of the later message,
/// gap in ns).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Gap {
    pub time_ns: i64,
    pub gap_ns: i64,
}

/// Grid rows of one quantity, row-major.
#[derive(Clone, Debug, Default)]
struct Rows {
    data: Vec<f64>,
    /// Every sample that contributed carried this quantity.
    complete: bool,
}

impl Rows {
    fn new() -> Self {
        Self {
            data: Vec::new(),
            complete: true,
        }
    }

    /// Append the interpolation `(1 - w) a + w b`, or mark incomplete if either is absent.
    fn push(&mut self, a: &[f64], b: &[f64], w: f64, n: usize) {
        if a.len() != n || b.len() != n {
            self.complete = false;
        }
        if !self.complete {
            return;
        }
        self.data
            .extend(a.iter().zip(b).map(|(&x, &y)| lerp(x, y, w)));
    }

    fn matrix(&self, n: usize) -> Option<DMatrix<f64>> {
        self.complete
            .then(|| DMatrix::from_row_slice(self.data.len() / n, n, &self.data))
    }
}

/// `(1 - w) a + w b`: exactly `a` at `w = 0` and exactly `b` at `w = 1`.
fn lerp(a: f64, b: f64, w: f64) -> f64 {
    (1.0 - w) * a + w * b
}

/// A recording being cut.
pub(crate) struct Window {
    pub spec: Spec,
    n: usize,
    dt: f64,
    desired_len: usize,
    target: Vec<f64>,
    /// Next grid index.
    k: usize,
    pos: Rows,
    vel: Rows,
    ref_pos: Rows,
    ref_vel: Rows,
    ref_acc: Rows,
    tracker: Settle,
}

impl Window {
    pub fn new(spec: Spec, n: usize, dt: f64, settle: &SettleCriterion) -> Self {
        let (desired_len, target) = match &spec.desired {
            Desired::Given(tr) => (tr.len(), tr.pos.row(tr.len() - 1).iter().copied().collect()),
            Desired::Reference { len, target } => (*len, target.clone()),
        };
        Self {
            spec,
            n,
            dt,
            desired_len,
            target,
            k: 0,
            pos: Rows::new(),
            vel: Rows::new(),
            ref_pos: Rows::new(),
            ref_vel: Rows::new(),
            ref_acc: Rows::new(),
            tracker: Settle::new(settle, dt),
        }
    }

    /// Time of grid sample `k` (ns).
    fn grid_ns(&self, k: usize) -> i64 {
        (self.spec.start_ns).saturating_add((k as f64 * self.dt * 1e9).round() as i64)
    }

    /// Grid rows so far.
    fn rows(&self) -> usize {
        self.k
    }

    /// Take every grid sample up to `cur`'s time, interpolated between `prev` and `cur`.
    pub fn feed(
        &mut self,
        prev: Option<&Sample>,
        cur: &Sample,
        max_gap_ns: i64,
    ) -> Result<Step, Gap> {
        loop {
            let t = self.grid_ns(self.k);
            if t > cur.t_ns {
                return Ok(Step::More);
            }
            if t >= self.spec.stop_ns {
                return Ok(self.cut_short());
            }
            let (a, w) = match prev {
                Some(p) if p.t_ns <= t => {
                    if p.t_ns < t && cur.t_ns.saturating_sub(p.t_ns) > max_gap_ns {
                        return Err(Gap {
                            time_ns: cur.t_ns,
                            gap_ns: cur.t_ns.saturating_sub(p.t_ns),
                        });
                    }
                    let span = cur.t_ns.saturating_sub(p.t_ns);
                    let w = if span == 0 {
                        1.0
                    } else {
                        t.saturating_sub(p.t_ns) as f64 / span as f64
                    };
                    (p, w)
                }
                _ if cur.t_ns == t => (cur, 1.0),
                _ => {
                    return Ok(Step::Skip(format!(
                        "the feedback starts at {} ns, after the trajectory start {t} ns",
                        cur.t_ns
                    )))
                }
            };
            let n = self.n;
            self.pos.push(&a.pos, &cur.pos, w, n);
            self.vel.push(&a.vel, &cur.vel, w, n);
            if self.k < self.desired_len {
                if let (Some(ra), Some(rb)) = (&a.reference, &cur.reference) {
                    self.ref_pos.push(&ra.pos, &rb.pos, w, n);
                    self.ref_vel.push(&ra.vel, &rb.vel, w, n);
                    self.ref_acc.push(&ra.acc, &rb.acc, w, n);
                } else {
                    self.ref_pos.complete = false;
                }
            }
            self.k += 1;
            if self.k >= self.desired_len {
                let row = &self.pos.data[(self.k - 1) * n..self.k * n];
                if let Some(extra) = self.tracker.push(row, &self.target).extra_s() {
                    return Ok(Step::Done(extra));
                }
            }
        }
    }

    /// The next trajectory started: complete if the desired part is, else skipped.
    fn cut_short(&self) -> Step {
        if self.rows() >= self.desired_len {
            Step::Done(unfinished(&self.tracker))
        } else {
            Step::Skip(format!(
                "the next trajectory starts at {} ns, {} of {} desired samples in",
                self.spec.stop_ns,
                self.rows(),
                self.desired_len
            ))
        }
    }

    /// The feedback ended.
    pub fn end_of_log(&self) -> Step {
        if self.rows() >= self.desired_len {
            Step::Done(unfinished(&self.tracker))
        } else {
            Step::Skip(format!(
                "the feedback ends {} of {} desired samples in",
                self.rows(),
                self.desired_len
            ))
        }
    }

    /// The recording, with `extra_s` after the desired end and `payload_kg` at the gripper.
    /// `None` when the controller reference was missing from the feedback.
    pub fn finish(
        self,
        joints: &[String],
        extra_s: f64,
        payload_kg: f64,
    ) -> Result<Option<Recording>, TrajError> {
        let (n, dt) = (self.n, self.dt);
        let desired = match self.spec.desired {
            Desired::Given(tr) => tr,
            Desired::Reference { .. } => {
                let Some(pos) = self.ref_pos.matrix(n) else {
                    return Ok(None);
                };
                let vel = match self.ref_vel.matrix(n) {
                    Some(v) => v,
                    None => spline_derivative_columns(dt, &pos)?,
                };
                let acc = match self.ref_acc.matrix(n) {
                    Some(a) => a,
                    None => spline_derivative_columns(dt, &vel)?,
                };
                Trajectory {
                    dt,
                    joints: joints.to_vec(),
                    pos,
                    vel,
                    acc,
                }
            }
        };
        let pos = self.pos.matrix(n).unwrap_or_else(|| DMatrix::zeros(0, n));
        let vel = match self.vel.matrix(n) {
            Some(v) => v,
            None => spline_derivative_columns(dt, &pos)?,
        };
        let acc = spline_derivative_columns(dt, &vel)?;
        let speed = desired.vel.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        Ok(Some(Recording {
            command: desired.clone(),
            desired,
            achieved: Trajectory {
                dt,
                joints: joints.to_vec(),
                pos,
                vel,
                acc,
            },
            payload_kg,
            speed,
            extra_s,
        }))
    }
}
