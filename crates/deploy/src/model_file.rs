//! A trained model on disk: safetensors with dynoNet/PyTorch tensor names, plus one metadata
//! entry that says what the model is for.
//!
//! Tensors are f32 and named as in dynoNet's reference model (`branch1.G1.b_coeff` (out, in, n_b),
//! `branch1.F.net.0.weight` (out, in), …), so a DWH file loads straight into dynoNet. The FIN
//! inside a FIN-DWH is stored alongside under the `fin.` prefix (`fin.net.0.weight`, …).
//!
//! Metadata (format version 3): the one `foresight` entry (see `record::tensors`) holds the
//! JSON object `Header`: `format` = `foresight-model`, `version`, `architecture`, `kind`
//! (`inverse`: outputs are commands; `forward`: outputs are predicted arm states), `robot`
//! (name, per-joint limits: position (rad; `null` = unbounded), velocity (rad/s), effort
//! (N m), acceleration (rad/s², where known), `goal_blend` ([`GoalBlend`]) when it is not
//! the default, and `payload_head` ([`PayloadHead`]: the arm, the payload's centre and radius,
//! and the weights) when the model has one), `joints`, `dt` (s), `lookahead` (the future
//! points k of the input window, [`crate::window`]; written only when it is not the paper's 1,
//! and a file without it reads as k = 1), `lead_s` (s, the correction lead,
//! [`crate::advance_correction`]; written only when not 0, and a file without it reads as 0),
//! `normalisation` ([`Norm`]), `training`
//! ([`TrainInfo`], when trained) and, for FIN-DWH, `fin` (the FIN's normalisation, training
//! and lookahead, and `steps`, the FIN predictions the DWH reads, written only when not the
//! paper's 1). The object's keys are written in sorted order, so the same model gives the
//! same bytes. Files of format 2 (before the robot and the single entry) are refused with
//! their version named.
//!
//! A network's output is a *residual*: the physical output is the input window's next point
//! `[θ(t+1), θ̇(t+1)]` plus the destandardised network output (see [`crate::window`]).
//!
//! **FIN-DWH wiring**, exactly: the window x (W = 3N(k + 1) values, 6N at k = 1) is
//! standardised with `normalisation`'s input statistics, giving x̂. The FIN, whose own lookahead
//! k_f is at most k, gets the first W_f = 3N(k_f + 1) values of x̂ (the window it was trained
//! on) restandardised into its own statistics,
//! x̂_f = x̂ · s_in / s_in,fin + (m_in − m_in,fin) / s_in,fin, and its raw (standardised,
//! residual) output ŷ_f (2N) is appended without the skip connection: the DWH branches read
//! concat(x̂, ŷ_f) (W + 2N channels, 8N at k = 1). The DWH output ŷ (2N) is destandardised with
//! `normalisation`'s output statistics and added to x's next point.
//!
//! **Several FIN steps** (`fin.steps` = s > 1, beyond the paper): the FIN also runs on the
//! windows that start 1, …, s − 1 points later inside x (values 3Nj … 3Nj + W_f − 1 of x̂ for
//! step j, restandardised from those channels' statistics the same way), so it predicts the arm
//! at t + 1, …, t + s; the s outputs are appended in that order (W + 2Ns channels). It needs
//! k_f + s − 1 ≤ k.

use crate::arch::{Arch, FIN_PREFIX};
use crate::error::DeployError;
use crate::norm::Norm;
use crate::params::{Param, Params};
use crate::payload::{HeadArm, PayloadHead};
use crate::window::check_lookahead;
use record::{tensors, GoalBlend};
use robot::JointLimit;
use safetensors::tensor::Dtype;
use safetensors::SafeTensors;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Value of the header's `format`.
pub const FORMAT: &str = "foresight-model";
/// The model file version this build writes and reads.
pub const MODEL_VERSION: u32 = 3;
const EXPECTED: &str = "a Foresight model (.safetensors)";

