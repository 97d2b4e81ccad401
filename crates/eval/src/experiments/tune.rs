//! Tuning a model's deployment settings on the plant: its correction lead
//! (`deploy::advance_correction`), then its goal blend (`record::GoalBlend`).
//!
//! Neither can be read off the training data. The FIN, which FIN-DWH was trained to invert,
//! predicts its own commands as best unshifted (BENCHMARKS.md), and settling is a matter of
//! the closed loop after the desired end, which no training window holds. So both are chosen
//! from executions, as an engineer would on the arm, on the last *training* motions of the
//! model's dataset, never an evaluation motion. The plant noise of tuning motion `i` is
//! `sim::job_seed(seed, TUNING_FIRST + i)`, apart from every evaluation motion's.
//!
//! 1. **Lead:** each candidate (0 to 2 samples in quarter samples) runs on the last
//!    [`LEAD_MOTIONS`] training motions; the lowest mean joint position error is kept (the
//!    smaller lead on a tie).
//! 2. **Goal blend**, with that lead: the model's own rule (its arm's, from the training data)
//!    and each candidate of a [`BlendPlan`] run on the last [`BLEND_MOTIONS`]; of those whose
//!    mean joint position error is within [`BLEND_POS_TOLERANCE`] of the own rule's, the one
//!    with the lowest mean extra time to settle is kept (the earlier on a tie, so the own rule
//!    wins ties). The blend's best length depends on the model: the lookahead models, which
//!    brake earlier by themselves, settle in half the time with a blend that starts later.
//!    The extra time is a mean over motions dominated by the few that settle late, so it
//!    needs more motions than the lead's position error: on 30 the choice did not carry over
//!    to held-out motions, on 100 it did (BENCHMARKS.md).

use super::execute::{evaluate, Control};
use super::setup::Setup;
use crate::results::{BlendPoint, TuneRow};
use crate::EvalError;
use deploy::ModelFile;
use record::{Dataset, GoalBlend};
use sim::Simulator;
use std::path::Path;
use traj::Sample;

/// Index offset of the tuning motions' noise streams, past any evaluation set.
pub const TUNING_FIRST: usize = 1 << 20;

/// Training motions a lead is tuned on: the last of the model's dataset.
pub const LEAD_MOTIONS: usize = 30;

/// Training motions a goal blend is tuned on: the last of the model's dataset.
pub const BLEND_MOTIONS: usize = 100;

/// How much more mean joint position error than the own rule's (a share of it) a candidate
/// blend may cost and still be kept for settling sooner.
pub const BLEND_POS_TOLERANCE: f64 = 0.01;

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

/// The candidate goal blends to try beside the model's own rule.
#[derive(Clone, Debug, PartialEq)]
pub struct BlendPlan {
    /// Candidate rules, in order (one equal to the model's own is skipped).
    pub candidates: Vec<GoalBlend>,
}

impl Default for BlendPlan {
    /// share × (D − offset) within [0.1, 1.5] s, for shares 0.6 and 0.8 and offsets 0.2, 0.3,
    /// 0.4 and 0.5 s: the corner of a wider scan (shares 0.4–1.0, offsets 0.2–0.5 s, fixed
    /// lengths 0.1–0.5 s) where every best rule of six Baxter models lay (BENCHMARKS.md).
    fn default() -> Self {
        let candidates = [0.6, 0.8]
            .iter()
            .flat_map(|&decel_share| {
                [0.2, 0.3, 0.4, 0.5].map(|decel_offset_s| GoalBlend {
                    decel_share,
                    decel_offset_s,
                    min_s: 0.1,
                    max_s: 1.5,
                })
            })
            .collect();
        BlendPlan { candidates }
    }
}

/// The last `n` recordings of `data` (all of them when it holds fewer) as motions: their
/// desired trajectories and speeds.
pub fn tuning_motions(data: &Dataset, n: usize) -> Vec<Sample> {
    let skip = data.records.len().saturating_sub(n);
    data.records[skip..]
        .iter()
        .map(|r| Sample {
            traj: r.desired.clone(),
            speed: r.speed,
            via: 0,
        })
        .collect()
}

/// Refuses an empty set of motions or candidates.
fn check_plan(what: &'static str, motions: usize, candidates: usize) -> Result<(), EvalError> {
    if motions > 0 && candidates > 0 {
        return Ok(());
    }
    Err(EvalError::InvalidOption {
        what,
        value: format!("{motions} motions, {candidates} candidates (at least one of each)"),
    })
}

