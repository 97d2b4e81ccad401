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
