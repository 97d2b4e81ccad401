//! Fitting a payload head ([`deploy::payload`]) to logs recorded with the payload.
//!
//! The fit uses hindsight relabelling, as the networks do: each recording's achieved trajectory
//! (its first T points, the motion) is treated as if it had been desired. The base model's
//! corrected commands for it ([`deploy::corrected`]) are set beside what was sent. Per joint,
//! the position residual (sent minus corrected, rad) at every point is regressed on the head's
//! features by ridge least squares (normal equations, Cholesky). The ridge is 1e-6 of the
//! features' mean square. The features are nearly collinear (a torque at t and t + 1, g and
//! tanh(g / 3 N m) for a small g, the correction at neighbouring points), so the ridge shrinks
//! the weakly excited directions, not only the unexcited ones; in-sample that costs little
//! (Baxter, 3 minutes of 1.1 kg logs: 0.00434 rad RMS residual against 0.00428 unregularised,
//! with weights 5–10 times smaller), and it keeps the weights of a direction the logs hardly
//! see from growing.
//!
//! **Refinement from the head's own runs** ([`refine_payload_head`]). Hindsight relabelling
//! fits the commands, not the tracking; the head's features leave about 0.0043 rad (RMS) of
//! the relabelled residual, and the hindsight fit tracks at 0.023 rad on Baxter whatever the
//! amount of logs. So the head is refined like an ILC whose basis is the head's features
//! (basis-function ILC): the arm runs the head's commands on fresh training motions, and per
//! joint the tracking error a lead ahead, e(t + λ) = θd(t + λ) − θa(t + λ), is projected onto
//! the features at t by the same ridge least squares; the weights move by γ times that
//! projection. The plant is taken as a delay of λ samples (as the ILC oracle's P-type update
//! takes it), which is why the step is a share γ < 1. The features generalise over motions,
//! so, unlike the oracle, this is deployable: each round is a minute of new training motions,
//! never the motion to be tracked. Measured on Baxter (1.1 kg, 20 evaluation motions, a
//! hindsight fit on 1 minute, then rounds of 1 minute): 0.0231 → 0.0205, 0.0197, 0.0196,
//! 0.0194 rad after one to four rounds at γ = 0.5, λ = 4 (0.2 s); λ = 2, 3, 5, 6 and γ = 0.7,
//! 1 were no better, half-minute rounds worse (BENCHMARKS.md, session 21).
//!
//! It is written here rather than taken from a crate because it is one small solve per joint
//! on nalgebra. The sums run in a fixed order, single-threaded, so the same logs give the
//! same weights, bit for bit.

use crate::error::LearnError;
use deploy::payload::{PayloadHead, FEATURES};
use deploy::{ModelFile, Net};
use nalgebra::{DMatrix, DVector};
use record::Dataset;
use robot::RobotSpec;

/// Relative ridge on the normal equations (of the features' mean square).
const RIDGE: f64 = 1e-6;

/// What the head is fitted for: the arm and the payload's shape. Its mass is not needed.
#[derive(Clone, Debug)]
pub struct HeadPlan {
    /// The arm (its dynamics give the payload torques), e.g. `robot::Model::spec`.
    pub arm: RobotSpec,
    /// The payload's centre of mass in the end-effector frame (m).
    pub com: [f64; 3],
    /// Radius of the solid sphere its rotational inertia is taken from (m).
    pub radius: f64,
}

/// A fitted head and how well it explains the logs.
#[derive(Clone, Debug)]
pub struct HeadFit {
    /// The base model with the head.
    pub model: ModelFile,
    /// Logged points the fit used (every joint at each).
    pub points: usize,
    /// Root mean square of the position residual over all points and joints (rad): before
    /// the head (sent minus the network's corrected command) and after it.
    pub rms: [f64; 2],
}

