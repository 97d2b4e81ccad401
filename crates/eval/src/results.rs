//! Everything the evaluation measured, as written to `report/results.json`.
//!
//! Units: joint position errors in rad, joint velocity errors in rad/s (both per trajectory
//! point, summed over joints), end-effector errors in cm, times in s, distances in m unless a
//! field name says `_cm`. Improvements are percent over the baseline (positive = better).
//! [`Results::check_finite`] refuses NaN and infinities before anything is written.

use crate::stat::{improvement_pct, Stat};
use crate::EvalError;
use record::GoalBlend;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Improvement over the baseline per metric, percent; `None` where the baseline is zero.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Improvement {
    pub pos: Option<f64>,
    pub vel: Option<f64>,
    pub eef_cm: Option<f64>,
    pub extra_s: Option<f64>,
}

impl Improvement {
    /// Improvement of each metric's mean over the baseline's (see [`improvement_pct`]).
    pub fn over(baseline: [Stat; 4], method: [Stat; 4]) -> Improvement {
        let p = |i: usize| improvement_pct(baseline[i].mean, method[i].mean);
        Improvement {
            pos: p(0),
            vel: p(1),
            eef_cm: p(2),
            extra_s: p(3),
        }
    }
}

/// One method's row of Tables I and II.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MethodSummary {
    /// Trajectories evaluated.
    pub n: usize,
    pub pos: Stat,
    pub vel: Stat,
    pub eef_cm: Stat,
    pub extra_s: Stat,
    /// Velocity error against the plant's true, noise-free velocity (rad/s): a simulator-only
    /// diagnostic beside `vel`, which is against the measured estimate as on a real arm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vel_true: Option<Stat>,
    /// The sensor's own velocity error, measured against true (rad/s): the floor the measured
    /// `vel` cannot go below by much, whatever the command (simulator-only diagnostic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vel_sensor: Option<Stat>,
    /// Wall time of the model's feed-forward per trajectory (s); `None` for the plain controllers.
    pub runtime_s: Option<Stat>,
    /// Command points clamped to the joint limits by the feed-forward, over all trajectories.
    pub clamped_points: Option<usize>,
    /// Improvement over the baseline; `None` for the baseline itself.
    pub improvement_pct: Option<Improvement>,
    /// For a method trained with several seeds: each seed's means and their spread. The
    /// statistics above are then over the per-trajectory mean across seeds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seeds: Option<SeedSpread>,
}

/// A learned method's results per training seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeedSpread {
    /// The training seeds, primary first.
    pub seeds: Vec<u64>,
    /// Per seed: mean [pos (rad), vel (rad/s), eef (cm), extra (s)] over the trajectories.
    pub means: Vec<[f64; 4]>,
    /// Sample standard deviation of the seed means, per metric (0 with one seed).
    pub sd: [f64; 4],
}

impl SeedSpread {
    /// The spread of per-seed means `means` (one row per seed).
    pub fn of(seeds: Vec<u64>, means: Vec<[f64; 4]>) -> SeedSpread {
        let sd = std::array::from_fn(|k| {
            crate::stat::sd(&means.iter().map(|m| m[k]).collect::<Vec<_>>())
        });
        SeedSpread { seeds, means, sd }
    }

    /// In how many seeds `self`'s metric `k` is below `other`'s, of the seeds both have.
    pub fn below(&self, other: &SeedSpread, k: usize) -> (usize, usize) {
        let pairs: Vec<(f64, f64)> = self
            .seeds
            .iter()
            .zip(&self.means)
            .filter_map(|(s, m)| {
                let i = other.seeds.iter().position(|o| o == s)?;
                Some((m[k], other.means[i][k]))
            })
            .collect();
        (pairs.iter().filter(|(a, b)| a < b).count(), pairs.len())
    }
}

impl MethodSummary {
    /// The four tracking metrics in table order: position, velocity, end effector, extra time.
    pub fn metrics(&self) -> [Stat; 4] {
        [self.pos, self.vel, self.eef_cm, self.extra_s]
    }
}

