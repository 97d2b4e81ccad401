//! Streaming feed-forward for a control loop: one window of the desired trajectory in, one
//! command out, every tick (20 Hz for the paper's models).
//!
//! A [`Stepper`] owns a [`Net`], its [`Workspace`], a few samples of history and the joint
//! limits, so a controller thread holds everything it needs. Each [`Stepper::step`] takes the
//! window at t: the desired points t to t + k + D ([`Stepper::points`] of them: the model's
//! lookahead k, [`Stepper::lookahead`], and the stream's delay D, [`Stepper::delay`]), laid out
//! as in [`crate::window`] ([`fill_window`] builds it), and writes the command for t + 1,
//! `[θ (rad) ×N, θ̇ (rad/s) ×N, θ̈ (rad/s²) ×N]`, clamped into the joint limits by the rule
//! [`crate::feedforward()`] applies ([`clamp_command`]). A step allocates nothing, takes no lock
//! and does not panic, whatever its input: its error is a plain [`StepFault`].
//!
//! **What a step computes: the batch commands without the smoothing.** The stream does what
//! [`crate::feedforward()`] does to the model's raw commands, in the same order and with the
//! same arithmetic, except the Savitzky–Golay filter (zero-phase, so it needs samples after t;
//! and measured on 100 held-out Baxter motions it no longer adds anything once the lead and the
//! matching acceleration are there: BENCHMARKS.md):
//! 1. the correction is advanced by the model file's lead ([`crate::advance_correction`]): the
//!    command for t + 1 needs the model's output for t + 1 + ⌈lead⌉;
//! 2. the acceleration matches the velocity command ([`crate::match_acceleration`]: central
//!    differences, so it needs the command for t + 2, and so the model's output for
//!    t + 2 + ⌈lead⌉). Hence the stream runs D = ⌈lead / dt⌉ + 1 samples behind the newest
//!    point it is given;
//! 3. once told where the trajectory ends ([`Stepper::set_end`]: its length and the duration of
//!    its final deceleration), the correction is blended onto the goal by the model file's
//!    [`GoalBlend`] and the lead stops at the final point, exactly as in batch (with a command
//!    tail of H samples, [`Stepper::tail`], H points past the desired end, so the stream sends
//!    T + H commands as batch does). Without it the stream cannot know where to blend: after
//!    the last point, hold the desired goal.
//!
//! So with the end set, streamed commands are those of feed-forward without its filter, bit for
//! bit (tested); the first command of a trajectory is the desired first point itself, which the
//! caller sends. Measured on 100 held-out Baxter motions (three FIN-DWH models, k = 1), the
//! stream tracks as the batch path does: joint position 0.0159 rad against 0.0160, extra time
//! 0.063 s against 0.079; the raw model outputs that streaming sent before gave 0.0213 rad and
//! 0.51 s (BENCHMARKS.md).
//!
//! **The points to pass.** At a trajectory's start, call [`Stepper::reset`] (and
//! [`Stepper::set_end`] when the end is known), send the desired first point, and from then on
//! pass, for the command at t + 1, the desired points t to t + k + D: the planner runs
//! k + D points ahead of the stream (for k = 1: 3 points without a lead, 4 with a lead of up
//! to one sample, 5 up to two). Past the trajectory's end, pass the final point again for every
//! point beyond it, as [`crate::window`] and training do.

use crate::error::DeployError;
use crate::feedforward::ClampReport;
use crate::model_file::ModelFile;
use crate::net::{Net, StepFault, Workspace};
use record::GoalBlend;
use robot::JointLimit;
use traj::Trajectory;

/// One desired sample of N joints: positions (rad), velocities (rad/s), accelerations (rad/s²).
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a> {
    /// θ (rad), N values.
    pub pos: &'a [f64],
    /// θ̇ (rad/s), N values.
    pub vel: &'a [f64],
    /// θ̈ (rad/s²), N values.
    pub acc: &'a [f64],
}

