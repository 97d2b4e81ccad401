//! The lookahead study's section: error and feed-forward runtime against the number of future
//! desired points k in the window, for DWH and FIN-DWH.

use super::format::{head, micros, pm, signed_pct, EEF_DP, EXTRA_DP, POS_DP, VEL_DP};
use crate::results::Results;
use std::fmt::Write;

/// The table, when the study ran.
pub(crate) fn lookahead_section(out: &mut String, r: &Results) {
    let Some(rows) = r.lookahead.as_ref().filter(|rows| !rows.is_empty()) else {
        return;
    };
    let n = rows[0].summary.n;
    let _ = writeln!(out, "### Lookahead windows\n");
    let _ = writeln!(
        out,
        "The paper's future work: the models' input window holds the desired points t, t + 1, …, t + k (the paper: k = 1); a point past the trajectory's end repeats its final point. Each model trained as in the tables, with one FIN (k = 1) frozen inside every FIN-DWH. FIN-DWH with s FIN steps (beyond the paper): its DWH also reads the FIN's predictions from the windows that start 1, …, s − 1 points later, the arm at t + 1, …, t + s. {n} held-out trajectories, improvements over the baseline on the same motions and noise.\n"
    );
    head(
        out,
        &[
            "k",
            "Method",
            "Parameters",
            "Position, rad",
            "Velocity, rad/s",
            "End effector, cm",
            "Extra time, s",
            "Runtime, µs",
        ],
    );
    for row in rows {
        let m = &row.summary;
        let imp = m.improvement_pct.as_ref();
        let cell = |s, dp, pick: fn(&crate::results::Improvement) -> Option<f64>| {
            format!("{} ({})", pm(s, dp), signed_pct(imp.and_then(pick)))
        };
        let name = row.name();
        let _ = writeln!(
            out,
            "| {} | {name} | {} | {} | {} | {} | {} | {} |",
            row.lookahead,
            row.params,
            cell(m.pos, POS_DP, |i| i.pos),
            cell(m.vel, VEL_DP, |i| i.vel),
            cell(m.eef_cm, EEF_DP, |i| i.eef_cm),
            cell(m.extra_s, EXTRA_DP, |i| i.extra_s),
            m.runtime_s.map_or("—".into(), micros),
        );
    }
    let _ = writeln!(
        out,
        "\nRuntime: one `deploy::feedforward` call per trajectory, as in the runtime table.\n"
    );
}
