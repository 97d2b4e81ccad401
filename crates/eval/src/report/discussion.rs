//! Factual sentences generated from the numbers: where our simulated reproduction matches,
//! beats or misses the paper. Nothing here is a fixed claim; every sentence is computed.
//!
//! Conventions: signed percentages are improvements, positive = better (see
//! [`super::format`]). An improvement "matches" the paper's when it is within ±5 percentage
//! points, "beats" it when higher, "misses" when lower. The baseline calibration target is ±25% of the
//! paper's values, ±30% for the extra time (SPEC.md). Two means "differ" when their 95%
//! intervals do not overlap.

use super::format::{
    above_below, micros, pm, signed_pct, CLEARANCE_DP, EEF_DP, EXTRA_DP, POS_DP, VEL_DP,
};
use crate::paper;
use crate::results::{Improvement, MethodSummary, Results};
use crate::stat::{improvement_pct, Stat};

/// Tolerance for "matches the paper's improvement", percentage points.
const MATCH_PP: f64 = 5.0;
/// Calibration band for the baseline's `metric`, relative to the paper's value.
fn calibration_band(metric: &str) -> f64 {
    if metric == "extra_s" {
        0.30
    } else {
        0.25
    }
}

const METRICS: [(&str, &str); 4] = [
    ("pos", "joint position"),
    ("vel", "joint velocity"),
    ("eef_cm", "end-effector position"),
    ("extra_s", "extra time"),
];

/// Decimals of a metric's values in sentences, as in the tables.
fn decimals(metric: &str) -> usize {
    match metric {
        "pos" => POS_DP,
        "vel" => VEL_DP,
        "eef_cm" => EEF_DP,
        _ => EXTRA_DP,
    }
}

fn stat_of(m: &MethodSummary, metric: &str) -> Stat {
    match metric {
        "pos" => m.pos,
        "vel" => m.vel,
        "eef_cm" => m.eef_cm,
        _ => m.extra_s,
    }
}

fn paper_stat(p: &paper::PaperMethod, metric: &str) -> f64 {
    match metric {
        "pos" => p.pos.mean,
        "vel" => p.vel.mean,
        "eef_cm" => p.eef_cm.mean,
        _ => p.extra_s.mean,
    }
}

fn improvement_of(i: &Improvement, metric: &str) -> Option<f64> {
    match metric {
        "pos" => i.pos,
        "vel" => i.vel,
        "eef_cm" => i.eef_cm,
        _ => i.extra_s,
    }
}

fn overlap(a: Stat, b: Stat) -> bool {
    (a.mean - b.mean).abs() <= a.ci95 + b.ci95
}

fn display(key: &str) -> &'static str {
    match key {
        "fc" => "FC",
        "rnn" => "RNN",
        "dwh" => "DWH",
        "fin_dwh" => "FIN-DWH",
        "fin_dwh_unfrozen" => "FIN-DWH (FIN unfrozen)",
        "position" => "position mode",
        "ilc" => "ILC",
        _ => "baseline",
    }
}

fn verdict(ours: f64, theirs: f64) -> &'static str {
    if ours > theirs + MATCH_PP {
        "beats"
    } else if ours < theirs - MATCH_PP {
        "misses"
    } else {
        "matches"
    }
}

fn calibration(r: &Results, out: &mut Vec<String>) {
    let (Some(b), Some(p)) = (r.methods.get("baseline"), paper::method("baseline")) else {
        return;
    };
    let parts: Vec<String> = METRICS
        .iter()
        .map(|(key, name)| {
            let (ours, theirs) = (stat_of(b, key).mean, paper_stat(p, key));
            let rel = (ours - theirs) / theirs;
            let band = calibration_band(key);
            let dp = decimals(key);
            let side = if rel.abs() <= band {
                "inside"
            } else {
                "outside"
            };
            format!(
                "{name} {ours:.dp$} vs {theirs:.dp$} ({} the paper, {side} the ±{:.0}% band)",
                above_below(rel),
                100.0 * band
            )
        })
        .collect();
    out.push(format!(
        "Baseline calibration against the real robot: {}.",
        parts.join("; ")
    ));
    if let Some(pm) = r.methods.get("position") {
        let ratio = pm.pos.mean / b.pos.mean;
        let paper_ratio = paper::POSITION_MODE_POS.0 / p.pos.mean;
        out.push(format!(
            "Plain position mode has {ratio:.2}× the baseline's joint position error (paper: {paper_ratio:.2}×)."
        ));
    }
}

