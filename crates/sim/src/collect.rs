//! Running many trajectories through the plant in parallel, deterministically.
//!
//! Each trajectory gets its own noise seed derived from the run seed and its index (SplitMix64),
//! and results are gathered in input order, so the output is identical for any number of
//! rayon threads.

use crate::controller::Mode;
use crate::error::SimError;
use crate::execute::{ExecuteOptions, Simulator};
use crate::profile::Profile;
use rayon::prelude::*;
use record::{Dataset, DatasetMeta, Recording, DATASET_VERSION};
use std::sync::atomic::{AtomicUsize, Ordering};
use traj::{GenConfig, Trajectory};

/// Something to execute: a desired trajectory and the maximum speed it was made for.
pub trait Job: Sync {
    /// The desired trajectory (also sent as the command).
    fn trajectory(&self) -> &Trajectory;
    /// Maximum joint speed of the trajectory (rad/s).
    fn speed(&self) -> f64;
}

impl Job for (Trajectory, f64) {
    fn trajectory(&self) -> &Trajectory {
        &self.0
    }
    fn speed(&self) -> f64 {
        self.1
    }
}

impl Job for traj::Sample {
    fn trajectory(&self) -> &Trajectory {
        &self.traj
    }
    fn speed(&self) -> f64 {
        self.speed
    }
}

/// The noise seed of trajectory `index` in a run seeded with `seed` (SplitMix64 mix).
pub fn job_seed(seed: u64, index: usize) -> u64 {
    let mut z = seed ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Execute every job with its desired trajectory as the command (the data-collection
/// setting), in parallel. `progress` is called with the number finished so far.
pub fn collect<J: Job>(
    profile: &Profile,
    jobs: &[J],
    mode: Mode,
    payload_kg: f64,
    seed: u64,
    progress: impl Fn(usize) + Sync,
) -> Result<Vec<Recording>, SimError> {
    let sim = Simulator::new(profile, payload_kg)?;
    let done = AtomicUsize::new(0);
    jobs.par_iter()
        .enumerate()
        .map(|(i, job)| {
            let tr = job.trajectory();
            let out = sim.run(
                mode,
                tr,
                tr,
                job.speed(),
                job_seed(seed, i),
                ExecuteOptions::default(),
            );
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            out.map(|e| e.recording)
        })
        .collect()
}

/// Generates `minutes` of functional training motions (training seed domain) for the
/// profile's robot, executes them on the plant in `mode` with `payload_kg` at the gripper, in
/// parallel and deterministically, and returns the dataset. `progress(done, total)` may be
/// called from worker threads.
pub fn dataset(
    profile: &Profile,
    minutes: f64,
    seed: u64,
    mode: Mode,
    payload_kg: f64,
    progress: impl Fn(usize, usize) + Sync,
) -> Result<Dataset, SimError> {
    let model = profile.model()?;
    let motions = traj::training_set(&model, &GenConfig::default(), minutes, seed)?;
    let total = motions.len();
    let records = collect(profile, &motions, mode, payload_kg, seed, |done| {
        progress(done, total)
    })?;
    let first = &motions[0].traj;
    Ok(Dataset {
        meta: DatasetMeta {
            version: DATASET_VERSION,
            robot: model.name().to_string(),
            dt: first.dt,
            joints: first.joints.clone(),
            limits: model.limits().to_vec(),
            profile: profile.name.clone(),
            seed,
            mode: mode.name().to_string(),
        },
        records,
    })
}
