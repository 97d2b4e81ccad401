//! When has the arm arrived? The settle rule that ends a recording after its desired end.
//!
//! It is the simulator's criterion (`sim::settle`, which `record` cannot depend on), written
//! again here in a few lines: after the desired end, the arm is settled at the first grid
//! sample from which every joint stays within `pos_tol` of the final desired position for
//! `dwell_s`; the extra time is that sample's time after the desired end, capped at
//! `timeout_s` when it never settles. With the same numbers (the CLI passes the profile's) an
//! imported recording of a simulated run ends exactly where the simulator stopped it.

use super::ImportError;

/// Parameters of the settle test (rad, s). Default: Baxter's profile (0.5°, 0.25 s, 3 s).
#[derive(Clone, Debug, PartialEq)]
pub struct SettleRule {
    /// Largest per-joint distance from the final desired point that counts as arrived (rad).
    pub pos_tol: f64,
    /// How long the arm must stay inside (s).
    pub dwell_s: f64,
    /// Extra time reported, and where the recording stops, when the arm never settles (s).
    pub timeout_s: f64,
}

impl Default for SettleRule {
    fn default() -> Self {
        Self {
            pos_tol: 0.008727,
            dwell_s: 0.25,
            timeout_s: 3.0,
        }
    }
}

impl SettleRule {
    pub(crate) fn check(&self) -> Result<(), ImportError> {
        for (name, v) in [
            ("settle pos_tol", self.pos_tol),
            ("settle dwell_s", self.dwell_s),
            ("settle timeout_s", self.timeout_s),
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
}

/// The settle test run online over grid samples `dt` apart, from the desired end on.
#[derive(Clone, Debug)]
pub(crate) struct Tracker {
    dt: f64,
    dwell: usize,
    timeout: usize,
    tol: f64,
    pushed: usize,
    run_start: Option<usize>,
}

impl Tracker {
    pub fn new(rule: &SettleRule, dt: f64) -> Self {
        Self {
            dt,
            dwell: (rule.dwell_s / dt).round() as usize,
            timeout: (rule.timeout_s / dt).round() as usize,
            tol: rule.pos_tol,
            pushed: 0,
            run_start: None,
        }
    }

    /// Feed the next sample (the first one is at the desired end); `Some(extra_s)` once
    /// settled or timed out.
    pub fn push(&mut self, pos: &[f64], target: &[f64]) -> Option<f64> {
        let k = self.pushed;
        self.pushed += 1;
        let inside = pos
            .iter()
            .zip(target)
            .all(|(p, t)| (p - t).abs() <= self.tol);
        self.run_start = match (inside, self.run_start) {
            (false, _) => None,
            (true, None) => Some(k),
            (true, s) => s,
        };
        match self.run_start {
            Some(start) if k - start >= self.dwell => Some(start as f64 * self.dt),
            _ if k >= self.timeout + self.dwell => Some(self.timeout as f64 * self.dt),
            _ => None,
        }
    }

    /// Extra time when the recording ends before a verdict: the start of the current run
    /// inside the tolerance, or the timeout.
    pub fn unfinished(&self) -> f64 {
        self.run_start
            .map_or(self.timeout as f64 * self.dt, |s| s as f64 * self.dt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settles_at_the_start_of_the_first_long_enough_run() {
        let rule = SettleRule {
            pos_tol: 0.01,
            dwell_s: 0.1,
            timeout_s: 1.0,
        };
        let mut t = Tracker::new(&rule, 0.05);
        // out, in, out, then in for good from sample 3 (0.15 s after the end).
        let v: Vec<Option<f64>> = [0.05, 0.0, 0.05, 0.005, 0.0, -0.009]
            .iter()
            .map(|&p| t.push(&[p], &[0.0]))
            .collect();
        assert_eq!(v[4], None);
        assert!((v[5].unwrap() - 0.15).abs() < 1e-12);
        let mut t = Tracker::new(&rule, 0.05);
        let last = (0..30).map(|_| t.push(&[0.5], &[0.0])).last().unwrap();
        assert_eq!(last, Some(1.0));
        let mut t = Tracker::new(&rule, 0.05);
        t.push(&[0.5], &[0.0]);
        t.push(&[0.0], &[0.0]);
        assert!((t.unfinished() - 0.05).abs() < 1e-12);
    }
}
