//! The payload-adaptation study at tiny scale (a minute of logs, a few epochs): its baseline
//! and unadapted numbers are the payload table's on the same motions, its logs are the
//! training generator's, and the fine-tuned file starts from the base, keeps its FIN and
//! improves on the payload logs; the payload head is the base with a head, better with the
//! payload than the base; its limits are the ILC oracle's on the same motions and
//! plants, rebuilt here from `ilc::learn` and the simulator.

mod common;

use deploy::{Arch, ModelFile};
use eval::{adaptation, payload_table, AdaptationPlan, EvalError, Methods};
use learn::{RunOptions, TrainConfig};
use sim::{Mode, Profile};

const SEED: u64 = 2024;

/// A FIN-DWH trained for a few epochs on a minute without payload.
fn base(profile: &Profile, dir: &std::path::Path) -> ModelFile {
    let data = sim::dataset(profile, 1.0, SEED, Mode::PositionWId, 0.0, |_, _| {}).unwrap();
    let cfg = TrainConfig {
        epochs: 3,
        seed: SEED,
        ..TrainConfig::quick(Arch::FinDwh)
    };
    let out = dir.join("fin_dwh.safetensors");
    learn::train(
        Arch::FinDwh,
        &data,
        &cfg,
        None,
        &out,
        &RunOptions::default(),
    )
    .unwrap()
}

#[test]
fn a_minute_of_payload_logs_fine_tunes_fin_dwh_and_is_scored_like_the_payload_table() {
    let profile = Profile::baxter();
    let setup = common::setup(&profile, SEED);
    let dir = tempfile::tempdir().unwrap();
    let base = base(&profile, dir.path());
    let plan = AdaptationPlan {
        minutes: vec![1.0],
        n_eval: 3,
        finetune: TrainConfig {
            epochs: 3,
            lr: 3e-3,
            ..AdaptationPlan::issue(SEED).finetune
        },
        round_minutes: 0.5,
        ..AdaptationPlan::issue(SEED)
    };
    assert_eq!(plan.payload_kg, 1.1);
    assert_ne!(
        plan.data_seed, SEED,
        "the logs are not the training set's motions"
    );
    let a = adaptation(&setup, &base, &plan, dir.path()).unwrap();

    // Independent path: Table III's machinery on the same first motions, with and without
    // the payload.
    let motions = eval::calibrate::eval_motions(&profile, 3, 1.0, SEED).unwrap();
    let methods = Methods {
        fin_dwh: Some(&base),
        ..Methods::default()
    };
    let table = payload_table(&setup, &methods, &motions, &[1.1, 0.0]).unwrap();
    assert_eq!(a.baseline_payload, table[0].pos);
    assert_eq!(a.unadapted_payload, table[1].pos);
    assert_eq!(a.unadapted_no_payload, table[3].pos);
    assert_eq!((a.n, a.payload_kg, a.data_seed), (3, 1.1, plan.data_seed));
    let limits = a.limits.expect("the study measures its limits");
    assert_eq!(limits.baseline_no_payload, table[2].pos);
    for (kg, ilc, baseline) in [
        (1.1, limits.ilc_payload, a.baseline_payload),
        (0.0, limits.ilc_no_payload, limits.baseline_no_payload),
    ] {
        let plant = sim::Simulator::new(&profile, kg).unwrap();
        let arm = plant.arm().clone();
        let mut data = robot::Data::new(&arm);
        let errors: Vec<f64> = motions
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let seed = sim::job_seed(SEED, i);
                let opts = eval::experiments::ilc::IlcOptions::default();
                let learned = eval::experiments::ilc::learn(&plant, &m.traj, m.speed, seed, &opts);
                let run = plant.run(
                    Mode::PositionWId,
                    &m.traj,
                    &learned.unwrap().command,
                    m.speed,
                    seed,
                    sim::ExecuteOptions::default(),
                );
                eval::metrics::recording(&arm, &mut data, &run.unwrap().recording).unwrap()[0]
            })
            .collect();
        let mean = errors.iter().sum::<f64>() / errors.len() as f64;
        assert!(
            (ilc.mean - mean).abs() < 1e-12,
            "{kg} kg: {} vs {mean}",
            ilc.mean
        );
        assert!(
            ilc.mean < 0.5 * baseline.mean,
            "{kg} kg: ILC {ilc:?} vs {baseline:?}"
        );
    }

    // The logs are the training generator's minute for the plan's seed.
    let model = profile.model().unwrap();
    let set = traj::training_set(&model, &profile.gen_config(), 1.0, plan.data_seed).unwrap();
    let [row] = a.rows.as_slice() else {
        panic!("one row per amount of logs: {:?}", a.rows)
    };
    assert_eq!((row.minutes, row.trajectories), (1.0, set.len()));
    assert_eq!(row.epochs, 3);
    assert!(row.payload.mean.is_finite() && row.no_payload.mean.is_finite());

    // The fine-tune is scored on the study's evaluation motions (never its own logs), with
    // and without the payload, as Table III scores a model.
    // A model's position error as Table III scores it: with the payload, and without it.
    let scored = |model: &ModelFile| {
        let methods = Methods {
            fin_dwh: Some(model),
            ..Methods::default()
        };
        let table = payload_table(&setup, &methods, &motions, &[1.1, 0.0]).unwrap();
        (table[1].pos, table[3].pos)
    };
    let tuned = ModelFile::load(&dir.path().join("fin_dwh_adapt_1min.safetensors")).unwrap();
    assert_eq!((row.payload, row.no_payload), scored(&tuned));

    // The payload head: the base's network, lead and blend with a head, scored the same way,
    // and better with the payload than the unadapted model.
    let head = ModelFile::load(&dir.path().join("fin_dwh_head_1min.safetensors")).unwrap();
    let mut network = head.clone();
    network.robot.payload_head = None;
    let saved = ModelFile::load(&dir.path().join("fin_dwh.safetensors")).unwrap();
    assert!(network == saved, "only the head is new");
    let stats = row.head.expect("the study fits a head");
    assert_eq!((stats.payload, stats.no_payload), scored(&head));
    assert!(
        stats.payload.mean < a.unadapted_payload.mean,
        "{:?} !< {:?}",
        stats.payload,
        a.unadapted_payload
    );

    // The refined head (half a minute fitted, one half-minute round): the base's network with
    // a head of other weights, scored the same way, and better with the payload than the
    // unadapted model.
    let refined = ModelFile::load(&dir.path().join("fin_dwh_refined_1min.safetensors")).unwrap();
    let mut network = refined.clone();
    let weights = network.robot.payload_head.take().unwrap().weights;
    assert!(network == saved, "only the head is new");
    assert_ne!(weights, head.robot.payload_head.as_ref().unwrap().weights);
    let stats = row.refined.expect("one round fits in a minute");
    assert_eq!((stats.payload, stats.no_payload), scored(&refined));
    assert!(stats.payload.mean < a.unadapted_payload.mean, "{stats:?}");

    // The fine-tuned file: from the base, its FIN untouched, better on the payload logs than
    // the base was before the first step.
    assert_eq!(tuned.fin, base.fin);
    assert_eq!(tuned.norm, base.norm);
    let info = tuned.train.as_ref().unwrap();
    assert!(info.config["init_sha256"].is_string());
    let logs = sim::dataset(
        &profile,
        1.0,
        plan.data_seed,
        Mode::PositionWId,
        1.1,
        |_, _| {},
    );
    let start = learn::prepare_finetune(Arch::FinDwh, &logs.unwrap(), &plan.finetune, &base)
        .unwrap()
        .initial_val_loss()
        .unwrap();
    assert!(
        info.best_val_loss < start,
        "{} !< {start}",
        info.best_val_loss
    );
}

