//! The motion-kinds suite and the training-mix study, at a tiny scale: every kind present in
//! order, the functional kind's baseline equal to what sim's own collection and the calibration
//! figures measure on the main table's motions, thread independence, a mix study that trains
//! and evaluates, and the report section with its two verdicts.

mod common;

use eval::{kinds_suite, mix_study, Learned, Methods, MixStudy, Results};
use sim::{Mode, Profile};
use traj::{Kind, Mix};

const SEED: u64 = 31;

#[test]
fn suite_covers_every_kind_and_its_functional_baseline_is_the_calibration_one() {
    let profile = Profile::baxter();
    let setup = common::setup(&profile, SEED);
    let one = common::on_threads(1, || kinds_suite(&setup, &Methods::default(), 2, 1.0)).unwrap();
    let two = common::on_threads(2, || kinds_suite(&setup, &Methods::default(), 2, 1.0)).unwrap();
    assert_eq!(one, two, "the suite depends on the thread count");
    let names: Vec<&str> = one.kinds.iter().map(|k| k.kind.as_str()).collect();
    assert_eq!(names, Kind::ALL.map(|k| k.name()));
    let speeds: Vec<f64> = one.kinds.iter().map(|k| k.speed).collect();
    assert_eq!(speeds, [1.0, 1.0, 1.0, 1.0, 1.0, 0.4, 1.3]);
    for k in &one.kinds {
        assert_eq!(k.methods.keys().collect::<Vec<_>>(), ["baseline"]);
        assert!(k.no_later.is_empty(), "only learned methods are counted");
        let b = &k.methods["baseline"];
        assert_eq!(b.n, 2);
        assert!(
            b.pos.mean > 0.0 && b.improvement_pct.is_none(),
            "{}",
            k.kind
        );
    }
    // Independent path for the functional kind: the main table's motions through sim's
    // collection and the calibration figures.
    let motions = eval::calibrate::eval_motions(&profile, 2, 1.0, SEED).unwrap();
    let recs = sim::collect(&profile, &motions, Mode::PositionWId, 0.0, SEED, |_| {}).unwrap();
    let f = eval::calibrate::figures(&profile, &recs).unwrap();
    let b = &one.kinds[0].methods["baseline"];
    assert_eq!((b.pos.mean, b.extra_s.mean), (f.pos.mean, f.extra_s.mean));
    // Bad sizes are typed errors.
    assert!(kinds_suite(&setup, &Methods::default(), 1, 1.0).is_err());
    assert!(kinds_suite(&setup, &Methods::default(), 2, f64::NAN).is_err());
}

/// Two epochs of each model: enough to check the plumbing, not the learning.
fn tiny(m: Learned, seed: u64) -> learn::TrainConfig {
    learn::TrainConfig {
        epochs: 2,
        seed,
        ..learn::TrainConfig::quick(m.arch())
    }
}

#[test]
fn mix_study_trains_on_each_mix_and_reports_fin_dwh_per_kind() {
    let profile = Profile::baxter();
    let setup = common::setup(&profile, SEED);
    let work = std::env::temp_dir().join(format!("foresight_mix_study_{}", std::process::id()));
    std::fs::create_dir_all(&work).unwrap();
    let mixed: Mix = "functional=0.5,sines=0.25,line=0.25".parse().unwrap();
    let study = MixStudy {
        mixes: vec![Mix::default(), mixed.clone()],
        minutes: 1.0,
        train_seed: 3,
        n: 2,
        speed: 1.0,
        config: tiny,
    };
    let rows = mix_study(&setup, &study, &work).unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0].mix, "functional=1");
    assert_eq!(rows[1].mix, mixed.to_string());
    let model = profile.model().unwrap();
    for (row, mix) in rows.iter().zip(&study.mixes) {
        let set = traj::mixed_training_set(&model, &profile.gen_config(), mix, 1.0, 3).unwrap();
        assert_eq!(row.trajectories, set.len());
        let pct = row.fin_dwh_pos_pct();
        assert_eq!(pct.len(), Kind::ALL.len());
        assert!(
            pct.iter().all(|(_, p)| p.is_some_and(f64::is_finite)),
            "{pct:?}"
        );
        assert!(work.join("mix0_fin_dwh.safetensors").exists());
        // Settling no later on every motion implies no later on the mean; never more than n.
        for k in &row.suite.kinds {
            let c = k.no_later["fin_dwh"];
            assert!(c <= row.suite.n, "{}: {c}", k.kind);
            let (m, b) = (&k.methods["fin_dwh"], &k.methods["baseline"]);
            if c == row.suite.n {
                assert!(m.extra_s.mean <= b.extra_s.mean, "{}", k.kind);
            }
        }
    }
    // Different training data, different models, different numbers.
    assert_ne!(rows[0].fin_dwh_pos_pct(), rows[1].fin_dwh_pos_pct());
    std::fs::remove_dir_all(&work).ok();
}