/// The robot a model was trained for: its name, its joint limits (one per joint) and how
/// its commands end.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotInfo {
    /// Robot name, e.g. `baxter_left`.
    pub name: String,
    /// Limits, in the model's joint order.
    pub limits: Vec<JointLimit>,
    /// How this model's commands end ([`GoalBlend`]): the arm's rule from the training data,
    /// unless tuned for the model on the plant (`eval::tune_and_save`); left out of the file when
    /// it is the default, and a file without it reads as the current default
    /// ([`GoalBlend::is_default`]).
    #[serde(default, skip_serializing_if = "GoalBlend::is_default")]
    pub goal_blend: GoalBlend,
    /// The correction for a payload the network was trained without ([`PayloadHead`]),
    /// fitted to logs recorded with it; absent (and left out of the file) for none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub payload_head: Option<PayloadHead>,
}

/// How a model was trained.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainInfo {
    /// The training options, as the trainer wrote them (`learn::TrainConfig`).
    pub config: serde_json::Value,
    /// SHA-256 of the training dataset.
    pub dataset_sha256: String,
    /// Epochs run.
    pub epochs: usize,
    /// Epoch (0-based) whose weights were kept (lowest validation loss).
    pub best_epoch: usize,
    /// Validation MSE (standardised units) of the kept weights.
    pub best_val_loss: f64,
    /// FIN-DWH only: whether the FIN was trained too (the ablation).
    pub train_fin: bool,
    /// LTI (output, input) pairs of the kept weights outside the stability triangle
    /// ([`ModelFile::unstable_lti_pairs`]).
    pub unstable_lti_pairs: usize,
}

/// A model: architecture, robot, joints, sample period, standardisation and weights.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelFile {
    /// Which architecture (and so whether it is an inverse or a forward model).
    pub arch: Arch,
    /// The robot it was trained for.
    pub robot: RobotInfo,
    /// Joint names, in column order.
    pub joints: Vec<String>,
    /// Sample period the model was trained at (s).
    pub dt: f64,
    /// Future points k in the input window (at least 1; the paper's 1), see [`crate::window`].
    pub lookahead: usize,
    /// Input/output standardisation.
    pub norm: Norm,
    /// The architecture's tensors, in [`Arch::specs`] order (names without prefix).
    pub params: Params,
    /// FIN-DWH only: the FIN inside it.
    pub fin: Option<Box<ModelFile>>,
    /// FIN-DWH only: how many FIN predictions the DWH reads, s ≥ 1 (the paper's 1): the FIN
    /// on the windows starting at t, …, t + s − 1 inside this model's window, predicting the arm
    /// at t + 1, …, t + s (module docs). 1 for the other architectures.
    pub fin_steps: usize,
    /// How far feed-forward advances this model's correction (s; 0 to
    /// [`crate::MAX_LEAD_S`]): 0 as trained, set by tuning on the plant ([`crate::advance_correction`]).
    pub lead_s: f64,
    /// Training provenance, when trained.
    pub train: Option<TrainInfo>,
}

/// The FIN inside a FIN-DWH file: its statistics and provenance.
#[derive(Serialize, Deserialize)]
struct FinHeader {
    normalisation: Norm,
    training: Option<TrainInfo>,
    #[serde(default = "paper_one", skip_serializing_if = "is_paper_one")]
    lookahead: usize,
    #[serde(default = "paper_one", skip_serializing_if = "is_paper_one")]
    steps: usize,
}

/// The paper's lookahead k and FIN steps, both 1: what a model file or training
/// configuration without the key means (a serde default, shared with `learn`).
pub fn paper_one() -> usize {
    1
}

/// True for [`paper_one`]'s value: the key is then left out of the file.
pub fn is_paper_one(k: &usize) -> bool {
    *k == paper_one()
}

/// The metadata object of a model file (module docs).
#[derive(Serialize, Deserialize)]
struct Header {
    format: String,
    version: u32,
    architecture: Arch,
    kind: String,
    robot: RobotInfo,
    joints: Vec<String>,
    dt: f64,
    #[serde(default = "paper_one", skip_serializing_if = "is_paper_one")]
    lookahead: usize,
    #[serde(default, skip_serializing_if = "is_zero")]
    lead_s: f64,
    normalisation: Norm,
    training: Option<TrainInfo>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fin: Option<FinHeader>,
}

