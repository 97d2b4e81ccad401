//! Summary statistics of per-trajectory metrics: the mean with the half-width of its 95%
//! confidence interval (Student's t), as the paper reports them, and the improvement over a
//! baseline. The one `{mean, ci95}` type of the workspace.

use crate::EvalError;
use serde::{Deserialize, Serialize};

/// Two-sided 95 % quantiles t_{0.975, ν} for ν = 1 … 10 (exact to 4 decimals).
const T975_SMALL: [f64; 10] = [
    12.7062, 4.3027, 3.1824, 2.7764, 2.5706, 2.4469, 2.3646, 2.3060, 2.2622, 2.2281,
];

/// The 0.975 quantile of Student's t with `dof` degrees of freedom (dof ≥ 1).
///
/// ν ≤ 10 uses a table; larger ν the Cornish–Fisher expansion around the normal quantile
/// (Abramowitz & Stegun 26.7.5), accurate to better than 1e-4 there.
pub fn t_quantile_975(dof: usize) -> f64 {
    if dof == 0 {
        return f64::INFINITY;
    }
    if dof <= T975_SMALL.len() {
        return T975_SMALL[dof - 1];
    }
    let z: f64 = 1.959_963_984_540_054;
    let n = dof as f64;
    let z3 = z.powi(3);
    let z5 = z.powi(5);
    let z7 = z.powi(7);
    let z9 = z.powi(9);
    let g1 = (z3 + z) / 4.0;
    let g2 = (5.0 * z5 + 16.0 * z3 + 3.0 * z) / 96.0;
    let g3 = (3.0 * z7 + 19.0 * z5 + 17.0 * z3 - 15.0 * z) / 384.0;
    let g4 = (79.0 * z9 + 776.0 * z7 + 1482.0 * z5 - 1920.0 * z3 - 945.0 * z) / 92160.0;
    z + g1 / n + g2 / (n * n) + g3 / n.powi(3) + g4 / n.powi(4)
}

/// Mean of a per-trajectory metric and the half-width of its 95% CI (same unit as the metric).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stat {
    pub mean: f64,
    pub ci95: f64,
}

impl Stat {
    /// Mean of `samples` and the half-width of its 95 % confidence interval, `t · s / √n` with
    /// the sample standard deviation s; `field` names the metric in errors. Fewer than two
    /// samples or a non-finite one is an error.
    pub fn of(field: &str, samples: &[f64]) -> Result<Stat, EvalError> {
        if let Some(&value) = samples.iter().find(|v| !v.is_finite()) {
            return Err(EvalError::NonFinite {
                field: field.to_string(),
                value,
            });
        }
        if samples.len() < 2 {
            return Err(EvalError::Stats {
                field: field.to_string(),
                len: samples.len(),
            });
        }
        let n = samples.len() as f64;
        let mean = samples.iter().sum::<f64>() / n;
        let ci95 = t_quantile_975(samples.len() - 1) * sd(samples) / n.sqrt();
        Ok(Stat { mean, ci95 })
    }
}

/// Sample standard deviation of `samples` (divisor n − 1); 0 for fewer than two.
pub fn sd(samples: &[f64]) -> f64 {
    if samples.len() < 2 {
        return 0.0;
    }
    let n = samples.len() as f64;
    let mean = samples.iter().sum::<f64>() / n;
    (samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
}

/// Improvement of `method` over `baseline` in percent: 100 (b − m) / b; positive means a smaller
/// error than the baseline. `None` when the baseline is zero (no room to improve).
pub fn improvement_pct(baseline: f64, method: f64) -> Option<f64> {
    (baseline != 0.0).then(|| 100.0 * (baseline - method) / baseline)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_tables() {
        // scipy.stats.t.ppf(0.975, ν)
        for (dof, t) in [
            (9, 2.262157),
            (11, 2.200985),
            (19, 2.093024),
            (29, 2.045230),
            (99, 1.984217),
            (1000, 1.962339),
        ] {
            assert!(
                (t_quantile_975(dof) - t).abs() < 2e-4,
                "dof {dof}: {}",
                t_quantile_975(dof)
            );
        }
    }

    #[test]
    fn stat_uses_the_t_interval() {
        // 1..=5: mean 3, s = √2.5, t(0.975, 4) = 2.776445 (scipy) -> half-width 1.963243.
        let s = Stat::of("x", &[1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
        assert!((s.mean - 3.0).abs() < 1e-12);
        assert!((s.ci95 - 1.963_243).abs() < 1e-4, "{}", s.ci95);
        // Two samples 0 and 1: s = 1/√2, t(0.975, 1) = 12.7062 -> half-width 6.3531.
        let s = Stat::of("x", &[0.0, 1.0]).unwrap();
        assert!((s.ci95 - 6.3531).abs() < 1e-3, "{}", s.ci95);
        assert!(matches!(
            Stat::of("pos", &[1.0, f64::NAN]),
            Err(EvalError::NonFinite { .. })
        ));
        assert!(matches!(
            Stat::of("pos", &[1.0]),
            Err(EvalError::Stats { .. })
        ));
    }

    #[test]
    fn improvement_matches_the_papers_rounding() {
        // Table I: baseline 0.069 rad, FIN-DWH 0.036 rad -> 47.8 %, printed as 47 % in the paper.
        let p = improvement_pct(0.069, 0.036).unwrap();
        assert!((p - 47.826_086_956_521_74).abs() < 1e-9);
        // A method worse than the baseline is a negative improvement.
        assert!((improvement_pct(2.0, 3.0).unwrap() + 50.0).abs() < 1e-12);
        assert_eq!(improvement_pct(0.0, 0.1), None);
    }
}