/// Writes the window `[x(t), x(t+1), …, x(t+k)]`, x = `[θ, θ̇, θ̈]`, from the desired samples
/// `points` at t, t + 1, …, t + k (k + 1 of them; `[now, next]` for the paper's k = 1), with
/// N = `window.len() / (3 · points.len())`. Allocates nothing.
pub fn fill_window(points: &[Sample], window: &mut [f64]) -> Result<(), StepFault> {
    let fault = StepFault::Points {
        got: points.len(),
        values: window.len(),
    };
    if points.is_empty() || !window.len().is_multiple_of(3 * points.len()) {
        return Err(fault);
    }
    let n = window.len() / (3 * points.len());
    let parts = points.iter().flat_map(|p| [p.pos, p.vel, p.acc]);
    if let Some(bad) = parts.clone().find(|p| p.len() != n) {
        return Err(StepFault::Joints {
            got: bad.len(),
            need: n,
        });
    }
    for (chunk, part) in window.chunks_exact_mut(n.max(1)).zip(parts) {
        chunk.copy_from_slice(part);
    }
    Ok(())
}

/// Writes the window of [`fill_window`] from `pos`, `vel` and `acc`, each P × `joints`
/// values row-major (the desired points t … t + P − 1), for callers that keep their points in
/// arrays (the C ABI). Allocates nothing.
pub fn fill_window_rows(
    joints: usize,
    pos: &[f64],
    vel: &[f64],
    acc: &[f64],
    window: &mut [f64],
) -> Result<(), StepFault> {
    let values = window.len() / 3;
    let whole = joints > 0 && window.len().is_multiple_of(3 * joints);
    let bad = [pos, vel, acc]
        .into_iter()
        .find(|p| p.len() != values || !whole);
    if let Some(bad) = bad {
        return Err(StepFault::Points {
            got: bad.len() / joints.max(1),
            values: window.len(),
        });
    }
    for (p, point) in window.chunks_exact_mut(3 * joints).enumerate() {
        let rows = p * joints..(p + 1) * joints;
        for (part, src) in point.chunks_exact_mut(joints).zip([pos, vel, acc]) {
            part.copy_from_slice(&src[rows.clone()]);
        }
    }
    Ok(())
}

/// The velocities (rad/s) a command at position `pos` (rad) may carry under `limit`: ±velocity,
/// narrowed to 0 on the side that points further out of a bound the position sits on (or lies
/// beyond). The one rule of [`clamp_command`] and [`crate::check_limits`].
pub fn velocity_bounds(limit: &JointLimit, pos: f64) -> (f64, f64) {
    let lo = if pos <= limit.lower {
        0.0
    } else {
        -limit.velocity
    };
    let hi = if pos >= limit.upper {
        0.0
    } else {
        limit.velocity
    };
    (lo, hi)
}

/// Clamps one joint's command into its limit, as [`crate::feedforward()`] does: the position
/// into [lower, upper] and the velocity into [`velocity_bounds`] at the commanded position
/// (±velocity, and a velocity pointing further out of a bound the position sits on, or lies
/// beyond, to zero). Returns (position clamped, velocity clamped).
pub fn clamp_command(limit: &JointLimit, pos: &mut f64, vel: &mut f64) -> (bool, bool) {
    let (p, v) = (*pos, *vel);
    let pos_clamped = p < limit.lower || p > limit.upper;
    if pos_clamped {
        *pos = p.clamp(limit.lower, limit.upper);
    }
    let (lo, hi) = velocity_bounds(limit, p);
    let vel_clamped = v < lo || v > hi;
    if vel_clamped {
        *vel = v.clamp(lo, hi);
    }
    (pos_clamped, vel_clamped)
}

/// Clamps one joint's acceleration command (rad/s²) into ±acceleration where `limit` has
/// one; true when it was clamped. The acceleration rule of [`crate::clamp`] and the stream.
pub fn clamp_acceleration(limit: &JointLimit, acc: &mut f64) -> bool {
    limit.acceleration.is_some_and(|amax| {
        let over = acc.abs() > amax;
        if over {
            *acc = acc.clamp(-amax, amax);
        }
        over
    })
}

/// What the limit check did to one streamed command.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Clamped {
    /// Joints whose position was clamped into [lower, upper].
    pub pos: usize,
    /// Joints whose velocity was clamped into ±velocity, or zeroed because it pointed out of a
    /// bound the position sits on.
    pub vel: usize,
    /// Joints whose acceleration was clamped into ±acceleration (where a limit has one).
    pub acc: usize,
}

impl Clamped {
    /// Positions, velocities and accelerations clamped together.
    pub fn total(&self) -> usize {
        self.pos + self.vel + self.acc
    }
}

/// Where a streamed trajectory ends ([`Stepper::set_end`]).
#[derive(Clone, Copy, Debug, PartialEq)]
struct End {
    /// Points of the trajectory, T.
    t_len: usize,
    /// Samples of the goal blend ([`GoalBlend::samples_for`]).
    blend: usize,
}

