//! The training-mix study's table: FIN-DWH's joint position improvement on every motion kind
//! for each training mix, and which mix generalises best (the highest worst-kind improvement).

use super::format::{head, signed_pct};
use crate::experiments::MixRow;
use std::fmt::Write;

/// The worst per-kind improvement of a mix (%), or `None` when a kind has none.
fn worst(row: &MixRow) -> Option<f64> {
    row.fin_dwh_pos_pct()
        .iter()
        .map(|(_, p)| *p)
        .try_fold(f64::INFINITY, |w, p| p.map(|p| w.min(p)))
}

/// Appends the table when the study ran.
pub(crate) fn mixes_section(out: &mut String, rows: &[MixRow]) {
    let Some(first) = rows.first() else {
        return;
    };
    let kinds: Vec<&str> = first.fin_dwh_pos_pct().iter().map(|(k, _)| *k).collect();
    let _ = writeln!(out, "### Which training mix generalises best\n");
    let _ = writeln!(
        out,
        "FIN (then FIN-DWH) trained on each mix of motion kinds (the same robot time), scored on the motion-kinds suite ({} motions per kind): FIN-DWH's joint position improvement over each kind's baseline. The best mix has the highest worst-kind improvement.\n",
        first.suite.n
    );
    let cols = ["Training mix", "trajectories"]
        .into_iter()
        .chain(kinds.iter().copied());
    head(out, &cols.chain(["worst kind"]).collect::<Vec<_>>());
    for row in rows {
        let cells: Vec<String> = row
            .fin_dwh_pos_pct()
            .iter()
            .map(|(_, p)| signed_pct(*p))
            .collect();
        let _ = writeln!(
            out,
            "| `{}` | {} | {} | {} |",
            row.mix,
            row.trajectories,
            cells.join(" | "),
            signed_pct(worst(row))
        );
    }
    let best = rows
        .iter()
        .filter_map(|r| worst(r).map(|w| (r, w)))
        .max_by(|a, b| a.1.total_cmp(&b.1));
    if let Some((r, w)) = best {
        let _ = writeln!(
            out,
            "\nBest: `{}` (worst kind {}).\n",
            r.mix,
            signed_pct(Some(w))
        );
    }
}
