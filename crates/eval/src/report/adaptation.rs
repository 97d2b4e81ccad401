//! The payload-adaptation section of `REPORT.md` (issue 13; beyond the paper): FIN-DWH's
//! joint position error with the payload after fine-tuning on N minutes of payload logs, and
//! with a payload head fitted to the same logs,
//! against the no-payload error it is meant to regain, and what the fine-tune costs without
//! the payload. Where the study measured its limits, each row also shows its share of the
//! baseline → ILC gap with the payload (100 % = as good as the oracle), and the text sets that
//! beside the unadapted model's share of the no-payload gap, so a reader can see how near the
//! limit adaptation comes compared with the model on the arm it was trained for.

use super::format::{above_below, head, pm, share_pct, POS_DP};
use super::gap::closed;
use crate::results::{AdaptationLimits, AdaptationSummary};
use crate::stat::Stat;
use std::fmt::Write;

/// The target: within this fraction of the unadapted no-payload error.
const TARGET: f64 = 0.2;
/// … after this many minutes of payload logs.
const TARGET_MINUTES: f64 = 5.0;

/// How far `err` lies from `reference`, in words (`18% above`).
fn versus(err: f64, reference: f64) -> String {
    above_below(err / reference - 1.0)
}

/// The share of the payload's baseline → ILC gap that `err` closes, as a table cell.
fn share(a: &AdaptationSummary, err: f64) -> String {
    let cell =
        |l: &AdaptationLimits| share_pct(closed(a.baseline_payload.mean, l.ilc_payload.mean, err));
    a.limits.as_ref().map_or("—".into(), cell)
}

/// The sentence on the limits: the oracle's errors and the no-payload model's share of its gap.
fn limits_text(out: &mut String, a: &AdaptationSummary, l: &AdaptationLimits) {
    let free = closed(
        l.baseline_no_payload.mean,
        l.ilc_no_payload.mean,
        a.unadapted_no_payload.mean,
    );
    let _ = writeln!(
        out,
        "The limit on the same motions: the ILC oracle (not deployable) reaches {} with the payload and {} without it. Without the payload the unadapted FIN-DWH closes {} of the no-payload baseline → ILC gap ({:.4} → {:.4} rad); \"Payload gap closed\" is each model's share of the gap with the payload ({:.4} → {:.4} rad).\n",
        pm(l.ilc_payload, POS_DP),
        pm(l.ilc_no_payload, POS_DP),
        share_pct(free),
        l.baseline_no_payload.mean,
        l.ilc_no_payload.mean,
        a.baseline_payload.mean,
        l.ilc_payload.mean,
    );
}

/// One table row: the `lead` cells, then the errors (with, without the payload), the share of
/// the payload's gap and each error against the no-payload reference (`—` for the reference
/// itself unless `against_free`).
fn row(
    out: &mut String,
    a: &AdaptationSummary,
    lead: &str,
    (payload, free): (Stat, Stat),
    against_free: bool,
) {
    let reference = a.unadapted_no_payload.mean;
    let free_vs = if against_free {
        versus(free.mean, reference)
    } else {
        "—".into()
    };
    let _ = writeln!(
        out,
        "| {lead} | {} | {} | {} | {} | {free_vs} |",
        pm(payload, POS_DP),
        share(a, payload.mean),
        versus(payload.mean, reference),
        pm(free, POS_DP),
    );
}

/// Appends the section; writes nothing when the study was not run.
pub(crate) fn section(out: &mut String, a: Option<&AdaptationSummary>) {
    let Some(a) = a else {
        return;
    };
    let reference = a.unadapted_no_payload.mean;
    let _ = writeln!(
        out,
        "### Payload adaptation: FIN-DWH adapted to {} kg logs\n",
        a.payload_kg
    );
    let _ = writeln!(
        out,
        "Beyond the paper: FIN-DWH, trained without payload, is adapted from N minutes recorded with a {} kg payload (training generator, seed {}): fine-tuned (`foresight train --init`), or given a payload head fitted to the same logs by least squares (`foresight train --init --payload-head`; the network unchanged, a linear correction on the payload's own torques, their saturation, their high-passed part and the network's correction), or given that head fitted on the first minute and then refined round by round from its own runs, each round a fresh minute of training motions run with its commands (`foresight collect --model`, then `foresight train --init --payload-head --refine`), so N minutes of payload logs in all. Each is then evaluated on the first {} motions of the main set with the payload and without it. Joint position error per point (rad); the reference is the unadapted FIN-DWH without payload, {}. The baseline with the payload: {}.\n",
        a.payload_kg,
        a.data_seed,
        a.n,
        pm(a.unadapted_no_payload, POS_DP),
        pm(a.baseline_payload, POS_DP),
    );
    if let Some(l) = &a.limits {
        limits_text(out, a, l);
    }
    head(
        out,
        &[
            "Payload logs, min",
            "Trajectories",
            "Adaptation",
            "With payload, rad",
            "Payload gap closed",
            "Against the no-payload reference",
            "Without payload, rad",
            "Against the no-payload reference",
        ],
    );
    let unadapted = (a.unadapted_payload, a.unadapted_no_payload);
    row(out, a, "0 (unadapted) | — | —", unadapted, false);
    for r in &a.rows {
        let lead = format!(
            "{} | {} | fine-tune, {} epochs (kept {})",
            r.minutes, r.trajectories, r.epochs, r.best_epoch
        );
        row(out, a, &lead, (r.payload, r.no_payload), true);
        if let Some(h) = &r.head {
            let lead = format!("{} | {} | payload head", r.minutes, r.trajectories);
            row(out, a, &lead, (h.payload, h.no_payload), true);
        }
        if let Some(h) = &r.refined {
            let lead = format!(
                "{} | — | payload head, refined from its own runs",
                r.minutes
            );
            row(out, a, &lead, (h.payload, h.no_payload), true);
        }
    }
    if let Some(l) = &a.limits {
        let ilc = (l.ilc_payload, l.ilc_no_payload);
        row(out, a, "ILC (oracle, not deployable) | — | —", ilc, true);
    }
    let Some(r) = a.rows.iter().find(|r| r.minutes == TARGET_MINUTES) else {
        let _ = writeln!(out);
        return;
    };
    let verdict = |err: f64| {
        let met = err / reference - 1.0 <= TARGET;
        format!(
            "**{}** ({} it)",
            if met { "met" } else { "not met" },
            versus(err, reference)
        )
    };
    let head = r.head.map_or(String::new(), |h| {
        format!("; payload head {}", verdict(h.payload.mean))
    });
    let refined = r.refined.map_or(String::new(), |h| {
        format!("; refined payload head {}", verdict(h.payload.mean))
    });
    let _ = writeln!(
        out,
        "\nTarget (issue 13): within {:.0}% of the no-payload error after {TARGET_MINUTES} minutes: fine-tune {}{head}{refined}.\n",
        100.0 * TARGET,
        verdict(r.payload.mean),
    );
}
