//! The streaming stepper: the same commands as `commands_raw` then the same clamp rule as
//! `feedforward`, restart from rest, typed faults, and no allocation in a step (`allocation-counter`'s
//! global allocator, which counts per thread).

use deploy::window::window;
use deploy::{
    clamp_command, commands_raw, feedforward, fill_window, testing, Arch, Clamped, DeployError,
    Net, Sample, StepFault, Stepper,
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

fn windows(d: &Trajectory) -> Vec<Vec<f64>> {
    (0..d.len() - 1)
        .map(|t| {
            let mut w = vec![0.0; 42];
            window(&d.pos, &d.vel, &d.acc, d.len(), t, 1, &mut w);
            w
        })
        .collect()
}

#[test]
fn streamed_commands_are_the_raw_commands_clamped_and_restart_from_rest() {
    let m = testing::model(Arch::FinDwh, 7, 3);
    let net = Net::new(&m).unwrap();
    // Swings past the ±2 rad bounds and the 1.5 rad/s limit, so some commands are clamped.
    let d = desired(60, 2.1);
    let raw = commands_raw(&net, &mut net.workspace(), &d).unwrap();
    let mut s = Stepper::from_model(&m).unwrap();
    let mut clamps = (0, 0);
    for pass in 0..2 {
        s.reset();
        for (t, w) in windows(&d).iter().enumerate() {
            let mut cmd = [0.0; 14];
            let c = s.step(w, &mut cmd).unwrap();
            let mut want = Clamped::default();
            for (j, l) in m.robot.limits.iter().enumerate() {
                let (mut p, mut v) = (raw.pos[(t + 1, j)], raw.vel[(t + 1, j)]);
                let (pc, vc) = clamp_command(l, &mut p, &mut v);
                want.pos += usize::from(pc);
                want.vel += usize::from(vc);
                assert_eq!(cmd[j].to_bits(), p.to_bits(), "pass {pass} t {t} pos {j}");
                assert_eq!(
                    cmd[7 + j].to_bits(),
                    v.to_bits(),
                    "pass {pass} t {t} vel {j}"
                );
            }
            assert_eq!(c, want, "pass {pass} t {t}");
            clamps.0 += c.pos;
            clamps.1 += c.vel;
        }
        let r = s.report();
        assert_eq!(r.pos_clamped.iter().sum::<usize>() * (pass + 1), clamps.0);
        assert_eq!(r.vel_clamped.iter().sum::<usize>() * (pass + 1), clamps.1);
        assert_eq!((r.filter_window, r.checked), (0, true));
    }
    assert!(
        clamps.0 > 0 && clamps.1 > 0,
        "the test should clamp: {clamps:?}"
    );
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
    let m = testing::model(Arch::FinDwh, 7, 7);
    let mut s = Stepper::from_model(&m).unwrap();
    let d = desired(80, 2.1);
    let w = windows(&d);
    let mut bad = w[3].clone();
    bad[5] = f64::NAN;
    let mut cmd = [0.0; 14];
    let (pos, vel, acc) = (d.pos.row(4), d.vel.row(4), d.acc.row(4));
    let (p1, v1, a1): (Vec<f64>, Vec<f64>, Vec<f64>) = (
        d.pos.row(5).iter().copied().collect(),
        d.vel.row(5).iter().copied().collect(),
        d.acc.row(5).iter().copied().collect(),
    );
    let (p0, v0, a0): (Vec<f64>, Vec<f64>, Vec<f64>) = (
        pos.iter().copied().collect(),
        vel.iter().copied().collect(),
        acc.iter().copied().collect(),
    );
    let now = Sample {
        pos: &p0,
        vel: &v0,
        acc: &a0,
    };
    let next = Sample {
        pos: &p1,
        vel: &v1,
        acc: &a1,
    };
    let short = Sample {
        pos: &p1[..6],
        ..next
    };
    let mut faults = Vec::with_capacity(3);
    let mut clamped = 0;
    let n = allocations(|| {
        for _ in 0..3 {
            s.reset();
            for w in &w {
                clamped += s.step(w, &mut cmd).map_or(0, |c| c.total());
            }
            clamped += s.step_samples(&[now, next], &mut cmd).unwrap().total();
        }
        faults.push(s.step(&bad, &mut cmd).unwrap_err());
        faults.push(s.step(&w[0][..41], &mut cmd).unwrap_err());
        faults.push(s.step_samples(&[now, short], &mut cmd).unwrap_err());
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
                out: 14,
                need_window: 42,
                need_out: 14
            },
            StepFault::Joints { got: 6, need: 7 },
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
