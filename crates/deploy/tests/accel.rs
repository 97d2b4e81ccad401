//! The acceleration command that matches the velocity command: θ̈f = θ̈d + d/dt(θ̇f − θ̇d).
//! Checked against analytic derivatives (central differences are exact for a quadratic inside
//! the trajectory, one-sided ones for a line at the ends), and in feed-forward: after the goal
//! blend, so the final command's acceleration brakes the correction onto the goal, and within
//! the acceleration limits.

use deploy::{match_acceleration, testing, Arch, Net};
use robot::JointLimit;

const DT: f64 = 0.05;

fn desired() -> traj::Trajectory {
    let joints = vec!["j0".to_string(), "j1".to_string()];
    traj::min_jerk_move(joints, &[0.1, -0.2], &[0.9, 0.4], 2.0, DT).unwrap()
}

#[test]
fn a_quadratic_velocity_correction_gets_its_exact_derivative_inside_and_a_line_at_the_ends() {
    let d = desired();
    let t_len = d.len();
    // Correction c_j(s) = α_j + β_j s + γ_j s² (rad/s) at time s = t·dt: derivative β + 2γs.
    let coef = [(0.02, -0.3, 0.4), (-0.01, 0.15, -0.2)];
    let mut cmd = d.clone();
    for (j, (a, b, g)) in coef.iter().enumerate() {
        for t in 0..t_len {
            let s = t as f64 * DT;
            cmd.vel[(t, j)] += a + b * s + g * s * s;
        }
    }
    cmd.acc.fill(7.0); // overwritten
    match_acceleration(&mut cmd, &d);
    for (j, (_, b, g)) in coef.iter().enumerate() {
        for t in 0..t_len {
            let s = t as f64 * DT;
            let want = if t == 0 {
                // (c(dt) − c(0)) / dt
                b + g * DT
            } else if t == t_len - 1 {
                b + g * (2.0 * s - DT)
            } else {
                b + 2.0 * g * s
            };
            let got = cmd.acc[(t, j)] - d.acc[(t, j)];
            assert!(
                (got - want).abs() < 1e-9,
                "joint {j}, t {t}: {got} vs {want}"
            );
        }
    }
    // No correction, no change; one sample keeps θ̈d.
    let mut same = d.clone();
    same.acc.fill(0.0);
    match_acceleration(&mut same, &d);
    assert_eq!(same.acc, d.acc);
    let one = traj::Trajectory::zeros(DT, d.joints.clone(), 1);
    let mut c = one.clone();
    c.vel.fill(1.0);
    match_acceleration(&mut c, &one);
    assert_eq!(c.acc, one.acc);
}

#[test]
fn feedforward_sends_the_acceleration_of_its_final_velocity_command_within_the_limits() {
    let d = desired();
    let t_len = d.len();
    let m = testing::model(Arch::FinDwh, 2, 3);
    let net = Net::new(&m).unwrap();
    let free = testing::wide_limit();
    let (cmd, _) = deploy::feedforward(&net, &d, &[free, free]).unwrap();
    // The raw commands keep θ̈d; the processed ones differ from it.
    let raw = deploy::commands_raw(&net, &mut net.workspace(), &d).unwrap();
    assert_eq!(raw.acc, d.acc);
    assert_ne!(cmd.acc, d.acc);
    let corr = |t: usize, j: usize| cmd.vel[(t, j)] - d.vel[(t, j)];
    for j in 0..2 {
        for t in 1..t_len - 1 {
            let want = d.acc[(t, j)] + (corr(t + 1, j) - corr(t - 1, j)) / (2.0 * DT);
            assert!((cmd.acc[(t, j)] - want).abs() < 1e-9, "joint {j}, t {t}");
        }
        // The goal's command is the desired goal, so its acceleration brakes the last
        // correction away: θ̈d − c(T − 2)/dt.
        let last = d.acc[(t_len - 1, j)] - corr(t_len - 2, j) / DT;
        assert!((cmd.acc[(t_len - 1, j)] - last).abs() < 1e-9);
    }
    // An acceleration limit below what the rule asks for clamps, and is counted.
    let peak = cmd.acc.iter().fold(0.0_f64, |m, a| m.max(a.abs()));
    let tight = JointLimit {
        acceleration: Some(0.5 * peak),
        ..free
    };
    let (clamped, report) = deploy::feedforward(&net, &d, &[tight, tight]).unwrap();
    assert!(clamped.acc.iter().all(|a| a.abs() <= 0.5 * peak));
    assert!(report.acc_clamped.iter().sum::<usize>() > 0);
}
