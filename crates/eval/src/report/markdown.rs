//! `REPORT.md`: the paper's tables with our numbers beside the paper's, the figures, and the
//! generated discussion.
//!
//! Cells follow the paper's layout: `mean±ci95 (improvement over the baseline)`, where the
//! improvement is signed whole percent, positive = better (see [`super::format`]), and the
//! baseline's own cell shows `(—)`.

use super::discussion;
use super::format::{
    head, micros, pm, signed_pct, summed_over, CLEARANCE_DP, EEF_DP, EXTRA_DP, POS_DP, SIGN_NOTE,
    VEL_DP,
};
use crate::paper::{self, PaperStat};
use crate::results::{Improvement, MethodSummary, PregraspSummary, Results};
use std::fmt::Write;

/// Display order and names of the methods of Tables I and II.
/// ILC is an oracle (repeated runs of each motion), listed last as the bound on feed-forward.
pub(crate) const ROWS: [(&str, &str); 7] = [
    ("baseline", "Baseline (position_w_id)"),
    ("position", "Position mode"),
    ("fc", "FC"),
    ("rnn", "RNN"),
    ("dwh", "DWH"),
    ("fin_dwh", "FIN-DWH"),
    ("ilc", "ILC (oracle, not deployable)"),
];

/// The figure files the report links, written next to it.
pub(crate) const FIG_JOINT: &str = "fig_joint_s0.png";
pub(crate) const FIG_EEF: &str = "fig_eef_path.png";
pub(crate) const FIG_SPEED: &str = "fig_error_vs_speed.png";
pub(crate) const FIG_PREGRASP: &str = "fig_pregrasp.png";

/// `(+47%)`, or `(—)` where there is no baseline to compare with.
fn pct(p: Option<f64>) -> String {
    format!("({})", signed_pct(p))
}

fn improvement(m: &MethodSummary, pick: fn(&Improvement) -> Option<f64>) -> String {
    pct(m.improvement_pct.as_ref().and_then(pick))
}

/// `mean±ci (impr%)`, then `; σ 0.0008 over 3 seeds` for a method trained with several seeds
/// (the standard deviation of the seed means of metric `k`: 0 pos, 1 vel, 2 eef, 3 extra).
pub(crate) fn cell(
    m: &MethodSummary,
    k: usize,
    dp: usize,
    pick: fn(&Improvement) -> Option<f64>,
) -> String {
    let spread = match &m.seeds {
        Some(s) if s.seeds.len() > 1 => {
            format!("; σ {:.*} over {} seeds", dp, s.sd[k], s.seeds.len())
        }
        _ => String::new(),
    };
    format!(
        "{} {}{spread}",
        pm(m.metrics()[k], dp),
        improvement(m, pick)
    )
}

