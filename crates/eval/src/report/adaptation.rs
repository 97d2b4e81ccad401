//! The payload-adaptation section of `REPORT.md` (issue 13; beyond the paper): FIN-DWH's
//! joint position error with the payload after fine-tuning on N minutes of payload logs,
//! against the no-payload error it is meant to regain, and what the fine-tune costs without
//! the payload.

use super::format::{above_below, head, pm, POS_DP};
use crate::results::AdaptationSummary;
use std::fmt::Write;

/// The target: within this fraction of the unadapted no-payload error.
const TARGET: f64 = 0.2;
/// … after this many minutes of payload logs.
const TARGET_MINUTES: f64 = 5.0;

/// How far `err` lies from `reference`, in words (`18% above`).
fn versus(err: f64, reference: f64) -> String {
    above_below(err / reference - 1.0)
}

/// Appends the section; writes nothing when the study was not run.
pub(crate) fn section(out: &mut String, a: Option<&AdaptationSummary>) {
    let Some(a) = a else {
        return;
    };
    let reference = a.unadapted_no_payload.mean;
    let _ = writeln!(
        out,
        "### Payload adaptation: FIN-DWH fine-tuned on {} kg logs\n",
        a.payload_kg
    );
    let _ = writeln!(
        out,
        "Beyond the paper: FIN-DWH, trained without payload, is fine-tuned (`foresight train --init`) on N minutes recorded with a {} kg payload (training generator, seed {}), then evaluated on the first {} motions of the main set with the payload and without it. Joint position error per point (rad); the reference is the unadapted FIN-DWH without payload, {}. The baseline with the payload: {}.\n",
        a.payload_kg,
        a.data_seed,
        a.n,
        pm(a.unadapted_no_payload, POS_DP),
        pm(a.baseline_payload, POS_DP),
    );
    head(
        out,
        &[
            "Payload logs, min",
            "Trajectories",
            "Epochs (kept)",
            "With payload, rad",
            "Against the no-payload reference",
            "Without payload, rad",
            "Against the no-payload reference",
        ],
    );
    let _ = writeln!(
        out,
        "| 0 (unadapted) | — | — | {} | {} | {} | — |",
        pm(a.unadapted_payload, POS_DP),
        versus(a.unadapted_payload.mean, reference),
        pm(a.unadapted_no_payload, POS_DP),
    );
    for r in &a.rows {
        let _ = writeln!(
            out,
            "| {} | {} | {} ({}) | {} | {} | {} | {} |",
            r.minutes,
            r.trajectories,
            r.epochs,
            r.best_epoch,
            pm(r.payload, POS_DP),
            versus(r.payload.mean, reference),
            pm(r.no_payload, POS_DP),
            versus(r.no_payload.mean, reference),
        );
    }
    let target = a
        .rows
        .iter()
        .find(|r| r.minutes == TARGET_MINUTES)
        .map(|r| (r.payload.mean / reference - 1.0 <= TARGET, r));
    match target {
        Some((met, r)) => {
            let _ = writeln!(
                out,
                "\nTarget (issue 13): within {:.0}% of the no-payload error after {TARGET_MINUTES} minutes: **{}** ({} it).\n",
                100.0 * TARGET,
                if met { "met" } else { "not met" },
                versus(r.payload.mean, reference),
            );
        }
        None => {
            let _ = writeln!(out);
        }
    }
}
