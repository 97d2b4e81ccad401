//! Training on a synthetic plant: it learns, it is deterministic, it resumes, FIN stays frozen,
//! and the feed-forward path filters, checks limits and refuses non-finite data.

mod common;

use common::{cfg, history, QUIET};

use deploy::{feedforward, Arch, ModelFile};
use learn::{train, LearnError, RunOptions, TrainConfig};
use robot::JointLimit;

#[test]
fn every_architecture_learns_the_synthetic_plant() {
    let ds = common::dataset(24);
    let dir = tempfile::tempdir().unwrap();
    for (arch, epochs) in [
        (Arch::Fc, 6),
        (Arch::Fin, 6),
        (Arch::Rnn, 12),
        (Arch::Dwh, 25),
    ] {
        let out = dir.path().join(format!("{arch}.safetensors"));
        let m = train(arch, &ds, &cfg(arch, epochs), None, &out, &QUIET).unwrap();
        let h = history(&out);
        assert_eq!(h.len(), epochs);
        let (first, last) = (h[0].1, h.iter().map(|e| e.1).fold(f64::INFINITY, f64::min));
        // Targets are standardised on the training set, so predicting their mean scores about
        // 1: a model that learned must beat that by half, and keep improving after epoch 1.
        assert!(
            last < 0.5 && last < first,
            "{arch}: validation MSE {first} -> {last}"
        );
        let info = m.train.as_ref().unwrap();
        assert_eq!(info.best_val_loss, last);
        assert_eq!(ModelFile::load(&out).unwrap(), m);
    }
}

#[test]
fn fin_dwh_keeps_its_fin_frozen_and_the_ablation_does_not() {
    let ds = common::dataset(12);
    let dir = tempfile::tempdir().unwrap();
    let fin = train(
        Arch::Fin,
        &ds,
        &cfg(Arch::Fin, 2),
        None,
        &dir.path().join("fin.safetensors"),
        &QUIET,
    )
    .unwrap();
    let c = cfg(Arch::FinDwh, 3);
    let m = train(
        Arch::FinDwh,
        &ds,
        &c,
        Some(&fin),
        &dir.path().join("fd.safetensors"),
        &QUIET,
    )
    .unwrap();
    assert_eq!(
        m.fin.as_ref().unwrap().params,
        fin.params,
        "frozen FIN unchanged"
    );
    assert_eq!(m.params.count(), 8_086);
    let ablation = TrainConfig {
        train_fin: true,
        ..c
    };
    let a = train(
        Arch::FinDwh,
        &ds,
        &ablation,
        Some(&fin),
        &dir.path().join("fa.safetensors"),
        &QUIET,
    )
    .unwrap();
    assert_ne!(
        a.fin.as_ref().unwrap().params,
        fin.params,
        "ablation trains the FIN"
    );
    assert!(a.train.unwrap().train_fin);
}

#[test]
fn same_seed_same_weights_and_resume_continues_exactly() {
    let ds = common::dataset(10);
    let dir = tempfile::tempdir().unwrap();
    for arch in [Arch::Fc, Arch::Dwh] {
        let full = train(
            arch,
            &ds,
            &cfg(arch, 4),
            None,
            &dir.path().join(format!("{arch}a.safetensors")),
            &QUIET,
        )
        .unwrap();
        let again = train(
            arch,
            &ds,
            &cfg(arch, 4),
            None,
            &dir.path().join(format!("{arch}b.safetensors")),
            &QUIET,
        )
        .unwrap();
        assert_eq!(full.params, again.params, "{arch}: deterministic");
        let bytes = |k: &str| std::fs::read(dir.path().join(format!("{arch}{k}.safetensors")));
        assert_eq!(
            bytes("a").unwrap(),
            bytes("b").unwrap(),
            "{arch}: byte-identical files"
        );
        // Stop after 2 epochs, then resume to 4.
        let out = dir.path().join(format!("{arch}c.safetensors"));
        train(arch, &ds, &cfg(arch, 2), None, &out, &QUIET).unwrap();
        let resume = RunOptions {
            resume: true,
            ..RunOptions::default()
        };
        let resumed = train(arch, &ds, &cfg(arch, 4), None, &out, &resume).unwrap();
        assert_eq!(
            resumed.params, full.params,
            "{arch}: resumed run equals the uninterrupted one"
        );
        assert_eq!(history(&out).len(), 4);
        let other_seed = TrainConfig {
            seed: 8,
            ..cfg(arch, 4)
        };
        let e = train(arch, &ds, &other_seed, None, &out, &resume).unwrap_err();
        assert!(matches!(e, LearnError::ResumeMismatch { .. }), "{e}");
        assert!(e.to_string().contains("seed: 7 → 8"), "{e}");
    }
}

fn limits(pos: f64, vel: f64) -> Vec<JointLimit> {
    vec![
        JointLimit {
            lower: -pos,
            upper: pos,
            velocity: vel,
            effort: 50.0,
            acceleration: None,
        };
        7
    ]
}

