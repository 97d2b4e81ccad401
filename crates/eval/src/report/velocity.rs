//! The simulator-only velocity diagnostic: how much of the measured velocity error is the
//! sensor's own, so the velocity results can be judged against the floor the ILC row reveals.
//!
//! The tables' velocity error compares the *measured* velocity (the joint board's estimate from
//! noisy, quantised encoder readings) with θ̇d, as a real arm must. The simulator also knows the
//! true link velocity: the error of the true velocity is what the command achieved, and the
//! error of the measurement against the truth is a floor no command can remove.

use super::format::{head, pm, signed_pct, VEL_DP};
use super::markdown::ROWS;
use crate::results::Results;
use crate::stat::improvement_pct;
use std::fmt::Write;

/// Appends the diagnostic table when the run recorded true velocities.
pub(crate) fn true_velocity_table(out: &mut String, r: &Results) {
    let Some(base) = r.methods.get("baseline").and_then(|b| b.vel_true) else {
        return;
    };
    let measured_base = r.methods["baseline"].vel.mean;
    let _ = writeln!(
        out,
        "### Velocity against the plant's true velocity (simulator-only diagnostic)\n"
    );
    let _ = writeln!(out, "The velocity columns above compare the measured velocity estimate with the desired one, as a real arm must. The simulator also knows the true, noise-free link velocity. \"True\" is the error of that velocity (what the command achieved); \"sensor\" is the error of the estimate against the truth, a floor that no command can remove.\n");
    head(
        out,
        &[
            "Method",
            "Measured velocity error, rad/s",
            "True velocity error, rad/s",
            "Sensor's own error, rad/s",
        ],
    );
    for (key, name) in ROWS {
        let Some(m) = r.methods.get(key) else {
            continue;
        };
        let (Some(t), Some(s)) = (m.vel_true, m.vel_sensor) else {
            continue;
        };
        let imp = |b: f64, v: f64| {
            if key == "baseline" {
                "(—)".to_string()
            } else {
                format!("({})", signed_pct(improvement_pct(b, v)))
            }
        };
        let _ = writeln!(
            out,
            "| {name} | {} {} | {} {} | {} |",
            pm(m.vel, VEL_DP),
            imp(measured_base, m.vel.mean),
            pm(t, VEL_DP),
            imp(base.mean, t.mean),
            pm(s, VEL_DP),
        );
    }
    let _ = writeln!(out);
}
