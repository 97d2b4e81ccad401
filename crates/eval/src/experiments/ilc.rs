//! The limit of feed-forward on the simulated plant: iterative learning control (ILC), run per
//! motion with repeated executions of the same motion. It needs repetitions on the arm, so it
//! cannot be deployed; it bounds what any feed-forward can achieve on that motion.
//!
//! The update is a P-type ILC with phase lead and a zero-phase Q-filter (Bristow, Tharayil &
//! Alleyne, IEEE CSM 2006): after execution k with joint position error
//! e_k(t) = θd(t) − θa,k(t) (first T achieved rows) and velocity error ė_k,
//! - u_{k+1}.pos(t) = u_k.pos(t) + γ_p Q\[e_k\](t + λ),
//! - u_{k+1}.vel(t) = u_k.vel(t) + γ_v Q\[ė_k\](t + λ),
//!
//! with the lead λ in samples, at most 30 iterations and a 15-sample Q-filter. Two laws run on
//! every motion, each from the desired trajectory, and the better command over both is kept,
//! since neither is the better one on both built-in arms:
//! - [`Law::MATCHING`]: λ = 4 (0.2 s), γ_p = 0.2, γ_v = 0.15, and the command sent carries the
//!   acceleration that matches its velocity, as deployment's does
//!   (`deploy::match_acceleration`: the arm's server feeds it to the inverse dynamics). A scan
//!   of 31 settings of γ_p 0.05–0.3, γ_v 0.05–0.25 and leads 2–5 on Baxter's 100 main motions
//!   chose it, checked on 100 motions of another evaluation seed, where it beat the law below
//!   on position, velocity and end effector (0.0046 → 0.0036 rad, 0.199 → 0.188 rad/s, 0.142
//!   → 0.108 cm);
//! - [`Law::DESIRED_ACC`]: λ = 3 (0.15 s), γ_p = 0.15, γ_v = 0.22, θ̈d passed through: the
//!   oracle before the matching acceleration, chosen by a scan of γ_p 0.1–0.8 and γ_v 0.15–1.5
//!   at 20 and 30 iterations (small gains keep the sensor noise from building up: position
//!   0.0091 → 0.0051 rad against the earlier 0.6 / 0.3). On Sawyer, whose plant lags more, it
//!   is the better one: 0.0076 rad against 0.0094 for the law above (leads 3–6 tried with the
//!   matching acceleration; BENCHMARKS.md).
//!
//! The filter was chosen on three Baxter motions of the evaluation domain (windows 7–15). The
//! error past
//! the last point held at its last value, and Q a Savitzky–Golay filter of order 2 (zero-phase,
//! so it adds no lag) that keeps sensor noise from accumulating. The first
//! command is θd itself. The update reaches the first point too: the arm rests at the first
//! command before the motion, so that point sets where it starts (with a payload the inner
//! controller cannot hold, the start sags unless it moves). The last points are blended with
//! deployment's blend of a learned command, onto a learned hold offset h_k: the updates
//! accumulate in an unblended command u_k, and the arm is sent
//! θd + w(t)·(u_k − θd) + (1 − w(t))·h_k with the learned models' per-sample share w
//! (`record::GoalBlend::kept`). After each execution h_{k+1} = h_k + γ_h (θd(T − 1) − θa,k(end)),
//! from where the arm comes to rest: each learning execution holds its final command for
//! [`IlcOptions::rest_s`] (3 s) past the end, and θa,k(end) is the last row after that hold and
//! the settle phase. So the arm rests at the goal even where holding it needs a standing
//! command offset, as the payload head's rest offset does (`deploy::payload`); where the
//! integral can hold the arm, h stays near 0. Read at the settle verdict instead (until
//! 2026-12-25), h chased the arm's passing position: on Sawyer it grew to 8–17 mrad, the
//! oracle's arm drifted out of the arrival band once counted as settled, and 20 of 20 main
//! motions rested outside it 4 s after the end (BENCHMARKS.md, session 22).
//! Before the start and the hold were learned, Baxter's oracle with 1.1 kg had 0.0139 rad
//! and 2.70 s extra time on 20 main motions; with them 0.0047 rad and 0.035 s (0.0040 rad
//! either way without the payload; BENCHMARKS.md, session 21). Positions and velocities of
//! u_k are clamped into the joint limits, each on its own, which keeps the accumulation from
//! winding up against a limit; the command sent is clamped by deployment's own rule
//! (`deploy::clamp`). Each execution uses its own noise seed (a repetition on a real arm sees
//! new noise); the command with the lowest position error over the iterations of both laws is
//! kept and then scored, like every other method, with the evaluation seed; a law stops early
//! after three iterations without a better command of its own.