/// A model streaming commands, one window per tick (module docs).
#[derive(Clone, Debug)]
pub struct Stepper {
    net: Net,
    ws: Workspace,
    limits: Vec<JointLimit>,
    /// The model file's lead in samples (`lead_s / dt`).
    lead: f64,
    /// D: ⌈lead⌉ + 1 (module docs).
    delay: usize,
    /// Per point u, in a ring of D + 2 slots: the model's raw command `[θ, θ̇]` for u and its
    /// correction (raw − desired), 4N values a slot.
    ring: Vec<f64>,
    /// The processed command `[θ, θ̇]` (lead and blend, before the clamp) for the next point
    /// to send, s, and for s + 1: 2N values each.
    cur: Vec<f64>,
    ahead: Vec<f64>,
    /// Velocity correction of the command for s − 1 (N values; 0 before the first command).
    prev: Vec<f64>,
    /// Ticks since the last reset.
    tick: usize,
    end: Option<End>,
    /// One model output, 2N values.
    out: Vec<f64>,
    /// The window [`Stepper::step_samples`] fills.
    window: Vec<f64>,
    /// Per joint, clamps since the last reset.
    pos_clamped: Vec<usize>,
    vel_clamped: Vec<usize>,
    acc_clamped: Vec<usize>,
}

impl Stepper {
    /// A stepper at rest over `net`, clamping into `limits` (one per joint, in the model's
    /// order). Refuses a forward model, whose outputs are predicted states, not commands.
    pub fn new(net: Net, limits: Vec<JointLimit>) -> Result<Stepper, DeployError> {
        if !net.arch().is_inverse() {
            return Err(DeployError::ForwardModel { arch: net.arch() });
        }
        if net.payload_head().is_some() {
            return Err(DeployError::NotStreamable);
        }
        let n = net.joints().len();
        if limits.len() != n {
            return Err(DeployError::Data(format!(
                "{} joint limits for {n} joints",
                limits.len()
            )));
        }
        let lead = net.lead_s() / net.dt();
        let delay = lead.ceil() as usize + 1;
        let mut s = Stepper {
            ws: net.workspace(),
            window: Vec::new(),
            ring: vec![0.0; 4 * n * (delay + 2)],
            cur: vec![0.0; 2 * n],
            ahead: vec![0.0; 2 * n],
            prev: vec![0.0; n],
            out: vec![0.0; 2 * n],
            tick: 0,
            end: None,
            lead,
            delay,
            net,
            limits,
            pos_clamped: vec![0; n],
            vel_clamped: vec![0; n],
            acc_clamped: vec![0; n],
        };
        s.window = vec![0.0; s.window_len()];
        Ok(s)
    }

    /// A stepper for a model file, clamping into the limits the file records.
    pub fn from_model(m: &ModelFile) -> Result<Stepper, DeployError> {
        Stepper::new(Net::new(m)?, m.robot.limits.clone())
    }

    /// The network (joints, dt, architecture).
    pub fn net(&self) -> &Net {
        &self.net
    }

    /// The limits commands are clamped into.
    pub fn limits(&self) -> &[JointLimit] {
        &self.limits
    }

    /// Values in one window, 3N · [`Stepper::points`].
    pub fn window_len(&self) -> usize {
        3 * self.limits.len() * self.points()
    }

    /// Desired points one window holds: t to t + k + D, k + D + 1 of them (module docs).
    pub fn points(&self) -> usize {
        self.net.lookahead() + self.delay + 1
    }

    /// The model's lookahead k: future points each of its own windows holds after t.
    pub fn lookahead(&self) -> usize {
        self.net.lookahead()
    }

    /// Samples D the stream runs behind the newest point it is given, for the lead and the
    /// matching acceleration: ⌈lead_s / dt⌉ + 1 (module docs).
    pub fn delay(&self) -> usize {
        self.delay
    }

    /// Samples of the model's command tail, H ([`Net::tail`]): a trajectory of T points with
    /// its end set gets T + H commands.
    pub fn tail(&self) -> usize {
        self.net.tail()
    }

    /// Values in one command (3N: positions, velocities, accelerations).
    pub fn command_len(&self) -> usize {
        3 * self.limits.len()
    }

    /// Back to rest for a new trajectory: zero filter and hidden state, no end, zero clamp
    /// counts.
    pub fn reset(&mut self) {
        self.net.reset(&mut self.ws);
        self.tick = 0;
        self.end = None;
        self.prev.fill(0.0);
        self.pos_clamped.fill(0);
        self.vel_clamped.fill(0);
        self.acc_clamped.fill(0);
    }