#[test]
fn old_results_files_load_without_kinds_and_new_ones_keep_them() {
    let profile = Profile::baxter();
    let setup = common::setup(&profile, SEED);
    let suite = kinds_suite(&setup, &Methods::default(), 2, 0.8).unwrap();
    let mut r = Results {
        run: eval::RunInfo {
            profile: "baxter".into(),
            seed: SEED,
            speed: 0.8,
            quick: true,
            joints: 7,
            training_seeds: vec![],
        },
        methods: suite.kinds[0].methods.clone(),
        payload: vec![],
        speed_sweep: vec![],
        pregrasp: None,
        kinds: None,
        lookahead: None,
        mixes: None,
        adaptation: None,
        tuning: None,
    };
    let old = serde_json::to_string(&r).unwrap();
    assert!(!old.contains("\"kinds\""));
    assert_eq!(serde_json::from_str::<Results>(&old).unwrap(), r);
    // Hand-set FIN-DWH rows for the verdicts: +50% and slower to settle on functional, +30%
    // and faster on sines, +45% on long where the baseline needs no extra time but FIN-DWH does
    // (no improvement percentage, yet worse).
    let mut suite = suite;
    let cases = [(50.0, 0.1), (30.0, -0.1), (45.0, 0.05)];
    for (k, (row, (pos, extra))) in suite.kinds.iter_mut().zip(cases).enumerate() {
        let base = row.methods.get_mut("baseline").unwrap();
        if k == 2 {
            base.extra_s.mean = 0.0;
        }
        let mut m = base.clone();
        m.extra_s.mean = (m.extra_s.mean + extra).max(0.0);
        m.improvement_pct = Some(eval::Improvement {
            pos: Some(pos),
            vel: Some(0.0),
            eef_cm: Some(0.0),
            extra_s: eval::improvement_pct(base.extra_s.mean, m.extra_s.mean),
        });
        row.methods.insert("fin_dwh".into(), m);
        // 2 motions per kind: both settle no later (functional), one of them (sines), none.
        row.no_later.insert("fin_dwh".into(), 2 - k.min(2));
    }
    r.kinds = Some(suite);
    r.check_finite().unwrap();
    let new = serde_json::to_string(&r).unwrap();
    assert_eq!(serde_json::from_str::<Results>(&new).unwrap(), r);
    let dir = std::env::temp_dir().join(format!("foresight_kinds_report_{}", std::process::id()));
    eval::write_report(&dir, &r, None).unwrap();
    let md = std::fs::read_to_string(dir.join(eval::REPORT_MD)).unwrap();
    assert!(md.contains("### Motion kinds"));
    assert!(md.contains("- functional: FIN-DWH is +50% on joint position: at least 40% better than the baseline; **worse than the baseline on extra time: FIN-DWH**; FIN-DWH settles no later than the baseline on 2 of 2 motions (at least 90%)."), "{md}");
    assert!(md.contains("- sines: FIN-DWH is +30% on joint position: **less than 40% better** than the baseline; no method is worse than the baseline on extra time; FIN-DWH settles no later than the baseline on **only 1 of 2 motions** (under 90%)."), "{md}");
    for k in &Kind::ALL[3..] {
        assert!(md.contains(&format!(
            "- {}: FIN-DWH was not run; no method is worse",
            k.name()
        )));
    }
    assert!(md.contains("- long: FIN-DWH is +45% on joint position: at least 40% better than the baseline; **worse than the baseline on extra time: FIN-DWH**; FIN-DWH settles no later than the baseline on **only 0 of 2 motions** (under 90%)."), "{md}");
    assert!(md.contains("| sines (0.8 rad/s) | FIN-DWH |"));
    assert!(md.contains("| slow (0.4 rad/s) | Baseline |"));
    // A NaN inside the suite is refused with its path.
    let mut bad = r.clone();
    bad.kinds.as_mut().unwrap().kinds[2]
        .methods
        .get_mut("baseline")
        .unwrap()
        .pos
        .mean = f64::NAN;
    let err = bad.check_finite().unwrap_err().to_string();
    assert!(err.contains("kinds.long.baseline.pos.mean"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
