//! Training motions for a real arm: the paper's functional motions, drawn for the profile's
//! robot exactly as `collect` draws them for the simulated arm, as files a robot can execute.
//!
//! [`plan`] draws `minutes` of motions (training seed domain, equal shares at 0.6, 0.8 and
//! 1.0 rad/s) and checks every one against the robot's position, velocity and (where known)
//! acceleration limits with a margin ([`LIMIT_MARGIN`]); [`Plan::save`] writes one trajectory
//! CSV per motion (`traj::csv`, `motion_0000.csv`, …) and `plan.json`, the summary.

use crate::error::SimError;
use crate::profile::Profile;
use serde::Serialize;
use std::path::Path;
use traj::Sample;

/// Fraction of each joint's range, speed limit and acceleration limit kept clear (2 %).
pub const LIMIT_MARGIN: f64 = 0.02;

/// The planned motions of one robot.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The motions, in generation order (the order `collect` executes them in).
    pub motions: Vec<Sample>,
    /// What `plan.json` says about them.
    pub summary: PlanSummary,
}

/// Summary of a plan (written as `plan.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlanSummary {
    /// Robot name.
    pub robot: String,
    /// Profile name.
    pub profile: String,
    /// Joint names, in column order.
    pub joints: Vec<String>,
    /// Seed of the generator.
    pub seed: u64,
    /// Number of motions.
    pub count: usize,
    /// Total duration of all motions (s).
    pub total_s: f64,
    /// Sample period (s).
    pub dt: f64,
    /// Motions per maximum joint speed: (rad/s, count).
    pub speeds: Vec<(f64, usize)>,
    /// The safety margin every motion was checked with.
    pub limit_margin: f64,
}

/// Draws `minutes` of training motions for `profile`'s robot with `seed`, each checked against
/// the robot's limits with [`LIMIT_MARGIN`].
pub fn plan(profile: &Profile, minutes: f64, seed: u64) -> Result<Plan, SimError> {
    let model = profile.model()?;
    let motions = traj::training_set(&model, &profile.gen_config(), minutes, seed)?;
    for m in &motions {
        m.traj.check_limits_within(model.limits(), LIMIT_MARGIN)?;
    }
    let mut speeds: Vec<(f64, usize)> = Vec::new();
    for m in &motions {
        match speeds
            .iter_mut()
            .find(|(s, _)| (*s - m.speed).abs() < 1e-12)
        {
            Some((_, c)) => *c += 1,
            None => speeds.push((m.speed, 1)),
        }
    }
    speeds.sort_by(|a, b| a.0.total_cmp(&b.0));
    let first = &motions[0].traj;
    let summary = PlanSummary {
        robot: model.name().to_string(),
        profile: profile.name.clone(),
        joints: first.joints.clone(),
        seed,
        count: motions.len(),
        total_s: motions.iter().map(|m| m.traj.duration()).sum(),
        dt: first.dt,
        speeds,
        limit_margin: LIMIT_MARGIN,
    };
    Ok(Plan { motions, summary })
}

/// File name of motion `i`.
pub fn motion_file(i: usize) -> String {
    format!("motion_{i:04}.csv")
}

impl Plan {
    /// Writes every motion as a trajectory CSV (starting at t = 0) and `plan.json` into `dir`.
    pub fn save(&self, dir: &Path) -> Result<(), SimError> {
        for (i, m) in self.motions.iter().enumerate() {
            record::write_atomic_with(&dir.join(motion_file(i)), |w| {
                traj::csv::write(w, &m.traj, 0.0)
            })?;
        }
        let json = serde_json::to_string_pretty(&self.summary).expect("plain data serialises");
        record::write_atomic(&dir.join("plan.json"), json.as_bytes())?;
        Ok(())
    }
}
