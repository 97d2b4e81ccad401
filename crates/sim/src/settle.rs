//! When has the arm arrived? The settle criterion behind the "extra time" metric.
//!
//! After the desired trajectory ends, the arm counts as settled at the first recorded sample
//! from which every joint stays within `pos_tol` (rad) of the final desired position for at
//! least `dwell_s` (s). The extra time is that sample's time minus the desired end time; it is
//! 0 when the arm is already there at the end, and it is capped at `timeout_s` when the arm
//! does not settle in time. The criterion and its tracker live in `record::settle`, shared with
//! the log importer; the plant uses the tracker online to decide when to stop recording, and
//! [`extra_time`] re-applies it to any recording (simulated or real), so calibration and
//! evaluation measure exactly the same thing.

use crate::error::SimError;
pub use record::settle::{Settle, SettleCriterion, Verdict};
use traj::Trajectory;

/// Extra time (s) of a recording: `achieved` runs on past the desired end, whose last sample
/// is row `desired.len() - 1`; the target is the last desired position. A recording that ends
/// before the verdict gives the time of the last settle-run start, or the timeout if none.
pub fn extra_time(
    criterion: &SettleCriterion,
    desired: &Trajectory,
    achieved: &Trajectory,
) -> Result<f64, SimError> {
    if desired.is_empty() {
        return Err(SimError::TooShort {
            what: "desired trajectory",
            len: 0,
            min: 1,
        });
    }
    if achieved.len() < desired.len() || achieved.dof() != desired.dof() {
        return Err(SimError::Dimension {
            what: "achieved rows (at least the desired rows)",
            expected: desired.len(),
            got: achieved.len(),
        });
    }
    let end = desired.len() - 1;
    let target: Vec<f64> = desired.pos.row(end).iter().copied().collect();
    let mut row = vec![0.0; desired.dof()];
    let mut tracker = Settle::new(criterion, achieved.dt);
    for r in end..achieved.len() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = achieved.pos[(r, j)];
        }
        match tracker.push(&row, &target) {
            Verdict::Pending => {}
            Verdict::Settled(s) | Verdict::TimedOut(s) => return Ok(s),
        }
    }
    Ok(tracker.run_start_s().unwrap_or(criterion.timeout_s))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn crit() -> SettleCriterion {
        SettleCriterion {
            pos_tol: 0.01,
            dwell_s: 0.1,
            timeout_s: 1.0,
        }
    }

    #[test]
    fn extra_time_of_a_recording() {
        let j = vec!["a".to_string()];
        let desired = Trajectory::zeros(0.05, j.clone(), 4);
        let mut achieved = Trajectory::zeros(0.05, j, 10);
        for r in 0..6 {
            achieved.pos[(r, 0)] = 0.02;
        }
        // Rows 3,4,5 out; settled from row 6, i.e. 3 samples = 0.15 s after the end.
        assert!((extra_time(&crit(), &desired, &achieved).unwrap() - 0.15).abs() < 1e-12);
        let short = Trajectory::zeros(0.05, vec!["a".to_string()], 2);
        assert!(extra_time(&crit(), &desired, &short).is_err());
    }
}