/// True for a lead of zero: the key is then left out of the file.
fn is_zero(lead_s: &f64) -> bool {
    *lead_s == 0.0
}

fn bad(path: &Path, what: impl Into<String>) -> DeployError {
    DeployError::BadFile {
        path: path.to_path_buf(),
        what: what.into(),
    }
}

/// The version of a model file written before format 3 (`format` = `foresight-model/2` as
/// its own metadata key), if `bytes` are one.
fn legacy_version(bytes: &[u8]) -> Option<String> {
    let (_, meta) = SafeTensors::read_metadata(bytes).ok()?;
    let f = meta.metadata().as_ref()?.get("format")?;
    f.strip_prefix("foresight-model/").map(str::to_string)
}

impl ModelFile {
    /// The file's bytes (safetensors with the one metadata entry).
    pub fn to_bytes(&self) -> Result<Vec<u8>, DeployError> {
        self.check()?;
        let header = Header {
            format: FORMAT.into(),
            version: MODEL_VERSION,
            architecture: self.arch,
            kind: self.arch.kind().into(),
            robot: self.robot.clone(),
            joints: self.joints.clone(),
            dt: self.dt,
            lookahead: self.lookahead,
            lead_s: self.lead_s,
            normalisation: self.norm.clone(),
            training: self.train.clone(),
            fin: self.fin.as_ref().map(|f| FinHeader {
                normalisation: f.norm.clone(),
                training: f.train.clone(),
                lookahead: f.lookahead,
                steps: self.fin_steps,
            }),
        };
        let header = serde_json::to_value(&header).expect("plain data serialises");
        let tensor = |name: String, p: &Param| {
            (
                name,
                Dtype::F32,
                p.shape.clone(),
                tensors::f32_bytes(&p.data),
            )
        };
        let mut list: Vec<tensors::Owned> = self
            .params
            .list
            .iter()
            .map(|p| tensor(p.name.clone(), p))
            .collect();
        if let Some(fin) = &self.fin {
            list.extend(
                fin.params
                    .list
                    .iter()
                    .map(|p| tensor(format!("{FIN_PREFIX}{}", p.name), p)),
            );
        }
        tensors::serialize(&list, &header).map_err(|what| DeployError::Param {
            name: "(all)".into(),
            what,
        })
    }

    /// Writes the model atomically (temporary file, fsync, rename).
    pub fn save(&self, path: &Path) -> Result<(), DeployError> {
        Ok(record::write_atomic(path, &self.to_bytes()?)?)
    }

