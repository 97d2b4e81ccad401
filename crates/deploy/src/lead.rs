//! The correction lead: the learned correction sent a little earlier than the model places it.
//!
//! The inverse models learn from hindsight pairs (`learn::data`): the arm's achieved window
//! at t → the command at t + 1. Their correction (command − desired) comes out late on the
//! arms measured here. A model that sees one future point (k = 1, the paper's) cannot lead
//! its own output: the jerk it would need is buried in the noise of the achieved
//! accelerations it was trained on, while the desired trajectory it is deployed on is clean.
//! So feed-forward advances the correction by the model file's `lead_s` (s):
//! c'(t) = c(t + lead) for t ≥ 1, linearly interpolated between samples and holding the last
//! sample at the end. The first command stays the desired first point (the arm starts there),
//! and only the correction moves, never the desired trajectory under it. Advancing the whole
//! command instead lags the arm behind a time-shifted target (4× the position error on
//! Baxter; BENCHMARKS.md).
//!
//! The lead is a property of a model on a plant: `eval::tune_lead` picks it from executions of
//! training motions (never the evaluation motions), and `foresight tune` writes it into a model
//! file. Measured on 100 held-out Baxter motions, three FIN-DWH models at k = 1: one sample
//! (50 ms) took the joint position error from 0.0194 to 0.0161 rad and the end-effector error
//! from 0.69 to 0.54 cm; the k = 5 models, which see the future themselves, gain nothing.

use traj::Trajectory;

/// The longest lead a model file may carry (s): a bound far above any arm's lag, so a
/// corrupt value is refused rather than shifting a whole trajectory.
pub const MAX_LEAD_S: f64 = 1.0;

/// Checks that `lead_s` is finite and within 0 to [`MAX_LEAD_S`]; the message names the value.
pub fn check_lead(lead_s: f64) -> Result<(), String> {
    if lead_s.is_finite() && (0.0..=MAX_LEAD_S).contains(&lead_s) {
        Ok(())
    } else {
        Err(format!("lead_s {lead_s} s: need 0 to {MAX_LEAD_S} s"))
    }
}

/// Advances the correction `cmd − desired` (positions and velocities) by `lead` samples
/// (≥ 0, fractional): row t ≥ 1 of `cmd` becomes desired(t) + c(min(t + lead, T − 1)), linear
/// between the two nearest samples. Row 0 and the accelerations are left as they are. `cmd`
/// and `desired` have the same shape (checked by the caller).
pub fn advance_correction(cmd: &mut Trajectory, desired: &Trajectory, lead: f64) {
    let t_len = cmd.len();
    if lead <= 0.0 || t_len < 2 {
        return;
    }
    let last = (t_len - 1) as f64;
    for (m, d) in [(&mut cmd.pos, &desired.pos), (&mut cmd.vel, &desired.vel)] {
        let c = &*m - d;
        for t in 1..t_len {
            let x = (t as f64 + lead).min(last);
            let i0 = x.floor() as usize;
            let (i1, f) = ((i0 + 1).min(t_len - 1), x - x.floor());
            for j in 0..c.ncols() {
                m[(t, j)] = d[(t, j)] + (1.0 - f) * c[(i0, j)] + f * c[(i1, j)];
            }
        }
    }
}
