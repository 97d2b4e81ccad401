//! Payload adaptation (issue 13): the paper trains FIN-DWH without payload and never adapts
//! it. Here it is adapted two ways from the same logs: fine-tuned ([`learn::finetune`]), and
//! given a payload head ([`learn::fit_payload_head`], `deploy::payload`; the network
//! unchanged). Both use N minutes of logs recorded with a payload by the training generator ([`sim::dataset`], what `foresight collect --payload` runs) under
//! a seed of their own, and evaluated on the first motions of the main evaluation set carrying
//! the payload, beside the baseline and the unadapted model, and without the payload, to show
//! what adaptation costs the no-payload case.
//!
//! A third adaptation refines the head from its own runs ([`learn::refine_payload_head`]): the
//! head fitted on the first `round_minutes` of the logs, then N / `round_minutes` − 1 rounds
//! (rounded to whole rounds; none below one round),
//! each a fresh `round_minutes` of training motions (seeded `sim::job_seed(data_seed, round)`)
//! run with the current head's commands, so it too has used N minutes of payload logs in all.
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
    /// Minutes of training motions per round of the refined head (module docs; 1).
    pub round_minutes: f64,
    /// How each round refines the head (default [`learn::Refine`]).
    pub refine: learn::Refine,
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
            round_minutes: 1.0,
            refine: learn::Refine::default(),
        }
    }

    /// Rejects an empty or non-positive list of minutes, a non-positive payload or speed,
    /// fewer than two evaluation motions (no confidence interval), a non-positive round and a
    /// refinement step out of range.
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
        if !(self.round_minutes.is_finite() && self.round_minutes > 0.0) {
            return bad(
                "adaptation round_minutes",
                format!("{} min", self.round_minutes),
            );
        }
        if let Err(e) = self.refine.check() {
            return bad("adaptation refine", e.to_string());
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

/// The logs of `net`'s feed-forward run on `motions` on `profile`'s plant (`run`: mode,
/// payload in kg, noise seed; [`sim::commanded_dataset`]): what a refinement round, or
/// `foresight collect --model`, records. Commands are clamped into the profile arm's limits,
/// as deployment clamps them.
pub fn own_runs(
    profile: &sim::Profile,
    net: &deploy::Net,
    motions: &[Sample],
    run: (Mode, f64, u64),
    progress: impl Fn(usize, usize) + Sync,
) -> Result<record::Dataset, EvalError> {
    let arm = profile.model()?;
    let commands = motions
        .iter()
        .enumerate()
        .map(|(index, m)| {
            deploy::feedforward(net, &m.traj, arm.limits())
                .map(|c| c.0)
                .map_err(|source| EvalError::Deploy {
                    method: "feed-forward of the motions to log".into(),
                    index,
                    source: Box::new(source),
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(sim::commanded_dataset(
        profile, motions, &commands, run, progress,
    )?)
}

/// The refined heads (module docs) for each of `plan.minutes`, written to
/// `<work>/fin_dwh_refined_<N>min.safetensors`; `None` where N is below one round. Rounds run
/// once, in order, the head after each kept for the N that ends there.
fn refined_heads(
    setup: &Setup,
    (base, head_plan): (&ModelFile, &learn::HeadPlan),
    plan: &AdaptationPlan,
    work: &Path,
) -> Result<Vec<Option<ModelFile>>, EvalError> {
    let round = plan.round_minutes;
    let rounds_for = |n: f64| (n >= round).then(|| (n / round).round() as usize - 1);
    let last = plan.minutes.iter().filter_map(|&n| rounds_for(n)).max();
    let Some(last) = last else {
        return Ok(vec![None; plan.minutes.len()]);
    };
    let kg = plan.payload_kg;
    let label = "adaptation, refined head";
    let first = sim::dataset(
        setup.profile,
        round,
        plan.data_seed,
        Mode::PositionWId,
        kg,
        |_, _| {},
    )
    .map_err(|source| EvalError::Plant {
        what: format!("{round} min of logs with {kg} kg"),
        source: Box::new(source),
    })?;
    let learn_err = |r: usize, source| EvalError::Learn {
        method: format!("payload head, refinement round {r}"),
        source: Box::new(source),
    };
    let mut head = learn::fit_payload_head(base, &first, head_plan)
        .map_err(|e| learn_err(0, e))?
        .model;
    let arm = setup.profile.model()?;
    let mut heads = vec![head.clone()];
    for r in 1..=last {
        (setup.progress)(label, r - 1, last);
        let seed = sim::job_seed(plan.data_seed, r);
        let motions = traj::training_set(&arm, &setup.profile.gen_config(), round, seed)?;
        let net = deploy::Net::new(&head).map_err(|e| learn_err(r, e.into()))?;
        let run = (Mode::PositionWId, kg, seed);
        let logs = own_runs(setup.profile, &net, &motions, run, |_, _| {})?;
        head = learn::refine_payload_head(&head, &logs, &plan.refine)
            .map_err(|e| learn_err(r, e))?
            .model;
        heads.push(head.clone());
    }
    (setup.progress)(label, last, last);
    plan.minutes
        .iter()
        .map(|&n| {
            rounds_for(n)
                .map(|k| {
                    let out = work.join(format!("fin_dwh_refined_{n}min.safetensors"));
                    heads[k].save(&out).map_err(|source| EvalError::Model {
                        path: out,
                        source: Box::new(source),
                    })?;
                    Ok(heads[k].clone())
                })
                .transpose()
        })
        .collect()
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
    let refined = refined_heads(setup, (base, &head_plan), plan, work)?;
    let mut rows = Vec::with_capacity(plan.minutes.len());
    for (&minutes, refined) in plan.minutes.iter().zip(&refined) {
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
        let stats = |model: &ModelFile, what: &str| -> Result<HeadStats, EvalError> {
            Ok(HeadStats {
                payload: fin_dwh_pos(setup, &loaded, model, &format!("{label}: {what}"), &motions)?,
                no_payload: fin_dwh_pos(
                    setup,
                    &free,
                    model,
                    &format!("{label}: {what}, no payload"),
                    &motions,
                )?,
            })
        };
        let head = stats(&head, "payload head")?;
        let refined = refined
            .as_ref()
            .map(|m| stats(m, "refined payload head"))
            .transpose()?;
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
            refined,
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
