//! The motion-kinds section of `REPORT.md`: every method on every kind, and per kind whether
//! FIN-DWH keeps the paper's ≥ 40 % joint-position improvement, whether any method costs
//! extra settling time on the mean, and on how many motions FIN-DWH settles no later than the
//! baseline (issue 13: at least 90 % of them).

use super::format::{head, pm, signed_pct, EEF_DP, EXTRA_DP, POS_DP, VEL_DP};
use crate::results::{Improvement, KindsSummary, MethodSummary};
use std::fmt::Write;

/// The improvement on joint position FIN-DWH should keep on every kind (%).
pub(crate) const FIN_DWH_TARGET_PCT: f64 = 40.0;

/// Share of a kind's motions on which FIN-DWH should settle no later than the baseline.
pub(crate) const NO_LATER_SHARE: f64 = 0.9;

/// Method keys in table order and their names.
const METHODS: [(&str, &str); 6] = [
    ("baseline", "Baseline"),
    ("fc", "FC"),
    ("rnn", "RNN"),
    ("dwh", "DWH"),
    ("fin_dwh", "FIN-DWH"),
    ("fin_dwh_unfrozen", "FIN-DWH (FIN unfrozen)"),
];

/// `mean±ci (+x%)`.
fn cell(
    m: &MethodSummary,
    s: crate::Stat,
    dp: usize,
    pick: fn(&Improvement) -> Option<f64>,
) -> String {
    let imp = m.improvement_pct.as_ref().and_then(pick);
    format!("{} ({})", pm(s, dp), signed_pct(imp))
}

/// Append the section.
pub(crate) fn kinds_section(out: &mut String, k: &KindsSummary) {
    let _ = writeln!(out, "### Motion kinds\n");
    let _ = writeln!(
        out,
        "{} held-out motions per kind at {:.1} rad/s maximum joint speed (slow and fast: their own speed); every method on the same motions and noise as that kind's baseline.\n",
        k.n, k.speed
    );
    head(
        out,
        &[
            "Kind",
            "Method",
            "Joint position, rad",
            "Joint velocity, rad/s",
            "EEF, cm",
            "Extra time, s",
        ],
    );
    for row in &k.kinds {
        for (key, name) in METHODS {
            if let Some(m) = row.methods.get(key) {
                let _ = writeln!(
                    out,
                    "| {} ({:.1} rad/s) | {name} | {} | {} | {} | {} |",
                    row.kind,
                    row.speed,
                    cell(m, m.pos, POS_DP, |i| i.pos),
                    cell(m, m.vel, VEL_DP, |i| i.vel),
                    cell(m, m.eef_cm, EEF_DP, |i| i.eef_cm),
                    cell(m, m.extra_s, EXTRA_DP, |i| i.extra_s),
                );
            }
        }
    }
    let _ = writeln!(out);
    for row in &k.kinds {
        let fin_dwh = (row.methods.get("fin_dwh"))
            .and_then(|m| m.improvement_pct)
            .and_then(|i| i.pos);
        let target = match fin_dwh {
            Some(p) if p >= FIN_DWH_TARGET_PCT => format!("FIN-DWH is {} on joint position: at least {FIN_DWH_TARGET_PCT:.0}% better than the baseline", signed_pct(Some(p))),
            Some(p) => format!("FIN-DWH is {} on joint position: **less than {FIN_DWH_TARGET_PCT:.0}% better** than the baseline", signed_pct(Some(p))),
            None => "FIN-DWH was not run".to_string(),
        };
        // By the means, so that a baseline with no extra time at all still counts.
        let base_extra = row.methods.get("baseline").map(|b| b.extra_s.mean);
        let worse: Vec<&str> = METHODS[1..]
            .iter()
            .filter(|(key, _)| {
                (row.methods.get(*key).zip(base_extra)).is_some_and(|(m, b)| m.extra_s.mean > b)
            })
            .map(|(_, name)| *name)
            .collect();
        let extra = if worse.is_empty() {
            "no method is worse than the baseline on extra time".to_string()
        } else {
            format!(
                "**worse than the baseline on extra time: {}**",
                worse.join(", ")
            )
        };
        let settled = row.no_later.get("fin_dwh").map_or(String::new(), |&c| {
            let (count, bound) = if c as f64 >= NO_LATER_SHARE * k.n as f64 {
                (format!("{c} of {} motions", k.n), "at least")
            } else {
                (format!("**only {c} of {} motions**", k.n), "under")
            };
            format!(
                "; FIN-DWH settles no later than the baseline on {count} ({bound} {:.0}%)",
                100.0 * NO_LATER_SHARE
            )
        });
        let _ = writeln!(out, "- {}: {target}; {extra}{settled}.", row.kind);
    }
    let _ = writeln!(out);
}
