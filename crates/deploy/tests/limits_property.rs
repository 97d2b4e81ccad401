//! Property: whatever the desired trajectory, a command from `deploy::feedforward` never leaves
//! the joint limits. For seeded random models of every inverse architecture (ordinary and
//! wild weights) and random limits (some joints unbounded, some with an acceleration limit),
//! desired trajectories with wild values, steps, huge velocities and all lengths give either a
//! typed error or commands whose every position lies in [lower, upper], every |velocity| is at
//! most the velocity limit, every |acceleration| at most the acceleration limit where there is
//! one, and every value is finite. A forward model (FIN) is always refused.
//!
//! The raw output (`commands_raw`, not clamped) passes `check_limits` exactly when it lies
//! within the limits by the same test, and a refusal names a value that is outside them.

mod common;
#[path = "../../../tests/fuzz/mod.rs"]
mod fuzz;

use deploy::{check_limits, commands_raw, feedforward, Arch, DeployError, Net};
use fuzz::Rng;
use robot::JointLimit;
use traj::Trajectory;

const JOINTS: usize = 3;

/// Random models: two per architecture with ordinary weights (±0.3), one with wild ones (±4).
fn nets() -> Vec<Net> {
    let mut rng = Rng::new(5);
    let limits = vec![common::limit(-1.0, 1.0, 1.0, None); JOINTS];
    let mut out = Vec::new();
    for arch in Arch::ALL {
        for weight in [0.3, 0.3, 4.0] {
            let m = common::model(arch, &limits, weight, &mut rng);
            out.push(Net::new(&m).expect("a random model builds"));
        }
    }
    out
}

/// Random limits: bounds around zero (or unbounded), velocity limits from 0.01 to 10 rad/s,
/// and an acceleration limit on some joints.
fn limits(rng: &mut Rng) -> Vec<JointLimit> {
    (0..JOINTS)
        .map(|_| {
            let (lower, upper) = if rng.chance(0.15) {
                (f64::NEG_INFINITY, f64::INFINITY)
            } else {
                let lo = rng.range(-3.0, 0.5);
                (lo, lo + rng.range(0.0, 3.0))
            };
            let velocity = 10f64.powf(rng.range(-2.0, 1.0));
            let acc = rng.chance(0.5).then(|| 10f64.powf(rng.range(-1.0, 2.0)));
            common::limit(lower, upper, velocity, acc)
        })
        .collect()
}

/// One value of a wild signal: mostly moderate, sometimes huge, tiny or exactly on an edge.
fn wild(rng: &mut Rng, scale: f64) -> f64 {
    match rng.below(10) {
        0 => rng.range(-1.0, 1.0) * 10f64.powf(rng.range(0.0, 300.0)),
        1 => *rng.pick(&[0.0, -0.0, 1e-310, f64::MAX, f64::MIN, 3e38, -3e38]),
        _ => rng.range(-scale, scale),
    }
}

/// A desired trajectory of 1 to 120 samples: smooth, stepped or wild per joint.
fn desired(rng: &mut Rng) -> Trajectory {
    let len = if rng.chance(0.1) {
        1 + rng.below(4)
    } else {
        1 + rng.below(120)
    };
    let joints = (0..JOINTS).map(|j| format!("j{j}")).collect();
    let mut d = Trajectory::zeros(0.05, joints, len);
    for j in 0..JOINTS {
        let kind = rng.below(4);
        let scale = 10f64.powf(rng.range(-1.0, 3.0));
        let (w, phase, step_at) = (rng.range(0.1, 5.0), rng.range(0.0, 6.0), rng.below(len));
        for t in 0..len {
            let s = 0.05 * t as f64;
            let (p, v, a) = match kind {
                0 => (
                    scale * (w * s + phase).sin(),
                    scale * w * (w * s + phase).cos(),
                    -scale * w * w * (w * s + phase).sin(),
                ),
                1 => {
                    let p = if t < step_at { -scale } else { scale };
                    (p, if t == step_at { 1e6 } else { 0.0 }, 0.0)
                }
                2 => (wild(rng, scale), wild(rng, 1e4), wild(rng, 1e6)),
                _ => (scale, 0.0, 0.0),
            };
            d.pos[(t, j)] = p;
            d.vel[(t, j)] = v;
            d.acc[(t, j)] = a;
        }
    }
    d
}

fn within(cmd: &Trajectory, limits: &[JointLimit]) {
    if let Some(why) = outside(cmd, limits) {
        panic!("{why}");
    }
}

