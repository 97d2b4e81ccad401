//! The lookahead study's section: error and feed-forward runtime against the number of future
//! desired points k in the window, for DWH and FIN-DWH, over the training seeds (with their
//! spread, and for each k whether FIN-DWH's order against DWH holds in every seed).

use super::discussion::seed_order;
use super::format::{head, micros, EEF_DP, EXTRA_DP, POS_DP, VEL_DP};
use super::markdown::cell;
use crate::results::{LookaheadRow, Results};
use std::fmt::Write;

/// The training seeds behind the rows, in words (`training seed 1`, `3 training seeds (1, 2,
/// 3)`), or nothing for rows written before seeds were recorded.
fn seeds_text(rows: &[LookaheadRow]) -> String {
    let Some(s) = rows[0].summary.seeds.as_ref() else {
        return String::new();
    };
    let list: Vec<String> = s.seeds.iter().map(u64::to_string).collect();
    match list.len() {
        1 => format!(" Training seed {}.", list[0]),
        n => format!(
            " {n} training seeds ({}): each row is over the per-trajectory mean across seeds, and σ is the standard deviation of the seed means.",
            list.join(", ")
        ),
    }
}

/// Per k, FIN-DWH's joint position order against DWH over the seeds (one-FIN-step rows).
fn orders(out: &mut String, rows: &[LookaheadRow]) {
    let find = |k, method: &str| {
        rows.iter()
            .find(|r| r.lookahead == k && r.method == method && r.fin_steps == 1)
    };
    let mut ks: Vec<usize> = rows.iter().map(|r| r.lookahead).collect();
    ks.dedup();
    for k in ks {
        if let (Some(fd), Some(d)) = (find(k, "fin_dwh"), find(k, "dwh")) {
            let order = seed_order(&fd.summary, &d.summary);
            if !order.is_empty() {
                let _ = writeln!(out, "- k = {k}:{order}");
            }
        }
    }
}

/// The table, when the study ran.
pub(crate) fn lookahead_section(out: &mut String, r: &Results) {
    let Some(rows) = r.lookahead.as_ref().filter(|rows| !rows.is_empty()) else {
        return;
    };
    let n = rows[0].summary.n;
    let _ = writeln!(out, "### Lookahead windows\n");
    let _ = writeln!(
        out,
        "The paper's future work: the models' input window holds the desired points t, t + 1, …, t + k (the paper: k = 1); a point past the trajectory's end repeats its final point. Each model trained as in the tables, with one FIN (k = 1) frozen inside every FIN-DWH. FIN-DWH with s FIN steps (beyond the paper): its DWH also reads the FIN's predictions from the windows that start 1, …, s − 1 points later, the arm at t + 1, …, t + s. {n} held-out trajectories, improvements over the baseline on the same motions and noise.{}\n",
        seeds_text(rows)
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
        let name = row.name();
        let _ = writeln!(
            out,
            "| {} | {name} | {} | {} | {} | {} | {} | {} |",
            row.lookahead,
            row.params,
            cell(m, 0, POS_DP, |i| i.pos),
            cell(m, 1, VEL_DP, |i| i.vel),
            cell(m, 2, EEF_DP, |i| i.eef_cm),
            cell(m, 3, EXTRA_DP, |i| i.extra_s),
            m.runtime_s.map_or("—".into(), micros),
        );
    }
    let _ = writeln!(
        out,
        "\nRuntime: one `deploy::feedforward` call per trajectory (the first seed's model), as in the runtime table.\n"
    );
    let before = out.len();
    orders(out, rows);
    if out.len() > before {
        let _ = writeln!(out);
    }
}