fn learned(r: &Results, out: &mut Vec<String>) {
    for key in ["fc", "rnn", "dwh", "fin_dwh"] {
        let (Some(m), Some(p), Some(pb)) = (
            r.methods.get(key),
            paper::method(key),
            paper::method("baseline"),
        ) else {
            continue;
        };
        let Some(imp) = m.improvement_pct else {
            continue;
        };
        let parts: Vec<String> = METRICS
            .iter()
            .filter_map(|(metric, name)| {
                let ours = improvement_of(&imp, metric)?;
                let theirs = improvement_pct(paper_stat(pb, metric), paper_stat(p, metric))?;
                Some(format!(
                    "{} on {name} ({} vs {})",
                    verdict(ours, theirs),
                    signed_pct(Some(ours)),
                    signed_pct(Some(theirs))
                ))
            })
            .collect();
        if !parts.is_empty() {
            out.push(format!(
                "{} improvement over the baseline, ours vs the paper's: {}.",
                display(key),
                parts.join(", ")
            ));
        }
        if let Some(b) = r.methods.get("baseline") {
            let distinct: Vec<&str> = METRICS
                .iter()
                .filter(|(mk, _)| !overlap(stat_of(m, mk), stat_of(b, mk)))
                .map(|(_, n)| *n)
                .collect();
            out.push(format!(
                "{}'s 95% interval is separated from the baseline's on {} of 4 metrics{}.",
                display(key),
                distinct.len(),
                if distinct.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", distinct.join(", "))
                }
            ));
        }
    }
}

fn ranking(r: &Results, out: &mut Vec<String>) {
    let mut ours: Vec<(&str, f64)> = ["fc", "rnn", "dwh", "fin_dwh"]
        .iter()
        .filter_map(|k| r.methods.get(*k).map(|m| (*k, m.pos.mean)))
        .collect();
    if ours.len() < 2 {
        return;
    }
    let mut theirs: Vec<(&str, f64)> = ours
        .iter()
        .filter_map(|(k, _)| paper::method(k).map(|p| (*k, p.pos.mean)))
        .collect();
    ours.sort_by(|a, b| a.1.total_cmp(&b.1));
    theirs.sort_by(|a, b| a.1.total_cmp(&b.1));
    let names = |v: &[(&str, f64)]| {
        v.iter()
            .map(|(k, _)| display(k))
            .collect::<Vec<_>>()
            .join(" < ")
    };
    let same = ours.iter().map(|x| x.0).eq(theirs.iter().map(|x| x.0));
    out.push(format!(
        "Ranking by joint position error: {} here, {} in the paper ({}).",
        names(&ours),
        names(&theirs),
        if same {
            "same order"
        } else {
            "different order"
        }
    ));
    if !same {
        out.push(swapped_pairs(r, &ours, &theirs));
    }
    if let (Some(fd), Some(d)) = (r.methods.get("fin_dwh"), r.methods.get("dwh")) {
        let ours = improvement_pct(d.pos.mean, fd.pos.mean);
        let theirs = paper::method("dwh")
            .zip(paper::method("fin_dwh"))
            .and_then(|(d, f)| improvement_pct(d.pos.mean, f.pos.mean));
        out.push(format!(
            "Adding FIN to DWH improves the joint position error over DWH alone by {} (paper: {}); the intervals {}.{}",
            signed_pct(ours),
            signed_pct(theirs),
            if overlap(fd.pos, d.pos) { "overlap" } else { "do not overlap" },
            seed_order(fd, d)
        ));
    }
}

/// Whether FIN-DWH's order against DWH on joint position holds in every training seed.
pub(crate) fn seed_order(fd: &MethodSummary, d: &MethodSummary) -> String {
    let (Some(f), Some(g)) = (&fd.seeds, &d.seeds) else {
        return String::new();
    };
    let (below, n) = f.below(g, 0);
    if n < 2 {
        return String::new();
    }
    let verdict = if below == n {
        "FIN-DWH is better than DWH in every seed: the order holds over seeds"
    } else if below == 0 {
        "DWH is better than FIN-DWH in every seed: that order holds over seeds"
    } else {
        "the order changes with the seed, so no order between them is claimed"
    };
    format!(" Per training seed, FIN-DWH has the lower joint position error in {below} of {n}: {verdict}.")
}

