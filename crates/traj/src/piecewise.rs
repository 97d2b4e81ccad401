//! What Baxter's and Sawyer's trajectory servers share: every supplied channel (positions
//! always; velocities and accelerations when the goal carries them) and every joint fitted
//! *separately* through its knot values, `dt` apart, by one curve per segment; the final
//! velocity and acceleration forced to 0; a one-point goal with the current position
//! prepended; the first point held before time 0 and the last after the end; channels not
//! supplied coming out as zeros. Only the segment curve differs ([`Segment`]).

use crate::error::{check_finite, check_state_len, TrajError};
use crate::jtas::Channels;
use crate::Trajectory;

/// One segment's curve, fitted through all knot values of a channel at once.
pub trait Segment: Clone + std::fmt::Debug {
    /// The segments through knot values `p` (at least two), `dt` s apart.
    fn fit(p: &[f64], dt: f64) -> Vec<Self>;
    /// The value at `s` seconds into a segment of `dt` seconds (`0 ≤ s ≤ dt`).
    fn at(&self, s: f64, dt: f64) -> f64;
}

/// A fitted server over one command trajectory; [`Piecewise::sample`] does not allocate.
#[derive(Clone, Debug)]
pub struct Piecewise<S> {
    dof: usize,
    dt: f64,
    segments: usize,
    channels: Channels,
    /// Segments per (joint, segment), index `joint * segments + segment`; empty if not supplied.
    pos: Vec<S>,
    vel: Vec<S>,
    acc: Vec<S>,
}

impl<S: Segment> Piecewise<S> {
    /// Fits the server's curves to `cmd` (knots `dt` apart) given the arm's `current`
    /// position (rad, used only for a one-point goal).
    pub fn new(cmd: &Trajectory, channels: Channels, current: &[f64]) -> Result<Self, TrajError> {
        cmd.validate()?;
        let (len, dof) = (cmd.len(), cmd.dof());
        if current.len() != dof {
            return Err(TrajError::Dimension {
                what: "current position",
                expected: dof,
                got: current.len(),
            });
        }
        check_finite("current position", current)?;
        let one_point = len == 1;
        let knots = if one_point { 2 } else { len };
        let mut this = Self {
            dof,
            dt: cmd.dt,
            segments: knots - 1,
            channels,
            pos: Vec::new(),
            vel: Vec::new(),
            acc: Vec::new(),
        };
        let mut values = vec![0.0; knots];
        for (j, &now) in current.iter().enumerate() {
            // Positions: the knots as given (current position first for a one-point goal).
            for (k, v) in values.iter_mut().enumerate() {
                *v = if one_point && k == 0 {
                    now
                } else {
                    cmd.pos[(k.min(len - 1), j)]
                };
            }
            this.pos.extend(S::fit(&values, cmd.dt));
        }
        for (on, m, out) in [
            (channels.velocities, &cmd.vel, &mut this.vel),
            (channels.accelerations, &cmd.acc, &mut this.acc),
        ] {
            if !on {
                continue;
            }
            for j in 0..dof {
                for (k, v) in values.iter_mut().enumerate() {
                    *v = m[(k.min(len - 1), j)];
                }
                values[knots - 1] = 0.0; // the servers force the final value to 0
                out.extend(S::fit(&values, cmd.dt));
            }
        }
        Ok(this)
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The channels supplied at construction.
    pub fn channels(&self) -> Channels {
        self.channels
    }

    /// Time of the last knot (s); the final point is held from then on.
    pub fn end_time(&self) -> f64 {
        self.segments as f64 * self.dt
    }

    /// The interpolated command at time `t` (s from the first point): positions (rad),
    /// velocities (rad/s) and accelerations (rad/s²), zeros for channels not supplied.
    /// Each slice must have length [`Piecewise::dof`].
    pub fn sample(
        &self,
        t: f64,
        pos: &mut [f64],
        vel: &mut [f64],
        acc: &mut [f64],
    ) -> Result<(), TrajError> {
        check_state_len(
            self.dof,
            ["sample pos", "sample vel", "sample acc"],
            [&*pos, &*vel, &*acc],
        )?;
        if !t.is_finite() {
            return Err(TrajError::NonFinite {
                what: "sample time",
                index: 0,
                value: t,
            });
        }
        let (seg, s) = if t <= 0.0 {
            (0, 0.0)
        } else if t >= self.end_time() {
            (self.segments - 1, self.dt)
        } else {
            let seg = ((t / self.dt) as usize).min(self.segments - 1);
            (seg, t - seg as f64 * self.dt)
        };
        let at = |c: &[S], j: usize| c[j * self.segments + seg].at(s, self.dt);
        for j in 0..self.dof {
            pos[j] = at(&self.pos, j);
            vel[j] = if self.channels.velocities {
                at(&self.vel, j)
            } else {
                0.0
            };
            acc[j] = if self.channels.accelerations {
                at(&self.acc, j)
            } else {
                0.0
            };
        }
        Ok(())
    }
}
