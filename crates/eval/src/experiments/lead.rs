//! Tuning a model's correction lead (`deploy::advance_correction`) on the plant.
//!
//! The lead cannot be read off the training data: the FIN, which FIN-DWH was trained to
//! invert, predicts its own commands as best unshifted (BENCHMARKS.md). So it is chosen from
//! executions, as an engineer would on the arm: each candidate lead (0 to 2 samples in
//! quarter samples) runs the model's feed-forward on the last 30 *training* motions of its
//! dataset, never an evaluation motion, and the lead with the lowest mean joint position
//! error is kept (the smaller lead on a tie). The plant noise of tuning motion `i` is
//! `sim::job_seed(seed, TUNING_FIRST + i)`, apart from every evaluation motion's.

use super::execute::{evaluate, Control};
use super::setup::Setup;
use crate::results::LeadRow;
use crate::EvalError;
use deploy::ModelFile;
use record::Dataset;
use sim::Simulator;
use std::path::Path;
use traj::Sample;

/// Index offset of the tuning motions' noise streams, past any evaluation set.
pub const TUNING_FIRST: usize = 1 << 20;

/// Training motions a lead is tuned on: the last of the model's dataset.
pub const TUNING_MOTIONS: usize = 30;

/// The candidate leads to try.
#[derive(Clone, Debug, PartialEq)]
pub struct LeadPlan {
    /// Candidate leads, in samples of the model's dt, in order.
    pub candidates: Vec<f64>,
}

impl Default for LeadPlan {
    /// 0, 0.25, …, 2 samples.
    fn default() -> Self {
        LeadPlan {
            candidates: (0..=8).map(|i| f64::from(i) * 0.25).collect(),
        }
    }
}

/// The last [`TUNING_MOTIONS`] recordings of `data` as motions (their desired trajectories and
/// speeds).
pub fn tuning_motions(data: &Dataset) -> Vec<Sample> {
    let skip = data.records.len().saturating_sub(TUNING_MOTIONS);
    data.records[skip..]
        .iter()
        .map(|r| Sample {
            traj: r.desired.clone(),
            speed: r.speed,
            via: 0,
        })
        .collect()
}

/// Runs every candidate of `plan` for `model` on `motions` on the plant `sim` and returns the
/// row: the lead kept (s) and, per candidate, the lead (s) and the mean joint position error
/// (rad). `key` names the model in the row, errors and progress; the row's `seed` is 0, for
/// the caller who knows the training seed to set.
pub fn tune_lead(
    setup: &Setup,
    sim: &Simulator,
    model: &ModelFile,
    motions: &[Sample],
    plan: &LeadPlan,
    key: &str,
) -> Result<LeadRow, EvalError> {
    if motions.is_empty() || plan.candidates.is_empty() {
        return Err(EvalError::InvalidOption {
            what: "lead tuning",
            value: format!(
                "{} motions, {} candidates (at least one of each)",
                motions.len(),
                plan.candidates.len()
            ),
        });
    }
    let mut curve = Vec::with_capacity(plan.candidates.len());
    for &c in &plan.candidates {
        let trial = ModelFile {
            lead_s: c * model.dt,
            ..model.clone()
        };
        trial.check().map_err(|e| EvalError::InvalidOption {
            what: "lead candidate",
            value: format!("{c} samples of {} s for {key}: {e}", model.dt),
        })?;
        let stage = format!("lead: {key}, {c} samples");
        let run = evaluate(
            setup,
            sim,
            Control::Learned(&trial),
            (key, &stage),
            motions,
            TUNING_FIRST,
            false,
        )?;
        let pos = run.metrics.iter().map(|m| m[0]).sum::<f64>() / run.metrics.len() as f64;
        curve.push([trial.lead_s, pos]);
    }
    let best = curve
        .iter()
        .fold(curve[0], |b, p| if p[1] < b[1] { *p } else { b });
    Ok(LeadRow {
        method: key.to_string(),
        seed: 0,
        lead_s: best[0],
        curve,
    })
}

/// [`tune_lead`], then sets the kept lead in `model` and writes it to `path` (atomically).
pub fn tune_and_save(
    setup: &Setup,
    sim: &Simulator,
    model: &mut ModelFile,
    motions: &[Sample],
    key: &str,
    path: &Path,
) -> Result<LeadRow, EvalError> {
    let row = tune_lead(setup, sim, model, motions, &LeadPlan::default(), key)?;
    model.lead_s = row.lead_s;
    model.save(path).map_err(|source| EvalError::Model {
        path: path.to_path_buf(),
        source: Box::new(source),
    })?;
    Ok(row)
}
