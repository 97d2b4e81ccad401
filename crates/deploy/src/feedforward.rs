//! Desired trajectory → feed-forward commands.
//!
//! For a desired trajectory of T points, the window at t (points t and t+1) gives the command
//! for t + 1, t = 0 … T − 2; the first command is the start point itself, θf(0) = θd(0) and
//! θ̇f(0) = θ̇d(0) (the arm is there already; the smoothing below treats that sample like every
//! other, so after it θf(0) is close to, not exactly, θd(0)). Sequence models run once from rest over the T − 1
//! windows. A model whose goal blend has a command tail (`tail_s` of [`GoalBlend`]: none on
//! Baxter, 0.5 s on Sawyer) computes all of this for the desired trajectory held H = `tail_s`
//! / dt samples at its final point ([`extended`]), and so returns T + H commands: the braking
//! correction the model learned for the final approach is then taken away while the arm
//! already rests at the goal, not at the desired end (why: [`GoalBlend`]'s module docs). Then,
//! unless raw:
//! 1. the correction (command minus desired) is advanced by the model file's lead, `lead_s`
//!    ([`crate::advance_correction`]: the inverse models place it late; 0 leaves it as is);
//! 2. each joint's *correction* — command minus desired, for positions and velocities — is
//!    smoothed by a zero-phase Savitzky–Golay filter (window 21, order 3: inside the
//!    trajectory exactly the paper's order-2 smoothing, cubic fits at the two ends, see
//!    [`SAVGOL_ORDER`]; a shorter trajectory uses the largest odd window that fits, at least 5,
//!    and one shorter than 5 points is left unfiltered — the window used is reported), and
//!    added back to the desired trajectory. The
//!    paper smooths the commands themselves; a quadratic over 21 samples (1 s) cannot follow a
//!    fast trajectory's curvature, so that distorts the desired part of every command (most at
//!    the ends, where the fit extrapolates: several mrad on Baxter's wrist joints at the goal).
//!    Smoothing only the small learned correction removes the noise the paper's filter is
//!    for and leaves the desired trajectory exact: on 40 held-out Baxter motions the same
//!    FIN-DWH model tracks 15 % better (BENCHMARKS.md);
//! 3. over the last part of the final deceleration (the model file's [`GoalBlend`]: the arm's
//!    rule, on Baxter 0.6 × (its length − 0.3 s) within 0.1 to 1.5 s, unless tuned for the
//!    model, as `foresight tune` and `reproduce` do) the commands are blended
//!    smoothly back onto the desired trajectory, so the final command is exactly the goal
//!    (θd(T−1), θ̇d(T−1)). The inner controller holds the final command until the arm
//!    settles, and its integral action drives the arm exactly there: a learned correction,
//!    useful while moving, would otherwise leave a standing offset at rest (a few mrad,
//!    enough to miss Baxter's 0.5° arrival band);
//! 4. the acceleration command is set to match the velocity command,
//!    θ̈f = θ̈d + d/dt(θ̇f − θ̇d) ([`crate::match_acceleration`]): the inner controllers take
//!    the acceleration into their inverse dynamics, which should compute torque for the
//!    leading command, not for the desired motion;
//! 5. a model with a payload head ([`crate::payload`]) adds the head's offsets to positions and
//!    velocities at every point, the first and last included (the arm needs them to hold the
//!    start and the goal), after the acceleration is matched: the offsets hold a load, they
//!    are not a motion for the inner controller's inverse dynamics to accelerate;
//! 6. positions are clamped into [lower, upper] and velocities into ±velocity of each joint's
//!    limits, consistently: where a position sits on a bound, a velocity pointing further out
//!    is set to zero; accelerations are clamped into ±acceleration where the limit has one.
//!    Every clamp is counted in the [`ClampReport`].
//!
//! Only inverse models give commands: a forward model (FIN) predicts where the arm will be,
//! and is refused with [`DeployError::ForwardModel`]. The limits normally come from the model
//! file ([`crate::ModelFile::robot`]); a caller may pass others (from a URDF or a profile).
//!
//! The returned [`Trajectory`] has the desired `dt` and joints. The models output no
//! accelerations (the paper's choice): raw commands ([`commands_raw`]) carry the desired θ̈d
//! unchanged, processed ones the matching acceleration of step 4. Non-finite values never
//! leave: they are errors.

