//! Tables I and II and the ablation: every method on the same held-out motions, no payload,
//! with the ILC oracle (`ilc`) as the limit of feed-forward.
//!
//! A learned method trained with several seeds is run once per seed on the same motions and
//! noise; its row is over the per-trajectory mean across seeds (so the CI is still one of
//! trajectories), and [`SeedSpread`] keeps each seed's means beside it. Its runtime is the
//! primary seed's.

use super::execute::{evaluate, Control, Evaluated};
use super::setup::{Methods, Setup};
use crate::results::{MethodSummary, SeedSpread};
use crate::EvalError;
use sim::Simulator;
use std::collections::BTreeMap;
use traj::Sample;

/// A simulator for `profile` with `payload_kg` at the gripper.
pub(crate) fn simulator(setup: &Setup, payload_kg: f64) -> Result<Simulator, EvalError> {
    Simulator::new(setup.profile, payload_kg).map_err(|source| EvalError::Plant {
        what: format!("plant with {payload_kg} kg payload"),
        source: Box::new(source),
    })
}

/// Baseline, plain position mode and every learned model present in `per_seed[0]` (the
/// primary training seed; `per_seed[1..]`, the other seeds' models), on `motions` (the paper:
/// 100 at 1.0 rad/s). Keys as in `results.json`; improvements are over the baseline.
pub fn main_table(
    setup: &Setup,
    per_seed: &[(u64, Methods)],
    motions: &[Sample],
) -> Result<BTreeMap<String, MethodSummary>, EvalError> {
    let sim = simulator(setup, 0.0)?;
    let base = evaluate(
        setup,
        &sim,
        Control::Baseline,
        ("baseline", "main: baseline"),
        motions,
        0,
        false,
    )?;
    let b = base.stats("baseline")?;
    let mut out = BTreeMap::new();
    out.insert("baseline".to_string(), base.summary("baseline", None)?);
    let ilc = super::ilc::IlcOptions::default();
    for (key, control) in [("position", Control::Position), ("ilc", Control::Ilc(&ilc))] {
        let stage = format!("main: {key}");
        let run = evaluate(setup, &sim, control, (key, &stage), motions, 0, false)?;
        out.insert(key.to_string(), run.summary(key, Some(b))?);
    }
    let primary = per_seed
        .first()
        .map(|(_, m)| m.learned())
        .unwrap_or_default();
    for (key, _) in primary {
        let mut runs = Vec::new();
        for (seed, methods) in per_seed {
            if let Some((_, m)) = methods.learned().into_iter().find(|(k, _)| *k == key) {
                let stage = format!("main: {key} (seed {seed})");
                let run = evaluate(
                    setup,
                    &sim,
                    Control::Learned(m),
                    (key, &stage),
                    motions,
                    0,
                    false,
                )?;
                runs.push((*seed, run));
            }
        }
        out.insert(key.to_string(), over_seeds(key, runs, b)?);
    }
    Ok(out)
}

/// One method's row from its runs per seed (primary first): the statistics of the
/// per-trajectory mean across seeds, the primary seed's runtime, and the seeds' spread.
pub(super) fn over_seeds(
    key: &str,
    runs: Vec<(u64, Evaluated)>,
    baseline: [crate::Stat; 4],
) -> Result<MethodSummary, EvalError> {
    let n = runs.len() as f64;
    let mut means = Vec::with_capacity(runs.len());
    for (seed, run) in &runs {
        means.push(run.stats(&format!("{key} seed {seed}"))?.map(|s| s.mean));
    }
    let seeds = runs.iter().map(|(s, _)| *s).collect();
    let mut iter = runs.into_iter().map(|(_, r)| r);
    let mut first = iter.next().ok_or(EvalError::MissingModel {
        experiment: "a table over training seeds",
        model: "a learned method",
    })?;
    for run in iter {
        for (m, o) in first.metrics.iter_mut().zip(&run.metrics) {
            for k in 0..4 {
                m[k] += o[k];
            }
        }
        for (v, o) in first.true_vel.iter_mut().zip(&run.true_vel) {
            v[0] += o[0];
            v[1] += o[1];
        }
    }
    let all = first.metrics.iter_mut().flatten();
    for v in all.chain(first.true_vel.iter_mut().flatten()) {
        *v /= n;
    }
    let mut row = first.summary(key, Some(baseline))?;
    row.seeds = Some(SeedSpread::of(seeds, means));
    Ok(row)
}
