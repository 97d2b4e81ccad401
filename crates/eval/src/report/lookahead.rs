//! The lookahead study's section: error and feed-forward runtime against the number of future
//! desired points k in the window, for DWH and FIN-DWH, over the training seeds (with their
//! spread, and for each k whether FIN-DWH's order against DWH holds in every seed).

use super::discussion::seed_order;
use super::format::{head, micros, seeds_phrase, EEF_DP, EXTRA_DP, POS_DP, VEL_DP};
use super::markdown::cell;
use crate::results::{LookaheadRow, Results};
use std::fmt::Write;

/// The training seeds behind the rows, as a sentence that starts with a space
/// (` Training seeds 1, 2, 3: each row is over …`), or nothing for rows written before seeds
/// were recorded.
fn seeds_text(rows: &[LookaheadRow]) -> String {
    let Some(s) = rows[0].summary.seeds.as_ref() else {
        return String::new();
    };
    let phrase = seeds_phrase(&s.seeds);
    let mut text = format!(" {}{}", phrase[..1].to_uppercase(), &phrase[1..]);
    if s.seeds.len() > 1 {
        text.push_str(": each row is over the per-trajectory mean across seeds, and σ is the standard deviation of the seed means.");
    } else {
        text.push('.');
    }
    text
}

/// Per k, FIN-DWH's joint position order against DWH over the seeds (one-FIN-step rows), one
/// line per k where both rows have several seeds.
fn orders(rows: &[LookaheadRow]) -> Vec<String> {
    let find = |k, method: &str| {
        rows.iter()
            .find(|r| r.lookahead == k && r.method == method && r.fin_steps == 1)
    };
    let mut ks: Vec<usize> = rows.iter().map(|r| r.lookahead).collect();
    ks.dedup();
    ks.into_iter()
        .filter_map(|k| {
            let order = seed_order(&find(k, "fin_dwh")?.summary, &find(k, "dwh")?.summary);
            (!order.is_empty()).then(|| format!("- k = {k}:{order}"))
        })
        .collect()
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
        "The paper's future work: the models' input window holds the desired points t, t + 1, …, t + k (the paper: k = 1); a point past the trajectory's end repeats its final point. Each model trained as in the tables (the k = 1 rows are the tables' own models), with each training seed's FIN (k = 1) frozen inside that seed's FIN-DWHs. FIN-DWH with s FIN steps (beyond the paper): its DWH also reads the FIN's predictions from the windows that start 1, …, s − 1 points later, the arm at t + 1, …, t + s. {n} held-out trajectories, improvements over the baseline on the same motions and noise.{}\n",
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
    let orders = orders(rows);
    if !orders.is_empty() {
        let _ = writeln!(
            out,
            "FIN-DWH against DWH on joint position, per k:\n\n{}\n",
            orders.join("\n")
        );
    }
}
