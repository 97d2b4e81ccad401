//! When has the arm arrived? The settle criterion behind a recording's extra time, shared by
//! the simulator (which stops recording on it) and the log importer (which ends imported
//! recordings on it), so both measure exactly the same thing.
//!
//! After the desired trajectory ends, the arm counts as settled at the first recorded sample
//! from which every joint stays within `pos_tol` (rad) of the final desired position for at
//! least `dwell_s` (s). The extra time is that sample's time minus the desired end time; it is
//! 0 when the arm is already there at the end, and it is capped at `timeout_s` when the arm
//! does not settle in time.

use serde::{Deserialize, Serialize};

/// Parameters of the settle test. Default: Baxter's profile (0.5°, 0.25 s, 3 s).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SettleCriterion {
    /// Largest per-joint distance from the final point that counts as arrived (rad).
    pub pos_tol: f64,
    /// How long the arm must stay inside the tolerance (s).
    pub dwell_s: f64,
    /// Extra time reported when the arm never settles (s); also where recording stops.
    pub timeout_s: f64,
}

impl Default for SettleCriterion {
    fn default() -> Self {
        Self {
            pos_tol: 0.008727,
            dwell_s: 0.25,
            timeout_s: 3.0,
        }
    }
}

/// Online settle tracker over samples taken `dt` apart, starting at the desired end.
#[derive(Clone, Debug)]
pub struct Settle {
    dt: f64,
    dwell: usize,
    timeout: usize,
    tol: f64,
    pushed: usize,
    run_start: Option<usize>,
}

/// What the tracker concluded after a sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Verdict {
    /// Keep recording.
    Pending,
    /// Settled; the extra time (s) is given.
    Settled(f64),
    /// The timeout passed without settling; the extra time is capped at the timeout (s).
    TimedOut(f64),
}

impl Verdict {
    /// The extra time (s) once there is a verdict.
    pub fn extra_s(self) -> Option<f64> {
        match self {
            Verdict::Pending => None,
            Verdict::Settled(s) | Verdict::TimedOut(s) => Some(s),
        }
    }
}

impl Settle {
    /// A tracker for samples `dt` seconds apart (the recording period).
    pub fn new(criterion: &SettleCriterion, dt: f64) -> Self {
        Self {
            dt,
            dwell: (criterion.dwell_s / dt).round() as usize,
            timeout: (criterion.timeout_s / dt).round() as usize,
            tol: criterion.pos_tol,
            pushed: 0,
            run_start: None,
        }
    }

    /// Feed the next sample: `pos` is the achieved position, `target` the final desired one.
    /// The first sample pushed is the one at the desired end time.
    pub fn push(&mut self, pos: &[f64], target: &[f64]) -> Verdict {
        let k = self.pushed;
        self.pushed += 1;
        let inside = pos
            .iter()
            .zip(target)
            .all(|(p, t)| (p - t).abs() <= self.tol);
        match (inside, self.run_start) {
            (true, None) => self.run_start = Some(k),
            (false, _) => self.run_start = None,
            (true, Some(_)) => {}
        }
        if let Some(start) = self.run_start {
            if k - start >= self.dwell {
                return Verdict::Settled(start as f64 * self.dt);
            }
        }
        if k >= self.timeout + self.dwell {
            return Verdict::TimedOut(self.timeout as f64 * self.dt);
        }
        Verdict::Pending
    }

    /// Time (s after the desired end) at which the current run inside the tolerance began,
    /// if the arm is inside now: the extra time of a recording that ends before a verdict.
    pub fn run_start_s(&self) -> Option<f64> {
        self.run_start.map(|s| s as f64 * self.dt)
    }

    /// The timeout rounded to whole samples (s).
    pub fn timeout_s(&self) -> f64 {
        self.timeout as f64 * self.dt
    }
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
    fn settles_at_the_start_of_the_first_long_enough_run() {
        let mut s = Settle::new(&crit(), 0.05);
        // out, in, out (a short visit), then in for good from sample 3 (t = 0.15 s).
        let seq = [0.05, 0.0, 0.05, 0.005, 0.0, -0.009];
        let verdicts: Vec<Verdict> = seq.iter().map(|&p| s.push(&[p], &[0.0])).collect();
        assert_eq!(verdicts[4], Verdict::Pending);
        match verdicts[5] {
            Verdict::Settled(t) => assert!((t - 0.15).abs() < 1e-12, "{t}"),
            v => panic!("expected Settled, got {v:?}"),
        }
        let mut s = Settle::new(&crit(), 0.05);
        s.push(&[0.5], &[0.0]);
        s.push(&[0.0], &[0.0]);
        assert!((s.run_start_s().unwrap() - 0.05).abs() < 1e-12);
    }

    #[test]
    fn already_settled_gives_zero_and_never_gives_timeout() {
        let mut s = Settle::new(&crit(), 0.05);
        let v: Vec<Verdict> = (0..3).map(|_| s.push(&[0.0, 1.0], &[0.0, 1.0])).collect();
        assert_eq!(v[2], Verdict::Settled(0.0));
        let mut s = Settle::new(&crit(), 0.05);
        let last = (0..30).map(|_| s.push(&[0.5], &[0.0])).last().unwrap();
        assert_eq!(last, Verdict::TimedOut(1.0));
        assert_eq!(last.extra_s(), Some(1.0));
        assert_eq!(s.run_start_s(), None);
    }
}
