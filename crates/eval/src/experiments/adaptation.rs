//! Payload adaptation (issue 13): the paper trains FIN-DWH without payload and never adapts
//! it. Here it is adapted two ways from the same logs: fine-tuned ([`learn::finetune`]), and
//! given a payload head ([`learn::fit_payload_head`], `deploy::payload`; the network
//! unchanged). Both use N minutes of logs recorded with a payload by the training generator ([`sim::dataset`], what `foresight collect --payload` runs) under
//! a seed of their own, and evaluated on the first motions of the main evaluation set carrying
//! the payload, beside the baseline and the unadapted model, and without the payload, to show
//! what adaptation costs the no-payload case.
//!
//! The logs for each N are collected afresh; since motion `i` and its noise depend only on
//! (seed, `i`), a shorter log is the start of a longer one, as on an arm that keeps logging.
//! Evaluation motion `i` gets the noise seed `sim::job_seed(seed, i)` in every run, as in the
//! payload table, so all numbers are paired. The ILC oracle runs on the same motions with the
//! payload and without it, so each fine-tune's share of the baseline → ILC gap can be set
//! beside the no-payload model's: it is the limit of what adaptation could regain.

use super::execute::{baseline_and_fin_dwh, evaluate, Control, Evaluated};
use super::ilc::IlcOptions;
use super::main_table::simulator;
use super::setup::Setup;
use crate::results::{AdaptationLimits, AdaptationRow, AdaptationSummary, HeadStats};
use crate::stat::Stat;
use crate::EvalError;
use deploy::{Arch, ModelFile};
use learn::{RunOptions, TrainConfig};
use sim::{Mode, Simulator};
use std::path::Path;
use traj::Sample;

/// What the adaptation study runs.
#[derive(Clone, Debug, PartialEq)]
pub struct AdaptationPlan {
    /// Minutes of payload logs per fine-tune, in report order (the issue: 1, 2, 5, 10).
    pub minutes: Vec<f64>,
    /// Payload at the gripper while logging and evaluating (kg; the issue: 1.1).
    pub payload_kg: f64,
    /// Evaluation motions, the first of the main set (the issue: about 20).
    pub n_eval: usize,
    /// Maximum joint speed of the evaluation motions (rad/s), the main set's.
    pub speed: f64,
    /// Seed of the payload logs' motions and noise.
    pub data_seed: u64,
    /// Fine-tuning options (default [`TrainConfig::finetune`]).
    pub finetune: TrainConfig,
}

impl AdaptationPlan {
    /// The issue's study for a run seeded `seed`: 1, 2, 5 and 10 minutes at 1.1 kg, 20 motions
    /// at 1.0 rad/s, the fine-tune preset with `seed`. The logs use seed `seed + 1`, so their
    /// motions differ from the no-payload training set's (collected with `seed`).
    pub fn issue(seed: u64) -> AdaptationPlan {
        AdaptationPlan {
            minutes: vec![1.0, 2.0, 5.0, 10.0],
            payload_kg: 1.1,
            n_eval: 20,
            speed: 1.0,
            data_seed: seed.wrapping_add(1),
            finetune: TrainConfig {
                seed,
                ..TrainConfig::finetune(Arch::FinDwh)
            },
        }
    }

    /// Rejects an empty or non-positive list of minutes, a non-positive payload or speed, and
    /// fewer than two evaluation motions (no confidence interval).
    pub fn validate(&self) -> Result<(), EvalError> {
        let bad = |what, value: String| Err(EvalError::InvalidOption { what, value });
        if self.minutes.is_empty() {
            return bad("adaptation minutes", "[] (at least one amount)".into());
        }
        if let Some(m) = self.minutes.iter().find(|m| !(m.is_finite() && **m > 0.0)) {
            return bad("adaptation minutes", format!("{m} min"));
        }
        if !(self.payload_kg.is_finite() && self.payload_kg > 0.0) {
            return bad("adaptation payload", format!("{} kg", self.payload_kg));
        }
        if !(self.speed.is_finite() && self.speed > 0.0) {
            return bad("adaptation speed", format!("{} rad/s", self.speed));
        }
        if self.n_eval < 2 {
            return bad(
                "adaptation n_eval",
                format!("{} (at least 2 for a confidence interval)", self.n_eval),
            );
        }
        Ok(())
    }
}

/// The mean position error of `run` (rad), `key` naming it in errors.
fn pos(run: &Evaluated, key: &str) -> Result<Stat, EvalError> {
    Ok(run.stats(key)?[0])
}

/// FIN-DWH `model` on `motions` on the plant `sim`, its position error.
fn fin_dwh_pos(
    setup: &Setup,
    sim: &Simulator,
    model: &ModelFile,
    stage: &str,
    motions: &[Sample],
) -> Result<Stat, EvalError> {
    run_pos(
        setup,
        sim,
        Control::Learned(model),
        ("fin_dwh", stage),
        motions,
    )
}

/// The position error of `control` on `motions` on the plant `sim`, `key` naming it.
fn run_pos(
    setup: &Setup,
    sim: &Simulator,
    control: Control,
    (key, stage): (&str, &str),
    motions: &[Sample],
) -> Result<Stat, EvalError> {
    let run = evaluate(setup, sim, control, (key, stage), motions, 0, false)?;
    pos(&run, stage)
}

