//! The acceleration command that matches the velocity command.
//!
//! Feed-forward corrects positions and velocities; the models output no acceleration (the
//! paper's choice). But the inner controllers it sits on take one: Baxter's trajectory server
//! fits its spline through the accelerations it is sent (`traj::jtas`) and `position_w_id`
//! feeds them to the robot's inverse dynamics, and Sawyer's minimum-jerk server does the same.
//! Sending the desired θ̈d would have the inverse dynamics compute torque for the desired
//! motion, not for the leading command. So the command's acceleration is
//! θ̈f = θ̈d + d/dt(θ̇f − θ̇d): the desired acceleration plus the rate of change of the velocity
//! correction, by central differences (one-sided at the two ends). On 100 held-out Baxter
//! motions and three trained FIN-DWH models (k = 1) this took the joint position error from
//! 0.0214 to 0.0194 rad and the end-effector error from 0.85 to 0.70 cm, the velocity error
//! from 0.211 to 0.204 rad/s, with the goal blend re-chosen to 0.8 × (D − 0.5 s); a gain of
//! 0.5, 1.5 or 2 on the difference was worse (BENCHMARKS.md).
//!
//! Only the correction is differenced: where the command equals the desired trajectory (its
//! first point, and the goal after the blend) the acceleration is exactly θ̈d.

use traj::Trajectory;

/// Sets `cmd.acc` to θ̈d + d/dt(θ̇f − θ̇d) over `cmd`'s dt (rad/s²): central differences of the
/// velocity correction inside, one-sided at the first and last samples. A trajectory of fewer
/// than two samples keeps θ̈d. `cmd` and `desired` have the same shape (checked by the
/// caller); non-finite values pass through for the caller's check.
pub fn match_acceleration(cmd: &mut Trajectory, desired: &Trajectory) {
    let t_len = cmd.len();
    cmd.acc.copy_from(&desired.acc);
    if t_len < 2 {
        return;
    }
    let dt = cmd.dt;
    for j in 0..cmd.dof() {
        let c = |t: usize| cmd.vel[(t, j)] - desired.vel[(t, j)];
        for t in 0..t_len {
            let (a, b) = (t.saturating_sub(1), (t + 1).min(t_len - 1));
            let rate = (c(b) - c(a)) / ((b - a) as f64 * dt);
            cmd.acc[(t, j)] += rate;
        }
    }
}
