//! Trajectories: the joint-space [`Trajectory`] type that crosses every later stage, and the
//! signal tools around it.
//!
//! - [`mod@savgol`]: zero-phase Savitzky–Golay smoothing (scipy `mode='interp'` edges), used on
//!   feed-forward commands before they are sent;
//! - [`spline`]: cubic splines with scipy `CubicSpline` semantics; [`spline_derivative`] gives
//!   θ̈a from the recorded θ̇a;
//! - [`jtas`]: Baxter's joint trajectory action server interpolation (`bezier.py`), sampled by
//!   the plant at its inner-loop rate; [`minjerk`]: Sawyer's (`minjerk.py`), and minimum-jerk
//!   moves and holds as trajectory builders; [`server`]: the choice between them;
//! - [`timing`]: C2 time parameterisation of a waypoint path to a maximum joint speed;
//! - [`generator`]: functional pick-and-place motions over the front/side workspace;
//! - [`kinds`]: other motion kinds (sines, long moves, holds, Cartesian lines, other speeds)
//!   and their training mixes;
//! - [`sets`]: seeded, order-independent training and evaluation sets that never overlap;
//! - [`csv`]: the trajectory CSV format every command reads and writes.

pub mod csv;
mod error;
pub mod generator;
pub mod jtas;
pub mod kinds;
pub mod minjerk;
pub mod piecewise;
pub mod savgol;
pub mod server;
pub mod sets;
pub mod spline;
pub mod timing;
mod trajectory;

#[cfg(test)]
mod testdata;

pub use error::TrajError;
pub use generator::{GenConfig, Generator, Sample, Workspace};
pub use jtas::{Channels, Interpolator};
pub use kinds::{Kind, KindGen, Mix, MixError};
pub use minjerk::{concat, hold, min_jerk_move, MinJerk};
pub use savgol::{savgol, SavGol};
pub use server::{Interpolation, Server};
pub use sets::{
    eval_set, kind_eval_set, kind_motion, mixed_training_set, motion, training_set, training_speed,
    Domain, SPEEDS,
};
pub use spline::{spline_derivative, spline_derivative_columns, Boundary, CubicSpline};
pub use timing::{parameterise, TimedPath, TimingConfig};
pub use trajectory::Trajectory;