use crate::accel::match_acceleration;
use crate::error::DeployError;
use crate::lead::advance_correction;
use crate::net::{Net, Workspace};
use crate::window::window;
use record::GoalBlend;
use robot::JointLimit;
use traj::{SavGol, Trajectory};

/// The paper's Savitzky–Golay window (samples).
pub const SAVGOL_WINDOW: usize = 21;
/// Savitzky–Golay polynomial order: 3, where the paper has 2.
///
/// For a centred window the two smooth identically (the odd power adds nothing to the fitted
/// value at the centre), so inside the trajectory this is the paper's filter. They differ only
/// at the ends, where the filter evaluates one fit to the first or last 21 samples (1 s) at
/// the last 10: a quadratic there bends the learned braking correction of the final 0.5 s, a
/// cubic keeps it. On 100 held-out Baxter motions and three trained FIN-DWH models the extra
/// time to settle fell from 0.18 to 0.11 s (0.21 to 0.10 s on another evaluation seed) and
/// the joint position error from 0.0224 to 0.0214 rad, with the velocity error unchanged;
/// no other window (1 to 41 samples) or order (up to 5) was better on every metric at once
/// (BENCHMARKS.md).
pub const SAVGOL_ORDER: usize = 3;

/// Blends `cmd` onto `desired` over the last [`GoalBlend::samples`] (step 3 of
/// [`feedforward`]): the correction (command − desired) is kept whole before, then by
/// [`GoalBlend::kept`], falling as a smoothstep to 0 at the final sample, so the final command
/// equals the desired final point.
pub fn blend_goal(cmd: &mut Trajectory, desired: &Trajectory, rule: &GoalBlend) {
    let t_len = cmd.len();
    let k = rule.samples(desired).min(t_len);
    for t in t_len - k..t_len {
        let kept = GoalBlend::kept(t, t_len, k);
        for (c, d) in [(&mut cmd.pos, &desired.pos), (&mut cmd.vel, &desired.vel)] {
            for j in 0..cmd.joints.len() {
                c[(t, j)] = d[(t, j)] + kept * (c[(t, j)] - d[(t, j)]);
            }
        }
    }
}

/// One limit per joint, or a [`DeployError::Data`].
fn check_limit_count(limits: &[JointLimit], joints: usize) -> Result<(), DeployError> {
    if limits.len() == joints {
        return Ok(());
    }
    Err(DeployError::Data(format!(
        "{} joint limits for {joints} joints",
        limits.len()
    )))
}

/// Refuses `cmd` if any position lies outside [lower, upper], any velocity outside
/// [`crate::velocity_bounds`] at its position (±velocity, and none pointing further out of a
/// bound the position sits on: the rule of [`crate::clamp_command`]), any acceleration outside
/// ±acceleration (where the limit has one), or any value is not finite. The error names the
/// first such value, joint by joint and then sample by sample, with the bounds that applied
/// there. The check for commands that are to be written unclamped, such as [`commands_raw`]'s,
/// which must still never leave the limits.
pub fn check_limits(cmd: &Trajectory, limits: &[JointLimit]) -> Result<(), DeployError> {
    check_limit_count(limits, cmd.dof())?;
    for (j, l) in limits.iter().enumerate() {
        let amax = l.acceleration.unwrap_or(f64::INFINITY);
        for row in 0..cmd.len() {
            let p = cmd.pos[(row, j)];
            let (v_lo, v_hi) = crate::stream::velocity_bounds(l, p);
            for (what, value, lo, hi) in [
                ("position", p, l.lower, l.upper),
                ("velocity", cmd.vel[(row, j)], v_lo, v_hi),
                ("acceleration", cmd.acc[(row, j)], -amax, amax),
            ] {
                if !(value.is_finite() && (lo..=hi).contains(&value)) {
                    return Err(DeployError::OutsideLimits {
                        joint: cmd.joints[j].clone(),
                        row,
                        what,
                        value,
                        lo,
                        hi,
                    });
                }
            }
        }
    }
    Ok(())
}

