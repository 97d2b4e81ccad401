//! The correction-lead table: the lead tuned for each model of the main tables
//! (`experiments::lead`) and what it bought on the tuning motions.

use super::format::{head, POS_DP};
use crate::results::LeadRow;
use std::fmt::Write;

/// The error at lead 0 and at the kept lead on the tuning motions (rad).
fn ends(row: &LeadRow) -> Option<(f64, f64)> {
    let zero = row.curve.iter().find(|p| p[0] == 0.0)?[1];
    let kept = row.curve.iter().find(|p| p[0] == row.lead_s)?[1];
    Some((zero, kept))
}

/// Appends the table when the leads were tuned.
pub(crate) fn lead_section(out: &mut String, rows: Option<&Vec<LeadRow>>) {
    let Some(rows) = rows.filter(|r| !r.is_empty()) else {
        return;
    };
    let _ = writeln!(out, "### Correction lead\n");
    let _ = writeln!(
        out,
        "Feed-forward sends each model's correction (command − desired) earlier by the model's lead: the inverse models place it late. The lead is tuned per model on the plant, on the last {} training motions of its dataset (never an evaluation motion), from 0 to 2 samples in quarter samples, keeping the lowest mean joint position error. The models of the lookahead and training-mix studies and the payload fine-tunes are tuned the same way (the fine-tunes with the payload). Errors are on the tuning motions.\n",
        crate::TUNING_MOTIONS
    );
    head(
        out,
        &[
            "Model",
            "seed",
            "lead (ms)",
            "position, lead 0 (rad)",
            "position, kept lead (rad)",
        ],
    );
    for r in rows {
        let (zero, kept) = ends(r).map_or(("–".into(), "–".into()), |(z, k)| {
            (format!("{z:.POS_DP$}"), format!("{k:.POS_DP$}"))
        });
        let _ = writeln!(
            out,
            "| {} | {} | {:.1} | {zero} | {kept} |",
            r.method,
            r.seed,
            r.lead_s * 1e3
        );
    }
    let _ = writeln!(out);
}