    /// Tells the stream where its trajectory ends: it has `t_len` points (T, at least 2) and
    /// its final deceleration lasts `decel_s` seconds (what [`GoalBlend::decel_s`] measures on
    /// a whole trajectory). The commands are then blended onto the goal over the last
    /// [`GoalBlend::samples_for`] points, by the model file's rule, and the lead stops at the
    /// final point, as in batch. With a command tail of H samples ([`Stepper::tail`]) that end
    /// is H points later: keep stepping (past the end, with the final point repeated) until
    /// T + H − 1 commands have been sent after the first, as batch returns T + H. Call it
    /// before the blend would start: a stream that has already computed a command the end
    /// changes refuses it ([`StepFault::End`]), and so it does a `t_len` below 2 or a `decel_s`
    /// that is not finite and ≥ 0. Allocates nothing.
    pub fn set_end(&mut self, t_len: usize, decel_s: f64) -> Result<(), StepFault> {
        if t_len < 2 {
            return Err(StepFault::End {
                why: "a trajectory of fewer than 2 points has no command to send",
            });
        }
        if !(decel_s.is_finite() && decel_s >= 0.0) {
            return Err(StepFault::End {
                why: "the final deceleration must last a finite, non-negative time",
            });
        }
        // With a command tail of H samples the stream runs on the trajectory held H points
        // past its end, as batch does: T + H points, whose final deceleration (the hold keeps
        // the final speed) lasts H samples longer.
        let tail = self.net.tail();
        let t_len = t_len + tail;
        let decel_s = decel_s + tail as f64 * self.net.dt();
        let blend = (self.net.goal_blend()).samples_for(decel_s, self.net.dt(), t_len);
        // Commands computed so far are for the points up to tick + 1 (none before a step).
        if self.tick > 0 {
            let last = self.tick + 1;
            if last + blend >= t_len || last as f64 + self.lead > (t_len - 1) as f64 {
                return Err(StepFault::End {
                    why: "too late: commands the end changes were already computed",
                });
            }
        }
        self.end = Some(End { t_len, blend });
        Ok(())
    }

    /// [`Stepper::set_end`] for a trajectory given by its desired velocities (rad/s),
    /// row-major, T × N values at the model's dt: T points, the final deceleration measured by
    /// [`GoalBlend::decel_s_rows`], the rule batch feed-forward applies. Velocities that are
    /// not a whole number of points are refused ([`StepFault::End`]), as is all that
    /// [`Stepper::set_end`] refuses. Allocates nothing.
    pub fn set_end_for(&mut self, vel: &[f64]) -> Result<(), StepFault> {
        let n = self.limits.len();
        if n == 0 || !vel.len().is_multiple_of(n) {
            return Err(StepFault::End {
                why: "the velocities are not a whole number of points of the model's joints",
            });
        }
        let decel = GoalBlend::decel_s_rows(vel, n, self.net.dt());
        self.set_end(vel.len() / n, decel)
    }

    /// One tick: the window at t ([`Stepper::window_len`] values: the desired points t to
    /// t + k + D) → the command for t + 1 in `cmd` (3N values: positions (rad), velocities
    /// (rad/s), accelerations (rad/s²)), clamped into the limits. After the end set by
    /// [`Stepper::set_end`], the command is the desired point itself (the goal, held). On a
    /// fault nothing is written to `cmd` that should be sent; a non-finite window leaves the
    /// state as it was, a fault of the model's output needs a [`Stepper::reset`].
    pub fn step(&mut self, window: &[f64], cmd: &mut [f64]) -> Result<Clamped, StepFault> {
        let n = self.limits.len();
        if window.len() != self.window_len() || cmd.len() != 3 * n {
            return Err(StepFault::Length {
                window: window.len(),
                out: cmd.len(),
                need_window: self.window_len(),
                need_out: 3 * n,
            });
        }
        if let Some(k) = window.iter().position(|v| !v.is_finite()) {
            return Err(StepFault::NonFinite {
                output: false,
                row: 0,
                col: k,
            });
        }
        let t = self.tick;
        // The model's raw commands for the points t + 1 … t + D + 1 (the first tick) or for
        // t + D + 1 (each later one), from its windows at u = point − 1.
        let first = if t == 0 { 0 } else { self.delay };
        for u in t + first..=t + self.delay {
            if self.end.is_some_and(|e| u + 1 >= e.t_len) {
                break;
            }
            self.raw(window, u - t, u + 1)?;
        }
        if t == 0 {
            self.process(window, 1, false);
        } else {
            std::mem::swap(&mut self.cur, &mut self.ahead);
        }
        self.process(window, 2, true);
        let clamped = self.emit(window, cmd)?;
        self.tick += 1;
        Ok(clamped)
    }

