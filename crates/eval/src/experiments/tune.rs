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
//!    and each candidate of a [`BlendPlan`] run on the last [`BLEND_MOTIONS`]. A candidate may
//!    replace the own rule only if its mean joint position error is within
//!    [`BLEND_POS_TOLERANCE`] of the own rule's and it settles sooner *on the same motions*
//!    by more than [`BLEND_SOONER_SE`] standard errors of the paired mean difference of the
//!    extra times; of those, the lowest mean extra time is kept (the earlier on a tie), and
//!    the own rule when there is none. The blend's best length depends on the model: the
//!    lookahead models, which brake earlier by themselves, settle in half the time with a
//!    blend that starts later. The extra time is a mean over motions dominated by the few
//!    that settle late, so it needs more motions than the lead's position error (on 30 the
//!    choice did not carry over to held-out motions, on 100 it did) and a test that the gain
//!    is not noise: without it, two k = 1 models swapped their rule for one that was 2–7 %
//!    sooner on the tuning motions and settled later on the evaluation ones (BENCHMARKS.md).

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

/// Standard errors by which a candidate blend's paired mean extra time must beat the own
/// rule's to replace it.
pub const BLEND_SOONER_SE: f64 = 2.0;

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
    /// lengths 0.1–0.5 s) where every best rule of six Baxter models lay (BENCHMARKS.md); and
    /// the shortest blends, 0.05 s (one sample at 20 Hz: the goal sent at the final point) and
    /// 0.1 s, which on Sawyer settle sooner than its fixed 0.25 s at the same tracking (a FIN-DWH
    /// model on the 100 main motions: 1.00 and 1.02 s against 1.25 s; BENCHMARKS.md).
    fn default() -> Self {
        let rules = [0.6, 0.8].iter().flat_map(|&decel_share| {
            [0.2, 0.3, 0.4, 0.5].map(|decel_offset_s| GoalBlend {
                decel_share,
                decel_offset_s,
                min_s: 0.1,
                max_s: 1.5,
                tail_s: 0.0,
            })
        });
        let short = [0.05, 0.1].map(GoalBlend::fixed);
        BlendPlan {
            candidates: rules.chain(short).collect(),
        }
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

/// Per motion, the joint position error (rad) and extra time to settle (s) of `trial`'s
/// feed-forward on `motions`, on the plant `sim` with the tuning noise streams.
fn runs(
    setup: &Setup,
    sim: &Simulator,
    trial: &ModelFile,
    motions: &[Sample],
    (key, stage): (&str, &str),
) -> Result<Vec<[f64; 2]>, EvalError> {
    let run = evaluate(
        setup,
        sim,
        Control::Learned(trial),
        (key, stage),
        motions,
        TUNING_FIRST,
        false,
    )?;
    Ok(run.metrics.iter().map(|m| [m[0], m[3]]).collect())
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (n, sum) = v.fold((0usize, 0.0), |(n, s), x| (n + 1, s + x));
    sum / n as f64
}

/// Whether `candidate`'s extra times (s, per motion) beat `own`'s on the same motions by more
/// than [`BLEND_SOONER_SE`] standard errors of the paired mean difference (with one motion,
/// whose standard deviation [`crate::stat::sd`] gives as 0, by any amount).
fn sooner(candidate: &[[f64; 2]], own: &[[f64; 2]]) -> bool {
    let d: Vec<f64> = candidate
        .iter()
        .zip(own)
        .map(|(c, o)| c[1] - o[1])
        .collect();
    let se = crate::stat::sd(&d) / (d.len() as f64).sqrt();
    mean(d.iter().copied()) + BLEND_SOONER_SE * se < 0.0
}

/// The index of the rule to keep among per-rule, per-motion runs (the own rule at 0): the
/// lowest mean extra time among the candidates within [`BLEND_POS_TOLERANCE`] on position
/// that are [`sooner`], the earlier on a tie; 0 when none is.
pub(crate) fn keep_blend(runs: &[Vec<[f64; 2]>]) -> usize {
    let pos = |i: usize| mean(runs[i].iter().map(|r| r[0]));
    let extra = |i: usize| mean(runs[i].iter().map(|r| r[1]));
    let bound = pos(0) * (1.0 + BLEND_POS_TOLERANCE);
    (1..runs.len())
        .filter(|&i| pos(i) <= bound && sooner(&runs[i], &runs[0]))
        .fold(0, |b, i| if extra(i) < extra(b) { i } else { b })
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
        let run = runs(setup, sim, &trial, motions, (key, &stage))?;
        curve.push([trial.lead_s, mean(run.iter().map(|r| r[0]))]);
    }
    let best = curve
        .iter()
        .fold(curve[0], |b, p| if p[1] < b[1] { *p } else { b });
    Ok((best[0], curve))
}

