//! The table of how much of the baseline → ILC gap each learned model closes: the ILC oracle
//! is the limit (100 %) where no learned model beats it. It learns each motion's tracking, and
//! nothing in it seeks an early settle, so on Sawyer every learned model settles sooner than it
//! does: the text then says on which metric it is no bound.

use super::format::{head, seeds_phrase, share_pct};
use crate::results::{MethodSummary, Results};
use std::fmt::Write;

/// The learned models, in table order.
const LEARNED: [(&str, &str); 5] = [
    ("fc", "FC"),
    ("rnn", "RNN"),
    ("dwh", "DWH"),
    ("fin_dwh", "FIN-DWH"),
    ("fin_dwh_unfrozen", "FIN-DWH (FIN unfrozen)"),
];

/// Share of the gap closed, 100 (baseline − model) / (baseline − ilc), or `None` without a gap.
pub(crate) fn closed(baseline: f64, ilc: f64, model: f64) -> Option<f64> {
    let gap = baseline - ilc;
    (gap.abs() > 1e-12).then(|| 100.0 * (baseline - model) / gap)
}

fn metrics(m: &MethodSummary) -> [f64; 4] {
    [m.pos.mean, m.vel.mean, m.eef_cm.mean, m.extra_s.mean]
}

/// The metrics' names in the table, in order.
const METRICS: [&str; 4] = [
    "joint position",
    "joint velocity",
    "end effector",
    "extra time",
];

/// What the oracle bounds, given the names of the metrics on which some learned model beats
/// it (a share above 100 %): every metric when there is none.
fn bound_phrase(beaten: &[&str]) -> String {
    if beaten.is_empty() {
        return "it bounds what any feed-forward can do here".into();
    }
    format!(
        "it bounds what feed-forward can do here on the other metrics, but not on {}, where a learned model does better (a share above 100 %)",
        beaten.join(" and ")
    )
}

/// Appends the gap table when the run has both a baseline and an ILC row.
pub(crate) fn gap_table(out: &mut String, r: &Results) {
    let (Some(b), Some(i)) = (r.methods.get("baseline"), r.methods.get("ilc")) else {
        return;
    };
    let (b, i) = (metrics(b), metrics(i));
    let mut rows: Vec<(String, [Option<f64>; 4])> = Vec::new();
    let mut row = |name: String, m: &MethodSummary| {
        let m = metrics(m);
        rows.push((name, std::array::from_fn(|k| closed(b[k], i[k], m[k]))));
    };
    for (key, name) in LEARNED {
        if let Some(m) = r.methods.get(key) {
            row(name.to_string(), m);
        }
    }
    // The lookahead study's models, scored on the same held-out motions (its first n are the
    // main table's), with the paper's k = 1 left to the rows above.
    let n_ilc = r.methods.get("ilc").map_or(0, |m| m.n);
    let ahead = r.lookahead.iter().flatten();
    for l in ahead.filter(|l| l.lookahead > 1 && l.summary.n == n_ilc) {
        // Rows written before the study had seeds used the run's seed alone.
        let seeds = l
            .summary
            .seeds
            .as_ref()
            .map_or(vec![r.run.seed], |s| s.seeds.clone());
        let name = format!(
            "{}, lookahead k = {} ({})",
            l.name(),
            l.lookahead,
            seeds_phrase(&seeds)
        );
        row(name, &l.summary);
    }
    let beaten: Vec<&str> = (0..4)
        .filter(|&k| rows.iter().any(|(_, c)| c[k].is_some_and(|v| v > 100.0)))
        .map(|k| METRICS[k])
        .collect();
    let ilc = crate::experiments::ilc::IlcOptions::default();
    let _ = writeln!(
        out,
        "### How close to the limit: share of the baseline → ILC gap closed\n"
    );
    let _ = writeln!(
        out,
        "The ILC oracle learns each held-out motion by repeating it on the plant (up to {} times for each of its {} learning laws, keeping the best command), so it is not deployable; {}. Its updates reach the first command, and its final command holds an offset learned from where the arm rests {} s after the end (near 0 where the inner integral holds the arm). 100 % = as good as ILC, 0 % = no better than the baseline. Gap (baseline − ILC): position {:.4} rad, velocity {:.4} rad/s, EEF {:.3} cm, extra time {:.2} s.\n",
        ilc.iterations,
        ilc.laws.len(),
        bound_phrase(&beaten),
        ilc.rest_s,
        b[0] - i[0], b[1] - i[1], b[2] - i[2], b[3] - i[3]
    );
    let mut header = vec!["Method"];
    header.extend(METRICS);
    head(out, &header);
    for (name, cells) in &rows {
        let cells: Vec<String> = cells.iter().map(|&c| share_pct(c)).collect();
        let _ = writeln!(out, "| {name} | {} |", cells.join(" | "));
    }
    let _ = writeln!(out);
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_share_of_the_gap() {
        assert_eq!(super::closed(0.08, 0.02, 0.05), Some(50.0));
        assert_eq!(super::closed(0.08, 0.02, 0.02), Some(100.0));
        assert!(super::closed(0.08, 0.02, 0.09).unwrap() < 0.0);
        assert_eq!(super::closed(0.05, 0.05, 0.04), None);
    }

    #[test]
    fn the_oracle_is_called_a_bound_only_where_no_model_beats_it() {
        assert!(super::bound_phrase(&[]).contains("bounds what any feed-forward"));
        let some = super::bound_phrase(&["extra time"]);
        assert!(some.contains("but not on extra time"), "{some}");
        assert!(!some.contains("bounds what any"), "{some}");
    }
}
