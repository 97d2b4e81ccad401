//! The deployment-tuning table: the correction lead and goal blend tuned for each model of the
//! main tables (`experiments::tune`), and what each bought on its tuning motions.

use super::format::{head, POS_DP};
use crate::results::{BlendPoint, TuneRow};
use std::fmt::Write;

/// The error at lead 0 and at the kept lead on the lead's tuning motions (rad).
fn lead_ends(row: &TuneRow) -> Option<(f64, f64)> {
    let zero = row.lead_curve.iter().find(|p| p[0] == 0.0)?[1];
    let kept = row.lead_curve.iter().find(|p| p[0] == row.lead_s)?[1];
    Some((zero, kept))
}

/// Appends the table when the models were tuned.
pub(crate) fn tune_section(out: &mut String, rows: Option<&Vec<TuneRow>>) {
    let Some(rows) = rows.filter(|r| !r.is_empty()) else {
        return;
    };
    let _ = writeln!(
        out,
        "### Deployment tuning: correction lead and goal blend\n"
    );
    let _ = writeln!(
        out,
        "Each model is tuned on the plant with the last training motions of its dataset (never an evaluation motion). First the lead by which feed-forward sends its correction (command − desired) earlier, as the inverse models place it late: 0 to 2 samples in quarter samples on the last {} motions, keeping the lowest mean joint position error. Then, with that lead, the goal blend (how long before the end the correction is blended away; D is the motion's final deceleration): the arm's rule and {} others on the last {} motions, keeping the one that settles soonest on the mean among those within {:.0} % of the arm rule's position error that settle sooner than it on the same motions by more than {} standard errors of the paired difference (else the arm's rule). The models of the lookahead and training-mix studies and the payload fine-tunes are tuned the same way (the fine-tunes with the payload). Errors and times are on the tuning motions.\n",
        crate::LEAD_MOTIONS,
        crate::BlendPlan::default().candidates.len(),
        crate::BLEND_MOTIONS,
        crate::BLEND_POS_TOLERANCE * 100.0,
        crate::BLEND_SOONER_SE
    );
    head(
        out,
        &[
            "Model",
            "seed",
            "lead (ms)",
            "position, lead 0 (rad)",
            "position, kept lead (rad)",
            "goal blend kept",
            "extra time, arm's blend (s)",
            "extra time, kept blend (s)",
        ],
    );
    for r in rows {
        let (zero, kept) = lead_ends(r).map_or(("–".into(), "–".into()), |(z, k)| {
            (format!("{z:.POS_DP$}"), format!("{k:.POS_DP$}"))
        });
        let extra =
            |p: Option<&BlendPoint>| p.map_or("–".into(), |p| format!("{:.3}", p.extra_s));
        let kept_blend = r.blend_curve.iter().find(|p| p.rule == r.goal_blend);
        let _ = writeln!(
            out,
            "| {} | {} | {:.1} | {zero} | {kept} | {} | {} | {} |",
            r.method,
            r.seed,
            r.lead_s * 1e3,
            r.goal_blend,
            extra(r.blend_curve.first()),
            extra(kept_blend)
        );
    }
    let _ = writeln!(out);
}