/// One (payload, method) row of Table III.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PayloadRow {
    /// Payload at the gripper (kg).
    pub kg: f64,
    /// `baseline` or `fin_dwh`.
    pub method: String,
    pub n: usize,
    pub pos: Stat,
    pub vel: Stat,
    pub eef_cm: Stat,
    pub extra_s: Stat,
    /// Improvement over the baseline at the same payload; `None` for the baseline.
    pub improvement_pct: Option<Improvement>,
}

/// One (speed, method) point of the error-versus-maximum-speed figure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpeedRow {
    /// Maximum joint speed the trajectories were parameterised for (rad/s).
    pub speed: f64,
    pub method: String,
    pub n: usize,
    pub pos: Stat,
    pub vel: Stat,
    pub eef_cm: Stat,
}

/// One random pre-grasp placement: the goal, the box, and the minimum signed distance between
/// the end-effector sphere and the box along each path (m; negative = collision).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PregraspTrial {
    /// Pre-grasp end-effector position in the base frame (m).
    pub goal_m: [f64; 3],
    /// Unit approach direction at the goal (base frame).
    pub approach: [f64; 3],
    /// Box centre in the base frame (m).
    pub box_centre_m: [f64; 3],
    pub desired_clearance_m: f64,
    pub baseline_clearance_m: f64,
    pub fin_dwh_clearance_m: f64,
}

/// The pre-grasp experiment over random placements.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PregraspSummary {
    pub trials: usize,
    /// Radius of the sphere around the gripper frame origin (m).
    pub sphere_radius_m: f64,
    /// Gap between the sphere at the goal and the box's near face (m).
    pub margin_m: f64,
    /// Half side lengths of the box: along the approach, across, and vertical-ish (m).
    pub box_half_extents_m: [f64; 3],
    /// Placements where even the desired path touches the box (should be 0).
    pub desired_collisions: usize,
    pub baseline_collisions: usize,
    pub fin_dwh_collisions: usize,
    /// Minimum clearance per trial, mean and CI (cm).
    pub baseline_clearance_cm: Stat,
    pub fin_dwh_clearance_cm: Stat,
    pub per_trial: Vec<PregraspTrial>,
}

/// One motion kind of the kinds suite: every method on the same held-out motions and noise.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KindRow {
    /// The kind's name (`traj::Kind::name`: functional, sines, long, holds, line, slow, fast).
    pub kind: String,
    /// Maximum joint speed the kind's motions were made for (rad/s).
    pub speed: f64,
    /// Keyed `baseline` and the learned methods' keys; improvements over this kind's baseline.
    pub methods: BTreeMap<String, MethodSummary>,
    /// Per learned method: on how many of the kind's motions it settles no later than the
    /// baseline does on the same motion (of [`KindsSummary::n`]). Absent in files written
    /// before it was counted.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub no_later: BTreeMap<String, usize>,
}

/// The kinds suite: the baseline and the learned methods on held-out motions of every kind.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KindsSummary {
    /// Motions per kind.
    pub n: usize,
    /// Requested maximum joint speed (rad/s; the slow and fast kinds use their own).
    pub speed: f64,
    pub kinds: Vec<KindRow>,
}

/// One amount of payload logs of the adaptation study: FIN-DWH fine-tuned on them, evaluated
/// with and without the payload (joint position error per point, rad).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AdaptationRow {
    /// Minutes of payload logs asked for (the generator rounds up to whole triples of motions).
    pub minutes: f64,
    /// Recordings in those logs.
    pub trajectories: usize,
    /// Fine-tuning epochs run, and the (0-based) epoch whose weights were kept.
    pub epochs: usize,
    pub best_epoch: usize,
    /// The fine-tuned FIN-DWH carrying the payload.
    pub payload: Stat,
    /// The fine-tuned FIN-DWH without it (does adaptation cost the no-payload case?).
    pub no_payload: Stat,
    /// The unadapted FIN-DWH with a payload head fitted to the same logs
    /// (`learn::fit_payload_head`), carrying the payload and without it (absent in files
    /// written before the head existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub head: Option<HeadStats>,
    /// The head refined from its own runs over the same total minutes of payload logs
    /// (`learn::refine_payload_head`; absent below one round and in older files).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refined: Option<HeadStats>,
}

