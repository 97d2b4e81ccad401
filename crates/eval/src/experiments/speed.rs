//! Error against maximum joint speed (paper Fig. 4): the baseline, FIN-DWH and the ILC oracle
//! (the limit of feed-forward at each speed) on evaluation motions parameterised for each speed.

use super::execute::{baseline_and_fin_dwh, evaluate, Control};
use super::main_table::simulator;
use super::setup::{Methods, Setup};
use crate::results::SpeedRow;
use crate::EvalError;

/// `n` evaluation motions per speed (rad/s), the same motions `foresight calibrate` sweeps.
pub fn speed_sweep(
    setup: &Setup,
    methods: &Methods,
    speeds: &[f64],
    n: usize,
) -> Result<Vec<SpeedRow>, EvalError> {
    let fin_dwh = methods.require_fin_dwh("the speed sweep")?;
    let sim = simulator(setup, 0.0)?;
    let mut rows = Vec::with_capacity(3 * speeds.len());
    for &speed in speeds {
        let motions = crate::calibrate::eval_motions(setup.profile, n, speed, setup.seed)?;
        let what = format!("speed {speed} rad/s");
        let pair = baseline_and_fin_dwh(setup, &sim, fin_dwh, &what, &motions, 0, false)?;
        let ilc = super::ilc::IlcOptions::default();
        let stage = format!("{what}: ilc");
        let ilc = evaluate(
            setup,
            &sim,
            Control::Ilc(&ilc),
            ("ilc", &stage),
            &motions,
            0,
            false,
        )?;
        for (key, run) in [("baseline", pair.0), ("fin_dwh", pair.1), ("ilc", ilc)] {
            let [pos, vel, eef_cm, _] = run.stats(&format!("speed {speed} {key}"))?;
            rows.push(SpeedRow {
                speed,
                method: key.to_string(),
                n: run.metrics.len(),
                pos,
                vel,
                eef_cm,
            });
        }
    }
    Ok(rows)
}