/// Runs `model`'s own goal blend, then every other candidate of `plan`, on `motions` on the
/// plant `sim`: the rule kept (the module's rule) and each rule's means, the own rule first.
/// Each candidate takes the own rule's command tail (`GoalBlend::tail_s`): the tail is the
/// arm's, only the blend's length is tuned.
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
    let tailed: Vec<GoalBlend> = (plan.candidates.iter())
        .map(|c| c.clone().with_tail(own.tail_s))
        .collect();
    let rules = std::iter::once(own).chain(tailed.iter().filter(|c| *c != own));
    let (mut curve, mut all) = (Vec::new(), Vec::new());
    for (i, rule) in rules.enumerate() {
        rule.check().map_err(|e| EvalError::InvalidOption {
            what: "goal-blend candidate",
            value: format!("{i} for {key}: {e}"),
        })?;
        let mut trial = model.clone();
        trial.robot.goal_blend = rule.clone();
        let stage = format!("goal blend: {key}, rule {i}");
        let run = runs(setup, sim, &trial, motions, (key, &stage))?;
        curve.push(BlendPoint {
            rule: rule.clone(),
            pos: mean(run.iter().map(|r| r[0])),
            extra_s: mean(run.iter().map(|r| r[1])),
        });
        all.push(run);
    }
    Ok((curve[keep_blend(&all)].rule.clone(), curve))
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

#[cfg(test)]
mod tests {
    use super::keep_blend;

    /// Per-motion [position, extra] runs with one position error and these extra times.
    fn rule(pos: f64, extra: &[f64]) -> Vec<[f64; 2]> {
        extra.iter().map(|&e| [pos, e]).collect()
    }

    #[test]
    fn a_blend_is_kept_only_when_it_settles_sooner_beyond_noise_and_tracks_as_well() {
        let own = rule(0.010, &[0.2, 0.4, 0.1, 0.3]);
        // 0.05 s sooner on every motion: a paired difference with no spread.
        let steady = rule(0.010, &[0.15, 0.35, 0.05, 0.25]);
        // Sooner on the mean (by 0.025 s) but by luck: paired differences −0.2, +0.1, −0.1,
        // +0.1 (standard error 0.075 s).
        let lucky = rule(0.010, &[0.0, 0.5, 0.0, 0.4]);
        assert_eq!(keep_blend(&[own.clone(), lucky.clone()]), 0);
        assert_eq!(keep_blend(&[own.clone(), lucky, steady.clone()]), 2);
        // Sooner still (0.1 s everywhere), but 2 % worse on position: not allowed.
        let worse = rule(0.0102, &[0.1, 0.3, 0.0, 0.2]);
        assert_eq!(keep_blend(&[own.clone(), worse, steady.clone()]), 2);
        // Within 1 % on position, the soonest of the significant ones; the earlier on a tie.
        let soonest = rule(0.01009, &[0.1, 0.3, 0.0, 0.2]);
        assert_eq!(
            keep_blend(&[own.clone(), steady.clone(), soonest.clone()]),
            2
        );
        assert_eq!(keep_blend(&[own.clone(), steady.clone(), steady]), 1);
        // One motion: any gain counts; none, and the own rule stays.
        assert_eq!(keep_blend(&[rule(0.01, &[0.2]), rule(0.01, &[0.19])]), 1);
        assert_eq!(keep_blend(&[rule(0.01, &[0.2]), rule(0.01, &[0.2])]), 0);
        assert_eq!(keep_blend(&[own]), 0);
    }
}