/// Which pairs our order swaps relative to the paper's, and whether the data resolve them.
fn swapped_pairs(r: &Results, ours: &[(&str, f64)], theirs: &[(&str, f64)]) -> String {
    let rank = |v: &[(&str, f64)], k: &str| v.iter().position(|x| x.0 == k);
    let mut parts = Vec::new();
    for (i, (a, _)) in theirs.iter().enumerate() {
        for (b, _) in &theirs[i + 1..] {
            // The paper has a better than b; we have b better than a.
            if rank(ours, b) < rank(ours, a) {
                let (ma, mb) = (&r.methods[*a], &r.methods[*b]);
                parts.push(format!(
                    "{} {:.4} vs {} {:.4} rad, intervals {}",
                    display(a),
                    ma.pos.mean,
                    display(b),
                    mb.pos.mean,
                    if overlap(ma.pos, mb.pos) {
                        format!("overlap: {} trajectories do not resolve this order", ma.n)
                    } else {
                        "do not overlap: a real swap".to_string()
                    }
                ));
            }
        }
    }
    format!("Swapped against the paper: {}.", parts.join("; "))
}

fn ablation(r: &Results, out: &mut Vec<String>) {
    let (Some(f), Some(u)) = (r.methods.get("fin_dwh"), r.methods.get("fin_dwh_unfrozen")) else {
        return;
    };
    let better = if f.pos.mean < u.pos.mean {
        "frozen"
    } else {
        "unfrozen"
    };
    out.push(format!(
        "Ablation: joint position error {:.4} rad with FIN frozen vs {:.4} rad unfrozen, so {better} is better here (the paper found frozen better); the intervals {}.",
        f.pos.mean,
        u.pos.mean,
        if overlap(f.pos, u.pos) { "overlap" } else { "do not overlap" }
    ));
}

/// The baseline's position error without payload that a payload's effect is measured against,
/// and what it is: the payload table's own 0 kg row (the same motions and noise) when the run
/// has one, else Table I's baseline, which is also how the paper's effect follows from its
/// Tables I and III.
fn unloaded_reference(r: &Results) -> Option<(f64, String)> {
    let same = r
        .payload
        .iter()
        .find(|p| p.method == "baseline" && p.kg == 0.0)
        .map(|p| {
            (
                p.pos.mean,
                format!("the same {} motions without payload", p.n),
            )
        });
    same.or_else(|| {
        r.methods.get("baseline").map(|b| {
            (
                b.pos.mean,
                format!("Table I's baseline ({} motions without payload)", b.n),
            )
        })
    })
}

/// `raises … by 56%` or `lowers … by 3%`: a payload's effect on an error, in words.
fn raises(rel: f64) -> String {
    let verb = if rel < 0.0 { "lowers" } else { "raises" };
    format!(
        "{verb} the baseline's joint position error by {:.0}%",
        100.0 * rel.abs()
    )
}

fn payload(r: &Results, out: &mut Vec<String>) {
    let heaviest = r
        .payload
        .iter()
        .filter(|p| p.method == "baseline" && p.kg > 0.0)
        .max_by(|a, b| a.kg.total_cmp(&b.kg));
    if let (Some(h), Some((unloaded, reference))) = (heaviest, unloaded_reference(r)) {
        let paper_rise = paper::payload(h.kg)
            .zip(paper::method("baseline"))
            .map(|(p, b)| p.baseline_pos.mean / b.pos.mean - 1.0);
        out.push(format!(
            "A {} kg payload {} over {reference}{}.",
            h.kg,
            raises(h.pos.mean / unloaded - 1.0),
            paper_rise.map_or(String::new(), |p| format!(
                " (paper: {:.0}%, its Table III over its Table I)",
                100.0 * p
            ))
        ));
    }
    for row in r
        .payload
        .iter()
        .filter(|p| p.method == "fin_dwh" && p.kg > 0.0)
    {
        let Some(ours) = row.improvement_pct.and_then(|i| i.pos) else {
            continue;
        };
        let theirs = paper::payload(row.kg)
            .and_then(|p| improvement_pct(p.baseline_pos.mean, p.fin_dwh_pos.mean));
        out.push(match theirs {
            Some(t) => format!(
                "With {} kg, FIN-DWH (trained without payload) has a joint position improvement over the baseline of {} (paper: {}): it {} the paper.",
                row.kg,
                signed_pct(Some(ours)),
                signed_pct(Some(t)),
                verdict(ours, t)
            ),
            None => format!(
                "With {} kg, FIN-DWH has a joint position improvement over the baseline of {}.",
                row.kg,
                signed_pct(Some(ours))
            ),
        });
    }
}