/// The note under Tables I and II on what ± and σ are.
fn seeds_note(r: &Results) -> String {
    match r.run.training_seeds.len() {
        0 | 1 => String::new(),
        n => format!(
            " Learned methods: {n} training seeds ({}); each row is over the per-trajectory mean across seeds, and σ is the standard deviation of the {n} seed means (the spread a reader retraining the model should expect).",
            r.run
                .training_seeds
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Paper cell `mean±ci (impr%)` for a method key, computing the paper's improvement from its means.
fn paper_cell(key: &str, pick: fn(&paper::PaperMethod) -> PaperStat, dp: usize) -> String {
    match (paper::method(key), paper::method("baseline")) {
        (Some(m), Some(b)) => {
            let imp = (key != "baseline")
                .then(|| crate::stat::improvement_pct(pick(b).mean, pick(m).mean))
                .flatten();
            format!("{} {}", pm(pick(m), dp), pct(imp))
        }
        _ => "—".to_string(),
    }
}

fn table_one(out: &mut String, r: &Results) {
    let (mean, sd) = paper::POSITION_MODE_POS;
    let position_mode_paper = format!("{mean:.POS_DP$} (σ {sd:.POS_DP$})");
    let _ = writeln!(
        out,
        "### Table I: joint position and velocity error per point ({})\n",
        summed_over(r.run.joints)
    );
    head(
        out,
        &[
            "Method",
            "Joint position error, rad",
            "Joint velocity error, rad/s",
            "Paper: position, rad",
            "Paper: velocity, rad/s",
        ],
    );
    for (key, name) in ROWS {
        if let Some(m) = r.methods.get(key) {
            let _ = writeln!(
                out,
                "| {name} | {} | {} | {} | {} |",
                cell(m, 0, POS_DP, |i| i.pos),
                cell(m, 1, VEL_DP, |i| i.vel),
                if key == "position" {
                    position_mode_paper.clone()
                } else {
                    paper_cell(key, |p| p.pos, POS_DP)
                },
                paper_cell(key, |p| p.vel, VEL_DP),
            );
        }
    }
    let _ = writeln!(out, "\n95% confidence interval of the mean after ±; improvement over the baseline in brackets (positive = better). The paper gives plain position mode as mean (σ), not a CI.{}\n", seeds_note(r));
}

fn table_two(out: &mut String, r: &Results) {
    let _ = writeln!(
        out,
        "### Table II: end-effector position error per point and extra time to settle\n"
    );
    head(
        out,
        &[
            "Method",
            "EEF position error, cm",
            "Extra time, s",
            "Paper: EEF, cm",
            "Paper: extra time, s",
        ],
    );
    for (key, name) in ROWS {
        if let Some(m) = r.methods.get(key) {
            let _ = writeln!(
                out,
                "| {name} | {} | {} | {} | {} |",
                cell(m, 2, EEF_DP, |i| i.eef_cm),
                cell(m, 3, EXTRA_DP, |i| i.extra_s),
                paper_cell(key, |p| p.eef_cm, EEF_DP),
                paper_cell(key, |p| p.extra_s, EXTRA_DP),
            );
        }
    }
    let _ = writeln!(out);
}

fn runtime_table(out: &mut String, r: &Results) {
    let rows: Vec<_> = ROWS
        .iter()
        .filter_map(|(k, n)| {
            r.methods
                .get(*k)
                .and_then(|m| m.runtime_s.map(|s| (*k, *n, s, m)))
        })
        .collect();
    if rows.is_empty() {
        return;
    }
    let _ = writeln!(out, "### Feed-forward runtime per trajectory\n");
    head(
        out,
        &[
            "Method",
            "Runtime, µs (this machine)",
            "Paper, µs (i7-6700HQ)",
            "Command points clamped to joint limits",
        ],
    );
    for (key, name, s, m) in rows {
        let paper = paper::method(key)
            .and_then(|p| p.runtime_s)
            .map_or("—".into(), |v| format!("{:.0}", 1e6 * v));
        let clamped = m.clamped_points.map_or("—".into(), |c| c.to_string());
        let _ = writeln!(out, "| {name} | {} | {paper} | {clamped} |", micros(s));
    }
    let _ = writeln!(
        out,
        "\nWall time of one `deploy::feedforward` call per trajectory (network, Savitzky–Golay filter, limit check), measured one trajectory at a time.\n"
    );
}

fn ablation_table(out: &mut String, r: &Results) {
    let (Some(frozen), Some(unfrozen)) =
        (r.methods.get("fin_dwh"), r.methods.get("fin_dwh_unfrozen"))
    else {
        return;
    };
    let _ = writeln!(
        out,
        "### Ablation: FIN frozen or trained jointly inside FIN-DWH\n"
    );
    head(
        out,
        &[
            "FIN during FIN-DWH training",
            "Joint position, rad",
            "Joint velocity, rad/s",
            "EEF, cm",
            "Extra time, s",
        ],
    );
    for (name, m) in [("frozen (paper's choice)", frozen), ("unfrozen", unfrozen)] {
        let _ = writeln!(
            out,
            "| {name} | {} {} | {} {} | {} {} | {} {} |",
            pm(m.pos, POS_DP),
            improvement(m, |i| i.pos),
            pm(m.vel, VEL_DP),
            improvement(m, |i| i.vel),
            pm(m.eef_cm, EEF_DP),
            improvement(m, |i| i.eef_cm),
            pm(m.extra_s, EXTRA_DP),
            improvement(m, |i| i.extra_s),
        );
    }
    let _ = writeln!(
        out,
        "\nThe paper states that unfreezing FIN gave inferior results but prints no numbers.\n"
    );
}

fn payload_table(out: &mut String, r: &Results) {
    if r.payload.is_empty() {
        return;
    }
    let _ = writeln!(
        out,
        "### Table III: joint errors with a payload the models were trained without\n"
    );
    head(
        out,
        &[
            "Payload, kg",
            "Method",
            "Joint position error, rad",
            "Joint velocity error, rad/s",
            "Paper: position, rad",
            "Paper: velocity, rad/s",
        ],
    );
    for row in &r.payload {
        let p = paper::payload(row.kg);
        let (name, paper_pos, paper_vel) = match row.method.as_str() {
            "baseline" => (
                "Baseline",
                p.map(|p| p.baseline_pos),
                p.map(|p| p.baseline_vel),
            ),
            "fin_dwh" => (
                "FIN-DWH",
                p.map(|p| p.fin_dwh_pos),
                p.map(|p| p.fin_dwh_vel),
            ),
            other => (other, None, None),
        };
        let base = p.map(|p| (p.baseline_pos.mean, p.baseline_vel.mean));
        let paper_imp = |b: Option<f64>, m: Option<PaperStat>| match (row.method.as_str(), b, m) {
            ("baseline", _, _) => String::new(),
            (_, Some(b), Some(m)) => format!(" {}", pct(crate::stat::improvement_pct(b, m.mean))),
            _ => String::new(),
        };
        let cell = |s: Option<PaperStat>, b: Option<f64>, dp: usize| {
            s.map_or("—".to_string(), |s| {
                format!("{}{}", pm(s, dp), paper_imp(b, Some(s)))
            })
        };
        let imp = |pick: fn(&Improvement) -> Option<f64>| {
            if row.method == "baseline" {
                String::new()
            } else {
                format!(" {}", pct(row.improvement_pct.as_ref().and_then(pick)))
            }
        };
        let _ = writeln!(
            out,
            "| {} | {name} | {}{} | {}{} | {} | {} |",
            row.kg,
            pm(row.pos, POS_DP),
            imp(|i| i.pos),
            pm(row.vel, VEL_DP),
            imp(|i| i.vel),
            cell(paper_pos, base.map(|b| b.0), POS_DP),
            cell(paper_vel, base.map(|b| b.1), VEL_DP),
        );
    }
    let _ = writeln!(out);
}

fn speed_table(out: &mut String, r: &Results) {
    if r.speed_sweep.is_empty() {
        return;
    }
    let _ = writeln!(out, "### Error against maximum joint speed\n");
    head(
        out,
        &[
            "Max speed, rad/s",
            "Method",
            "n",
            "Joint position error, rad",
            "Joint velocity error, rad/s",
            "EEF, cm",
        ],
    );
    for row in &r.speed_sweep {
        let name = match row.method.as_str() {
            "fin_dwh" => "FIN-DWH",
            "ilc" => "ILC (oracle)",
            _ => "Baseline",
        };
        let _ = writeln!(
            out,
            "| {:.1} | {name} | {} | {} | {} | {} |",
            row.speed,
            row.n,
            pm(row.pos, POS_DP),
            pm(row.vel, VEL_DP),
            pm(row.eef_cm, EEF_DP)
        );
    }
    let _ = writeln!(
        out,
        "\nIn the figure: means with their 95% confidence intervals as bars, joint errors {}; the methods are drawn slightly apart along the speed axis so that their bars do not overlap. ILC learns each motion by repeating it, so its curve is the limit of feed-forward at each speed, not a deployable method.\n",
        summed_over(r.run.joints)
    );
    let _ = writeln!(out, "![error against maximum speed]({FIG_SPEED})\n");
}

fn pregrasp_section(out: &mut String, p: &PregraspSummary) {
    let h = p.box_half_extents_m;
    let _ = writeln!(out, "### Pre-grasp approach\n");
    let _ = writeln!(
        out,
        "Each of {} random fast approaches ends at a pre-grasp pose. A box of {:.0} × {:.0} × {:.0} cm is placed just beyond it along the final approach direction, its near face {:.1} cm beyond a sphere of radius {:.1} cm around the gripper frame at the goal. The clearance is the minimum signed sphere–box distance along the achieved path (negative: collision).\n",
        p.trials,
        200.0 * h[0],
        200.0 * h[1],
        200.0 * h[2],
        100.0 * p.margin_m,
        100.0 * p.sphere_radius_m
    );
    head(out, &["Method", "Collisions", "Minimum clearance, cm"]);
    let _ = writeln!(
        out,
        "| Desired path | {} / {} | — |",
        p.desired_collisions, p.trials
    );
    let _ = writeln!(
        out,
        "| Baseline | {} / {} | {} |",
        p.baseline_collisions,
        p.trials,
        pm(p.baseline_clearance_cm, CLEARANCE_DP)
    );
    let _ = writeln!(
        out,
        "| FIN-DWH | {} / {} | {} |",
        p.fin_dwh_collisions,
        p.trials,
        pm(p.fin_dwh_clearance_cm, CLEARANCE_DP)
    );
    let _ = writeln!(out, "\nThe paper shows one such approach on the real robot: the baseline hit the object and FIN-DWH did not.\n");
}

/// The whole report as Markdown. `figures` says which figure files were drawn.
pub(crate) fn render(r: &Results, has_examples: bool, has_pregrasp_trace: bool) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Foresight: reproduction of Pavlichenko & Behnke (IRC 2021)\n"
    );
    let n = r.methods.get("baseline").map_or(0, |m| m.n);
    let _ = writeln!(
        out,
        "Simulated arm, profile `{}`; {} held-out trajectories at {:.1} rad/s maximum joint speed (seed {}){}. Every learned command is smoothed by the Savitzky–Golay filter and executed by the plant's `position_w_id` controller. The paper's numbers come from a real Baxter.\n",
        r.run.profile,
        n,
        r.run.speed,
        r.run.seed,
        if r.run.quick { "; **quick run: fewer trajectories, wide intervals**" } else { "" }
    );
    let _ = writeln!(out, "## Results\n");
    let _ = writeln!(out, "{SIGN_NOTE}\n");
    table_one(&mut out, r);
    table_two(&mut out, r);
    super::gap::gap_table(&mut out, r);
    super::velocity::true_velocity_table(&mut out, r);
    runtime_table(&mut out, r);
    ablation_table(&mut out, r);
    super::tune::tune_section(&mut out, r.tuning.as_ref());
    payload_table(&mut out, r);
    speed_table(&mut out, r);
    super::lookahead::lookahead_section(&mut out, r);
    super::adaptation::section(&mut out, r.adaptation.as_ref());
    if let Some(p) = &r.pregrasp {
        pregrasp_section(&mut out, p);
    }
    if let Some(k) = &r.kinds {
        super::kinds::kinds_section(&mut out, k);
    }
    if let Some(m) = &r.mixes {
        super::mixes::mixes_section(&mut out, m);
    }
    let _ = writeln!(out, "## Figures\n");
    if has_examples {
        let _ = writeln!(out, "Shoulder yaw on one held-out trajectory: position, position error, velocity, velocity error (desired blue, baseline red dashed, FIN-DWH green, FIN-DWH command magenta dotted). All four panels span the whole achieved motion; after its end the desired trajectory holds its final point.\n");
        let _ = writeln!(out, "![shoulder yaw example]({FIG_JOINT})\n");
        let _ = writeln!(
            out,
            "The same trajectory's end-effector path and its error.\n"
        );
        let _ = writeln!(out, "![end-effector path]({FIG_EEF})\n");
    }
    if has_pregrasp_trace {
        let _ = writeln!(
            out,
            "Sphere–box distance during the first pre-grasp placement: the final approach (left) and the closest approach, zoomed (right). The shaded band below 0 is contact; a dot marks each path's closest approach, whose distance the legend gives.\n"
        );
        let _ = writeln!(out, "![pre-grasp clearance]({FIG_PREGRASP})\n");
    }
    let _ = writeln!(out, "## Discussion\n");
    for sentence in discussion::sentences(r) {
        let _ = writeln!(out, "- {sentence}");
    }
    out
}