    /// Writes the command for the point s = tick + 1 (`cur`, with the acceleration matching
    /// its velocity between s − 1 and s + 1) into `cmd`, clamped, and keeps its velocity
    /// correction for the next tick. `window` starts at point `tick`.
    fn emit(&mut self, window: &[f64], cmd: &mut [f64]) -> Result<Clamped, StepFault> {
        let n = self.limits.len();
        let s = self.tick + 1;
        let point = |rel: usize| &window[3 * n * rel..3 * n * (rel + 1)];
        let (d, d_next) = (point(1), point(2));
        let done = self.end.is_some_and(|e| s >= e.t_len);
        let (pos, rest) = cmd.split_at_mut(n);
        let (vel, acc) = rest.split_at_mut(n);
        if done {
            pos.copy_from_slice(&d[..n]);
            vel.copy_from_slice(&d[n..2 * n]);
            acc.copy_from_slice(&d[2 * n..]);
        } else {
            pos.copy_from_slice(&self.cur[..n]);
            vel.copy_from_slice(&self.cur[n..]);
            // One-sided at the final point, as crate::match_acceleration.
            let last = self.end.is_some_and(|e| s + 1 >= e.t_len);
            let dt = self.net.dt();
            for j in 0..n {
                let here = self.cur[n + j] - d[n + j];
                let (after, span) = if last {
                    (here, 1.0)
                } else {
                    (self.ahead[n + j] - d_next[n + j], 2.0)
                };
                acc[j] = d[2 * n + j] + (after - self.prev[j]) / (span * dt);
            }
        }
        if let Some(k) = cmd.iter().position(|v| !v.is_finite()) {
            return Err(StepFault::NonFinite {
                output: true,
                row: 0,
                col: k,
            });
        }
        for j in 0..n {
            self.prev[j] = cmd[n + j] - d[n + j];
        }
        Ok(self.clamp(cmd))
    }

    /// Clamps a command into the limits ([`clamp_command`], and the accelerations into
    /// ±acceleration where a limit has one, as [`crate::clamp`]), counting each clamp.
    fn clamp(&mut self, cmd: &mut [f64]) -> Clamped {
        let n = self.limits.len();
        let (pos, rest) = cmd.split_at_mut(n);
        let (vel, acc) = rest.split_at_mut(n);
        let mut clamped = Clamped::default();
        for (j, l) in self.limits.iter().enumerate() {
            let (pc, vc) = clamp_command(l, &mut pos[j], &mut vel[j]);
            let ac = clamp_acceleration(l, &mut acc[j]);
            for (count, total, hit) in [
                (&mut self.pos_clamped[j], &mut clamped.pos, pc),
                (&mut self.vel_clamped[j], &mut clamped.vel, vc),
                (&mut self.acc_clamped[j], &mut clamped.acc, ac),
            ] {
                *count += usize::from(hit);
                *total += usize::from(hit);
            }
        }
        clamped
    }

    /// The model's raw command for the point `p` from its window at `p − 1`, which starts at
    /// point `offset` of the stream's `window`, into the ring with its correction.
    fn raw(&mut self, window: &[f64], offset: usize, p: usize) -> Result<(), StepFault> {
        let n = self.limits.len();
        let w = self.net.window_len();
        let sub = &window[3 * n * offset..3 * n * offset + w];
        self.net.step_rt(&mut self.ws, sub, &mut self.out)?;
        let slot = p % (self.delay + 2);
        let (raw, c) = self.ring[4 * n * slot..4 * n * (slot + 1)].split_at_mut(2 * n);
        raw.copy_from_slice(&self.out);
        // The desired θ, θ̇ of p: the window's own next point (crate::window::NEXT).
        let d = &window[3 * n * (offset + 1)..3 * n * (offset + 1) + 2 * n];
        for ((c, r), d) in c.iter_mut().zip(&*raw).zip(d) {
            *c = r - d;
        }
        Ok(())
    }

