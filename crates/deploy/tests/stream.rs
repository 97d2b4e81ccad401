//! The streaming stepper: feed-forward's commands without its filter (from the batch path's
//! public steps), the same clamp rule, restart from rest, typed faults, and no allocation in a
//! step (`allocation-counter`'s global allocator, which counts per thread).

use deploy::window::window;
use deploy::{
    advance_correction, blend_goal, clamp, clamp_command, commands_raw, feedforward, fill_window,
    match_acceleration, testing, Arch, DeployError, GoalBlend, ModelFile, Net, Sample, StepFault,
    Stepper,
};
use nalgebra::DMatrix;
use robot::JointLimit;
use traj::Trajectory;

/// Allocations (reallocations included) made by `f` on this thread.
fn allocations(f: impl FnOnce()) -> u64 {
    allocation_counter::measure(f).count_total
}

/// A smooth desired trajectory of `t_len` points over 7 joints, swinging by `amp` rad.
fn desired(t_len: usize, amp: f64) -> Trajectory {
    let s = |t: usize, j: usize| 0.25 * t as f64 + 0.7 * j as f64;
    let w = 0.25 / 0.05;
    Trajectory {
        dt: 0.05,
        joints: (0..7).map(|j| format!("j{j}")).collect(),
        pos: DMatrix::from_fn(t_len, 7, |t, j| amp * s(t, j).sin()),
        vel: DMatrix::from_fn(t_len, 7, |t, j| amp * w * s(t, j).cos()),
        acc: DMatrix::from_fn(t_len, 7, |t, j| -amp * w * w * s(t, j).sin()),
    }
}

/// The stream's windows for `s` over `d`: the points t … t + k + D, each past the end
/// repeating the final point, for t = 0 … `ticks` − 1.
fn windows(s: &Stepper, d: &Trajectory, ticks: usize) -> Vec<Vec<f64>> {
    (0..ticks)
        .map(|t| {
            let mut w = vec![0.0; s.window_len()];
            s.window_of(d, t, &mut w).unwrap();
            w
        })
        .collect()
}

/// `m` with a lead of `lead_s`, a goal blend of at least 0.6 s (the test trajectories end
/// moving) and a tight acceleration limit, so every clamp path runs.
fn with_lead(mut m: ModelFile, lead_s: f64) -> ModelFile {
    m.lead_s = lead_s;
    m.robot.goal_blend.min_s = 0.6;
    for l in &mut m.robot.limits {
        l.acceleration = Some(40.0);
    }
    m
}

/// The batch path without its filter, from its public steps: raw commands, the lead, the
/// goal blend (when `blend`), the matching acceleration; not yet clamped.
fn unfiltered(net: &Net, d: &Trajectory, blend: bool) -> Trajectory {
    let mut c = commands_raw(net, &mut net.workspace(), d).unwrap();
    advance_correction(&mut c, d, net.lead_s() / net.dt());
    if blend {
        blend_goal(&mut c, d, net.goal_blend());
    }
    match_acceleration(&mut c, d);
    c
}

/// Rows 1 … T − 1 of `c`: the commands a stream sends (row 0 is the desired first point).
fn sent(c: &Trajectory) -> Trajectory {
    let rows = c.len() - 1;
    Trajectory {
        pos: c.pos.rows(1, rows).into_owned(),
        vel: c.vel.rows(1, rows).into_owned(),
        acc: c.acc.rows(1, rows).into_owned(),
        ..c.clone()
    }
}

/// Asserts that the streamed command `cmd` is row `t` of `want`, bit for bit.
fn assert_row(cmd: &[f64], want: &Trajectory, t: usize, what: &str) {
    let n = want.dof();
    for j in 0..n {
        for (k, m) in [&want.pos, &want.vel, &want.acc].into_iter().enumerate() {
            assert_eq!(
                cmd[k * n + j].to_bits(),
                m[(t, j)].to_bits(),
                "{what}: row {t}, part {k}, joint {j}: {} against {}",
                cmd[k * n + j],
                m[(t, j)]
            );
        }
    }
}