/// The ILC oracle with and without the payload, and the baseline without it.
fn limits(
    setup: &Setup,
    (loaded, free): (&Simulator, &Simulator),
    motions: &[Sample],
) -> Result<AdaptationLimits, EvalError> {
    let ilc = IlcOptions::default();
    Ok(AdaptationLimits {
        ilc_payload: run_pos(
            setup,
            loaded,
            Control::Ilc(&ilc),
            ("ilc", "adaptation, payload: ilc"),
            motions,
        )?,
        ilc_no_payload: run_pos(
            setup,
            free,
            Control::Ilc(&ilc),
            ("ilc", "adaptation, no payload: ilc"),
            motions,
        )?,
        baseline_no_payload: run_pos(
            setup,
            free,
            Control::Baseline,
            ("baseline", "adaptation, no payload: baseline"),
            motions,
        )?,
    })
}

/// `base` with a payload head fitted to `data` ([`learn::fit_payload_head`]) for `plan` (the
/// profile's arm and payload shape), written to `<work>/fin_dwh_head_<N>min.safetensors`. Its
/// lead and goal blend stay `base`'s: the head was fitted to the commands they give.
fn payload_head(
    setup: &Setup,
    (base, plan): (&ModelFile, &learn::HeadPlan),
    data: &record::Dataset,
    label: &str,
    work: &Path,
    minutes: f64,
) -> Result<ModelFile, EvalError> {
    let stage = format!("{label}: payload head");
    (setup.progress)(&stage, 0, 1);
    let learn_err = |source| EvalError::Learn {
        method: format!("payload head on {minutes} min"),
        source: Box::new(source),
    };
    let model = learn::fit_payload_head(base, data, plan)
        .map_err(learn_err)?
        .model;
    let out = work.join(format!("fin_dwh_head_{minutes}min.safetensors"));
    model
        .save(&out)
        .map_err(|e| learn_err(learn::LearnError::Deploy(e)))?;
    (setup.progress)(&stage, 1, 1);
    Ok(model)
}

/// Runs `plan` from `base`, a FIN-DWH trained without payload, writing each fine-tuned model
/// to `<work>/fin_dwh_adapt_<N>min.safetensors` (with its loss curve and checkpoint beside it),
/// its correction lead and goal blend tuned again on the payload logs' last motions, with the
/// payload.
pub fn adaptation(
    setup: &Setup,
    base: &ModelFile,
    plan: &AdaptationPlan,
    work: &Path,
) -> Result<AdaptationSummary, EvalError> {
    plan.validate()?;
    if base.arch != Arch::FinDwh {
        return Err(EvalError::InvalidOption {
            what: "adaptation base model",
            value: format!("{} (need fin-dwh)", base.arch),
        });
    }
    let kg = plan.payload_kg;
    let motions =
        crate::calibrate::eval_motions(setup.profile, plan.n_eval, plan.speed, setup.seed)?;
    let (loaded, free) = (simulator(setup, kg)?, simulator(setup, 0.0)?);
    let what = format!("adaptation {kg} kg");
    let (baseline, unadapted) =
        baseline_and_fin_dwh(setup, &loaded, base, &what, &motions, 0, false)?;
    let stage = "adaptation, no payload: fin_dwh".to_string();
    let unadapted_no_payload = fin_dwh_pos(setup, &free, base, &stage, &motions)?;
    let limits = limits(setup, (&loaded, &free), &motions)?;
    let head_plan = learn::HeadPlan {
        arm: free.arm().spec(),
        com: setup.profile.payload.com,
        radius: setup.profile.payload.radius,
    };
    let mut rows = Vec::with_capacity(plan.minutes.len());
    for &minutes in &plan.minutes {
        let label = format!("adaptation {minutes} min");
        let collect = format!("{label}: collect");
        let data = sim::dataset(
            setup.profile,
            minutes,
            plan.data_seed,
            Mode::PositionWId,
            kg,
            |done, total| (setup.progress)(&collect, done, total),
        )
        .map_err(|source| EvalError::Plant {
            what: format!("{minutes} min of logs with {kg} kg"),
            source: Box::new(source),
        })?;
        let tune = format!("{label}: fine-tune");
        (setup.progress)(&tune, 0, 1);
        let out = work.join(format!("fin_dwh_adapt_{minutes}min.safetensors"));
        let opts = RunOptions::default();
        let mut tuned = learn::finetune(Arch::FinDwh, &data, &plan.finetune, base, &out, &opts)
            .map_err(|source| EvalError::Learn {
                method: format!("fin_dwh fine-tuned on {minutes} min"),
                source: Box::new(source),
            })?;
        (setup.progress)(&tune, 1, 1);
        super::tune::tune_and_save(setup, &loaded, &mut tuned, &data, &label, &out)?;
        let (epochs, best_epoch) = tuned
            .train
            .as_ref()
            .map_or((0, 0), |t| (t.epochs, t.best_epoch));
        let head = payload_head(setup, (base, &head_plan), &data, &label, work, minutes)?;
        let head = HeadStats {
            payload: fin_dwh_pos(
                setup,
                &loaded,
                &head,
                &format!("{label}: payload head"),
                &motions,
            )?,
            no_payload: fin_dwh_pos(
                setup,
                &free,
                &head,
                &format!("{label}: payload head, no payload"),
                &motions,
            )?,
        };
        rows.push(AdaptationRow {
            minutes,
            trajectories: data.records.len(),
            epochs,
            best_epoch,
            payload: fin_dwh_pos(
                setup,
                &loaded,
                &tuned,
                &format!("{label}: payload"),
                &motions,
            )?,
            no_payload: fin_dwh_pos(
                setup,
                &free,
                &tuned,
                &format!("{label}: no payload"),
                &motions,
            )?,
            head: Some(head),
        });
    }
    Ok(AdaptationSummary {
        payload_kg: kg,
        n: motions.len(),
        data_seed: plan.data_seed,
        baseline_payload: pos(&baseline, "adaptation baseline")?,
        unadapted_payload: pos(&unadapted, "adaptation fin_dwh")?,
        unadapted_no_payload,
        rows,
        limits: Some(limits),
    })
}