/// A payload head's joint position error per point (rad) with the payload and without it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeadStats {
    /// Carrying the payload it was fitted for.
    pub payload: Stat,
    /// Without it.
    pub no_payload: Stat,
}

/// The payload-adaptation study (issue 13): FIN-DWH trained without payload, fine-tuned on a
/// few minutes of logs recorded with one. Joint position errors per point (rad, summed over
/// joints) on the first motions of the main evaluation set, paired noise seeds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AdaptationSummary {
    /// Payload at the gripper while logging and evaluating (kg).
    pub payload_kg: f64,
    /// Evaluation motions behind every number.
    pub n: usize,
    /// Seed of the payload logs' motions and noise (not the training set's).
    pub data_seed: u64,
    /// The baseline carrying the payload.
    pub baseline_payload: Stat,
    /// FIN-DWH before adaptation, carrying the payload and without it.
    pub unadapted_payload: Stat,
    pub unadapted_no_payload: Stat,
    /// One row per amount of logs, in the order asked for.
    pub rows: Vec<AdaptationRow>,
    /// The limits on the same motions: the ILC oracle with the payload and without it, and
    /// the baseline without it (absent in files written before they were measured).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<AdaptationLimits>,
}

/// What bounds the adaptation study: the ILC oracle ([`crate::experiments::ilc`]) on the
/// study's motions with the payload and without it, and the baseline without it, so each
/// fine-tune's share of the baseline → ILC gap can be set beside the no-payload model's.
/// Joint position error per point (rad, summed over joints). `baseline_no_payload` equals the
/// payload table's 0 kg baseline on the same motions; it is kept here so the study stands
/// alone.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AdaptationLimits {
    /// The ILC oracle carrying the payload.
    pub ilc_payload: Stat,
    /// The ILC oracle without it.
    pub ilc_no_payload: Stat,
    /// The baseline without the payload.
    pub baseline_no_payload: Stat,
}

/// How the numbers were produced, so a reader can rerun them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    /// Plant profile name (e.g. `baxter`).
    pub profile: String,
    /// Seed of the held-out evaluation trajectories and plant noise.
    pub seed: u64,
    /// Maximum joint speed of the main evaluation set (rad/s).
    pub speed: f64,
    /// Whether this was a reduced (`--quick`) run.
    pub quick: bool,
    /// Number of joints the joint errors are summed over (0 in files written before it was
    /// recorded).
    #[serde(default)]
    pub joints: usize,
    /// Training seeds of the learned models, primary first (the payload, speed, pre-grasp and
    /// example experiments use the primary seed's models); empty in older files.
    #[serde(default)]
    pub training_seeds: Vec<u64>,
}

/// Every number of the evaluation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Results {
    pub run: RunInfo,
    /// Tables I and II and the ablation, keyed `baseline`, `position`, `fc`, `rnn`, `dwh`,
    /// `fin_dwh`, `fin_dwh_unfrozen`; methods that were not run are absent.
    pub methods: BTreeMap<String, MethodSummary>,
    pub payload: Vec<PayloadRow>,
    pub speed_sweep: Vec<SpeedRow>,
    pub pregrasp: Option<PregraspSummary>,
    /// The motion-kinds suite, when it was run (absent from older files).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kinds: Option<KindsSummary>,
    /// The lookahead study (`experiments::lookahead`), when run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lookahead: Option<Vec<LookaheadRow>>,
    /// The training-mix study (`experiments::kinds::mix_study`), when run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mixes: Option<Vec<crate::experiments::MixRow>>,
    /// The payload-adaptation study, when it was run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adaptation: Option<AdaptationSummary>,
    /// Each model of the main tables' deployment settings, tuned on training motions
    /// (`experiments::tune`): its correction lead and goal blend, when tuned.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tuning: Option<Vec<TuneRow>>,
}