use crate::EvalError;
use record::GoalBlend;
use sim::{ExecuteOptions, Mode, Simulator};
use traj::{SavGol, Trajectory};

/// One learning law of the oracle: its gains, its phase lead and the acceleration it sends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Law {
    /// Learning gain on the position error.
    pub gain_pos: f64,
    /// Learning gain on the velocity error.
    pub gain_vel: f64,
    /// Phase lead (samples).
    pub lead: usize,
    /// Whether the command sent carries the acceleration matching its velocity
    /// (`deploy::match_acceleration`), or the desired θ̈d.
    pub matching_acc: bool,
}

impl Law {
    /// γ_p 0.2, γ_v 0.15, lead 4 samples, matching acceleration: the better law on Baxter.
    pub const MATCHING: Law = Law {
        gain_pos: 0.2,
        gain_vel: 0.15,
        lead: 4,
        matching_acc: true,
    };
    /// γ_p 0.15, γ_v 0.22, lead 3 samples, θ̈d passed through: the better law on Sawyer.
    pub const DESIRED_ACC: Law = Law {
        gain_pos: 0.15,
        gain_vel: 0.22,
        lead: 3,
        matching_acc: false,
    };
}

/// Longest [`IlcOptions::rest_s`] (s).
pub const MAX_REST_S: f64 = 60.0;

/// Settings of the ILC oracle.
#[derive(Clone, Debug, PartialEq)]
pub struct IlcOptions {
    /// Executions of each motion at most, per law.
    pub iterations: usize,
    /// The laws run on each motion, each from the desired trajectory; the command with the
    /// lowest position error over all of them is kept.
    pub laws: Vec<Law>,
    /// Savitzky–Golay window of the Q-filter (samples, odd), order 2.
    pub filter_window: usize,
    /// Stop a law after this many iterations without a new lowest position error.
    pub patience: usize,
    /// Gain γ_h of the hold offset's update from the final position error (module docs).
    pub hold_gain: f64,
    /// How long each learning execution holds its final command past the end before the arm's
    /// resting position is read for the hold offset's update (s, 0 to [`MAX_REST_S`]; module
    /// docs).
    pub rest_s: f64,
}

impl Default for IlcOptions {
    fn default() -> Self {
        Self {
            iterations: 30,
            laws: vec![Law::MATCHING, Law::DESIRED_ACC],
            filter_window: 15,
            patience: 3,
            hold_gain: 0.5,
            rest_s: 3.0,
        }
    }
}

/// The ILC command for one motion: the best command found and the position error (rad) of
/// every iteration.
pub struct Learned {
    pub command: Trajectory,
    pub history: Vec<f64>,
}

/// Summed absolute joint position error per point over the first `desired.len()` samples.
fn pos_error(desired: &Trajectory, achieved: &Trajectory) -> f64 {
    let t = desired.len();
    (0..t)
        .map(|r| {
            (0..desired.dof())
                .map(|j| (desired.pos[(r, j)] - achieved.pos[(r, j)]).abs())
                .sum::<f64>()
        })
        .sum::<f64>()
        / t as f64
}

