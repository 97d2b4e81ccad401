//! The payload head: a correction, fitted to logs, for a payload the network was trained
//! without (issue 13, beyond the paper).
//!
//! **Why not only fine-tuning.** On Baxter with 1.1 kg at the gripper, FIN-DWH fine-tuned on
//! 5 minutes of payload logs still tracks at 0.056 rad, and trained from scratch on 45 minutes
//! of them at 0.041 rad, against 0.015 rad without the payload (BENCHMARKS.md). The payload's
//! gravity torque is a smooth function of all the arm's angles that the DWH's static
//! nonlinearity (32 units behind 14 LTI channels) does not represent. The inner controller's
//! integral cannot absorb it either: Baxter's clamp (1.39 N m) is far below the load.
//!
//! **What the head adds.** To the position command of joint j at desired point t it adds
//! w_j · φ_j(t), a linear combination of [`FEATURES`] features. Each feature is physically
//! motivated and needs neither the controller's gains nor the payload's mass:
//! - for o in 0 and 1, at point t + o: the torque (N m) that a 1 kg point payload at the
//!   head's `com` needs at joint j, split into its gravity part g_j (at rest) and its motion
//!   part m_j (the rest of the inverse dynamics at θ̇d, θ̈d). These come from RNEA on the arm with
//!   that payload, minus RNEA without it, on the arm the head carries;
//! - also for o in 0 and 1, tanh(g_j / s) for s in [`SCALES`] (N m), so the fit can model how
//!   much of a static load the inner controller's clamped integral still holds. This is a
//!   basis, so no gains need to be known;
//! - g_j − LP_τ(g_j) for τ in [`HIGH_PASS_S`] (s), the gravity torque minus its first-order
//!   low-pass along the trajectory (started at the first point): what an inner integral that
//!   *can* hold the load has not yet taken over (Sawyer's holds 2 kg; Baxter's cannot);
//! - for o in [`CORRECTION_AT`] (−3 … 3), the network's own correction (command minus
//!   desired; the position correction in rad, the velocity correction in rad/s). A heavier
//!   arm needs a larger and differently timed version of the correction the network learned
//!   without the payload;
//! - the desired motion at t: θ̇d (rad/s), θ̈d (rad/s²) and tanh(θ̇d / [`FRICTION_SPEED`]),
//!   for what the network leaves of the joint's own viscous, inertial and Coulomb-friction
//!   lag. These matter once the head is refined from its own runs (`learn::payload`): on
//!   Baxter with 1.1 kg, after four one-minute rounds, 0.0185 rad without them, 0.0159 with
//!   the first two and 0.0140 with all three; a second friction scale (0.2 rad/s) added
//!   nothing (BENCHMARKS.md, session 21). They also help the hindsight fit itself (0.0229 →
//!   0.0204 rad), and they are zero at rest;
//! - 1: what is left of the static offset.
//!
//! Points before the first or after the last one repeat the end points. Over the goal blend's
//! last samples (the model's [`GoalBlend`], as the network's correction is blended) the offset
//! fades onto the offset for *holding* the goal: the features there with no motion, no
//! high-passed part, no correction and no desired motion. The inner controller holds the final
//! command until the arm settles, so what is left there must be a rest offset: where the
//! integral holds the load the fit makes it small, where it cannot (Baxter) it is the sag. The
//! velocity command gets the central difference of the offsets (rad/s): one-sided at the ends.
//!
//! **Where it runs.** [`crate::feedforward()`] applies the head after the goal blend and the
//! matching acceleration, and before the limit check, at every point, the first one
//! included. Matching the acceleration to the head's offsets too would make the inner
//! controller's inverse dynamics accelerate a load offset as if it were motion: on Baxter's
//! adaptation study that tracked worse (0.0255 against 0.0232 rad). The arm needs the head's
//! offset to hold the goal, and also to hold the start, where it rests before the motion. The
//! stream ([`crate::Stepper`]) refuses a model with a
//! head, because its features need whole-trajectory RNEA. A model with a head is meant for
//! the arm carrying the payload: without the payload, use the model it was fitted on.
//!
//! The weights are fitted by least squares (`learn::fit_payload_head`) on logs recorded with
//! the payload, by hindsight relabelling, as the networks are trained. Each achieved
//! trajectory is treated as if it had been desired, and the residual between what was sent
//! and the network's corrected command for it is regressed on these features.