/// With the end set, the stream gives feed-forward's commands without the filter, bit for bit,
/// for leads of none, a whole sample and fractions of two, then the goal held; it restarts
/// from rest, and counts every clamp as the batch clamp does.
#[test]
fn with_the_end_set_streamed_commands_are_the_unfiltered_batch_commands() {
    // Swings past the ±2 rad bounds and the 1.5 rad/s limit, so some commands are clamped.
    let d = desired(60, 2.1);
    let decel = GoalBlend::decel_s(&d);
    for (lead_s, delay) in [(0.0, 1), (0.05, 2), (0.0625, 3), (0.075, 3)] {
        let m = with_lead(testing::model(Arch::FinDwh, 7, 3), lead_s);
        let net = Net::new(&m).unwrap();
        assert!(
            net.goal_blend().samples(&d) >= 5,
            "the blend should span samples"
        );
        let mut want = unfiltered(&net, &d, true);
        let report = clamp(&mut sent(&want), &m.robot.limits).unwrap();
        clamp(&mut want, &m.robot.limits).unwrap();
        let mut goal = d.clone();
        clamp(&mut goal, &m.robot.limits).unwrap();
        let mut s = Stepper::from_model(&m).unwrap();
        assert_eq!(
            (s.delay(), s.points(), s.command_len()),
            (delay, delay + 2, 21)
        );
        // Row-major velocities, as a caller holding plain arrays has them.
        let vel: Vec<f64> = (0..d.len())
            .flat_map(|t| d.vel.row(t).iter().copied().collect::<Vec<f64>>())
            .collect();
        for pass in 0..2 {
            s.reset();
            if pass == 0 {
                s.set_end(d.len(), decel).unwrap();
            } else {
                // The same end, measured from the velocities alone.
                s.set_end_for(&vel).unwrap();
            }
            let mut r = None;
            for (t, w) in windows(&s, &d, d.len() + 2).iter().enumerate() {
                let mut cmd = [0.0; 21];
                s.step(w, &mut cmd).unwrap();
                let row = (t + 1).min(d.len() - 1);
                let what = format!("lead {lead_s} s, pass {pass}");
                if t + 1 < d.len() {
                    assert_row(&cmd, &want, row, &what);
                    r = Some(s.report());
                } else {
                    // After the end: the goal, held (clamped: this one moves at the end).
                    assert_row(&cmd, &goal, row, &what);
                }
            }
            let r = r.unwrap();
            assert_eq!(
                (&r.pos_clamped, &r.vel_clamped, &r.acc_clamped),
                (
                    &report.pos_clamped,
                    &report.vel_clamped,
                    &report.acc_clamped
                ),
                "lead {lead_s} s"
            );
            assert_eq!((r.filter_window, r.checked), (0, true));
        }
        let parts = [
            &report.pos_clamped,
            &report.vel_clamped,
            &report.acc_clamped,
        ];
        assert!(
            parts.iter().all(|p| p.iter().sum::<usize>() > 0),
            "the test should clamp every part: {report:?}"
        );
    }
}

/// A command tail of H samples: batch returns T + H commands, those of the same model without
/// a tail for the desired trajectory held H points past its end, the last one the goal; a
/// stream with its end set for the T desired points sends the same T + H commands, bit for bit
/// (unfiltered, as always).
#[test]
fn a_command_tail_extends_batch_and_stream_alike() {
    let d = desired(60, 0.5);
    let h = 5;
    let plain = with_lead(testing::model(Arch::FinDwh, 7, 3), 0.05);
    let mut m = plain.clone();
    m.robot.goal_blend.tail_s = h as f64 * d.dt;
    let (net, net0) = (Net::new(&m).unwrap(), Net::new(&plain).unwrap());
    let held = d.held(h);
    let limits = &m.robot.limits;
    let (c, _) = feedforward(&net, &d, limits).unwrap();
    assert_eq!(c.len(), d.len() + h);
    assert_eq!(c, feedforward(&net0, &held, limits).unwrap().0);
    let end = c.len() - 1;
    assert_eq!(
        c.pos.row(end),
        d.pos.row(d.len() - 1),
        "it ends on the goal"
    );
    let untailed = feedforward(&net0, &d, limits).unwrap().0;
    assert_ne!(
        c.pos.rows(0, d.len()),
        untailed.pos,
        "the blend moves with the tail"
    );
    let mut want = unfiltered(&net0, &held, true);
    clamp(&mut want, limits).unwrap();
    let mut s = Stepper::from_model(&m).unwrap();
    assert_eq!(s.tail(), h);
    s.set_end(d.len(), GoalBlend::decel_s(&d)).unwrap();
    for (t, w) in windows(&s, &d, d.len() + h - 1).iter().enumerate() {
        let mut cmd = [0.0; 21];
        s.step(w, &mut cmd).unwrap();
        assert_row(&cmd, &want, t + 1, "tail");
    }
}