/// Runs ILC on `desired` (speed `speed` rad/s) on `sim`, each law of `opts` in turn; the n-th
/// execution over all laws gets noise seed `seed ^ (n + 1)·φ`.
pub fn learn(
    sim: &Simulator,
    desired: &Trajectory,
    speed: f64,
    seed: u64,
    opts: &IlcOptions,
) -> Result<Learned, EvalError> {
    let t_len = desired.len();
    let largest_odd = if t_len % 2 == 1 { t_len } else { t_len - 1 };
    let sg = SavGol::new(opts.filter_window.min(largest_odd).max(3), 2)?;
    let blend = sim.profile().goal_blend.samples(desired);
    let limits = sim.arm().limits();
    if !(opts.rest_s.is_finite() && (0.0..=MAX_REST_S).contains(&opts.rest_s)) {
        return Err(EvalError::InvalidOption {
            what: "ILC rest before the hold update",
            value: format!("{} s (0 to {MAX_REST_S} s)", opts.rest_s),
        });
    }
    // Each learning execution holds the goal and the final command `rest` samples past the
    // end (module docs); its first T rows are those of a plain execution.
    let rest = if opts.hold_gain == 0.0 {
        0
    } else {
        (opts.rest_s / desired.dt).round() as usize
    };
    let held = desired.held(rest);
    let mut best = (f64::INFINITY, desired.clone());
    let mut history = Vec::with_capacity(opts.iterations * opts.laws.len());
    let (mut e, mut f) = (vec![0.0; t_len], vec![0.0; t_len]);
    for law in &opts.laws {
        // u_k, the unblended command the updates accumulate in, and the command sent.
        let mut raw = desired.clone();
        let mut command = desired.clone();
        let mut hold = vec![0.0; desired.dof()];
        let (mut law_best, mut since_best) = (f64::INFINITY, 0);
        for _ in 0..opts.iterations {
            let n = history.len();
            let s = seed ^ (n as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15);
            let run = sim
                .run(
                    Mode::PositionWId,
                    &held,
                    &command.held(rest),
                    speed,
                    s,
                    ExecuteOptions::default(),
                )
                .map_err(|source| EvalError::Plant {
                    what: format!("ILC iteration {n}"),
                    source: Box::new(source),
                })?;
            let a = &run.recording.achieved;
            let err = pos_error(desired, a);
            history.push(err);
            if err < best.0 {
                best = (err, command.clone());
            }
            if err < law_best {
                (law_best, since_best) = (err, 0);
            } else {
                since_best += 1;
                if since_best >= opts.patience {
                    break;
                }
            }
            let end = a.len() - 1;
            for (j, h) in hold.iter_mut().enumerate() {
                *h += opts.hold_gain * (desired.pos[(t_len - 1, j)] - a.pos[(end, j)]);
            }
            for (gain, d, m, u, c, pos) in [
                (
                    law.gain_pos,
                    &desired.pos,
                    &a.pos,
                    &mut raw.pos,
                    &mut command.pos,
                    true,
                ),
                (
                    law.gain_vel,
                    &desired.vel,
                    &a.vel,
                    &mut raw.vel,
                    &mut command.vel,
                    false,
                ),
            ] {
                for (j, l) in limits.iter().enumerate() {
                    let (lo, hi) = if pos {
                        (l.lower, l.upper)
                    } else {
                        (-l.velocity, l.velocity)
                    };
                    for (t, et) in e.iter_mut().enumerate() {
                        let r = (t + law.lead).min(t_len - 1);
                        *et = d[(r, j)] - m[(r, j)];
                    }
                    sg.apply(&e, &mut f)?;
                    let rest = if pos { hold[j] } else { 0.0 };
                    for t in 0..t_len {
                        u[(t, j)] = (u[(t, j)] + gain * f[t]).clamp(lo, hi);
                        let w = GoalBlend::kept(t, t_len, blend);
                        c[(t, j)] = d[(t, j)] + w * (u[(t, j)] - d[(t, j)]) + (1.0 - w) * rest;
                    }
                }
            }
            if law.matching_acc {
                deploy::match_acceleration(&mut command, desired);
            }
            deploy::clamp(&mut command, limits).map_err(|source| EvalError::Ilc {
                iteration: n,
                source: Box::new(source),
            })?;
        }
    }
    Ok(Learned {
        command: best.1,
        history,
    })
}