/// `base` (an inverse model) with a payload head fitted to `data` (logs recorded with the
/// payload; same robot, joints and period). Any head `base` already has is replaced, and the
/// residual is taken against `base`'s network alone.
pub fn fit_payload_head(
    base: &ModelFile,
    data: &Dataset,
    plan: &HeadPlan,
) -> Result<HeadFit, LearnError> {
    if !base.arch.is_inverse() {
        return Err(deploy::DeployError::ForwardModel { arch: base.arch }.into());
    }
    crate::train::check_init(base.arch, base, data)?;
    let mut bare = base.clone();
    bare.robot.payload_head = None;
    let net = Net::new(&bare)?;
    let n = base.joints.len();
    let head = PayloadHead {
        arm: plan.arm.clone(),
        com: plan.com,
        radius: plan.radius,
        weights: vec![0.0; n * FEATURES],
    };
    let built = head.build(&base.joints)?;
    let mut sums = Sums::new(n);
    for (i, rec) in data.records.iter().enumerate() {
        check_lengths(i, rec)?;
        let mut achieved = rec.achieved.clone();
        for m in [&mut achieved.pos, &mut achieved.vel, &mut achieved.acc] {
            *m = m.rows(0, rec.desired.len()).into_owned();
        }
        let (corrected, _) = deploy::corrected(&net, &achieved)?;
        let phi = features(
            &built,
            &deploy::extended(&net, &achieved),
            &corrected,
            rec.desired.len(),
        )?;
        sums.add_record(i, &phi, "residual", |t, j| {
            (rec.command.pos[(t, j)] - corrected.pos[(t, j)], t)
        })?;
    }
    let points = sums.points()?;
    let rss = sums.rss;
    let (weights, rss_after) = solve(&sums, &base.joints, 1.0)?;
    let mut model = base.clone();
    model.robot.payload_head = Some(PayloadHead { weights, ..head });
    model.check()?;
    let count = (points * n) as f64;
    Ok(HeadFit {
        model,
        points,
        rms: [(rss / count).sqrt(), (rss_after / count).sqrt()],
    })
}

/// The head's features of the first `t_len` points: those of the desired points, where a
/// model with a command tail computes them for the `extended` trajectory (its `corrected`
/// commands run on past the end).
fn features(
    built: &deploy::payload::HeadArm,
    extended: &traj::Trajectory,
    corrected: &traj::Trajectory,
    t_len: usize,
) -> Result<Vec<f64>, LearnError> {
    let mut phi = built.features(extended, corrected)?;
    phi.truncate(t_len * extended.dof() * FEATURES);
    Ok(phi)
}

/// A record whose achieved motion or commands are shorter than its desired motion.
fn check_lengths(i: usize, rec: &record::Recording) -> Result<(), LearnError> {
    let t_len = rec.desired.len();
    if rec.achieved.len() < t_len || rec.command.len() < t_len {
        return Err(LearnError::Data(format!(
            "record {i}: {} achieved and {} command samples for {t_len} desired",
            rec.achieved.len(),
            rec.command.len()
        )));
    }
    Ok(())
}

/// The normal equations' sums per joint: ΦᵀΦ, Φᵀr, Σ r² over all joints, and the points.
struct Sums {
    ata: Vec<DMatrix<f64>>,
    atb: Vec<DVector<f64>>,
    rss: f64,
    points: usize,
}

impl Sums {
    fn new(n: usize) -> Sums {
        Sums {
            ata: vec![DMatrix::zeros(FEATURES, FEATURES); n],
            atb: vec![DVector::zeros(FEATURES); n],
            rss: 0.0,
            points: 0,
        }
    }

    /// Adds record `i`'s points: `phi` their features (row-major, as `HeadArm::features`
    /// gives them), `target(t, j)` the value to explain at point t, joint j, with the row it
    /// was read at; `what` names it when it is not finite.
    fn add_record(
        &mut self,
        i: usize,
        phi: &[f64],
        what: &str,
        target: impl Fn(usize, usize) -> (f64, usize),
    ) -> Result<(), LearnError> {
        let n = self.ata.len();
        for (k, f) in phi.chunks_exact(FEATURES).enumerate() {
            let (t, j) = (k / n, k % n);
            let (r, row) = target(t, j);
            if !r.is_finite() {
                return Err(LearnError::NonFinite {
                    what: format!("record {i} {what}"),
                    row,
                    col: j,
                });
            }
            let x = DVector::from_column_slice(f);
            self.ata[j].ger(1.0, &x, &x, 1.0);
            self.atb[j].axpy(r, &x, 1.0);
            self.rss += r * r;
        }
        self.points += phi.len() / (n * FEATURES);
        Ok(())
    }

    /// The points added, if enough to determine the weights.
    fn points(&self) -> Result<usize, LearnError> {
        if self.points < FEATURES {
            return Err(LearnError::Data(format!(
                "{} logged points, the payload head needs at least {FEATURES}",
                self.points
            )));
        }
        Ok(self.points)
    }
}

/// Per joint the ridge solution w of the sums, scaled by `share`, joint-major, and what is
/// left of Σ r² after subtracting share·w·φ from every target.
fn solve(sums: &Sums, joints: &[String], share: f64) -> Result<(Vec<f64>, f64), LearnError> {
    let mut weights = Vec::with_capacity(joints.len() * FEATURES);
    let mut rss_after = sums.rss;
    for (j, (a, b)) in sums.ata.iter().zip(&sums.atb).enumerate() {
        let ridge = RIDGE * a.trace() / FEATURES as f64;
        let reg = a + DMatrix::identity(FEATURES, FEATURES) * ridge;
        let w = reg.cholesky().map(|c| c.solve(b) * share).ok_or_else(|| {
            LearnError::Data(format!(
                "payload head: the logs do not determine joint {}'s weights",
                joints[j]
            ))
        })?;
        if w.iter().any(|v| !v.is_finite()) {
            return Err(LearnError::Data(format!(
                "payload head: non-finite weight for joint {}",
                joints[j]
            )));
        }
        // Σ (r − w·φ)² = Σ r² − 2 w·(Φᵀr) + wᵀ(ΦᵀΦ)w, from the normal equations' sums.
        rss_after += -2.0 * w.dot(b) + (a * &w).dot(&w);
        weights.extend(w.iter());
    }
    Ok((weights, rss_after.max(0.0)))
}