/// One model's deployment settings, tuned on the plant with training motions
/// (`experiments::tune`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TuneRow {
    /// The method's key (`fin_dwh`, …).
    pub method: String,
    /// Its training seed.
    pub seed: u64,
    /// The correction lead kept (s).
    pub lead_s: f64,
    /// Per candidate lead: the lead (s) and the mean joint position error on the lead's tuning
    /// motions (rad).
    pub lead_curve: Vec<[f64; 2]>,
    /// The goal blend kept.
    pub goal_blend: GoalBlend,
    /// Per candidate blend, with the kept lead: the rule and its means on the blend's tuning
    /// motions. The first is the rule the model was trained with (its arm's).
    pub blend_curve: Vec<BlendPoint>,
}

/// One candidate goal blend's means on the tuning motions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BlendPoint {
    /// The rule.
    pub rule: GoalBlend,
    /// Mean joint position error (rad).
    pub pos: f64,
    /// Mean extra time to settle (s).
    pub extra_s: f64,
}

/// One method with one lookahead k in the lookahead study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LookaheadRow {
    /// Future desired points in the window (the paper's 1).
    pub lookahead: usize,
    /// `dwh` or `fin_dwh`.
    pub method: String,
    /// FIN-DWH: the FIN predictions its DWH reads (`deploy::ModelFile::fin_steps`); 1 for
    /// the paper's FIN-DWH and for DWH.
    #[serde(default = "one")]
    pub fin_steps: usize,
    /// Trainable parameters (FIN-DWH: without its frozen FIN).
    pub params: usize,
    /// The four metrics (over the per-trajectory mean across training seeds, with the seeds'
    /// spread), the feed-forward runtime per trajectory (the first seed's model) and the
    /// improvement over the baseline on the same motions.
    pub summary: MethodSummary,
}

fn one() -> usize {
    1
}

impl LookaheadRow {
    /// The method as the report names it: `DWH`, `FIN-DWH`, or `FIN-DWH, s FIN steps`.
    pub fn name(&self) -> String {
        match (self.method.as_str(), self.fin_steps) {
            ("fin_dwh", 1) => "FIN-DWH".into(),
            ("fin_dwh", s) => format!("FIN-DWH, {s} FIN steps"),
            ("dwh", _) => "DWH".into(),
            (m, _) => m.into(),
        }
    }
}

/// Walks a value and reports the path of the first non-finite number.
trait Finite {
    fn check(&self, path: &str) -> Result<(), EvalError>;
}

impl Finite for f64 {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        if self.is_finite() {
            Ok(())
        } else {
            Err(EvalError::NonFinite {
                field: path.to_string(),
                value: *self,
            })
        }
    }
}

impl<T: Finite> Finite for Option<T> {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        self.as_ref().map_or(Ok(()), |v| v.check(path))
    }
}

impl<const N: usize> Finite for [f64; N] {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        self.iter()
            .enumerate()
            .try_for_each(|(i, v)| v.check(&format!("{path}[{i}]")))
    }
}

/// `check_fields!(self, path, a, b, ...)` checks each named field under `path.field`.
macro_rules! check_fields {
    ($s:expr, $path:expr, $($f:ident),+) => {{
        $( $s.$f.check(&format!("{}.{}", $path, stringify!($f)))?; )+
        Ok::<(), EvalError>(())
    }};
}

impl Finite for Stat {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        check_fields!(self, path, mean, ci95)
    }
}

impl Finite for Improvement {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        check_fields!(self, path, pos, vel, eef_cm, extra_s)
    }
}

impl Finite for MethodSummary {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        check_fields!(
            self,
            path,
            pos,
            vel,
            eef_cm,
            extra_s,
            vel_true,
            vel_sensor,
            runtime_s,
            improvement_pct,
            seeds
        )
    }
}

impl Finite for SeedSpread {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        let rows = self
            .means
            .iter()
            .enumerate()
            .map(|(i, m)| (format!("means[{i}]"), m));
        for (name, m) in rows.chain([("sd".to_string(), &self.sd)]) {
            for (k, v) in m.iter().enumerate() {
                v.check(&format!("{path}.{name}[{k}]"))?;
            }
        }
        Ok(())
    }
}

