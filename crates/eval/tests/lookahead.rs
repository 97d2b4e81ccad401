//! A tiny lookahead study: one FIN, then DWH and FIN-DWH for k = 1 and 2 (and for k = 2 a
//! FIN-DWH reading two FIN steps), trained on a few seconds of data and evaluated on two
//! motions. Checks the rows, the models written, and the parameter counts against a hand count;
//! then that the paper-window models handed in as the main run's are used, not retrained.

mod common;

use deploy::ModelFile;
use eval::{lookahead_study, EvalError, Job, Learned, Trained};
use sim::{Mode, Profile};
use std::sync::{Arc, Mutex};

#[test]
fn the_study_trains_and_evaluates_each_method_for_each_lookahead() {
    let profile = Profile::baxter();
    let setup = common::setup(&profile, 5);
    let data = sim::dataset(&profile, 0.3, 3, Mode::PositionWId, 0.0, |_, _| {}).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let heard = Arc::new(Mutex::new(std::collections::BTreeSet::new()));
    let h = heard.clone();
    let on_epoch: eval::LookaheadEpoch = Arc::new(move |seed, k, m, _| {
        h.lock().unwrap().insert((seed, k, m.key()));
    });
    let study = |ks: &[usize], seeds: &[u64]| {
        let none = Trained::new(seeds.to_vec(), vec![]);
        lookahead_study(&setup, &data, ks, &none, 2, dir.path(), on_epoch.clone())
    };
    for (ks, seeds, what) in [
        (&[1, 0][..], &[1][..], "lookahead"),
        (&[1], &[], "lookahead training seeds"),
    ] {
        match study(ks, seeds) {
            Err(EvalError::InvalidOption { what: w, .. }) => assert_eq!(w, what),
            other => panic!("{ks:?} {seeds:?}: {:?}", other.map(|r| r.len())),
        }
    }
    let rows = study(&[1, 2], &[1, 4]).unwrap();
    let keys: Vec<(usize, &str, usize)> = rows
        .iter()
        .map(|r| (r.lookahead, r.method.as_str(), r.fin_steps))
        .collect();
    assert_eq!(
        keys,
        [
            (1, "dwh", 1),
            (1, "fin_dwh", 1),
            (2, "dwh", 1),
            (2, "fin_dwh", 1),
            (2, "fin_dwh", 2)
        ]
    );
    // G1 of both branches grows by (outputs 14) × (extra inputs 21) × (b and a, 2 each) per
    // branch when the window grows from 42 to 63 values, and by 14 inputs more for a second
    // FIN prediction.
    let grow = |inputs: usize| 2 * 14 * inputs * 4;
    let params: Vec<usize> = rows.iter().map(|r| r.params).collect();
    assert_eq!(
        params,
        [
            6_518,
            8_086,
            6_518 + grow(21),
            8_086 + grow(21),
            8_086 + grow(21 + 14)
        ]
    );
    // Each row is over the two seeds: per seed, the model file's own run on the same motions
    // and noise (the per-trajectory mean across seeds has the mean of the seeds' means).
    let motions = eval::calibrate::eval_motions(&profile, 2, 1.0, 5).unwrap();
    let plant = sim::Simulator::new(&profile, 0.0).unwrap();
    let arm = plant.arm().clone();
    let mut kin = robot::Data::new(&arm);
    for r in &rows {
        assert_eq!(r.summary.n, 2);
        assert!(r.summary.runtime_s.is_some() && r.summary.improvement_pct.is_some());
        let steps = match r.fin_steps {
            1 => String::new(),
            s => format!("_s{s}"),
        };
        let spread = r.summary.seeds.as_ref().unwrap();
        assert_eq!(spread.seeds, [1, 4]);
        let mut fins = Vec::new();
        for (seed, suffix) in [(1, ""), (4, ".seed4")] {
            let path = dir.path().join(format!(
                "lookahead/{}_k{}{steps}{suffix}.safetensors",
                r.method, r.lookahead
            ));
            let m = ModelFile::load(&path).unwrap();
            assert_eq!((m.lookahead, m.fin_steps), (r.lookahead, r.fin_steps));
            assert_eq!(m.train.as_ref().unwrap().config["seed"], seed);
            if let Some(fin) = &m.fin {
                assert_eq!(fin.lookahead, 1, "one FIN with the paper's window");
                let own = dir
                    .path()
                    .join(format!("lookahead/fin_k1{suffix}.safetensors"));
                let own = ModelFile::load(&own).unwrap();
                assert_eq!(
                    (&fin.params, &fin.norm),
                    (&own.params, &own.norm),
                    "seed {seed}"
                );
                fins.push(fin.clone());
            }
            let net = deploy::Net::new(&m).unwrap();
            let errors: Vec<f64> = motions
                .iter()
                .enumerate()
                .map(|(i, mo)| {
                    let cmd = deploy::feedforward(&net, &mo.traj, arm.limits()).unwrap().0;
                    let seed = sim::job_seed(5, i);
                    let opts = sim::ExecuteOptions::default();
                    let run = plant.run(Mode::PositionWId, &mo.traj, &cmd, mo.speed, seed, opts);
                    eval::metrics::recording(&arm, &mut kin, &run.unwrap().recording).unwrap()[0]
                })
                .collect();
            let i = usize::from(seed == 4);
            let mean = errors.iter().sum::<f64>() / 2.0;
            assert!(
                (spread.means[i][0] - mean).abs() < 1e-12,
                "{mean} vs {spread:?}"
            );
        }
        if let [a, b] = fins.as_slice() {
            assert_ne!(a, b, "each seed trains its own FIN");
        }
        let both = (spread.means[0][0] + spread.means[1][0]) / 2.0;
        assert!((r.summary.pos.mean - both).abs() < 1e-12);
    }
    {
        let heard = heard.lock().unwrap();
        for seed in [1, 4] {
            for (k, m) in [(1, "fin"), (1, "dwh"), (2, "dwh"), (2, "fin_dwh")] {
                let want = (seed, k, m);
                assert!(heard.contains(&want), "{want:?} in {heard:?}");
            }
        }
    }

    // Reuse: hand seed 4's paper-window models in as training seed 1's main-run models. The
    // k = 1 rows must then be seed 4's (not seed 1's, which a retraining would give), nothing
    // with the paper's window is trained or written, and the k = 2 FIN-DWH freezes the FIN
    // handed in.
    let file = |stem: &str| {
        ModelFile::load(
            &dir.path()
                .join(format!("lookahead/{stem}.seed4.safetensors")),
        )
        .unwrap()
    };
    let job = |method| Job { method, seed: 1 };
    let main = Trained::new(
        vec![1],
        vec![
            (job(Learned::Fin), file("fin_k1")),
            (job(Learned::Dwh), file("dwh_k1")),
            (job(Learned::FinDwh), file("fin_dwh_k1")),
        ],
    );
    let again = tempfile::tempdir().unwrap();
    heard.lock().unwrap().clear();
    let reused = lookahead_study(
        &setup,
        &data,
        &[1, 2],
        &main,
        2,
        again.path(),
        on_epoch.clone(),
    )
    .unwrap();
    for (r, before) in reused.iter().zip(&rows).take(2) {
        let seed4 = &before.summary.seeds.as_ref().unwrap().means[1];
        assert_eq!(r.summary.pos.mean, seed4[0], "{} k = 1", r.method);
    }
    let heard = heard.lock().unwrap();
    assert!(heard.iter().all(|&(_, k, _)| k == 2), "{heard:?}");
    let written = |stem: &str| {
        again
            .path()
            .join(format!("lookahead/{stem}.safetensors"))
            .exists()
    };
    assert!(!written("fin_k1") && !written("dwh_k1") && !written("fin_dwh_k1"));
    let k2 = ModelFile::load(&again.path().join("lookahead/fin_dwh_k2.safetensors")).unwrap();
    assert_eq!(k2.fin.unwrap().params, file("fin_k1").params);

    // A handed-in model with another window, or a FIN-DWH freezing another FIN, is refused
    // before any training.
    for bad in [
        (job(Learned::Dwh), file("dwh_k2")),
        (
            job(Learned::FinDwh),
            ModelFile::load(&dir.path().join("lookahead/fin_dwh_k1.safetensors")).unwrap(),
        ),
    ] {
        let main = Trained::new(vec![1], vec![(job(Learned::Fin), file("fin_k1")), bad]);
        match lookahead_study(
            &setup,
            &data,
            &[1],
            &main,
            2,
            again.path(),
            on_epoch.clone(),
        ) {
            Err(EvalError::InvalidOption { what, .. }) => {
                assert_eq!(what, "main run's model for the lookahead study")
            }
            other => panic!("{:?}", other.map(|r| r.len())),
        }
    }
}
