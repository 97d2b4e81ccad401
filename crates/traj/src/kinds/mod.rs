//! Motion kinds beyond the paper's functional pick-and-place motions, as a planner would hand
//! them to the arm: sums of sines under a smooth envelope, long minimum-jerk moves, moves with
//! holds on the way, Cartesian straight lines of the end effector, and the functional motions at
//! speeds outside the training set.
//!
//! Every kind gives a [`Sample`] sampled every `timing.dt` s that
//! - starts and ends at rest (zero velocity and acceleration);
//! - stays inside the joint limits shrunk by the generator's `limit_margin` (the functional
//!   kinds: inside the joint limits, as [`Generator`] checks them);
//! - moves no joint faster than `min(speed, velocity limit)` rad/s, accelerates none beyond
//!   `timing.acc_max` rad/s², and keeps the end effector in the profile's [`Workspace`] when
//!   there is one.
//!
//! Draws that break a bound are redrawn, up to `max_attempts` times, all from the caller's RNG,
//! so a seeded RNG gives the same motion every time. [`crate::sets`] gives each kind its own
//! random streams.
//!
//! [`Workspace`]: crate::Workspace

mod check;
mod holds;
mod line;
mod long;
mod mix;
mod sines;

pub use mix::{Mix, MixError};

use rand::Rng;
use robot::Model;
use serde::{Deserialize, Serialize};

use crate::error::{check_positive, TrajError};
use crate::generator::{GenConfig, Generator, Sample};

/// Maximum joint speed of [`Kind::Slow`] (rad/s), below the training speeds.
pub const SLOW_SPEED: f64 = 0.4;
/// Maximum joint speed of [`Kind::Fast`] (rad/s), above the training speeds.
pub const FAST_SPEED: f64 = 1.3;

/// A family of motions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// The paper's pick-and-place motions ([`Generator`]) at the requested speed.
    Functional,
    /// Per joint a sum of three sines (0.1–0.35 Hz) under the envelope 64 τ³(1 − τ)³.
    Sines,
    /// One minimum-jerk move per joint over 50–90 % of its (shrunk) range.
    Long,
    /// Minimum-jerk moves through one or two points, holding still 0.5–1.5 s at each.
    Holds,
    /// The end effector on a straight segment of 0.15–0.4 m, minimum-jerk along it, by IK.
    Line,
    /// Functional motions at [`SLOW_SPEED`].
    Slow,
    /// Functional motions at [`FAST_SPEED`].
    Fast,
}

impl Kind {
    /// Every kind, in table order.
    pub const ALL: [Kind; 7] = [
        Kind::Functional,
        Kind::Sines,
        Kind::Long,
        Kind::Holds,
        Kind::Line,
        Kind::Slow,
        Kind::Fast,
    ];

    /// The name used on the command line and in `results.json`.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Functional => "functional",
            Kind::Sines => "sines",
            Kind::Long => "long",
            Kind::Holds => "holds",
            Kind::Line => "line",
            Kind::Slow => "slow",
            Kind::Fast => "fast",
        }
    }

    /// The kind called `name`.
    pub fn from_name(name: &str) -> Option<Kind> {
        Kind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Position in [`Kind::ALL`] (0 for functional): the declaration order.
    pub fn index(self) -> u64 {
        self as u64
    }

    /// The maximum joint speed (rad/s) a motion of this kind is made for when `requested` is
    /// asked: the requested one, except for the slow and fast kinds.
    pub fn speed(self, requested: f64) -> f64 {
        match self {
            Kind::Slow => SLOW_SPEED,
            Kind::Fast => FAST_SPEED,
            _ => requested,
        }
    }
}

/// The generator settings for functional motions at `speed` (rad/s): below 0.5 rad/s the
/// longest accepted duration grows as 1/speed (`max_duration · 0.5 / speed`), so slow motions
/// still cover the workspace; at the training speeds the settings are unchanged.
pub fn speed_config(cfg: &GenConfig, speed: f64) -> GenConfig {
    let mut cfg = cfg.clone();
    cfg.max_duration = cfg.max_duration.max(cfg.max_duration * 0.5 / speed);
    cfg
}

/// Draws motions of every kind for one robot model.
pub struct KindGen<'m> {
    gen: Generator<'m>,
    ik: robot::IkWorkspace,
}

impl<'m> KindGen<'m> {
    /// A generator for `model` with the functional generator's settings `cfg`.
    pub fn new(model: &'m Model, cfg: GenConfig) -> Result<Self, TrajError> {
        Ok(Self {
            gen: Generator::new(model, cfg)?,
            ik: robot::IkWorkspace::new(model),
        })
    }

    /// Draw one motion of `kind` for the maximum joint speed `speed` (rad/s; the slow and fast
    /// kinds use their own, see [`Kind::speed`]).
    pub fn sample<R: Rng>(
        &mut self,
        kind: Kind,
        rng: &mut R,
        speed: f64,
    ) -> Result<Sample, TrajError> {
        check_positive("speed", speed)?;
        let speed = kind.speed(speed);
        match kind {
            Kind::Functional | Kind::Slow | Kind::Fast => {
                let cfg = speed_config(self.gen.config(), speed);
                Generator::new(self.gen.model(), cfg)?.sample(rng, speed)
            }
            Kind::Sines => attempts(&mut self.gen, speed, |g| sines::draw(g, rng, speed)),
            Kind::Long => attempts(&mut self.gen, speed, |g| long::draw(g, rng, speed)),
            Kind::Holds => attempts(&mut self.gen, speed, |g| holds::draw(g, rng, speed)),
            Kind::Line => {
                let ik = &mut self.ik;
                attempts(&mut self.gen, speed, |g| line::draw(g, ik, rng, speed))
            }
        }
    }
}

/// Run `draw` until it gives a motion within every bound of [`check::within_bounds`], at most
/// `max_attempts` times. `draw` returns `None` for a draw it rejected itself.
fn attempts(
    gen: &mut Generator<'_>,
    speed: f64,
    mut draw: impl FnMut(&mut Generator<'_>) -> Result<Option<Sample>, TrajError>,
) -> Result<Sample, TrajError> {
    let tries = gen.config().max_attempts;
    for _ in 0..tries {
        if let Some(s) = draw(gen)? {
            if check::within_bounds(gen, &s.traj, speed)? {
                return Ok(s);
            }
        }
    }
    Err(TrajError::GenerationFailed {
        attempts: tries,
        speed,
    })
}