/// Mean joint position error (rad) and mean extra time to settle (s) of `trial`'s
/// feed-forward on `motions`, on the plant `sim` with the tuning noise streams.
fn means(
    setup: &Setup,
    sim: &Simulator,
    trial: &ModelFile,
    motions: &[Sample],
    (key, stage): (&str, &str),
) -> Result<[f64; 2], EvalError> {
    let run = evaluate(
        setup,
        sim,
        Control::Learned(trial),
        (key, stage),
        motions,
        TUNING_FIRST,
        false,
    )?;
    let n = run.metrics.len() as f64;
    Ok([
        run.metrics.iter().map(|m| m[0]).sum::<f64>() / n,
        run.metrics.iter().map(|m| m[3]).sum::<f64>() / n,
    ])
}

/// Runs every candidate lead of `plan` for `model` on `motions` on the plant `sim`: the lead
/// kept (s) and, per candidate, the lead (s) and the mean joint position error (rad). `key`
/// names the model in errors and progress.
pub fn tune_lead(
    setup: &Setup,
    sim: &Simulator,
    model: &ModelFile,
    motions: &[Sample],
    plan: &LeadPlan,
    key: &str,
) -> Result<(f64, Vec<[f64; 2]>), EvalError> {
    check_plan("lead tuning", motions.len(), plan.candidates.len())?;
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
        let [pos, _] = means(setup, sim, &trial, motions, (key, &stage))?;
        curve.push([trial.lead_s, pos]);
    }
    let best = curve
        .iter()
        .fold(curve[0], |b, p| if p[1] < b[1] { *p } else { b });
    Ok((best[0], curve))
}

/// Runs `model`'s own goal blend, then every other candidate of `plan`, on `motions` on the
/// plant `sim`: the rule kept (the module's rule) and each rule's means, the own rule first.
pub fn tune_blend(
    setup: &Setup,
    sim: &Simulator,
    model: &ModelFile,
    motions: &[Sample],
    plan: &BlendPlan,
    key: &str,
) -> Result<(GoalBlend, Vec<BlendPoint>), EvalError> {
    check_plan("goal-blend tuning", motions.len(), plan.candidates.len())?;
    let own = &model.robot.goal_blend;
    let rules = std::iter::once(own).chain(plan.candidates.iter().filter(|c| *c != own));
    let mut curve = Vec::with_capacity(plan.candidates.len() + 1);
    for (i, rule) in rules.enumerate() {
        rule.check().map_err(|e| EvalError::InvalidOption {
            what: "goal-blend candidate",
            value: format!("{i} for {key}: {e}"),
        })?;
        let mut trial = model.clone();
        trial.robot.goal_blend = rule.clone();
        let stage = format!("goal blend: {key}, rule {i}");
        let [pos, extra_s] = means(setup, sim, &trial, motions, (key, &stage))?;
        curve.push(BlendPoint {
            rule: rule.clone(),
            pos,
            extra_s,
        });
    }
    let bound = curve[0].pos * (1.0 + BLEND_POS_TOLERANCE);
    let kept = curve
        .iter()
        .filter(|p| p.pos <= bound)
        .fold(&curve[0], |b, p| if p.extra_s < b.extra_s { p } else { b });
    Ok((kept.rule.clone(), curve))
}

/// Tunes `model`'s lead ([`tune_lead`], default plan, the last [`LEAD_MOTIONS`] of `data`),
/// sets it, then its goal blend ([`tune_blend`], default plan, the last [`BLEND_MOTIONS`]),
/// sets that, and writes the model to `path` (atomically). The row's `seed` is 0, for the
/// caller who knows the training seed to set.
pub fn tune_and_save(
    setup: &Setup,
    sim: &Simulator,
    model: &mut ModelFile,
    data: &Dataset,
    key: &str,
    path: &Path,
) -> Result<TuneRow, EvalError> {
    let motions = tuning_motions(data, LEAD_MOTIONS);
    let (lead_s, lead_curve) = tune_lead(setup, sim, model, &motions, &LeadPlan::default(), key)?;
    model.lead_s = lead_s;
    let motions = tuning_motions(data, BLEND_MOTIONS);
    let plan = BlendPlan::default();
    let (goal_blend, blend_curve) = tune_blend(setup, sim, model, &motions, &plan, key)?;
    model.robot.goal_blend = goal_blend.clone();
    model.save(path).map_err(|source| EvalError::Model {
        path: path.to_path_buf(),
        source: Box::new(source),
    })?;
    Ok(TuneRow {
        method: key.to_string(),
        seed: 0,
        lead_s,
        lead_curve,
        goal_blend,
        blend_curve,
    })
}