use crate::error::DeployError;
use record::GoalBlend;
use robot::{Data, Model, Payload, RobotSpec};
use serde::{Deserialize, Serialize};
use traj::Trajectory;

/// Torque scales of the saturating features tanh(g / s) (N m, for a 1 kg payload).
pub const SCALES: [f64; 4] = [0.1, 0.3, 1.0, 3.0];
/// Time constants (s) of the high-passed gravity features g − LP_τ(g).
pub const HIGH_PASS_S: [f64; 3] = [0.25, 0.5, 1.0];
/// Offsets (points) of the payload-torque features.
const TORQUE_AT: [isize; 2] = [0, 1];
/// Offsets (points) of the network-correction features: ±1 was enough for the hindsight fit,
/// ±3 tracks better once refined (0.0194 → 0.0185 rad, Baxter, four rounds).
pub const CORRECTION_AT: [isize; 7] = [-3, -2, -1, 0, 1, 2, 3];
/// Speed scale (rad/s) of the Coulomb-friction feature tanh(θ̇d / FRICTION_SPEED).
pub const FRICTION_SPEED: f64 = 0.05;
/// Desired-motion features: θ̇d, θ̈d and tanh(θ̇d / [`FRICTION_SPEED`]).
const MOTION: usize = 3;
/// Features per joint: the payload torques with their saturating parts, the high-passed
/// gravity torques, the network's corrections (position and velocity), the desired motion,
/// and the constant.
pub const FEATURES: usize =
    TORQUE_AT.len() * (2 + SCALES.len()) + HIGH_PASS_S.len() + CORRECTION_AT.len() * 2 + MOTION + 1;

/// A payload head as stored in a model file (module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadHead {
    /// The arm whose dynamics give the payload torques, under standard gravity (9.81 m/s²
    /// along the base's −z; a robot description has no gravity of its own). It is carried in
    /// the file, so a deployed model needs no URDF; its joints are the model's.
    pub arm: RobotSpec,
    /// The payload's centre of mass in the end-effector frame (m).
    pub com: [f64; 3],
    /// Radius of the solid sphere the payload's rotational inertia is taken from (m).
    pub radius: f64,
    /// Weights, joint-major: [`FEATURES`] per joint (position offset in rad per feature unit).
    pub weights: Vec<f64>,
}

/// The head ready to run: the arm with a 1 kg payload and without it (each call makes its own
/// RNEA workspaces: batch feed-forward allocates anyway), and the weights.
#[derive(Clone, Debug)]
pub struct HeadArm {
    loaded: Model,
    bare: Model,
    weights: Vec<f64>,
}

impl PayloadHead {
    /// Checks the head against a model of `joints`, and builds its arm.
    pub fn build(&self, joints: &[String]) -> Result<HeadArm, DeployError> {
        let bad = |what: String| DeployError::Param {
            name: "robot.payload_head".into(),
            what,
        };
        let n = joints.len();
        if self.weights.len() != n * FEATURES {
            return Err(bad(format!(
                "{} weights for {n} joints, expected {} ({FEATURES} per joint)",
                self.weights.len(),
                n * FEATURES
            )));
        }
        if let Some(k) = self.weights.iter().position(|w| !w.is_finite()) {
            return Err(bad(format!("weight {k} is {}", self.weights[k])));
        }
        if !self.com.iter().all(|c| c.is_finite()) {
            return Err(bad(format!("com {:?} m is not finite", self.com)));
        }
        if !(self.radius.is_finite() && self.radius >= 0.0) {
            return Err(bad(format!("radius {} m, need ≥ 0", self.radius)));
        }
        // The file's metadata is JSON, which has no infinity: an arm with an infinite limit
        // (other than a continuous joint's) would be written and then fail to load.
        serde_json::to_string(&self.arm)
            .ok()
            .and_then(|j| serde_json::from_str::<RobotSpec>(&j).ok())
            .ok_or_else(|| bad("arm: a limit is infinite, which JSON cannot hold".into()))?;
        let bare = Model::from_spec(&self.arm).map_err(|e| bad(format!("arm: {e}")))?;
        if bare.joint_names() != joints {
            return Err(bad(format!(
                "arm joints {:?}, the model's are {joints:?}",
                bare.joint_names()
            )));
        }
        let mut loaded = bare.clone();
        loaded.set_payload(Some(unit_payload(self.com, self.radius)));
        Ok(HeadArm {
            loaded,
            bare,
            weights: self.weights.clone(),
        })
    }
}

