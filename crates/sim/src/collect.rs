//! Running many trajectories through the plant in parallel, deterministically.
//!
//! Each trajectory gets its own noise seed derived from the run seed and its index (SplitMix64),
//! and results are gathered in input order, so the output is identical for any number of
//! rayon threads.

use crate::controller::Mode;
use crate::error::SimError;
use crate::execute::{ExecuteOptions, Execution, Simulator};
use crate::profile::Profile;
use rayon::prelude::*;
use record::{Dataset, DatasetMeta, Recording, DATASET_VERSION};
use std::sync::atomic::{AtomicUsize, Ordering};
use traj::{Mix, Trajectory};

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
    let (run, options) = ((mode, payload_kg, seed), ExecuteOptions::default());
    run_all(profile, jobs, None, run, options, |e| e.recording, progress)
}

/// Run every job with `options`, in parallel, keeping `keep` of each execution in input order
/// (so a full-rate trace can be thinned before the next job runs). Job i's command is
/// `commands[i]` when given, else its desired trajectory.
fn run_all<J: Job, T: Send>(
    profile: &Profile,
    jobs: &[J],
    commands: Option<&[Trajectory]>,
    (mode, payload_kg, seed): (Mode, f64, u64),
    options: ExecuteOptions,
    keep: impl Fn(Execution) -> T + Sync,
    progress: impl Fn(usize) + Sync,
) -> Result<Vec<T>, SimError> {
    if let Some(c) = commands.filter(|c| c.len() != jobs.len()) {
        return Err(SimError::Dimension {
            what: "commands for the motions",
            expected: jobs.len(),
            got: c.len(),
        });
    }
    let sim = Simulator::new(profile, payload_kg)?;
    let done = AtomicUsize::new(0);
    jobs.par_iter()
        .enumerate()
        .map(|(i, job)| {
            let tr = job.trajectory();
            let cmd = commands.map_or(tr, |c| &c[i]);
            let out = sim.run(mode, tr, cmd, job.speed(), job_seed(seed, i), options);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            out.map(&keep)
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
    mixed_dataset(
        profile,
        &Mix::default(),
        minutes,
        seed,
        mode,
        payload_kg,
        progress,
    )
}

/// [`dataset`] with the training motions of the kinds of `mix` in its shares of robot time
/// ([`traj::mixed_training_set`]); the default mix gives exactly [`dataset`].
pub fn mixed_dataset(
    profile: &Profile,
    mix: &Mix,
    minutes: f64,
    seed: u64,
    mode: Mode,
    payload_kg: f64,
    progress: impl Fn(usize, usize) + Sync,
) -> Result<Dataset, SimError> {
    let run = (mode, payload_kg, seed);
    Ok(dataset_with(profile, minutes, mix, run, None, progress)?.0)
}

/// [`mixed_dataset`], and for every recording the sensor trace a real arm's log would hold: the
/// sensor positions and velocity estimates (noise and quantisation included) from t = 0 to
/// the recording's end, every `every`-th control-rate sample (a period of
/// `every / control_hz` s; acc: spline derivative of the full-rate velocity, thinned).
#[allow(clippy::too_many_arguments)] // mixed_dataset's seven, and the thinning
pub fn dataset_with_sensor(
    profile: &Profile,
    mix: &Mix,
    minutes: f64,
    seed: u64,
    mode: Mode,
    payload_kg: f64,
    every: usize,
    progress: impl Fn(usize, usize) + Sync,
) -> Result<(Dataset, Vec<Trajectory>), SimError> {
    if every == 0 {
        return Err(SimError::OutOfRange {
            what: "sensor trace thinning (samples)",
            value: 0.0,
            lower: 1.0,
            upper: f64::INFINITY,
        });
    }
    let run = (mode, payload_kg, seed);
    dataset_with(profile, minutes, mix, run, Some(every), progress)
}

/// Every `every`-th row of `tr`.
fn thin(tr: &Trajectory, every: usize) -> Trajectory {
    let rows: Vec<usize> = (0..tr.len()).step_by(every).collect();
    Trajectory {
        dt: tr.dt * every as f64,
        joints: tr.joints.clone(),
        pos: tr.pos.select_rows(&rows),
        vel: tr.vel.select_rows(&rows),
        acc: tr.acc.select_rows(&rows),
    }
}

/// The dataset of `mix`'s motions, and with `every` the thinned sensor trace of each recording.
fn dataset_with(
    profile: &Profile,
    minutes: f64,
    mix: &Mix,
    (mode, payload_kg, seed): (Mode, f64, u64),
    every: Option<usize>,
    progress: impl Fn(usize, usize) + Sync,
) -> Result<(Dataset, Vec<Trajectory>), SimError> {
    let model = profile.model()?;
    let motions = traj::mixed_training_set(&model, &profile.gen_config(), mix, minutes, seed)?;
    let total = motions.len();
    let options = ExecuteOptions {
        full_rate: every.is_some(),
    };
    let keep = |e: Execution| {
        let trace = e.full_rate.as_ref().zip(every).map(|(f, n)| thin(f, n));
        (e.recording, trace)
    };
    let run = (mode, payload_kg, seed);
    let runs = run_all(profile, &motions, None, run, options, keep, |done| {
        progress(done, total)
    })?;
    let (records, traces): (Vec<Recording>, Vec<Option<Trajectory>>) = runs.into_iter().unzip();
    let data = Dataset {
        meta: meta(profile, &model, &motions[0].traj, run),
        records,
    };
    Ok((data, traces.into_iter().flatten().collect()))
}

/// The logs of `commands[i]` sent for `motions[i]` (e.g. a learned feed-forward's commands for
/// training motions), each with [`dataset`]'s noise seed for its index: what a run of that
/// feed-forward on the arm records. The motions must be the profile robot's and not empty.
pub fn commanded_dataset(
    profile: &Profile,
    motions: &[traj::Sample],
    commands: &[Trajectory],
    (mode, payload_kg, seed): (Mode, f64, u64),
    progress: impl Fn(usize, usize) + Sync,
) -> Result<Dataset, SimError> {
    let Some(first) = motions.first() else {
        return Err(SimError::TooShort {
            what: "motions to log",
            len: 0,
            min: 1,
        });
    };
    let run = (mode, payload_kg, seed);
    let total = motions.len();
    let options = ExecuteOptions::default();
    let records = run_all(
        profile,
        motions,
        Some(commands),
        run,
        options,
        |e| e.recording,
        |done| progress(done, total),
    )?;
    Ok(Dataset {
        meta: meta(profile, &profile.model()?, &first.traj, run),
        records,
    })
}

/// A dataset's header for runs of `profile`'s robot `model` like `first`, seeded `seed`, in
/// `mode`.
fn meta(
    profile: &Profile,
    model: &robot::Model,
    first: &Trajectory,
    (mode, _, seed): (Mode, f64, u64),
) -> DatasetMeta {
    DatasetMeta {
        version: DATASET_VERSION,
        robot: model.name().to_string(),
        dt: first.dt,
        joints: first.joints.clone(),
        limits: model.limits().to_vec(),
        profile: profile.name.clone(),
        seed,
        mode: mode.name().to_string(),
        goal_blend: profile.goal_blend.clone(),
    }
}