impl Finite for PayloadRow {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        check_fields!(self, path, kg, pos, vel, eef_cm, extra_s, improvement_pct)
    }
}

impl Finite for SpeedRow {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        check_fields!(self, path, speed, pos, vel, eef_cm)
    }
}

impl Finite for LookaheadRow {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        check_fields!(self, path, summary)
    }
}

impl<T: Finite> Finite for Vec<T> {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        self.iter()
            .enumerate()
            .try_for_each(|(i, v)| v.check(&format!("{path}[{i}]")))
    }
}

impl Finite for PregraspTrial {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        check_fields!(
            self,
            path,
            goal_m,
            approach,
            box_centre_m,
            desired_clearance_m,
            baseline_clearance_m,
            fin_dwh_clearance_m
        )
    }
}

impl Finite for PregraspSummary {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        check_fields!(
            self,
            path,
            sphere_radius_m,
            margin_m,
            box_half_extents_m,
            baseline_clearance_cm,
            fin_dwh_clearance_cm
        )?;
        for (i, t) in self.per_trial.iter().enumerate() {
            t.check(&format!("{path}.per_trial[{i}]"))?;
        }
        Ok(())
    }
}

impl Finite for KindsSummary {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        self.speed.check(&format!("{path}.speed"))?;
        for row in &self.kinds {
            let at = format!("{path}.{}", row.kind);
            row.speed.check(&format!("{at}.speed"))?;
            for (name, m) in &row.methods {
                m.check(&format!("{at}.{name}"))?;
            }
        }
        Ok(())
    }
}

impl Finite for AdaptationRow {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        check_fields!(self, path, minutes, payload, no_payload, head, refined)
    }
}

impl Finite for HeadStats {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        check_fields!(self, path, payload, no_payload)
    }
}

impl Finite for AdaptationLimits {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        check_fields!(self, path, ilc_payload, ilc_no_payload, baseline_no_payload)
    }
}

impl Finite for AdaptationSummary {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        check_fields!(
            self,
            path,
            payload_kg,
            baseline_payload,
            unadapted_payload,
            unadapted_no_payload,
            limits
        )?;
        for (i, r) in self.rows.iter().enumerate() {
            r.check(&format!("{path}.rows[{i}]"))?;
        }
        Ok(())
    }
}

impl Results {
    /// Refuse any NaN or infinity, naming its field path (e.g. `methods.fc.pos.mean`).
    pub fn check_finite(&self) -> Result<(), EvalError> {
        self.run.speed.check("run.speed")?;
        for (name, m) in &self.methods {
            m.check(&format!("methods.{name}"))?;
        }
        for (i, r) in self.payload.iter().enumerate() {
            r.check(&format!("payload[{i}]"))?;
        }
        for (i, r) in self.speed_sweep.iter().enumerate() {
            r.check(&format!("speed_sweep[{i}]"))?;
        }
        self.pregrasp.check("pregrasp")?;
        self.kinds.check("kinds")?;
        self.lookahead.check("lookahead")?;
        for (i, m) in self.mixes.iter().flatten().enumerate() {
            m.suite.check(&format!("mixes[{i}].suite"))?;
        }
        self.tuning.check("tuning")?;
        self.adaptation.check("adaptation")
    }
}

impl Finite for TuneRow {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        Finite::check(&self.goal_blend, &format!("{path}.goal_blend"))?;
        check_fields!(self, path, lead_s, lead_curve, blend_curve)
    }
}

impl Finite for BlendPoint {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        Finite::check(&self.rule, &format!("{path}.rule"))?;
        check_fields!(self, path, pos, extra_s)
    }
}

/// (`GoalBlend::check` is the rule's own range check; this is the finiteness walk's.)
impl Finite for GoalBlend {
    fn check(&self, path: &str) -> Result<(), EvalError> {
        check_fields!(self, path, decel_share, decel_offset_s, min_s, max_s)
    }
}
