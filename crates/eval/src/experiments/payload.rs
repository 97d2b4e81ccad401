//! Table III: the baseline and FIN-DWH (trained without payload) carrying payloads the
//! controller's internal model is not told about.

use super::execute::{baseline_and_fin_dwh, Evaluated};
use super::main_table::simulator;
use super::setup::{Methods, Setup};
use crate::results::{Improvement, PayloadRow};
use crate::EvalError;
use traj::Sample;

fn row(
    kg: f64,
    key: &str,
    run: &Evaluated,
    imp: Option<Improvement>,
) -> Result<PayloadRow, EvalError> {
    let [pos, vel, eef_cm, extra_s] = run.stats(&format!("payload {kg} kg {key}"))?;
    Ok(PayloadRow {
        kg,
        method: key.to_string(),
        n: run.metrics.len(),
        pos,
        vel,
        eef_cm,
        extra_s,
        improvement_pct: imp,
    })
}

/// For each payload (kg), the baseline and FIN-DWH on `motions` (the paper: the first 20 of
/// the main set, noise seeds as there), baseline row first.
pub fn payload_table(
    setup: &Setup,
    methods: &Methods,
    motions: &[Sample],
    payloads: &[f64],
) -> Result<Vec<PayloadRow>, EvalError> {
    let fin_dwh = methods.require_fin_dwh("the payload table")?;
    let mut rows = Vec::with_capacity(2 * payloads.len());
    for &kg in payloads {
        let sim = simulator(setup, kg)?;
        let what = format!("payload {kg} kg");
        let (base, ours) = baseline_and_fin_dwh(setup, &sim, fin_dwh, &what, motions, 0, false)?;
        let (b, o) = (base.stats("baseline")?, ours.stats("fin_dwh")?);
        rows.push(row(kg, "baseline", &base, None)?);
        rows.push(row(kg, "fin_dwh", &ours, Some(Improvement::over(b, o)))?);
    }
    Ok(rows)
}