    /// Reads a model written by [`ModelFile::save`]; `path` only names errors.
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<ModelFile, DeployError> {
        if let Some(found) = legacy_version(bytes) {
            return Err(DeployError::Version {
                path: path.to_path_buf(),
                found,
                supported: MODEL_VERSION,
            });
        }
        let (st, header) = tensors::open(bytes, path, FORMAT, EXPECTED)?;
        let version = &header["version"];
        if version.as_u64() != Some(u64::from(MODEL_VERSION)) {
            return Err(DeployError::Version {
                path: path.to_path_buf(),
                found: version.to_string(),
                supported: MODEL_VERSION,
            });
        }
        let h: Header =
            serde_json::from_value(header).map_err(|e| bad(path, format!("metadata: {e}")))?;
        if h.kind != h.architecture.kind() {
            return Err(bad(
                path,
                format!(
                    "metadata `kind` is `{}`, but a `{}` model is {}",
                    h.kind,
                    h.architecture,
                    h.architecture.kind()
                ),
            ));
        }
        for k in std::iter::once(h.lookahead).chain(h.fin.as_ref().map(|f| f.lookahead)) {
            check_lookahead(k).map_err(|what| bad(path, what))?;
        }
        let mut all = Params::default();
        for (name, view) in st.tensors() {
            if view.dtype() != Dtype::F32 {
                return Err(bad(
                    path,
                    format!("tensor `{name}` is {:?}, expected F32", view.dtype()),
                ));
            }
            all.list.push(Param {
                name,
                shape: view.shape().to_vec(),
                data: tensors::f32s(view.data()),
            });
        }
        let n = h.joints.len();
        let param = |e: DeployError| bad(path, e.to_string());
        let mut fin_params = all.take_prefixed(FIN_PREFIX);
        let fin_steps = h.fin.as_ref().map_or(1, |f| f.steps);
        let params = all
            .take(&h.architecture.specs_steps(n, h.lookahead, fin_steps))
            .map_err(param)?;
        if let Some(extra) = all.list.first() {
            return Err(bad(
                path,
                format!(
                    "tensor `{}` is not part of a `{}`",
                    extra.name, h.architecture
                ),
            ));
        }
        let fin = match (h.architecture, h.fin) {
            (Arch::FinDwh, Some(f)) => Some(Box::new(ModelFile {
                arch: Arch::Fin,
                // The payload head corrects the FIN-DWH's commands, not the FIN's predictions.
                robot: RobotInfo {
                    payload_head: None,
                    ..h.robot.clone()
                },
                joints: h.joints.clone(),
                dt: h.dt,
                lookahead: f.lookahead,
                norm: f.normalisation,
                params: fin_params
                    .take(&Arch::Fin.specs(n, f.lookahead))
                    .map_err(param)?,
                fin: None,
                fin_steps: 1,
                lead_s: 0.0,
                train: f.training,
            })),
            (Arch::FinDwh, None) => return Err(bad(path, "metadata `fin` missing")),
            _ => None,
        };
        let m = ModelFile {
            arch: h.architecture,
            robot: h.robot,
            joints: h.joints,
            dt: h.dt,
            lookahead: h.lookahead,
            norm: h.normalisation,
            params,
            fin,
            fin_steps,
            lead_s: h.lead_s,
            train: h.training,
        };
        m.check().map_err(param)?;
        Ok(m)
    }

    /// Reads a model file (its header is checked before the whole file is read).
    pub fn load(path: &Path) -> Result<ModelFile, DeployError> {
        let bytes = tensors::read(path, EXPECTED)?;
        ModelFile::from_bytes(&bytes, path)
    }

    /// Number of LTI (output, input) pairs whose denominator 1 + a₁q⁻¹ + a₂q⁻² has a pole on or
    /// outside the unit circle (stable iff |a₂| < 1 and |a₁| < 1 + a₂). The coefficients are
    /// unconstrained, as in dynoNet; an unstable pair makes the output grow along a sequence.
    pub fn unstable_lti_pairs(&self) -> usize {
        self.params
            .list
            .iter()
            .filter(|p| p.name.ends_with(".a_coeff") && p.shape.last() == Some(&2))
            .flat_map(|p| p.data.chunks_exact(2))
            .filter(|a| {
                let (a1, a2) = (a[0] as f64, a[1] as f64);
                !(a2.abs() < 1.0 && a1.abs() < 1.0 + a2)
            })
            .count()
    }

    /// Consistency of sizes, finiteness of every weight and statistic, and sane limits.
    pub fn check(&self) -> Result<(), DeployError> {
        self.check_built().map(drop)
    }