#[test]
fn a_bad_plan_or_base_is_refused_before_anything_runs() {
    let profile = Profile::baxter();
    let setup = common::setup(&profile, SEED);
    let dir = tempfile::tempdir().unwrap();
    let fc = deploy::testing::model(Arch::Fc, 7, 1);
    let issue = AdaptationPlan::issue(SEED);
    let what = |plan: &AdaptationPlan, model: &ModelFile| match adaptation(
        &setup,
        model,
        plan,
        dir.path(),
    ) {
        Err(EvalError::InvalidOption { what, .. }) => what,
        other => panic!("expected InvalidOption, got {other:?}"),
    };
    assert_eq!(what(&issue, &fc), "adaptation base model");
    let empty = AdaptationPlan {
        minutes: vec![],
        ..issue.clone()
    };
    assert_eq!(what(&empty, &fc), "adaptation minutes");
    for round_minutes in [0.0, f64::NAN] {
        let plan = AdaptationPlan {
            round_minutes,
            ..issue.clone()
        };
        assert_eq!(what(&plan, &fc), "adaptation round_minutes");
    }
    let plan = AdaptationPlan {
        refine: learn::Refine { gain: 2.0, lead: 4 },
        ..issue.clone()
    };
    assert_eq!(what(&plan, &fc), "adaptation refine");
    let negative = AdaptationPlan {
        minutes: vec![1.0, -2.0],
        ..issue.clone()
    };
    assert_eq!(what(&negative, &fc), "adaptation minutes");
    let one = AdaptationPlan {
        n_eval: 1,
        ..issue.clone()
    };
    assert_eq!(what(&one, &fc), "adaptation n_eval");
    let unloaded = AdaptationPlan {
        payload_kg: 0.0,
        ..issue
    };
    assert_eq!(what(&unloaded, &fc), "adaptation payload");
    assert!(
        std::fs::read_dir(dir.path()).unwrap().next().is_none(),
        "nothing written"
    );
}
