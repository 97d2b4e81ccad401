//! How the report writes numbers, in one place so tables and sentences agree.
//!
//! - **One sign convention.** A signed percentage is always an *improvement*,
//!   100 (reference − method) / reference of an error (`stat::improvement_pct`): `+47%` is a
//!   smaller error than the reference (better), `-152%` a larger one (worse). Every other
//!   relative difference (ours against the paper, a payload's effect) is written in words
//!   ("18% above", "raises … by 56%"), never with a sign.
//! - **One precision per quantity**, for the mean and its 95 % CI alike and for our numbers and
//!   the paper's: joint position 4 decimals (rad), joint velocity 3 (rad/s), end effector 2
//!   (cm), extra time 2 (s), clearance 2 (cm), runtime whole microseconds.

use crate::stat::Stat;
use std::fmt::Write;

/// A markdown table's header row, `| a | b |`, and its separator row.
pub(crate) fn head<S: AsRef<str>>(out: &mut String, cols: &[S]) {
    let cols: Vec<&str> = cols.iter().map(AsRef::as_ref).collect();
    let _ = writeln!(out, "| {} |", cols.join(" | "));
    let _ = writeln!(out, "|{}", "---|".repeat(cols.len()));
}

/// Decimals of joint position errors (rad).
pub(crate) const POS_DP: usize = 4;
/// Decimals of joint velocity errors (rad/s).
pub(crate) const VEL_DP: usize = 3;
/// Decimals of end-effector errors (cm).
pub(crate) const EEF_DP: usize = 2;
/// Decimals of extra times (s).
pub(crate) const EXTRA_DP: usize = 2;
/// Decimals of pre-grasp clearances (cm).
pub(crate) const CLEARANCE_DP: usize = 2;

/// The sign convention, as the report and the README state it.
pub(crate) const SIGN_NOTE: &str = "Improvements are percent of the baseline's error, \
100 (baseline − method) / baseline: **positive = better than the baseline** (a smaller error), \
negative = worse. Other relative differences are written in words (above, below, raises).";

/// `summed over 7 joints`, or `summed over joints` where the count was not recorded (0).
pub(crate) fn summed_over(joints: usize) -> String {
    if joints == 0 {
        "summed over joints".to_string()
    } else {
        format!("summed over {joints} joints")
    }
}

/// `mean±ci95`, both with `dp` decimals.
pub(crate) fn pm(s: Stat, dp: usize) -> String {
    format!("{:.*}±{:.*}", dp, s.mean, dp, s.ci95)
}

/// A mean and CI in seconds as whole microseconds: `112±3`.
pub(crate) fn micros(s: Stat) -> String {
    pm(
        Stat {
            mean: 1e6 * s.mean,
            ci95: 1e6 * s.ci95,
        },
        0,
    )
}

/// An improvement in whole percent with its sign (`+47%`, `-152%`, `0%`), or `—` where there is
/// no reference to compare with.
pub(crate) fn signed_pct(p: Option<f64>) -> String {
    match p.map(f64::round) {
        None => "—".to_string(),
        Some(0.0) => "0%".to_string(),
        Some(r) => format!("{r:+.0}%"),
    }
}

/// A share of a gap in whole percent without a sign (`82%`, `-5%`), or `—` without a gap.
pub(crate) fn share_pct(p: Option<f64>) -> String {
    signed_pct(p).replace('+', "")
}

/// Training seeds in words: `training seed 1`, `training seeds 1, 2, 3`.
pub(crate) fn seeds_phrase(seeds: &[u64]) -> String {
    let list: Vec<String> = seeds.iter().map(u64::to_string).collect();
    match list.len() {
        1 => format!("training seed {}", list[0]),
        _ => format!("training seeds {}", list.join(", ")),
    }
}

/// A relative difference `rel` (fraction) in words: `18% above`, `7% below`, `level with`.
pub(crate) fn above_below(rel: f64) -> String {
    let pct = (100.0 * rel).round();
    if pct == 0.0 {
        "level with".to_string()
    } else if pct > 0.0 {
        format!("{pct:.0}% above")
    } else {
        format!("{:.0}% below", -pct)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signs_precision_and_units() {
        assert_eq!(signed_pct(Some(47.83)), "+48%");
        assert_eq!(signed_pct(Some(-151.6)), "-152%");
        assert_eq!(signed_pct(Some(-0.4)), "0%");
        assert_eq!(signed_pct(None), "—");
        assert_eq!(
            pm(
                Stat {
                    mean: 0.08114,
                    ci95: 0.00451
                },
                POS_DP
            ),
            "0.0811±0.0045"
        );
        assert_eq!(
            micros(Stat {
                mean: 1.123e-4,
                ci95: 2.6e-6
            }),
            "112±3"
        );
        assert_eq!(above_below(0.176), "18% above");
        assert_eq!(above_below(-0.074), "7% below");
        assert_eq!(above_below(0.001), "level with");
    }
}
