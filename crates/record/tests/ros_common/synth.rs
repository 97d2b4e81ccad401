//! Synthetic arm logs with analytic content, for the import tests.
//!
//! Desired motion of joint `j`: θd(t) = c_j + a_j (1 − cos(π t / T)) on [0, T], held after;
//! the arm follows it `LAG` late: θa(t) = θd(t − LAG). Both have closed-form derivatives, so
//! an import can be checked against the analytic values and the interpolation error bound.

use record::import::Arm;
use record::ros::{
    Duration, Header, JointState, JointTrajectory, JointTrajectoryPoint, Message, Time,
};
use robot::JointLimit;

pub const T0: i64 = 1_700_000_000_000_000_000;
pub const LAG: f64 = 0.02;
/// The feedback starts this long before the first command (ns).
pub const LEAD_NS: i64 = 100_000_000;

pub fn joints() -> Vec<String> {
    (1..=3).map(|i| format!("arm_joint_{i}")).collect()
}

pub fn limit(velocity: f64) -> JointLimit {
    serde_json::from_value(serde_json::json!({
        "lower": -3.0, "upper": 3.0, "velocity": velocity, "effort": 50.0
    }))
    .unwrap()
}

pub fn arm() -> Arm {
    Arm {
        robot: "test_arm".into(),
        joints: joints(),
        limits: vec![limit(2.0); 3],
        record_hz: 20.0,
    }
}

/// One motion: duration `t` (s), amplitudes and offsets per joint.
#[derive(Clone, Copy, Debug)]
pub struct Motion {
    pub t: f64,
    pub a: [f64; 3],
    pub c: [f64; 3],
}

impl Motion {
    pub fn new(t: f64, k: f64) -> Self {
        Self {
            t,
            a: [0.3 * k, -0.2 * k, 0.25 * k],
            c: [0.1, -0.4, 0.7],
        }
    }

    /// `motions` made continuous: each starts where the one before ends.
    pub fn chain(mut motions: Vec<Motion>) -> Vec<Motion> {
        for i in 1..motions.len() {
            let prev = motions[i - 1];
            motions[i].c = std::array::from_fn(|j| prev.c[j] + 2.0 * prev.a[j]);
        }
        motions
    }

    /// θ, θ̇, θ̈, θ⃛ of the desired motion at `t` (s from its start).
    pub fn desired(&self, j: usize, t: f64) -> [f64; 4] {
        let w = std::f64::consts::PI / self.t;
        let a = self.a[j];
        if t <= 0.0 {
            return [self.c[j], 0.0, 0.0, 0.0];
        }
        if t >= self.t {
            return [self.c[j] + 2.0 * a, 0.0, 0.0, 0.0];
        }
        let (s, c) = (w * t).sin_cos();
        [
            self.c[j] + a * (1.0 - c),
            a * w * s,
            a * w * w * c,
            -a * w * w * w * s,
        ]
    }

    /// The arm: the desired motion `LAG` late.
    pub fn achieved(&self, j: usize, t: f64) -> [f64; 4] {
        self.desired(j, t - LAG)
    }
}

pub fn header(t_ns: i64) -> Header {
    Header {
        seq: 0,
        stamp: Time::from_nanos(t_ns),
        frame_id: String::new(),
    }
}

/// The command of `m` starting at `t0_ns`: points every 50 ms with θ, θ̇, θ̈, joints in the
/// order `order` (indices into [`joints`]) plus `extra` joints.
pub fn command(m: &Motion, t0_ns: i64, order: &[usize], extra: &[&str]) -> JointTrajectory {
    let n_pts = (m.t / 0.05).round() as usize + 1;
    let mut names: Vec<String> = order.iter().map(|&j| joints()[j].clone()).collect();
    names.extend(extra.iter().map(|s| s.to_string()));
    let points = (0..n_pts)
        .map(|k| {
            let t = k as f64 * 0.05;
            let v = |c: usize| {
                let mut out: Vec<f64> = order.iter().map(|&j| m.desired(j, t)[c]).collect();
                out.extend(extra.iter().map(|_| 9.0));
                out
            };
            JointTrajectoryPoint {
                positions: v(0),
                velocities: v(1),
                accelerations: v(2),
                effort: vec![],
                time_from_start: Duration::from_nanos(k as i64 * 50_000_000),
            }
        })
        .collect();
    JointTrajectory {
        header: header(t0_ns),
        joint_names: names,
        points,
    }
}

/// JointState at `t_ns` for motion `m` started at `t0_ns`, joints rotated by `rot` with an
/// extra joint, velocities if `vel`.
pub fn joint_state(m: &Motion, t0_ns: i64, t_ns: i64, rot: usize, vel: bool) -> JointState {
    let t = (t_ns - t0_ns) as f64 * 1e-9;
    let mut order: Vec<usize> = (0..3).collect();
    order.rotate_left(rot % 3);
    let mut name: Vec<String> = order.iter().map(|&j| joints()[j].clone()).collect();
    name.insert(rot % 4, "head_pan".into());
    let value = |c: usize| -> Vec<f64> {
        let mut v: Vec<f64> = order.iter().map(|&j| m.achieved(j, t)[c]).collect();
        v.insert(rot % 4, 0.5);
        v
    };
    JointState {
        header: header(t_ns),
        name,
        position: value(0),
        velocity: if vel { value(1) } else { vec![] },
        effort: vec![],
    }
}

/// A log of `motions` back to back (each `hold_s` after the previous one's end), with
/// JointState every `period_ns` from `LEAD_NS - offset_ns` before the first start.
pub struct Log {
    pub messages: Vec<Message>,
    pub starts: Vec<i64>,
}

pub fn log(motions: &[Motion], hold_s: f64, period_ns: i64, offset_ns: i64, vel: bool) -> Log {
    let mut starts = Vec::new();
    let mut t = T0;
    for m in motions {
        starts.push(t);
        t += ((m.t + hold_s) * 1e9).round() as i64;
    }
    let end = t;
    let mut messages = Vec::new();
    for (i, (m, &s)) in motions.iter().zip(&starts).enumerate() {
        let order = [[0, 1, 2], [2, 0, 1], [1, 2, 0]][i % 3];
        let cmd = command(m, s, &order, &["gripper"]);
        messages.push(Message::new("/cmd", s as u64, cmd));
    }
    let mut k = 0;
    loop {
        let t = T0 - LEAD_NS + offset_ns + k * period_ns;
        if t >= end {
            break;
        }
        let i = starts.iter().rposition(|&s| s <= t).unwrap_or(0);
        let js = joint_state(&motions[i], starts[i], t, k as usize, vel);
        messages.push(Message::new("/joint_states", t as u64 + 300_000, js));
        k += 1;
    }
    messages.sort_by_key(|m| m.log_time_ns);
    Log { messages, starts }
}