/// Without the end, the stream cannot blend, and its lead reads the model's commands for the
/// repeated final point: until both matter, its commands are the batch ones without filter
/// and blend.
#[test]
fn without_the_end_streamed_commands_are_the_unblended_batch_commands() {
    let d = desired(60, 1.0);
    let m = with_lead(testing::model(Arch::Dwh, 7, 4), 0.0625);
    let net = Net::new(&m).unwrap();
    let mut want = unfiltered(&net, &d, false);
    clamp(&mut want, &m.robot.limits).unwrap();
    let mut s = Stepper::from_model(&m).unwrap();
    let mut cmd = [0.0; 21];
    // The command for t + 1 reads the correction at t + 2 + ⌈lead⌉ = t + 5.
    for (t, w) in windows(&s, &d, d.len() - 5).iter().enumerate() {
        s.step(w, &mut cmd).unwrap();
        assert_row(&cmd, &want, t + 1, "no end");
    }
}

#[test]
fn a_late_or_meaningless_end_is_refused_and_changes_nothing() {
    let d = desired(40, 1.0);
    let m = with_lead(testing::model(Arch::FinDwh, 7, 2), 0.075);
    let mut s = Stepper::from_model(&m).unwrap();
    for (t_len, decel) in [(1, 1.0), (40, f64::NAN), (40, -0.1), (40, f64::INFINITY)] {
        assert!(matches!(
            s.set_end(t_len, decel),
            Err(StepFault::End { .. })
        ));
    }
    let w = windows(&s, &d, 40);
    let mut cmd = [0.0; 21];
    for w in &w[..30] {
        s.step(w, &mut cmd).unwrap();
    }
    // 30 ticks computed the commands up to point 31: an end at 40 with a blend of 1.5 s (the
    // rule's longest, for a deceleration of 3 s) is too late; one of 0.4 s would not be.
    let e = s.set_end(40, 3.0).unwrap_err();
    assert_eq!(
        e.to_string(),
        "stream end refused: too late: commands the end changes were already computed"
    );
    // Refused, it was not kept: the stream goes on as one without an end.
    let mut again = Stepper::from_model(&m).unwrap();
    let mut other = [0.0; 21];
    for w in &w[..31] {
        again.step(w, &mut other).unwrap();
    }
    s.step(&w[30], &mut cmd).unwrap();
    assert_eq!(cmd, other);
}

/// `feedforward` with tight limits equals `feedforward` with none, clamped point by point by
/// `clamp_command`: the stream and the batch apply one rule.
#[test]
fn the_clamp_rule_is_feedforwards() {
    let m = testing::model(Arch::Dwh, 7, 5);
    let net = Net::new(&m).unwrap();
    let d = desired(50, 1.0);
    let free = JointLimit {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
        velocity: f64::INFINITY,
        effort: 1.0,
        acceleration: None,
    };
    let tight: Vec<JointLimit> = (0..7)
        .map(|j| JointLimit {
            lower: -0.6 - 0.05 * j as f64,
            upper: 0.5 + 0.05 * j as f64,
            velocity: 3.0,
            ..free
        })
        .collect();
    let (loose, _) = feedforward(&net, &d, &[free; 7]).unwrap();
    let (clamped, report) = feedforward(&net, &d, &tight).unwrap();
    let (mut pc, mut vc) = (vec![0; 7], vec![0; 7]);
    for (j, l) in tight.iter().enumerate() {
        for t in 0..d.len() {
            let (mut p, mut v) = (loose.pos[(t, j)], loose.vel[(t, j)]);
            let (a, b) = clamp_command(l, &mut p, &mut v);
            pc[j] += usize::from(a);
            vc[j] += usize::from(b);
            assert_eq!(
                p.to_bits(),
                clamped.pos[(t, j)].to_bits(),
                "t {t} joint {j}"
            );
            assert_eq!(
                v.to_bits(),
                clamped.vel[(t, j)].to_bits(),
                "t {t} joint {j}"
            );
        }
    }
    assert!(report.total() > 0, "the test should clamp");
    assert_eq!((pc, vc), (report.pos_clamped, report.vel_clamped));
}