/// What post-processing did to the commands.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ClampReport {
    /// Joint names, in column order.
    pub joints: Vec<String>,
    /// Per joint: samples whose position was clamped into [lower, upper].
    pub pos_clamped: Vec<usize>,
    /// Per joint: samples whose velocity was clamped into ±velocity (or zeroed where it
    /// pointed out of a position bound).
    pub vel_clamped: Vec<usize>,
    /// Per joint: samples whose acceleration was clamped into ±acceleration.
    pub acc_clamped: Vec<usize>,
    /// Savitzky–Golay window used (samples); 0 when not filtered.
    pub filter_window: usize,
    /// Whether the commands were clamped into the limits. False for raw output: not clamped,
    /// but refused by [`check_limits`] when a value lies outside them.
    pub checked: bool,
}

impl ClampReport {
    /// Total number of clamped values.
    pub fn total(&self) -> usize {
        self.pos_clamped
            .iter()
            .chain(&self.vel_clamped)
            .chain(&self.acc_clamped)
            .sum()
    }

    /// Fraction of all position, velocity and acceleration values that were clamped.
    pub fn fraction(&self, samples: usize) -> f64 {
        let values = 3 * samples * self.joints.len();
        self.total() as f64 / values.max(1) as f64
    }
}

/// Largest usable odd window ≤ min(T, [`SAVGOL_WINDOW`]) for [`SAVGOL_ORDER`] (longer than the
/// order), or 0 when there is none (T < 5).
fn filter_window(t: usize) -> usize {
    let w = SAVGOL_WINDOW.min(t);
    let w = if w.is_multiple_of(2) { w - 1 } else { w };
    if w > SAVGOL_ORDER {
        w
    } else {
        0
    }
}

fn check_desired(net: &Net, d: &Trajectory) -> Result<(), DeployError> {
    if !net.arch().is_inverse() {
        return Err(DeployError::ForwardModel { arch: net.arch() });
    }
    d.validate()?;
    if d.joints != net.joints() {
        return Err(DeployError::Data(format!(
            "desired joints {:?} differ from the model's {:?}",
            d.joints,
            net.joints()
        )));
    }
    if (d.dt - net.dt()).abs() > 1e-9 * net.dt() {
        return Err(DeployError::Data(format!(
            "desired dt {} s differs from the model's {} s",
            d.dt,
            net.dt()
        )));
    }
    Ok(())
}

/// The model's commands alone: no filter, no limit check (θ̈ column = desired θ̈d).
pub fn commands_raw(
    net: &Net,
    ws: &mut Workspace,
    desired: &Trajectory,
) -> Result<Trajectory, DeployError> {
    check_desired(net, desired)?;
    let (t_len, n) = (desired.len(), desired.dof());
    let mut cmd = desired.clone();
    let rows = t_len.saturating_sub(1);
    let mut windows = vec![0.0; rows * net.window_len()];
    for (t, w) in windows.chunks_exact_mut(net.window_len()).enumerate() {
        let (pos, vel, acc) = (&desired.pos, &desired.vel, &desired.acc);
        window(pos, vel, acc, t_len, t, net.lookahead(), w);
    }
    let mut y = vec![0.0; rows * 2 * n];
    // The batched run gives the same numbers as one step per window (tested in deploy).
    net.run(ws, &windows, &mut y).map_err(|e| match e {
        DeployError::NonFinite { what, row, col } => DeployError::NonFinite {
            what,
            row: row + 1,
            col,
        },
        e => e,
    })?;
    for (t, out) in y.chunks_exact(2 * n).enumerate() {
        for j in 0..n {
            cmd.pos[(t + 1, j)] = out[j];
            cmd.vel[(t + 1, j)] = out[n + j];
        }
    }
    Ok(cmd)
}

/// The model's commands for `desired` alone ([`commands_raw`]: no lead, no filter, no goal
/// blend, no clamping), refused by [`check_limits`] when a value lies outside `limits`: the raw output
/// that `foresight feedforward --raw`, Python's `raw=True` and C's `raw` hand out.
pub fn feedforward_raw(
    net: &Net,
    desired: &Trajectory,
    limits: &[JointLimit],
) -> Result<Trajectory, DeployError> {
    let cmd = commands_raw(net, &mut net.workspace(), desired)?;
    check_limits(&cmd, limits)?;
    Ok(cmd)
}