#[test]
fn feedforward_maps_starts_filters_and_reports_clamps() {
    let ds = common::dataset(8);
    let dir = tempfile::tempdir().unwrap();
    let m = train(
        Arch::Dwh,
        &ds,
        &cfg(Arch::Dwh, 3),
        None,
        &dir.path().join("d.safetensors"),
        &QUIET,
    )
    .unwrap();
    let net = deploy::Net::new(&m).unwrap();
    // A desired path with a 2 mrad zigzag: only the learned correction (command − desired) is
    // smoothed, so the zigzag, being the desired trajectory's own, stays in the commands.
    let mut d = common::desired(50, 99);
    for t in 1..d.len() - 1 {
        d.pos[(t, 0)] += if t % 2 == 0 { 1e-3 } else { -1e-3 };
    }
    let (cmd, rep) = feedforward(&net, &d, &limits(10.0, 100.0)).unwrap();
    assert_eq!(rep.total(), 0);
    assert_eq!(rep.filter_window, 21);
    let mut ws = net.workspace();
    let raw = deploy::commands_raw(&net, &mut ws, &d).unwrap();
    assert_eq!(
        raw.acc, d.acc,
        "raw commands carry the desired acceleration"
    );
    assert_ne!(
        cmd.acc, d.acc,
        "processed ones the acceleration of their velocity"
    );
    for j in 0..7 {
        assert_eq!(raw.pos[(0, j)], d.pos[(0, j)], "first command is the start");
        assert_eq!(raw.vel[(0, j)], d.vel[(0, j)]);
    }
    // The final command is the goal; the blend is local to the rule's last k samples.
    let last = d.len() - 1;
    let k = net.goal_blend().samples(&d);
    assert!((2..last).contains(&k), "{k}");
    for j in 0..7 {
        assert!((cmd.pos[(last, j)] - d.pos[(last, j)]).abs() < 1e-12);
        assert!((cmd.vel[(last, j)] - d.vel[(last, j)]).abs() < 1e-12);
    }
    let correction: Vec<f64> = (0..d.len())
        .map(|t| raw.pos[(t, 0)] - d.pos[(t, 0)])
        .collect();
    let sg = traj::savgol(&correction, deploy::SAVGOL_WINDOW, deploy::SAVGOL_ORDER).unwrap();
    assert!(
        (cmd.pos[(last - k, 0)] - (d.pos[(last - k, 0)] + sg[last - k])).abs() < 1e-15,
        "before the blend: desired plus the filtered correction"
    );
    assert!(
        (cmd.pos[(last - 1, 0)] - (d.pos[(last - 1, 0)] + sg[last - 1])).abs() > 1e-12,
        "inside the blend: moved towards the goal"
    );
    // Tight limits clamp, and the counts say so.
    let half_range: Vec<JointLimit> = (0..7)
        .map(|j| JointLimit {
            lower: -0.5 * cmd.pos.column(j).amax(),
            upper: 0.5 * cmd.pos.column(j).amax(),
            velocity: 0.5 * cmd.vel.column(j).amax(),
            effort: 50.0,
            acceleration: Some(1.0),
        })
        .collect();
    let (tight, rep) = feedforward(&net, &d, &half_range).unwrap();
    assert!(rep.pos_clamped.iter().all(|&c| c > 0) && rep.vel_clamped.iter().all(|&c| c > 0));
    for (j, l) in half_range.iter().enumerate() {
        assert!(tight
            .pos
            .column(j)
            .iter()
            .all(|v| (l.lower..=l.upper).contains(v)));
        assert!(tight.vel.column(j).amax() <= l.velocity);
        assert!(tight.acc.column(j).amax() <= 1.0);
        // A position held on a bound never keeps a velocity pointing further out.
        for t in 0..tight.len() {
            let (p, v) = (tight.pos[(t, j)], tight.vel[(t, j)]);
            assert!(
                !((p >= l.upper && v > 0.0) || (p <= l.lower && v < 0.0)),
                "t {t}"
            );
        }
    }
    assert!(rep.acc_clamped.iter().any(|&c| c > 0));
    // Non-finite input is an error naming where.
    let mut bad = d.clone();
    bad.vel[(7, 3)] = f64::NAN;
    let e = feedforward(&net, &bad, &limits(10.0, 100.0)).unwrap_err();
    assert!(
        matches!(
            e,
            deploy::DeployError::Traj(traj::TrajError::NonFiniteSample { sample: 7, .. })
        ),
        "{e}"
    );
    assert!(e.to_string().contains("trajectory vel"), "{e}");
    // Wrong joints or dt are errors.
    let mut other = d.clone();
    other.dt = 0.01;
    assert!(feedforward(&net, &other, &limits(10.0, 100.0)).is_err());
}

#[test]
fn models_train_in_parallel_threads_with_the_same_result() {
    let ds = common::dataset(8);
    let dir = tempfile::tempdir().unwrap();
    let run = |arch: Arch, tag: &str| {
        let out = dir.path().join(format!("{arch}{tag}.safetensors"));
        train(arch, &ds, &cfg(arch, 2), None, &out, &QUIET).unwrap()
    };
    let (fc, dwh) = std::thread::scope(|s| {
        let a = s.spawn(|| run(Arch::Fc, "p"));
        let b = s.spawn(|| run(Arch::Dwh, "p"));
        (a.join().unwrap(), b.join().unwrap())
    });
    assert_eq!(fc.params, run(Arch::Fc, "s").params);
    assert_eq!(dwh.params, run(Arch::Dwh, "s").params);
}

#[test]
fn a_model_carries_its_datasets_goal_blend() {
    let mut ds = common::dataset(4);
    ds.meta.goal_blend = deploy::GoalBlend::fixed(0.25);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fc.safetensors");
    let cfg = common::cfg(Arch::Fc, 2);
    let m = train(Arch::Fc, &ds, &cfg, None, &out, &RunOptions::default()).unwrap();
    assert_eq!(m.robot.goal_blend, ds.meta.goal_blend);
    assert_eq!(
        ModelFile::load(&out).unwrap().robot.goal_blend,
        ds.meta.goal_blend
    );
}
