//! Tables I and II and the ablation: every method on the same held-out motions, no payload,
//! with the ILC oracle (`ilc`) as the limit of feed-forward.

use super::execute::{evaluate, Control};
use super::setup::{Methods, Setup};
use crate::results::MethodSummary;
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

/// Baseline, plain position mode and every learned model present in `methods`, on `motions`
/// (the paper: 100 at 1.0 rad/s). Keys as in `results.json`; improvements are over the baseline.
pub fn main_table(
    setup: &Setup,
    methods: &Methods,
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
    let mut runs: Vec<(&str, Control)> =
        vec![("position", Control::Position), ("ilc", Control::Ilc(&ilc))];
    runs.extend(
        methods
            .learned()
            .into_iter()
            .map(|(k, m)| (k, Control::Learned(m))),
    );
    for (key, control) in runs {
        let stage = format!("main: {key}");
        let run = evaluate(setup, &sim, control, (key, &stage), motions, 0, false)?;
        out.insert(key.to_string(), run.summary(key, Some(b))?);
    }
    Ok(out)
}
