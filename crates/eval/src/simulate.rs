//! One trajectory on a simulated arm, scored with the paper's metrics ([`crate::metrics`], the
//! same per-recording loop every experiment uses): what `foresight simulate` runs, so a user
//! checks learned commands here before sending them to a real arm.

use crate::metrics;
use crate::EvalError;
use record::Recording;
use robot::Data;
use serde::Serialize;
use sim::{ExecuteOptions, Mode, Profile, Simulator};
use traj::Trajectory;

/// The paper's four metrics of one execution.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Metrics {
    /// Joint position error per point, summed over joints (rad).
    pub pos_rad: f64,
    /// Joint velocity error per point, summed over joints (rad/s).
    pub vel_rad_s: f64,
    /// End-effector position error per point (cm).
    pub eef_cm: f64,
    /// Time after the desired end until the arm settled (s).
    pub extra_s: f64,
}

/// A simulated execution and its metrics.
#[derive(Clone, Debug)]
pub struct Simulated {
    /// What the arm did.
    pub recording: Recording,
    /// How well it tracked the desired trajectory.
    pub metrics: Metrics,
}

/// Executes `desired` on `profile`'s arm with `payload_kg` at the gripper, sending `commands`
/// (learned feed-forward: as long as `desired`, or longer by a command tail) or else `desired`
/// itself, through the baseline controller (`position_w_id`), and scores it.
pub fn simulate(
    profile: &Profile,
    desired: &Trajectory,
    commands: Option<&Trajectory>,
    payload_kg: f64,
    seed: u64,
) -> Result<Simulated, EvalError> {
    let sim = Simulator::new(profile, payload_kg)?;
    let speed = desired.vel.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let e = sim.run(
        Mode::PositionWId,
        desired,
        commands.unwrap_or(desired),
        speed,
        seed,
        ExecuteOptions::default(),
    )?;
    let mut data = Data::new(sim.arm());
    let [pos_rad, vel_rad_s, eef_cm, extra_s] =
        metrics::recording(sim.arm(), &mut data, &e.recording)?;
    Ok(Simulated {
        recording: e.recording,
        metrics: Metrics {
            pos_rad,
            vel_rad_s,
            eef_cm,
            extra_s,
        },
    })
}
