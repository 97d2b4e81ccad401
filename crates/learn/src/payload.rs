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
    let mut ata = vec![DMatrix::<f64>::zeros(FEATURES, FEATURES); n];
    let mut atb = vec![DVector::<f64>::zeros(FEATURES); n];
    let mut points = 0usize;
    let mut rss = 0.0;
    for (i, rec) in data.records.iter().enumerate() {
        let t_len = rec.desired.len();
        if rec.achieved.len() < t_len || rec.command.len() < t_len {
            return Err(LearnError::Data(format!(
                "record {i}: {} achieved and {} command samples for {t_len} desired",
                rec.achieved.len(),
                rec.command.len()
            )));
        }
        let mut achieved = rec.achieved.clone();
        for m in [&mut achieved.pos, &mut achieved.vel, &mut achieved.acc] {
            *m = m.rows(0, t_len).into_owned();
        }
        let (corrected, _) = deploy::corrected(&net, &achieved)?;
        let phi = built.features(&achieved, &corrected)?;
        for t in 0..t_len {
            for j in 0..n {
                let r = rec.command.pos[(t, j)] - corrected.pos[(t, j)];
                if !r.is_finite() {
                    return Err(LearnError::NonFinite {
                        what: format!("record {i} residual"),
                        row: t,
                        col: j,
                    });
                }
                let x = DVector::from_column_slice(
                    &phi[(t * n + j) * FEATURES..(t * n + j + 1) * FEATURES],
                );
                ata[j].ger(1.0, &x, &x, 1.0);
                atb[j].axpy(r, &x, 1.0);
                rss += r * r;
            }
        }
        points += t_len;
    }
    if points < FEATURES {
        return Err(LearnError::Data(format!(
            "{points} logged points, the payload head needs at least {FEATURES}"
        )));
    }
    let mut weights = Vec::with_capacity(n * FEATURES);
    let mut rss_after = rss;
    for (j, (a, b)) in ata.into_iter().zip(&atb).enumerate() {
        let ridge = RIDGE * a.trace() / FEATURES as f64;
        let a_plain = a.clone();
        let a = a + DMatrix::identity(FEATURES, FEATURES) * ridge;
        let w = a.cholesky().map(|c| c.solve(b)).ok_or_else(|| {
            LearnError::Data(format!(
                "payload head: the logs do not determine joint {}'s weights",
                base.joints[j]
            ))
        })?;
        if w.iter().any(|v| !v.is_finite()) {
            return Err(LearnError::Data(format!(
                "payload head: non-finite weight for joint {}",
                base.joints[j]
            )));
        }
        // Σ (r − w·φ)² = Σ r² − 2 w·(Φᵀr) + wᵀ(ΦᵀΦ)w, from the normal equations' sums.
        rss_after += -2.0 * w.dot(b) + (&a_plain * &w).dot(&w);
        weights.extend(w.iter());
    }
    let mut model = base.clone();
    model.robot.payload_head = Some(PayloadHead { weights, ..head });
    model.check()?;
    let count = (points * n) as f64;
    Ok(HeadFit {
        model,
        points,
        rms: [(rss / count).sqrt(), (rss_after.max(0.0) / count).sqrt()],
    })
}