    /// The processed command `[θ, θ̇]` for the point q = tick + `rel` (lead, then blend, as
    /// [`crate::feedforward()`]), from the ring, into `ahead` or `cur`. `window` starts at
    /// point `tick`; after the end, the desired point itself.
    fn process(&mut self, window: &[f64], rel: usize, ahead: bool) {
        let n = self.limits.len();
        let q = self.tick + rel;
        let ring_len = self.delay + 2;
        let d = &window[3 * n * rel..3 * n * rel + 2 * n];
        let dst = if ahead {
            &mut self.ahead
        } else {
            &mut self.cur
        };
        if self.end.is_some_and(|e| q >= e.t_len) {
            dst.copy_from_slice(d);
            return;
        }
        let slot = |p: usize| 4 * n * (p % ring_len);
        if self.lead > 0.0 {
            let last = self.end.map_or(f64::INFINITY, |e| (e.t_len - 1) as f64);
            let x = (q as f64 + self.lead).min(last);
            let i0 = x.floor() as usize;
            let f = x - x.floor();
            let i1 = if f > 0.0 { i0 + 1 } else { i0 };
            let (c0, c1) = (slot(i0) + 2 * n, slot(i1) + 2 * n);
            for k in 0..2 * n {
                dst[k] = d[k] + (1.0 - f) * self.ring[c0 + k] + f * self.ring[c1 + k];
            }
        } else {
            dst.copy_from_slice(&self.ring[slot(q)..slot(q) + 2 * n]);
        }
        if let Some(e) = self.end {
            if q + e.blend >= e.t_len {
                let kept = GoalBlend::kept(q, e.t_len, e.blend);
                for k in 0..2 * n {
                    dst[k] = d[k] + kept * (dst[k] - d[k]);
                }
            }
        }
    }
}

impl Stepper {
    /// [`Stepper::step`] from the desired samples at t, t + 1, …, t + k + D
    /// ([`Stepper::points`] of them, N values each).
    pub fn step_samples(
        &mut self,
        points: &[Sample],
        cmd: &mut [f64],
    ) -> Result<Clamped, StepFault> {
        if points.len() != self.points() {
            return Err(StepFault::Points {
                got: points.len(),
                values: self.window_len(),
            });
        }
        let mut window = std::mem::take(&mut self.window);
        let result = fill_window(points, &mut window).and_then(|()| self.step(&window, cmd));
        self.window = window;
        result
    }

    /// Writes the window at t of a whole desired trajectory `desired` (N joints, the model's
    /// dt) into `window` ([`Stepper::window_len`] values): its points t … t + k + D, the final
    /// point repeated past its end. For callers that stream a trajectory they hold whole.
    pub fn window_of(
        &self,
        desired: &Trajectory,
        t: usize,
        window: &mut [f64],
    ) -> Result<(), StepFault> {
        let n = self.limits.len();
        if desired.dof() != n {
            return Err(StepFault::Joints {
                got: desired.dof(),
                need: n,
            });
        }
        if window.len() != self.window_len() {
            return Err(StepFault::Points {
                got: window.len() / (3 * n).max(1),
                values: self.window_len(),
            });
        }
        let (pos, vel, acc) = (&desired.pos, &desired.vel, &desired.acc);
        crate::window::window(pos, vel, acc, desired.len(), t, self.points() - 1, window);
        Ok(())
    }

    /// [`Stepper::step`] from `pos`, `vel` and `acc`: the desired points t … t + k + D
    /// ([`Stepper::points`]), N values each, row-major ([`fill_window_rows`]).
    pub fn step_rows(
        &mut self,
        pos: &[f64],
        vel: &[f64],
        acc: &[f64],
        cmd: &mut [f64],
    ) -> Result<Clamped, StepFault> {
        let n = self.limits.len();
        let mut window = std::mem::take(&mut self.window);
        let result =
            fill_window_rows(n, pos, vel, acc, &mut window).and_then(|()| self.step(&window, cmd));
        self.window = window;
        result
    }

    /// The clamps since the last reset, per joint, in [`crate::feedforward()`]'s report form
    /// (no filter: `filter_window` is 0). Allocates: call it outside the control loop.
    pub fn report(&self) -> ClampReport {
        ClampReport {
            joints: self.net.joints().to_vec(),
            pos_clamped: self.pos_clamped.clone(),
            vel_clamped: self.vel_clamped.clone(),
            acc_clamped: self.acc_clamped.clone(),
            filter_window: 0,
            checked: true,
        }
    }
}