/// How [`refine_payload_head`] steps: the share γ of the projection taken, and the lead λ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Refine {
    /// Share γ of the error's projection added to the weights (0 < γ ≤ 1).
    pub gain: f64,
    /// Lead λ (samples) of the tracking error over the features (at most [`MAX_LEAD`]).
    pub lead: usize,
}

/// The largest lead [`Refine`] accepts (samples).
pub const MAX_LEAD: usize = 20;

/// A logged command may differ from the model's own by this much (rad) and still count as
/// the model's: a real log's commands pass through a recorder and an import (in the
/// simulator they match exactly).
const SAME_COMMAND_RAD: f64 = 1e-3;

impl Refine {
    /// Refuses a gain outside 0 < γ ≤ 1 or a lead beyond [`MAX_LEAD`].
    pub fn check(&self) -> Result<(), LearnError> {
        if !(self.gain.is_finite() && self.gain > 0.0 && self.gain <= 1.0) || self.lead > MAX_LEAD {
            return Err(LearnError::Config(format!(
                "payload head refinement: gain {} (need 0 < γ ≤ 1) and lead {} samples (need ≤ {MAX_LEAD})",
                self.gain, self.lead
            )));
        }
        Ok(())
    }
}

impl Default for Refine {
    /// γ = 0.5, λ = 4 samples: the best of the scan in the module docs.
    fn default() -> Refine {
        Refine { gain: 0.5, lead: 4 }
    }
}

/// `model`'s payload head refined from `data`: logs of the arm, with the payload, running
/// `model`'s own feed-forward (same robot, joints and period; module docs). `rms` is the RMS
/// over all points and joints of the lead-shifted tracking error on the logs (rad), and of
/// what the step leaves of it if the error moved one for one with the offset. Logs whose
/// commands are not `model`'s are refused, naming the record.
pub fn refine_payload_head(
    model: &ModelFile,
    data: &Dataset,
    step: &Refine,
) -> Result<HeadFit, LearnError> {
    step.check()?;
    if model.robot.payload_head.is_none() {
        return Err(LearnError::NoPayloadHead);
    }
    crate::train::check_init(model.arch, model, data)?;
    let net = Net::new(model)?;
    // The head as `Net::new` built it; `deploy::corrected` stops before the head, so `net`
    // also gives the network's corrected commands the features read.
    let built = net.payload_head().ok_or(LearnError::NoPayloadHead)?;
    let n = model.joints.len();
    let mut sums = Sums::new(n);
    for (i, rec) in data.records.iter().enumerate() {
        check_lengths(i, rec)?;
        let d = &rec.desired;
        let (own, _) = deploy::feedforward(&net, d, &data.meta.limits)?;
        for t in 0..d.len() {
            for j in 0..n {
                let gap = (rec.command.pos[(t, j)] - own.pos[(t, j)]).abs();
                if gap.is_nan() || gap > SAME_COMMAND_RAD {
                    return Err(LearnError::Data(format!(
                        "record {i}: command {} rad at point {t}, joint {}, is not the model's \
                         ({} rad): refine on logs of this model's own commands",
                        rec.command.pos[(t, j)],
                        model.joints[j],
                        own.pos[(t, j)]
                    )));
                }
            }
        }
        let (corrected, _) = deploy::corrected(&net, d)?;
        let phi = features(built, &deploy::extended(&net, d), &corrected, d.len())?;
        let last = d.len() - 1;
        sums.add_record(i, &phi, "tracking error", |t, j| {
            let r = (t + step.lead).min(last);
            (d.pos[(r, j)] - rec.achieved.pos[(r, j)], r)
        })?;
    }
    let points = sums.points()?;
    let (dw, rss_after) = solve(&sums, &model.joints, step.gain)?;
    let mut out = model.clone();
    let weights = &mut out
        .robot
        .payload_head
        .as_mut()
        .expect("checked above")
        .weights;
    weights.iter_mut().zip(&dw).for_each(|(w, d)| *w += d);
    out.check()?;
    let count = (points * n) as f64;
    Ok(HeadFit {
        model: out,
        points,
        rms: [(sums.rss / count).sqrt(), (rss_after / count).sqrt()],
    })
}