/// A 1 kg solid sphere of `radius` (m) centred at `com` (m, end-effector frame).
fn unit_payload(com: [f64; 3], radius: f64) -> Payload {
    Payload {
        mass: 1.0,
        com: com.into(),
        inertia: nalgebra::Matrix3::identity() * (0.4 * radius * radius),
    }
}

/// One joint's features (module docs): the payload torques [gravity, motion] at each of
/// [`TORQUE_AT`] with the gravity's saturating parts, the high-passed gravity, the network's
/// [position, velocity] correction at each of [`CORRECTION_AT`], the desired [θ̇d, θ̈d], and
/// the constant.
fn fill(
    f: &mut [f64],
    torques: [[f64; 2]; TORQUE_AT.len()],
    hp: [f64; HIGH_PASS_S.len()],
    corr: [[f64; 2]; CORRECTION_AT.len()],
    [v, a]: [f64; 2],
) {
    let mut k = 0;
    let mut put = |v: f64| {
        f[k] = v;
        k += 1;
    };
    for [g, m] in torques {
        put(g);
        put(m);
        for s in SCALES {
            put((g / s).tanh());
        }
    }
    hp.into_iter().for_each(&mut put);
    corr.into_iter().flatten().for_each(&mut put);
    put(v);
    put(a);
    put((v / FRICTION_SPEED).tanh());
    put(1.0);
}

impl HeadArm {
    /// The features of every joint at every point of `desired`, for `corrected` commands
    /// (the network's, lead, filter and goal blend applied): row-major, point t's joint j at
    /// `(t * n + j) * FEATURES`.
    pub fn features(
        &self,
        desired: &Trajectory,
        corrected: &Trajectory,
    ) -> Result<Vec<f64>, DeployError> {
        let (t_len, n) = (desired.len(), desired.dof());
        if corrected.len() != t_len || corrected.dof() != n || self.bare.nq() != n {
            return Err(DeployError::Data(format!(
                "payload head: {t_len} desired points of {n} joints, {} corrected of {}, arm of {}",
                corrected.len(),
                corrected.dof(),
                self.bare.nq()
            )));
        }
        if t_len == 0 {
            return Ok(Vec::new());
        }
        let torques = self.torques(desired)?;
        // g − LP_τ(g), the low-pass started at rest on the first point's torque.
        let mut lp: Vec<[f64; HIGH_PASS_S.len()]> =
            (0..n).map(|j| [torques[j][0]; HIGH_PASS_S.len()]).collect();
        let mut hp = vec![[0.0; HIGH_PASS_S.len()]; t_len * n];
        for t in 0..t_len {
            for j in 0..n {
                let g = torques[t * n + j][0];
                for (i, tau) in HIGH_PASS_S.iter().enumerate() {
                    lp[j][i] += (desired.dt / tau).min(1.0) * (g - lp[j][i]);
                    hp[t * n + j][i] = g - lp[j][i];
                }
            }
        }
        let mut out = vec![0.0; t_len * n * FEATURES];
        let at = |t: usize, o: isize| (t as isize + o).clamp(0, t_len as isize - 1) as usize;
        for t in 0..t_len {
            for j in 0..n {
                let corr = CORRECTION_AT.map(|o| {
                    let r = at(t, o);
                    [
                        corrected.pos[(r, j)] - desired.pos[(r, j)],
                        corrected.vel[(r, j)] - desired.vel[(r, j)],
                    ]
                });
                fill(
                    &mut out[(t * n + j) * FEATURES..(t * n + j + 1) * FEATURES],
                    TORQUE_AT.map(|o| torques[at(t, o) * n + j]),
                    hp[t * n + j],
                    corr,
                    [desired.vel[(t, j)], desired.acc[(t, j)]],
                );
            }
        }
        Ok(out)
    }

