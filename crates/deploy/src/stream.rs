//! Streaming feed-forward for a control loop: one window of the desired trajectory in, one
//! command out, every tick (20 Hz for the paper's models).
//!
//! A [`Stepper`] owns a [`Net`], its [`Workspace`] and the joint limits, so a controller thread
//! holds everything it needs. Each [`Stepper::step`] takes the window at t (the desired points t
//! to t + k, k = [`Stepper::lookahead`], laid out as in [`crate::window`]; [`fill_window`] builds
//! it) and writes the command for t + 1, `[θ (rad) ×N, θ̇ (rad/s) ×N]`, clamped into the joint limits by the rule
//! [`crate::feedforward()`] applies ([`clamp_command`]). A step allocates nothing, takes no lock
//! and does not panic, whatever its input: its error is a plain [`StepFault`].
//!
//! What streaming does not do, compared with [`crate::feedforward()`]: there is no
//! Savitzky–Golay smoothing, since that filter is zero-phase and needs samples after t, which a
//! stream does not have yet; and there is no goal blend, since a stream does not know where the
//! trajectory ends; and a step gives no acceleration, since the one matching the velocity
//! command ([`crate::match_acceleration`]) differences the correction across t + 1, and the
//! stream's controller keeps the desired θ̈d; nor is the correction advanced by the model's
//! lead ([`crate::advance_correction`]), which would need the model's output for later points.
//! So streamed commands are `commands_raw`'s, clamped (bit for bit, tested).
//! At a trajectory's start, call [`Stepper::reset`] and send the desired first point itself;
//! after its last point, hold the desired goal, whose integral action the inner controller needs
//! to settle exactly there (see [`crate::feedforward`]).
//!
//! **Lookahead.** A model with lookahead k needs the desired points up to t + k before it can
//! emit the command for t + 1: the planner must run k points ahead of the stream (the paper's
//! models, k = 1, need only the next point). Past the trajectory's end, pass the final point
//! again for every point beyond it, as [`crate::window`] and training do; the commands are then
//! those of [`crate::commands_raw`] (tested).

use crate::error::DeployError;
use crate::feedforward::ClampReport;
use crate::model_file::ModelFile;
use crate::net::{Net, StepFault, Workspace};
use robot::JointLimit;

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

/// What the limit check did to one streamed command.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Clamped {
    /// Joints whose position was clamped into [lower, upper].
    pub pos: usize,
    /// Joints whose velocity was clamped into ±velocity, or zeroed because it pointed out of a
    /// bound the position sits on.
    pub vel: usize,
}

impl Clamped {
    /// Positions and velocities clamped together.
    pub fn total(&self) -> usize {
        self.pos + self.vel
    }
}

/// A model streaming commands, one window per tick (module docs).
#[derive(Clone, Debug)]
pub struct Stepper {
    net: Net,
    ws: Workspace,
    limits: Vec<JointLimit>,
    /// The window [`Stepper::step_samples`] fills.
    window: Vec<f64>,
    /// Per joint, clamps since the last reset.
    pos_clamped: Vec<usize>,
    vel_clamped: Vec<usize>,
}

impl Stepper {
    /// A stepper at rest over `net`, clamping into `limits` (one per joint, in the model's
    /// order). Refuses a forward model, whose outputs are predicted states, not commands.
    pub fn new(net: Net, limits: Vec<JointLimit>) -> Result<Stepper, DeployError> {
        if !net.arch().is_inverse() {
            return Err(DeployError::ForwardModel { arch: net.arch() });
        }
        let n = net.joints().len();
        if limits.len() != n {
            return Err(DeployError::Data(format!(
                "{} joint limits for {n} joints",
                limits.len()
            )));
        }
        Ok(Stepper {
            ws: net.workspace(),
            window: vec![0.0; net.window_len()],
            net,
            limits,
            pos_clamped: vec![0; n],
            vel_clamped: vec![0; n],
        })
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

    /// Values in one window, 3N(k + 1) (6N for k = 1).
    pub fn window_len(&self) -> usize {
        self.window.len()
    }

    /// Future points k each window holds after t: [`Stepper::step_samples`] takes k + 1
    /// desired points, and the command for t + 1 needs the desired point t + k (module docs).
    pub fn lookahead(&self) -> usize {
        self.net.lookahead()
    }

    /// Values in one command (2N).
    pub fn command_len(&self) -> usize {
        2 * self.limits.len()
    }

    /// Back to rest for a new trajectory: zero filter and hidden state, zero clamp counts.
    pub fn reset(&mut self) {
        self.net.reset(&mut self.ws);
        self.pos_clamped.fill(0);
        self.vel_clamped.fill(0);
    }

    /// One tick: the window at t ([`Stepper::window_len`] values) → the command for t + 1 in `cmd` (2N values:
    /// positions (rad), then velocities (rad/s)), clamped into the limits. On a fault nothing
    /// is written to `cmd` that should be sent, and a non-finite window leaves the state as it
    /// was.
    pub fn step(&mut self, window: &[f64], cmd: &mut [f64]) -> Result<Clamped, StepFault> {
        self.net.step_rt(&mut self.ws, window, cmd)?;
        let (pos, vel) = cmd.split_at_mut(self.limits.len());
        let mut clamped = Clamped::default();
        for (j, ((l, p), v)) in self.limits.iter().zip(pos).zip(vel).enumerate() {
            let (pc, vc) = clamp_command(l, p, v);
            self.pos_clamped[j] += usize::from(pc);
            self.vel_clamped[j] += usize::from(vc);
            clamped.pos += usize::from(pc);
            clamped.vel += usize::from(vc);
        }
        Ok(clamped)
    }

    /// [`Stepper::step`] from the desired samples at t, t + 1, …, t + k (k + 1 of them, N
    /// values each; `[now, next]` for k = 1).
    pub fn step_samples(
        &mut self,
        points: &[Sample],
        cmd: &mut [f64],
    ) -> Result<Clamped, StepFault> {
        if points.len() != self.lookahead() + 1 {
            return Err(StepFault::Points {
                got: points.len(),
                values: self.window.len(),
            });
        }
        let mut window = std::mem::take(&mut self.window);
        let result = fill_window(points, &mut window).and_then(|()| self.step(&window, cmd));
        self.window = window;
        result
    }

    /// The clamps since the last reset, per joint, in [`crate::feedforward()`]'s report form
    /// (no filter: `filter_window` is 0; accelerations are not streamed). Allocates: call it
    /// outside the control loop.
    pub fn report(&self) -> ClampReport {
        let n = self.limits.len();
        ClampReport {
            joints: self.net.joints().to_vec(),
            pos_clamped: self.pos_clamped.clone(),
            vel_clamped: self.vel_clamped.clone(),
            acc_clamped: vec![0; n],
            filter_window: 0,
            checked: true,
        }
    }
}