/// Clamps every command of `cmd` into `limits` (one per joint), as [`feedforward`] does last:
/// positions and velocities by [`crate::clamp_command`]'s rule, accelerations into
/// ±acceleration where the limit has one, each clamp counted in the report (`filter_window`
/// 0). Also for commands reshaped after feed-forward, such as ones resampled onto other
/// times, whose interpolation can overshoot a bound between samples. A non-finite value is an
/// error, never an output (an infinite value survives an infinite bound).
pub fn clamp(cmd: &mut Trajectory, limits: &[JointLimit]) -> Result<ClampReport, DeployError> {
    check_limit_count(limits, cmd.dof())?;
    let (t_len, n) = (cmd.len(), cmd.dof());
    let mut report = ClampReport {
        joints: cmd.joints.clone(),
        pos_clamped: vec![0; n],
        vel_clamped: vec![0; n],
        acc_clamped: vec![0; n],
        filter_window: 0,
        checked: true,
    };
    for (j, l) in limits.iter().enumerate() {
        for t in 0..t_len {
            let (mut p, mut v) = (cmd.pos[(t, j)], cmd.vel[(t, j)]);
            let (pc, vc) = crate::stream::clamp_command(l, &mut p, &mut v);
            cmd.pos[(t, j)] = p;
            cmd.vel[(t, j)] = v;
            report.pos_clamped[j] += usize::from(pc);
            report.vel_clamped[j] += usize::from(vc);
            if crate::stream::clamp_acceleration(l, &mut cmd.acc[(t, j)]) {
                report.acc_clamped[j] += 1;
            }
        }
    }
    for (what, m) in [
        ("command pos", &cmd.pos),
        ("command vel", &cmd.vel),
        ("command acc", &cmd.acc),
    ] {
        if let Some(k) = m.iter().position(|v| !v.is_finite()) {
            return Err(DeployError::NonFinite {
                what: what.into(),
                row: k % t_len,
                col: k / t_len,
            });
        }
    }
    Ok(report)
}

/// `desired` with the model's command tail: held [`Net::tail`] samples past its end
/// (repeating its final point), the trajectory feed-forward computes commands for. Itself
/// when the model has no tail.
pub fn extended(net: &Net, desired: &Trajectory) -> Trajectory {
    desired.held(net.tail())
}

/// The network's commands for `desired` with steps 1–3 of the module docs (lead, filter, goal
/// blend), for the [`extended`] trajectory (so with the model's command tail), and the filter
/// window used (0: none): what the payload head's features read, in deployment and, on logs,
/// when it is fitted. The acceleration column is still θ̈d.
pub fn corrected(net: &Net, desired: &Trajectory) -> Result<(Trajectory, usize), DeployError> {
    check_desired(net, desired)?;
    correct(net, &extended(net, desired))
}

/// [`corrected`] for a trajectory already [`extended`].
fn correct(net: &Net, desired: &Trajectory) -> Result<(Trajectory, usize), DeployError> {
    let mut cmd = commands_raw(net, &mut net.workspace(), desired)?;
    advance_correction(&mut cmd, desired, net.lead_s() / net.dt());
    let w = filter_window(cmd.len());
    if w > 0 {
        let sg = SavGol::new(w, SAVGOL_ORDER)?;
        for (m, d) in [(&mut cmd.pos, &desired.pos), (&mut cmd.vel, &desired.vel)] {
            *m = d + sg.apply_columns(&(&*m - d))?;
        }
    }
    blend_goal(&mut cmd, desired, net.goal_blend());
    Ok((cmd, w))
}

/// Commands for `desired`: model, the correction lead, Savitzky–Golay smoothing of the
/// correction, goal blend ([`corrected`]), the matching acceleration ([`match_acceleration`]),
/// the payload head if the model has one ([`crate::payload`]), then the limit
/// check ([`clamp`]). T + H of them for T desired points and the model's command tail of H
/// samples ([`Net::tail`], 0 unless its rule has one). Wild
/// inputs can overflow inside the filter (a sum of values near f64::MAX); such a command is an
/// error, never an output.
pub fn feedforward(
    net: &Net,
    desired: &Trajectory,
    limits: &[JointLimit],
) -> Result<(Trajectory, ClampReport), DeployError> {
    check_limit_count(limits, desired.dof())?;
    check_desired(net, desired)?;
    let desired = &extended(net, desired);
    let (mut cmd, w) = correct(net, desired)?;
    match_acceleration(&mut cmd, desired);
    if let Some(head) = net.payload_head() {
        head.apply(&mut cmd, desired, net.goal_blend())?;
    }
    let mut report = clamp(&mut cmd, limits)?;
    report.filter_window = w;
    Ok((cmd, report))
}