    /// [`ModelFile::check`], giving back the payload head it built to check it, so that
    /// [`crate::Net::new`] does not build the head's arm a second time.
    pub(crate) fn check_built(&self) -> Result<Option<HeadArm>, DeployError> {
        let n = self.joints.len();
        let param = |name: &str, what: String| DeployError::Param {
            name: name.into(),
            what,
        };
        if n == 0 {
            return Err(param("joints", "no joints".into()));
        }
        let k = self.lookahead;
        check_lookahead(k).map_err(|what| param("lookahead", what))?;
        let w = crate::window::width(n, k);
        let sizes = [
            ("in_mean", self.norm.in_mean.len(), w),
            ("in_std", self.norm.in_std.len(), w),
            ("out_mean", self.norm.out_mean.len(), 2 * n),
            ("out_std", self.norm.out_std.len(), 2 * n),
        ];
        for (what, got, want) in sizes {
            if got != want {
                return Err(param(
                    &format!("normalisation.{what}"),
                    format!("{got} channels for {n} joints and lookahead {k}, expected {want}"),
                ));
            }
        }
        let n = &self.norm;
        if [&n.in_mean, &n.in_std, &n.out_mean, &n.out_std]
            .iter()
            .any(|s| s.iter().any(|v| !v.is_finite()))
            || n.in_std.iter().chain(&n.out_std).any(|s| *s <= 0.0)
        {
            return Err(param(
                "normalisation",
                "non-finite statistic or non-positive standard deviation".into(),
            ));
        }
        crate::check_lead(self.lead_s).map_err(|what| param("lead_s", what))?;
        let head = match &self.robot.payload_head {
            Some(h) => Some(h.build(&self.joints)?),
            None => None,
        };
        self.robot
            .goal_blend
            .check()
            .map_err(|e| param("robot.goal_blend", e.to_string()))?;
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(param(
                "dt",
                format!("{} s is not a positive sample period", self.dt),
            ));
        }
        if self.robot.limits.len() != self.joints.len() {
            return Err(param(
                "robot.limits",
                format!(
                    "{} limits for {} joints",
                    self.robot.limits.len(),
                    self.joints.len()
                ),
            ));
        }
        for (j, l) in self.joints.iter().zip(&self.robot.limits) {
            let ok = !l.lower.is_nan()
                && !l.upper.is_nan()
                && l.lower <= l.upper
                && l.velocity.is_finite()
                && l.velocity > 0.0
                && l.acceleration.is_none_or(|a| a.is_finite() && a > 0.0);
            if !ok {
                return Err(param(
                    &format!("robot.limits.{j}"),
                    format!("{l:?} is not a valid limit"),
                ));
            }
        }
        let s = self.fin_steps;
        match (&self.fin, self.arch) {
            (Some(f), Arch::FinDwh)
                if f.arch == Arch::Fin
                    && f.joints == self.joints
                    && s >= 1
                    && f.lookahead.saturating_add(s - 1) <= k => {}
            (None, a) if a != Arch::FinDwh && s == 1 => {}
            _ => {
                return Err(param(
                    FIN_PREFIX,
                    format!(
                        "FIN-DWH needs a FIN over the same joints whose lookahead plus its {s} \
                         step(s) less one is at most its own lookahead {k}; other models have \
                         none, and 1 step"
                    ),
                ))
            }
        }
        self.params.check(&self.specs())?;
        self.fin.as_deref().map_or(Ok(()), ModelFile::check)?;
        Ok(head)
    }

    /// FIN-DWH: the inputs of its FIN's [`ModelFile::fin_steps`] runs, in order, each as
    /// (first value of the standardised window x̂ it reads, 3Nj for run j; scale; shift), the
    /// run reading `x̂[from + c]·scale[c] + shift[c]` for the FIN's value c (module docs). Empty
    /// for the other architectures.
    pub fn fin_runs(&self) -> Vec<(usize, Vec<f64>, Vec<f64>)> {
        let Some(f) = self.fin.as_deref() else {
            return Vec::new();
        };
        let point = crate::window::width(self.joints.len(), 0);
        (0..self.fin_steps)
            .map(|j| {
                let (scale, shift) = self.norm.input_map_into(&f.norm, point * j);
                (point * j, scale, shift)
            })
            .collect()
    }

    /// The layer table of this model ([`Arch::layout_steps`] for its joints, lookahead and FIN
    /// steps).
    pub fn layout(&self) -> crate::arch::Layout {
        self.arch
            .layout_steps(self.joints.len(), self.lookahead, self.fin_steps)
    }

    /// The trainable tensors this model must have ([`Arch::specs_steps`]; FIN-DWH: without its
    /// FIN).
    pub fn specs(&self) -> Vec<crate::arch::Spec> {
        self.arch
            .specs_steps(self.joints.len(), self.lookahead, self.fin_steps)
    }
}
