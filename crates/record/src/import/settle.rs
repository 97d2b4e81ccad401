//! The settle criterion (`crate::settle`, the simulator's own) as the importer uses it: the
//! option check, and the extra time of a recording that ends before a verdict. With the same
//! numbers (the CLI passes the profile's) an imported recording of a simulated run ends
//! exactly where the simulator stopped it.

use super::ImportError;
use crate::settle::{Settle, SettleCriterion};

/// Checks the settle option: every value finite and ≥ 0.
pub(crate) fn check(rule: &SettleCriterion) -> Result<(), ImportError> {
    for (name, v) in [
        ("settle pos_tol", rule.pos_tol),
        ("settle dwell_s", rule.dwell_s),
        ("settle timeout_s", rule.timeout_s),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(ImportError::Option {
                option: "settle",
                detail: format!("{name} is {v}, must be finite and ≥ 0"),
            });
        }
    }
    Ok(())
}

/// Extra time when the recording ends before a verdict: the start of the current run inside
/// the tolerance, or the timeout (rounded to whole samples).
pub(crate) fn unfinished(tracker: &Settle) -> f64 {
    tracker.run_start_s().unwrap_or_else(|| tracker.timeout_s())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unfinished_recording_ends_at_the_run_start_or_the_timeout() {
        let rule = SettleCriterion {
            pos_tol: 0.01,
            dwell_s: 0.1,
            timeout_s: 1.0,
        };
        let mut t = Settle::new(&rule, 0.05);
        t.push(&[0.5], &[0.0]);
        assert_eq!(unfinished(&t), 1.0, "never inside: the timeout");
        t.push(&[0.0], &[0.0]);
        assert!((unfinished(&t) - 0.05).abs() < 1e-12, "inside since 0.05 s");
        let bad = SettleCriterion {
            dwell_s: f64::NAN,
            ..rule
        };
        assert!(check(&bad).is_err());
    }
}