/// The rule itself, on seeded random points against its statement: inside stays, the position
/// ends in [lower, upper], |velocity| ≤ limit, and no velocity points out of a bound it sits on.
#[test]
fn clamp_command_keeps_commands_inside_the_limits() {
    let mut z = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        z ^= z << 13;
        z ^= z >> 7;
        z ^= z << 17;
        (z >> 11) as f64 / (1u64 << 53) as f64 * 8.0 - 4.0
    };
    let l = JointLimit {
        lower: -1.5,
        upper: 2.0,
        velocity: 1.2,
        effort: 1.0,
        acceleration: None,
    };
    let cases = std::env::var("FORESIGHT_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5000);
    for k in 0..cases {
        // Every fourth case sits exactly on a bound.
        let (p0, v0) = match k % 4 {
            0 => (l.upper, next()),
            1 => (l.lower, next()),
            _ => (next(), next()),
        };
        let (mut p, mut v) = (p0, v0);
        let (pc, vc) = clamp_command(&l, &mut p, &mut v);
        assert!(
            (l.lower..=l.upper).contains(&p) && v.abs() <= l.velocity,
            "{p0} {v0}"
        );
        assert!(
            !((p == l.upper && v > 0.0) || (p == l.lower && v < 0.0)),
            "{p0} {v0}"
        );
        let inside = (l.lower..=l.upper).contains(&p0);
        assert_eq!(pc, !inside, "{p0}");
        assert_eq!(p, p0.clamp(l.lower, l.upper));
        if !vc {
            assert_eq!(v, v0);
        }
        let outward = (p0 >= l.upper && v0 > 0.0) || (p0 <= l.lower && v0 < 0.0);
        assert_eq!(vc, outward || v0.abs() > l.velocity, "{p0} {v0}");
    }
}

#[test]
fn a_step_never_allocates_even_when_it_fails() {
    let m = with_lead(testing::model(Arch::FinDwh, 7, 7), 0.0625);
    let mut s = Stepper::from_model(&m).unwrap();
    let d = desired(80, 2.1);
    let w = windows(&s, &d, 80);
    let mut bad = w[3].clone();
    bad[5] = f64::NAN;
    let mut cmd = [0.0; 21];
    let row = |m: &DMatrix<f64>, t: usize| m.row(t).iter().copied().collect::<Vec<f64>>();
    let rows: Vec<[Vec<f64>; 3]> = (4..4 + s.points())
        .map(|t| [row(&d.pos, t), row(&d.vel, t), row(&d.acc, t)])
        .collect();
    let points: Vec<Sample> = rows
        .iter()
        .map(|[pos, vel, acc]| Sample { pos, vel, acc })
        .collect();
    let mut short = points.clone();
    short[1].pos = &rows[1][0][..6];
    let mut faults = Vec::with_capacity(4);
    let mut clamped = 0;
    let n = allocations(|| {
        for _ in 0..3 {
            s.reset();
            s.set_end(80, 0.5).unwrap();
            for w in &w {
                clamped += s.step(w, &mut cmd).map_or(0, |c| c.total());
            }
            clamped += s.step_samples(&points, &mut cmd).unwrap().total();
        }
        faults.push(s.step(&bad, &mut cmd).unwrap_err());
        faults.push(s.step(&w[0][..41], &mut cmd).unwrap_err());
        faults.push(s.step_samples(&short, &mut cmd).unwrap_err());
        faults.push(s.set_end(1, 0.5).unwrap_err());
    });
    assert_eq!(n, 0, "allocator calls during streaming");
    // The counter does see allocations.
    assert!(allocations(|| drop(std::hint::black_box(vec![1u8; 10]))) >= 1);
    assert!(clamped > 0, "the clamping path ran");
    assert_eq!(
        faults,
        [
            StepFault::NonFinite {
                output: false,
                row: 0,
                col: 5
            },
            StepFault::Length {
                window: 41,
                out: 21,
                need_window: 105,
                need_out: 21
            },
            StepFault::Joints { got: 6, need: 7 },
            StepFault::End {
                why: "a trajectory of fewer than 2 points has no command to send"
            },
        ]
    );
    // The faults convert into the errors the CLI prints.
    let e: DeployError = faults[0].into();
    assert_eq!(
        e.to_string(),
        "non-finite value in input window at row 0, column 5"
    );
}