/// The velocities (rad/s) `l` allows at position `p` (rad), written out here rather than taken
/// from `deploy::velocity_bounds`: ±velocity, and none pointing further out of a bound the
/// position sits on or lies beyond.
fn vel_bounds(l: &JointLimit, p: f64) -> (f64, f64) {
    let lo = if p <= l.lower { 0.0 } else { -l.velocity };
    let hi = if p >= l.upper { 0.0 } else { l.velocity };
    (lo, hi)
}

/// The first value of `cmd` outside `limits` (or not finite), described; `None` when all lie
/// within them.
fn outside(cmd: &Trajectory, limits: &[JointLimit]) -> Option<String> {
    for (j, l) in limits.iter().enumerate() {
        for t in 0..cmd.len() {
            let (p, v, a) = (cmd.pos[(t, j)], cmd.vel[(t, j)], cmd.acc[(t, j)]);
            let acc_ok = l.acceleration.is_none_or(|amax| a.abs() <= amax);
            let ok = p.is_finite() && v.is_finite() && a.is_finite();
            let (v_lo, v_hi) = vel_bounds(l, p);
            let vel_ok = v >= v_lo && v <= v_hi;
            if !(ok && p >= l.lower && p <= l.upper && vel_ok && acc_ok) {
                return Some(format!(
                    "sample {t}, joint {j}: pos {p}, vel {v}, acc {a} (limit {l:?})"
                ));
            }
        }
    }
    None
}

#[test]
fn no_command_leaves_the_limits_whatever_the_desired_input() {
    let nets = nets();
    let s = fuzz::run(
        "feed-forward limits",
        2000,
        nets.as_slice(),
        |rng, nets| (rng.below(nets.len()), desired(rng), limits(rng)),
        |(k, d, l): &(usize, Trajectory, Vec<JointLimit>)| {
            let net = &nets[*k];
            match feedforward(net, d, l) {
                Ok((cmd, report)) => {
                    assert!(net.arch().is_inverse(), "a forward model gave commands");
                    assert_eq!((cmd.len(), cmd.joints.clone()), (d.len(), d.joints.clone()));
                    assert!(report.checked);
                    within(&cmd, l);
                    true
                }
                Err(DeployError::ForwardModel { .. }) => {
                    assert!(!net.arch().is_inverse());
                    false
                }
                Err(e) => {
                    assert!(net.arch().is_inverse(), "{e}");
                    false
                }
            }
        },
    );
    fuzz::assert_clean(&s);
    // Most cases must reach the limit check, or the property says little.
    assert!(s.accepted > s.cases / 2, "{s}");
}

#[test]
fn raw_commands_pass_the_limit_check_exactly_when_they_are_within_the_limits() {
    let nets = nets();
    let s = fuzz::run(
        "raw commands against the limits",
        2000,
        nets.as_slice(),
        // Half the cases get generous limits, so that raw commands within them occur too.
        |rng, nets| {
            let mut l = limits(rng);
            if rng.chance(0.5) {
                l = vec![common::limit(-1e6, 1e6, 1e8, None); JOINTS];
            }
            (rng.below(nets.len()), desired(rng), l)
        },
        |(k, d, l): &(usize, Trajectory, Vec<JointLimit>)| {
            let net = &nets[*k];
            let Ok(cmd) = commands_raw(net, &mut net.workspace(), d) else {
                return false;
            };
            match check_limits(&cmd, l) {
                Ok(()) => {
                    within(&cmd, l);
                    true
                }
                Err(DeployError::OutsideLimits {
                    joint,
                    row,
                    what,
                    value,
                    lo,
                    hi,
                }) => {
                    let j = cmd
                        .joints
                        .iter()
                        .position(|n| *n == joint)
                        .expect("a joint");
                    let m = match what {
                        "position" => &cmd.pos,
                        "velocity" => &cmd.vel,
                        _ => &cmd.acc,
                    };
                    assert_eq!(m[(row, j)].to_bits(), value.to_bits());
                    assert!(
                        !(value >= lo && value <= hi),
                        "{value} is within [{lo}, {hi}]"
                    );
                    // The bounds named are the joint's, narrowed only for an outward velocity.
                    let lim = &l[j];
                    let named = match what {
                        "position" => (lo, hi) == (lim.lower, lim.upper),
                        "velocity" => (lo, hi) == vel_bounds(lim, cmd.pos[(row, j)]),
                        _ => hi == lim.acceleration.unwrap_or(f64::INFINITY) && lo == -hi,
                    };
                    assert!(named, "{what}: [{lo}, {hi}] against {lim:?}");
                    assert!(outside(&cmd, l).is_some());
                    false
                }
                Err(e) => panic!("unexpected error {e}"),
            }
        },
    );
    fuzz::assert_clean(&s);
    // Both outcomes must occur, or the property says little.
    assert!(s.accepted > 0 && s.accepted < s.cases, "{s}");
}