    /// Per point and joint, the 1 kg payload's [gravity, motion] torque (N m).
    fn torques(&self, d: &Trajectory) -> Result<Vec<[f64; 2]>, DeployError> {
        let n = d.dof();
        let (mut dl, mut db) = (Data::new(&self.loaded), Data::new(&self.bare));
        let mut out = Vec::with_capacity(d.len() * n);
        let err = |e: robot::RobotError| DeployError::Data(format!("payload head: {e}"));
        for t in 0..d.len() {
            let q: Vec<f64> = d.pos.row(t).iter().copied().collect();
            let v: Vec<f64> = d.vel.row(t).iter().copied().collect();
            let a: Vec<f64> = d.acc.row(t).iter().copied().collect();
            let gl = robot::gravity(&self.loaded, &mut dl, &q)
                .map_err(err)?
                .to_vec();
            let gb = robot::gravity(&self.bare, &mut db, &q)
                .map_err(err)?
                .to_vec();
            let tl = robot::rnea(&self.loaded, &mut dl, &q, &v, &a).map_err(err)?;
            let tb = robot::rnea(&self.bare, &mut db, &q, &v, &a).map_err(err)?;
            for j in 0..n {
                let g = gl[j] - gb[j];
                out.push([g, tl[j] - tb[j] - g]);
            }
        }
        Ok(out)
    }

    /// Adds the head's offsets to `cmd`, the corrected commands for `desired` ending by
    /// `blend`: w · φ to every position, blended over `blend`'s last samples (as the network's
    /// correction is) onto the offset for holding the goal at rest (the features there with no
    /// motion, no high-passed part, no correction and no desired motion), and the offsets'
    /// central difference (rad/s) to every velocity.
    pub fn apply(
        &self,
        cmd: &mut Trajectory,
        desired: &Trajectory,
        blend: &GoalBlend,
    ) -> Result<(), DeployError> {
        let phi = self.features(desired, cmd)?;
        let (t_len, n) = (desired.len(), desired.dof());
        let dot = |j: usize, f: &[f64]| -> f64 {
            let w = &self.weights[j * FEATURES..(j + 1) * FEATURES];
            f.iter().zip(w).map(|(f, w)| f * w).sum()
        };
        let mut off: Vec<f64> = phi
            .chunks_exact(FEATURES)
            .enumerate()
            .map(|(k, f)| dot(k % n, f))
            .collect();
        if t_len > 0 {
            let goal = &phi[(t_len - 1) * n * FEATURES..];
            let mut f = [0.0; FEATURES];
            let k = blend.samples(desired).min(t_len);
            for j in 0..n {
                let g = goal[j * FEATURES];
                let rest = [[g, 0.0]; TORQUE_AT.len()];
                fill(
                    &mut f,
                    rest,
                    [0.0; HIGH_PASS_S.len()],
                    [[0.0; 2]; CORRECTION_AT.len()],
                    [0.0; 2],
                );
                let rest = dot(j, &f);
                for t in t_len - k..t_len {
                    let o = &mut off[t * n + j];
                    *o = rest + GoalBlend::kept(t, t_len, k) * (*o - rest);
                }
            }
        }
        for t in 0..t_len {
            let (a, b) = (t.saturating_sub(1), (t + 1).min(t_len - 1));
            for j in 0..n {
                cmd.pos[(t, j)] += off[t * n + j];
                if b > a {
                    cmd.vel[(t, j)] +=
                        (off[b * n + j] - off[a * n + j]) / ((b - a) as f64 * cmd.dt);
                }
            }
        }
        Ok(())
    }
}