#[test]
fn fill_window_lays_out_the_training_window() {
    let d = desired(3, 1.0);
    let row = |m: &DMatrix<f64>, t: usize| m.row(t).iter().copied().collect::<Vec<f64>>();
    let (p0, v0, a0) = (row(&d.pos, 1), row(&d.vel, 1), row(&d.acc, 1));
    let (p1, v1, a1) = (row(&d.pos, 2), row(&d.vel, 2), row(&d.acc, 2));
    let mut w = vec![0.0; 42];
    let sample = |pos, vel, acc| Sample { pos, vel, acc };
    fill_window(&[sample(&p0, &v0, &a0), sample(&p1, &v1, &a1)], &mut w).unwrap();
    let mut want = vec![0.0; 42];
    window(&d.pos, &d.vel, &d.acc, d.len(), 1, 1, &mut want);
    assert_eq!(w, want);
}

#[test]
fn forward_models_and_wrong_limits_are_refused() {
    let fin = testing::model(Arch::Fin, 7, 1);
    assert!(matches!(
        Stepper::from_model(&fin),
        Err(DeployError::ForwardModel { .. })
    ));
    let m = testing::model(Arch::Fc, 7, 1);
    let e = Stepper::new(Net::new(&m).unwrap(), m.robot.limits[..6].to_vec()).unwrap_err();
    assert_eq!(e.to_string(), "data: 6 joint limits for 7 joints");
}

/// `window_of` lays out the points t … t + k + D of a whole trajectory as `fill_window` does,
/// the final point repeated past the end, and refuses a wrong window or joint count.
#[test]
fn window_of_a_trajectory_is_the_points_from_t_padded_at_the_end() {
    let m = with_lead(testing::model(Arch::FinDwh, 7, 2), 0.0625);
    let s = Stepper::from_model(&m).unwrap();
    let d = desired(6, 1.0);
    let row = |m: &DMatrix<f64>, t: usize| m.row(t).iter().copied().collect::<Vec<f64>>();
    for t in [0, 3, 5] {
        let rows: Vec<[Vec<f64>; 3]> = (t..t + s.points())
            .map(|p| p.min(5))
            .map(|p| [row(&d.pos, p), row(&d.vel, p), row(&d.acc, p)])
            .collect();
        let points: Vec<Sample> = rows
            .iter()
            .map(|[pos, vel, acc]| Sample { pos, vel, acc })
            .collect();
        let (mut got, mut want) = (vec![0.0; s.window_len()], vec![0.0; s.window_len()]);
        s.window_of(&d, t, &mut got).unwrap();
        fill_window(&points, &mut want).unwrap();
        assert_eq!(got, want, "t {t}");
    }
    let mut short = vec![0.0; s.window_len() - 21];
    assert_eq!(
        s.window_of(&d, 0, &mut short),
        Err(StepFault::Points {
            got: 4,
            values: 105
        })
    );
    let mut two = d.clone();
    two.joints.truncate(2);
    assert_eq!(
        s.window_of(&two, 0, &mut vec![0.0; 105]),
        Err(StepFault::Joints { got: 2, need: 7 })
    );
}
