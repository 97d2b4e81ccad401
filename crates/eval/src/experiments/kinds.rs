//! Motion kinds beyond the training distribution ([`traj::kinds`]): the baseline and every
//! learned method on held-out motions of each kind ([`kinds_suite`]), and which training mix of
//! kinds generalises best ([`mix_study`]).
//!
//! Within a kind every method runs the same motions (the kind's evaluation streams for the
//! setup's seed) with the same noise seeds (motion `i`: `sim::job_seed(seed, i)`), so the
//! comparison is paired as in the main table; the functional kind's motions are the main
//! table's.

use super::execute::{evaluate, Control};
use super::main_table::simulator;
use super::setup::{Methods, Setup};
use crate::results::{KindRow, KindsSummary};
use crate::schedule::Learned;
use crate::EvalError;
use learn::{RunOptions, TrainConfig};
use serde::{Deserialize, Serialize};
use sim::Mode;
use std::collections::BTreeMap;
use std::path::Path;
use traj::{Kind, Mix};

/// `n` held-out motions of every kind in [`Kind::ALL`] at maximum joint speed `speed` (rad/s;
/// the slow and fast kinds use their own), run by the baseline and every learned model of
/// `methods`; improvements are over the kind's baseline.
pub fn kinds_suite(
    setup: &Setup,
    methods: &Methods,
    n: usize,
    speed: f64,
) -> Result<KindsSummary, EvalError> {
    if n < 2 {
        return Err(EvalError::InvalidOption {
            what: "kinds suite motions per kind",
            value: format!("{n} (at least 2 for a confidence interval)"),
        });
    }
    if !(speed.is_finite() && speed > 0.0) {
        return Err(EvalError::InvalidOption {
            what: "kinds suite speed",
            value: format!("{speed} rad/s"),
        });
    }
    let sim = simulator(setup, 0.0)?;
    let model = setup.profile.model()?;
    let cfg = setup.profile.gen_config();
    let mut kinds = Vec::with_capacity(Kind::ALL.len());
    for kind in Kind::ALL {
        let name = kind.name();
        let motions =
            traj::kind_eval_set(&model, &cfg, kind, n, speed, setup.seed).map_err(|source| {
                EvalError::Traj {
                    what: format!("{n} `{name}` evaluation motions at {speed} rad/s"),
                    source,
                }
            })?;
        let run = |key: &str, control| {
            let stage = format!("kinds {name}: {key}");
            evaluate(setup, &sim, control, (key, &stage), &motions, 0, false)
        };
        let base = run("baseline", Control::Baseline)?;
        let b = base.stats(&format!("{name}.baseline"))?;
        let mut rows = BTreeMap::new();
        let mut no_later = BTreeMap::new();
        rows.insert("baseline".to_string(), base.summary("baseline", None)?);
        for (key, m) in methods.learned() {
            let done = run(key, Control::Learned(m))?;
            let settled = (done.metrics.iter().zip(&base.metrics))
                .filter(|(m, b)| m[3] <= b[3])
                .count();
            no_later.insert(key.to_string(), settled);
            rows.insert(key.to_string(), done.summary(key, Some(b))?);
        }
        kinds.push(KindRow {
            kind: name.to_string(),
            speed: kind.speed(speed),
            methods: rows,
            no_later,
        });
    }
    Ok(KindsSummary { n, speed, kinds })
}

/// The settings of [`mix_study`].
#[derive(Clone, Debug)]
pub struct MixStudy {
    /// The training mixes to compare.
    pub mixes: Vec<Mix>,
    /// Robot time of every mix's training data (minutes; the paper's set is 45).
    pub minutes: f64,
    /// Seed of the training motions, their plant noise and the training runs.
    pub train_seed: u64,
    /// Held-out motions per kind of the suite, and its maximum joint speed (rad/s).
    pub n: usize,
    pub speed: f64,
    /// The training options of FIN and FIN-DWH for a seed: [`Learned::config`] for the
    /// schedule's own, or a shorter run for tests.
    pub config: fn(Learned, u64) -> TrainConfig,
}

/// One training mix of [`mix_study`] and the kinds suite of the FIN-DWH trained on it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MixRow {
    /// The mix, as `foresight collect --kinds` takes it.
    pub mix: String,
    /// Trajectories in its training data.
    pub trajectories: usize,
    pub suite: KindsSummary,
}

impl MixRow {
    /// Per kind, FIN-DWH's joint position improvement over the kind's baseline (%).
    pub fn fin_dwh_pos_pct(&self) -> Vec<(&str, Option<f64>)> {
        (self.suite.kinds.iter())
            .map(|k| {
                let pct = (k.methods.get("fin_dwh"))
                    .and_then(|m| m.improvement_pct)
                    .and_then(|i| i.pos);
                (k.kind.as_str(), pct)
            })
            .collect()
    }
}

/// For every mix: collect `minutes` of its training motions on the plant (`position_w_id`, no
/// payload), train FIN and then FIN-DWH on them (models in `work/mix{i}_{fin,fin_dwh}
/// .safetensors`), tune FIN-DWH's correction lead and goal blend on the mix's last training motions, and run the kinds suite with that FIN-DWH. Rows in the order of the mixes.
pub fn mix_study(setup: &Setup, study: &MixStudy, work: &Path) -> Result<Vec<MixRow>, EvalError> {
    let learn_err = |m: Learned| {
        move |source| EvalError::Learn {
            method: m.key().into(),
            source: Box::new(source),
        }
    };
    let opts = RunOptions {
        progress: None,
        resume: false,
    };
    let plant = super::simulator(setup, 0.0)?;
    let mut rows = Vec::with_capacity(study.mixes.len());
    for (i, mix) in study.mixes.iter().enumerate() {
        let stage = format!("mix {mix}: collect");
        let data = sim::mixed_dataset(
            setup.profile,
            mix,
            study.minutes,
            study.train_seed,
            Mode::PositionWId,
            0.0,
            |done, total| (setup.progress)(&stage, done, total),
        )?;
        let out = |m: Learned| work.join(format!("mix{i}_{}.safetensors", m.key()));
        let train = |m: Learned, fin| {
            let cfg = (study.config)(m, study.train_seed);
            learn::train(m.arch(), &data, &cfg, fin, &out(m), &opts).map_err(learn_err(m))
        };
        let fin = train(Learned::Fin, None)?;
        let mut fin_dwh = train(Learned::FinDwh, Some(&fin))?;
        let key = Learned::FinDwh.key();
        let path = out(Learned::FinDwh);
        super::tune::tune_and_save(setup, &plant, &mut fin_dwh, &data, key, &path)?;
        let methods = Methods {
            fin_dwh: Some(&fin_dwh),
            ..Methods::default()
        };
        rows.push(MixRow {
            mix: mix.to_string(),
            trajectories: data.records.len(),
            suite: kinds_suite(setup, &methods, study.n, study.speed)?,
        });
    }
    Ok(rows)
}