fn speed(r: &Results, out: &mut Vec<String>) {
    let base: Vec<_> = r
        .speed_sweep
        .iter()
        .filter(|s| s.method == "baseline")
        .collect();
    if base.len() < 2 {
        return;
    }
    let rising = base
        .windows(2)
        .filter(|w| w[1].pos.mean > w[0].pos.mean)
        .count();
    let (first, last) = (base[0], base[base.len() - 1]);
    out.push(format!(
        "The baseline's joint position error rises in {rising} of {} speed steps, from {:.4} rad at {:.1} rad/s to {:.4} rad at {:.1} rad/s (the paper reports a monotone rise).",
        base.len() - 1,
        first.pos.mean,
        first.speed,
        last.pos.mean,
        last.speed
    ));
    let ours: Vec<_> = r
        .speed_sweep
        .iter()
        .filter(|s| s.method == "fin_dwh")
        .collect();
    if !ours.is_empty() {
        let wins = ours
            .iter()
            .filter(|o| {
                base.iter()
                    .any(|b| (b.speed - o.speed).abs() < 1e-9 && o.pos.mean < b.pos.mean)
            })
            .count();
        out.push(format!(
            "FIN-DWH has the lower joint position error at {wins} of {} speeds.",
            ours.len()
        ));
    }
}

fn runtime(r: &Results, out: &mut Vec<String>) {
    let parts: Vec<String> = ["fc", "rnn", "dwh", "fin_dwh"]
        .iter()
        .filter_map(|k| {
            let ours = r.methods.get(*k)?.runtime_s?;
            let theirs = paper::method(k)?.runtime_s?;
            Some(format!(
                "{} {} µs (paper {:.0} µs)",
                display(k),
                micros(ours),
                1e6 * theirs
            ))
        })
        .collect();
    if !parts.is_empty() {
        out.push(format!(
            "Feed-forward runtime per trajectory on this machine's CPU: {}.",
            parts.join(", ")
        ));
    }
}

fn pregrasp(r: &Results, out: &mut Vec<String>) {
    let Some(p) = &r.pregrasp else { return };
    out.push(format!(
        "Pre-grasp: the baseline collides in {} of {} placements and FIN-DWH in {} (mean minimum clearance {} cm vs {} cm); in the paper's single real-robot example the baseline collided and FIN-DWH did not.",
        p.baseline_collisions,
        p.trials,
        p.fin_dwh_collisions,
        pm(p.baseline_clearance_cm, CLEARANCE_DP),
        pm(p.fin_dwh_clearance_cm, CLEARANCE_DP)
    ));
    if p.desired_collisions > 0 {
        out.push(format!(
            "{} placements collide even along the desired path.",
            p.desired_collisions
        ));
    }
}

/// All discussion sentences, in report order.
/// The velocity floor, measured: the sensor's own error, and FIN-DWH's and ILC's true-velocity
/// improvements beside their measured ones.
fn velocity_floor(r: &Results, out: &mut Vec<String>) {
    let Some(b) = r.methods.get("baseline") else {
        return;
    };
    let (Some(bt), Some(bs)) = (b.vel_true, b.vel_sensor) else {
        return;
    };
    let mut parts = Vec::new();
    for key in ["fin_dwh", "ilc"] {
        if let Some(t) = r.methods.get(key).and_then(|m| m.vel_true.map(|t| (m, t))) {
            parts.push(format!(
                "{} {} measured, {} against the true velocity",
                display(key),
                signed_pct(improvement_pct(b.vel.mean, t.0.vel.mean)),
                signed_pct(improvement_pct(bt.mean, t.1.mean))
            ));
        }
    }
    out.push(format!(
        "Velocity floor, measured in the simulator: the sensor's own velocity error is {:.3} rad/s, {:.0}% of the baseline's measured velocity error ({:.3} rad/s); against the true velocity the baseline's error is {:.3} rad/s. Improvements over the baseline: {}.",
        bs.mean,
        100.0 * bs.mean / b.vel.mean,
        b.vel.mean,
        bt.mean,
        parts.join("; ")
    ));
}

pub(crate) fn sentences(r: &Results) -> Vec<String> {
    let mut out = Vec::new();
    if r.run.quick {
        out.push("This is a quick run on few trajectories: intervals are wide and verdicts are indicative only.".into());
    }
    calibration(r, &mut out);
    learned(r, &mut out);
    ranking(r, &mut out);
    velocity_floor(r, &mut out);
    ablation(r, &mut out);
    payload(r, &mut out);
    speed(r, &mut out);
    runtime(r, &mut out);
    pregrasp(r, &mut out);
    out
}
