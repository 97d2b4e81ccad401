//! The trajectory server between 20 Hz command points and the inner controller: which
//! interpolation an arm's joint trajectory action server uses.

use crate::error::TrajError;
use crate::jtas::{Channels, Interpolator};
use crate::minjerk::MinJerk;
use crate::Trajectory;
use serde::{Deserialize, Serialize};

/// The interpolation of an arm's trajectory server.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Interpolation {
    /// Baxter's cubic Bezier splines ([`crate::jtas`]).
    Bezier,
    /// Sawyer's minimum-jerk quintics ([`crate::minjerk`]).
    MinJerk,
}

/// A fitted server: sample it at the controller's times.
#[derive(Clone, Debug)]
pub enum Server {
    /// Bezier splines.
    Bezier(Interpolator),
    /// Minimum-jerk quintics.
    MinJerk(MinJerk),
}

impl Server {
    /// Fits `kind` to the command points (see [`Interpolator::new`] / [`MinJerk::new`]).
    pub fn new(
        kind: Interpolation,
        cmd: &Trajectory,
        channels: Channels,
        current: &[f64],
    ) -> Result<Self, TrajError> {
        Ok(match kind {
            Interpolation::Bezier => Server::Bezier(Interpolator::new(cmd, channels, current)?),
            Interpolation::MinJerk => Server::MinJerk(MinJerk::new(cmd, channels, current)?),
        })
    }

    /// The command at time `t` (s): positions (rad), velocities (rad/s), accelerations (rad/s²).
    pub fn sample(
        &self,
        t: f64,
        pos: &mut [f64],
        vel: &mut [f64],
        acc: &mut [f64],
    ) -> Result<(), TrajError> {
        match self {
            Server::Bezier(s) => s.sample(t, pos, vel, acc),
            Server::MinJerk(s) => s.sample(t, pos, vel, acc),
        }
    }
}
