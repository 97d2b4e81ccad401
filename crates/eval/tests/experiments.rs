//! The experiments on the real plant, with no learned model (those need trained files and are
//! covered by the CLI's end-to-end test): the baseline numbers must be exactly what
//! the calibration protocol measures on the same motions and seed, and results must not
//! depend on the number of threads.

mod common;

use eval::{improvement_pct, main_table, EvalError, Methods, Scale, Setup};
use sim::{Mode, Profile};

const SEED: u64 = 2024;

#[test]
fn baseline_matches_the_calibration_protocol_and_threads_do_not_matter() {
    let profile = Profile::baxter();
    let setup = common::setup(&profile, SEED);
    let motions = eval::calibrate::eval_motions(&profile, 4, 1.0, SEED).unwrap();
    let one = common::on_threads(1, || {
        main_table(&setup, &[(SEED, Methods::default())], &motions)
    })
    .unwrap();
    let three = common::on_threads(3, || {
        main_table(&setup, &[(SEED, Methods::default())], &motions)
    })
    .unwrap();
    assert_eq!(one, three, "results depend on the thread count");
    assert_eq!(
        one.keys().collect::<Vec<_>>(),
        ["baseline", "ilc", "position"]
    );

    // Independent path: sim's own collection and calibration's figures.
    for (key, mode) in [
        ("baseline", Mode::PositionWId),
        ("position", Mode::Position),
    ] {
        let recs = sim::collect(&profile, &motions, mode, 0.0, SEED, |_| {}).unwrap();
        let f = eval::calibrate::figures(&profile, &recs).unwrap();
        let m = &one[key];
        for (ours, theirs) in [
            (m.pos, f.pos),
            (m.vel, f.vel),
            (m.eef_cm, f.eef_cm),
            (m.extra_s, f.extra_s),
        ] {
            assert_eq!((ours.mean, ours.ci95), (theirs.mean, theirs.ci95), "{key}");
        }
        assert_eq!(m.n, 4);
        assert!(m.runtime_s.is_none() && m.clamped_points.is_none());
    }
    let (b, p) = (&one["baseline"], &one["position"]);
    assert!(b.improvement_pct.is_none());
    let imp = p.improvement_pct.unwrap();
    assert_eq!(imp.pos, improvement_pct(b.pos.mean, p.pos.mean));
    assert_eq!(imp.eef_cm, improvement_pct(b.eef_cm.mean, p.eef_cm.mean));
}

#[test]
fn experiments_that_need_fin_dwh_say_so_and_bad_scales_are_rejected() {
    let profile = Profile::baxter();
    let setup = common::setup(&profile, SEED);
    let err = eval::speed_sweep(&setup, &Methods::default(), &[1.0], 2).unwrap_err();
    assert!(
        matches!(
            err,
            EvalError::MissingModel {
                model: "fin_dwh",
                ..
            }
        ),
        "{err}"
    );
    let mut s = Scale::quick();
    s.n_main = 1;
    assert!(matches!(
        s.validate(),
        Err(EvalError::InvalidOption { what: "n_main", .. })
    ));
    let mut s = Scale::paper();
    s.payloads.push(f64::NAN);
    assert!(matches!(
        s.validate(),
        Err(EvalError::InvalidOption {
            what: "payload",
            ..
        })
    ));
    assert!(Scale::paper().validate().is_ok() && Scale::quick().validate().is_ok());
}

/// An FC network that outputs exactly its input's next point [θ(t+1), θ̇(t+1)] (window columns
/// 21..35 for 7 joints): each value is split into its positive and negative parts by the first
/// ReLU layer, passed through the second, and recombined by the output layer.
fn identity_fc(joints: Vec<String>, dt: f64) -> deploy::ModelFile {
    let n = joints.len();
    let (i, o) = (6 * n, 2 * n);
    // Models predict a residual over the window's next point, so all-zero weights command
    // the desired trajectory itself.
    let mut params = learn::init::init(&deploy::Arch::Fc.specs(n, 1), 0);
    for p in &mut params.list {
        p.data.iter_mut().for_each(|v| *v = 0.0);
    }
    let arm = robot::Model::baxter_left();
    deploy::ModelFile {
        arch: deploy::Arch::Fc,
        robot: deploy::RobotInfo {
            name: arm.name().into(),
            limits: arm.limits().to_vec(),
            goal_blend: Default::default(),
            payload_head: None,
        },
        joints,
        dt,
        lookahead: 1,
        norm: deploy::Norm {
            in_mean: vec![0.0; i],
            in_std: vec![1.0; i],
            out_mean: vec![0.0; o],
            out_std: vec![1.0; o],
        },
        params,
        fin: None,
        fin_steps: 1,
        lead_s: 0.0,
        train: None,
    }
}

#[test]
fn learned_commands_reach_the_plant_and_are_scored_against_the_desired_path() {
    let profile = Profile::baxter();
    let setup = common::setup(&profile, SEED);
    let motions = eval::calibrate::eval_motions(&profile, 3, 1.0, SEED).unwrap();
    // A network whose correction is a constant 3 mrad on every joint position.
    let mut model = identity_fc(motions[0].traj.joints.clone(), motions[0].traj.dt);
    model.norm.out_mean[..7].iter_mut().for_each(|m| *m = 0.003);
    let methods = Methods {
        fc: Some(&model),
        ..Methods::default()
    };
    let table = main_table(&setup, &[(SEED, methods)], &motions).unwrap();
    let fc = &table["fc"];
    assert_eq!(fc.runtime_s.map(|r| r.mean > 0.0), Some(true));

    // Independent path: the correction is 0 at the start (the first command is the start
    // point) and 3 mrad after it; smoothed by the scipy-checked Savitzky–Golay filter (deploy's window and order),
    // added to the desired positions, blended onto the goal over the last 5 samples
    // (smoothstep); execute it with the same noise seeds in position_w_id and score it against
    // the desired trajectory.
    let sim = sim::Simulator::new(&profile, 0.0).unwrap();
    let arm = sim.arm().clone();
    let limits = arm.limits();
    let mut data = robot::Data::new(&arm);
    let (mut pos, mut eef) = (Vec::new(), Vec::new());
    for (i, m) in motions.iter().enumerate() {
        let mut cmd = m.traj.clone();
        let mut step = vec![0.003; cmd.len()];
        step[0] = 0.0;
        let smooth = traj::savgol(&step, deploy::SAVGOL_WINDOW, deploy::SAVGOL_ORDER).unwrap();
        let last = cmd.len() - 1;
        // The blend's length has its own analytic test (deploy/tests/goal_blend.rs).
        let k = profile.goal_blend.samples(&m.traj);
        for (t, s) in smooth.iter().enumerate() {
            let w = match (t + k).checked_sub(last + 1) {
                None => 0.0,
                Some(i) => {
                    let x = (i + 1) as f64 / k as f64;
                    x * x * (3.0 - 2.0 * x)
                }
            };
            for j in 0..cmd.dof() {
                cmd.pos[(t, j)] += (1.0 - w) * s;
            }
        }
        for (j, l) in limits.iter().enumerate() {
            for t in 0..cmd.len() {
                cmd.pos[(t, j)] = cmd.pos[(t, j)].clamp(l.lower, l.upper);
                cmd.vel[(t, j)] = cmd.vel[(t, j)].clamp(-l.velocity, l.velocity);
            }
        }
        let rec = sim
            .run(
                Mode::PositionWId,
                &m.traj,
                &cmd,
                m.speed,
                sim::job_seed(SEED, i),
                Default::default(),
            )
            .unwrap()
            .recording;
        pos.push(eval::metrics::pos_error(&m.traj, &rec.achieved).unwrap());
        eef.push(eval::metrics::eef_error_cm(&arm, &mut data, &m.traj, &rec.achieved).unwrap());
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    // f32 network arithmetic perturbs the commands by ~1e-7 rad, which the 14-bit sensors and
    // the controller amplify to ~1e-4 of the error.
    const TOL: f64 = 2e-3;
    let (pos, eef) = (mean(&pos), mean(&eef));
    assert!(
        (fc.pos.mean - pos).abs() < TOL * pos,
        "{} vs {pos}",
        fc.pos.mean
    );
    assert!(
        (fc.eef_cm.mean - eef).abs() < TOL * eef,
        "{} vs {eef}",
        fc.eef_cm.mean
    );
    // And the check can tell commands apart: sending the raw desired (the baseline) instead of
    // the corrected, goal-blended copy moves the error by well over the tolerance above.
    let base = table["baseline"].pos.mean;
    assert!(
        (base - fc.pos.mean).abs() > 2.0 * TOL * fc.pos.mean,
        "{base} vs {}",
        fc.pos.mean
    );
}

#[test]
fn a_method_trained_with_several_seeds_is_averaged_per_trajectory_with_its_spread() {
    let profile = Profile::baxter();
    let setup = common::setup(&profile, SEED);
    let motions = eval::calibrate::eval_motions(&profile, 3, 1.0, SEED).unwrap();
    let identity = identity_fc(motions[0].traj.joints.clone(), motions[0].traj.dt);
    // A second "seed" that commands 3 mrad above the desired positions while moving.
    let mut offset = identity.clone();
    offset.norm.out_mean[..7]
        .iter_mut()
        .for_each(|m| *m = 0.003);
    let one = |m: &deploy::ModelFile| {
        let methods = Methods {
            fc: Some(m),
            ..Methods::default()
        };
        main_table(&setup, &[(SEED, methods)], &motions).unwrap()["fc"].clone()
    };
    let (a, b) = (one(&identity), one(&offset));
    assert_ne!(a.pos.mean, b.pos.mean);
    let both = main_table(
        &setup,
        &[
            (
                SEED,
                Methods {
                    fc: Some(&identity),
                    ..Methods::default()
                },
            ),
            (
                SEED + 1,
                Methods {
                    fc: Some(&offset),
                    ..Methods::default()
                },
            ),
        ],
        &motions,
    )
    .unwrap()["fc"]
        .clone();
    // The mean over trajectories of the per-trajectory seed mean is the mean of the seed means.
    let (am, bm) = (a.metrics(), b.metrics());
    for (k, s) in both.metrics().iter().enumerate() {
        let expect = 0.5 * (am[k].mean + bm[k].mean);
        assert!(
            (s.mean - expect).abs() <= 1e-12 * expect.abs().max(1.0),
            "metric {k}"
        );
    }
    let spread = both.seeds.unwrap();
    assert_eq!(spread.seeds, [SEED, SEED + 1]);
    assert_eq!(spread.means[0][0], a.pos.mean);
    assert_eq!(spread.means[1][0], b.pos.mean);
    // Sample s.d. of two values: |a − b| / √2.
    let sd = (a.pos.mean - b.pos.mean).abs() / 2f64.sqrt();
    assert!((spread.sd[0] - sd).abs() <= 1e-12 * sd);
    assert_eq!(spread.below(&spread, 0), (0, 2));
}

#[test]
fn pregrasp_boxes_sit_just_beyond_the_desired_goal() {
    let profile = Profile::baxter();
    let setup = common::setup(&profile, SEED);
    let motions = eval::calibrate::eval_motions(&profile, 1, 1.0, SEED).unwrap();
    let model = identity_fc(motions[0].traj.joints.clone(), motions[0].traj.dt);
    let methods = Methods {
        fin_dwh: Some(&model),
        ..Methods::default()
    };
    let g = eval::PregraspGeometry::default();
    let (summary, trace) = eval::pregrasp(&setup, &methods, 2, 1.0, &g).unwrap();
    assert_eq!((summary.trials, summary.per_trial.len()), (2, 2));
    for t in &summary.per_trial {
        // The desired path ends with the sphere exactly one margin short of the box.
        assert!(
            (t.desired_clearance_m - g.margin_m).abs() < 1e-9,
            "{}",
            t.desired_clearance_m
        );
        let dir = nalgebra::Vector3::from(t.approach);
        assert!((dir.norm() - 1.0).abs() < 1e-12);
        let offset = nalgebra::Vector3::from(t.box_centre_m) - nalgebra::Vector3::from(t.goal_m);
        let along = g.sphere_radius_m + g.margin_m + g.box_half_extents_m[0];
        assert!((offset - dir * along).norm() < 1e-12);
    }
    let negatives = |f: fn(&eval::PregraspTrial) -> f64| {
        summary.per_trial.iter().filter(|t| f(t) < 0.0).count()
    };
    assert_eq!(
        summary.baseline_collisions,
        negatives(|t| t.baseline_clearance_m)
    );
    assert_eq!(
        summary.fin_dwh_collisions,
        negatives(|t| t.fin_dwh_clearance_m)
    );
    // The trace's minimum is the first trial's clearance (the trace is decimated, so ≥).
    let min = trace
        .baseline_m
        .iter()
        .map(|p| p.1)
        .fold(f64::INFINITY, f64::min);
    assert!(min >= summary.per_trial[0].baseline_clearance_m - 1e-12);
    assert!(
        min - summary.per_trial[0].baseline_clearance_m < 0.005,
        "decimated trace misses the approach"
    );
}

#[test]
fn the_quick_protocol_runs_end_to_end_and_writes_a_report() {
    let profile = Profile::baxter();
    let stages = std::sync::Mutex::new(std::collections::BTreeSet::new());
    let progress = |stage: &str, _: usize, _: usize| {
        stages.lock().unwrap().insert(stage.to_string());
    };
    let setup = Setup {
        profile: &profile,
        seed: SEED,
        progress: &progress,
    };
    let joints = profile.model().unwrap().joint_names().to_vec();
    let model = identity_fc(joints, 0.05);
    let methods = Methods {
        fc: Some(&model),
        rnn: Some(&model),
        dwh: Some(&model),
        fin_dwh: Some(&model),
        fin_dwh_unfrozen: Some(&model),
    };
    let scale = Scale::quick();
    let (results, examples) = eval::run_all(&setup, &[(SEED, methods)], &scale).unwrap();
    let keys: Vec<&str> = results.methods.keys().map(|k| k.as_str()).collect();
    assert_eq!(
        keys,
        [
            "baseline",
            "dwh",
            "fc",
            "fin_dwh",
            "fin_dwh_unfrozen",
            "ilc",
            "position",
            "rnn"
        ]
    );
    // The ILC oracle improves on the baseline and, not being deployable, has no runtime.
    let ilc = results.methods["ilc"].pos.mean;
    assert!(ilc < results.methods["baseline"].pos.mean);
    assert!(results.methods["ilc"].runtime_s.is_none());
    assert!(results.methods.values().all(|m| m.n == scale.n_main));
    assert_eq!(results.payload.len(), 2 * scale.payloads.len());
    assert_eq!(results.speed_sweep.len(), 3 * scale.sweep_speeds.len());
    // At every speed the ILC oracle's row is there and beats the baseline on position.
    for &speed in &scale.sweep_speeds {
        let row = |m: &str| {
            results
                .speed_sweep
                .iter()
                .find(|r| r.speed == speed && r.method == m)
                .unwrap()
                .pos
                .mean
        };
        assert!(row("ilc") < row("baseline"), "speed {speed}");
    }
    // The true-velocity diagnostic obeys the triangle inequality per point, so in the mean:
    // |measured error − true error| ≤ the sensor's own error.
    for (key, m) in &results.methods {
        let (t, s) = (m.vel_true.unwrap().mean, m.vel_sensor.unwrap().mean);
        assert!(s > 0.0, "{key}: a noisy sensor has an error of its own");
        assert!(
            (m.vel.mean - t).abs() <= s + 1e-12,
            "{key}: {} {t} {s}",
            m.vel.mean
        );
    }
    assert_eq!(results.run.training_seeds, [SEED]);
    assert_eq!(
        results.pregrasp.as_ref().map(|p| p.trials),
        Some(scale.n_pregrasp)
    );
    assert!(examples.pregrasp.is_some() && examples.joint_name.ends_with("s0"));
    // Same network, same motions and noise: every learned row is identical but for runtime.
    let (fc, dwh) = (&results.methods["fc"], &results.methods["dwh"]);
    assert_eq!(
        (fc.pos, fc.vel, fc.eef_cm, fc.extra_s),
        (dwh.pos, dwh.vel, dwh.eef_cm, dwh.extra_s)
    );
    assert!(stages
        .lock()
        .unwrap()
        .iter()
        .any(|s| s.starts_with("pre-grasp")));
    let dir = tempfile::tempdir().unwrap();
    eval::write_report(dir.path(), &results, Some(&examples)).unwrap();
    assert!(dir.path().join("REPORT.md").exists() && dir.path().join("fig_pregrasp.png").exists());
}

#[test]
fn ilc_repetitions_shrink_the_error_far_below_the_baseline() {
    use eval::experiments::ilc::{learn, IlcOptions, Law};
    let profile = Profile::baxter();
    let motions = eval::calibrate::eval_motions(&profile, 2, 1.0, SEED).unwrap();
    let sim = sim::Simulator::new(&profile, 0.0).unwrap();
    let opts = IlcOptions::default();
    assert_eq!(opts.laws, [Law::MATCHING, Law::DESIRED_ACC]);
    let only = |law: Law| IlcOptions {
        laws: vec![law],
        ..IlcOptions::default()
    };
    for m in &motions {
        let l = learn(&sim, &m.traj, m.speed, 7, &opts).unwrap();
        let first = l.history[0];
        let best = l.history.iter().cloned().fold(f64::INFINITY, f64::min);
        // Iteration 0 sends the desired trajectory: the baseline.
        assert!(
            best < 0.5 * first,
            "ILC {best} vs baseline {first}: {:?}",
            l.history
        );
        assert_eq!(l.command.len(), m.traj.len());
        // The goal blend ends on the hold offset, which without a payload only takes up what
        // the integral leaves: the final command is the goal within 20 mrad, its velocity
        // exactly.
        let last = m.traj.len() - 1;
        let row = |m: &nalgebra::DMatrix<f64>| m.row(last).iter().copied().collect::<Vec<f64>>();
        for (c, d) in row(&l.command.pos).iter().zip(row(&m.traj.pos)) {
            assert!(
                (c - d).abs() < 2e-2,
                "final command {c} against the goal {d}"
            );
        }
        assert_eq!(row(&l.command.vel), row(&m.traj.vel));
        // Each law alone: its acceleration is the matching one (θ̈d plus the central
        // difference of the velocity correction) or θ̈d itself (Baxter's limits carry no
        // acceleration bound). The default runs the matching law first, with the same noise,
        // so its history starts with that law's alone, and it keeps the best over both laws.
        let d = &m.traj;
        let matching = learn(&sim, d, m.speed, 7, &only(Law::MATCHING)).unwrap();
        let c = &matching.command;
        let corr = |t: usize, j: usize| c.vel[(t, j)] - d.vel[(t, j)];
        for t in 1..last {
            for j in 0..7 {
                let rate = (corr(t + 1, j) - corr(t - 1, j)) / (2.0 * d.dt);
                assert!(
                    (c.acc[(t, j)] - d.acc[(t, j)] - rate).abs() < 1e-9,
                    "t {t}, joint {j}"
                );
            }
        }
        assert!((0..=last).any(|t| c.acc[(t, 0)] != d.acc[(t, 0)]));
        let desired_acc = learn(&sim, d, m.speed, 7, &only(Law::DESIRED_ACC)).unwrap();
        assert_eq!(desired_acc.command.acc, d.acc);
        assert_eq!(l.history[..matching.history.len()], matching.history[..]);
        let min = |h: &[f64]| h.iter().cloned().fold(f64::INFINITY, f64::min);
        assert_eq!(
            best,
            min(&matching.history).min(min(&l.history[matching.history.len()..]))
        );
        assert!(best <= min(&matching.history) && best < first);
    }
}

/// What the arm does when `command` for motion `m` is held 4 s past the end (noise seed 3):
/// the last row is where the arm rests.
fn at_rest(sim: &sim::Simulator, m: &traj::Sample, command: &traj::Trajectory) -> traj::Trajectory {
    let rest = (4.0 / m.traj.dt) as usize;
    let opts = sim::ExecuteOptions { full_rate: false };
    let (held, sent) = (m.traj.held(rest), command.held(rest));
    sim.run(sim::Mode::PositionWId, &held, &sent, m.speed, 3, opts)
        .unwrap()
        .recording
        .achieved
}

/// With a payload Baxter's inner integral cannot hold, the baseline sags at the start and at
/// the goal. The oracle learns both: its first command leans against the sag it sees at the
/// start, its final command holds an offset, and the arm comes to rest much closer to the goal.
#[test]
fn ilc_learns_the_start_and_the_hold_under_a_payload() {
    use eval::experiments::ilc::{learn, IlcOptions};
    let profile = Profile::baxter();
    let m = &eval::calibrate::eval_motions(&profile, 1, 1.0, SEED).unwrap()[0];
    let sim = sim::Simulator::new(&profile, 1.1).unwrap();
    let d = &m.traj;
    let base = at_rest(&sim, m, d);
    let l = learn(&sim, d, m.speed, 7, &IlcOptions::default()).unwrap();
    let ilc = at_rest(&sim, m, &l.command);
    let (last, end_b, end_i) = (d.len() - 1, base.len() - 1, ilc.len() - 1);
    let mut sagging = 0;
    for j in 0..7 {
        let start_sag = d.pos[(0, j)] - base.pos[(0, j)];
        let goal_sag = d.pos[(last, j)] - base.pos[(end_b, j)];
        if start_sag.abs() > 5e-3 {
            sagging += 1;
            let moved = l.command.pos[(0, j)] - d.pos[(0, j)];
            assert!(
                moved * start_sag > 0.0,
                "joint {j}: start moved {moved} for a sag {start_sag}"
            );
        }
        if goal_sag.abs() > 5e-3 {
            let held = l.command.pos[(last, j)] - d.pos[(last, j)];
            assert!(
                held * goal_sag > 0.0,
                "joint {j}: hold {held} for a sag {goal_sag}"
            );
            let left = d.pos[(last, j)] - ilc.pos[(end_i, j)];
            assert!(
                left.abs() < 0.25 * goal_sag.abs(),
                "joint {j}: {left} left of {goal_sag}"
            );
        }
    }
    assert!(
        sagging >= 2,
        "the payload should make the start sag on several joints"
    );
}

/// The oracle's hold offset comes from where the arm rests, not from where it passes at the
/// settle verdict: without a payload the integral holds the arm, so the learned command leaves
/// it at the goal long after the end. Read at the verdict, the offset chased the arm's
/// overshoot and the arm came to rest outside the arrival band (Sawyer: every one of 20
/// main motions, 8–26 mrad off 4 s after the end).
#[test]
fn ilc_leaves_no_standing_offset_where_the_integral_holds() {
    use eval::experiments::ilc::{learn, IlcOptions};
    let profile = Profile::sawyer();
    let sim = sim::Simulator::new(&profile, 0.0).unwrap();
    for m in &eval::calibrate::eval_motions(&profile, 2, 1.0, SEED).unwrap() {
        let d = &m.traj;
        let l = learn(&sim, d, m.speed, 7, &IlcOptions::default()).unwrap();
        let a = at_rest(&sim, m, &l.command);
        let last = a.len() - 1;
        for j in 0..d.dof() {
            let off = (a.pos[(last, j)] - d.pos[(d.len() - 1, j)]).abs();
            assert!(
                off < profile.settle.pos_tol,
                "joint {j}: {off} rad off the goal 4 s after the end"
            );
        }
    }
    let m = &eval::calibrate::eval_motions(&profile, 1, 1.0, SEED).unwrap()[0];
    for bad in [f64::NAN, f64::INFINITY, -1.0, 61.0] {
        let opts = IlcOptions {
            rest_s: bad,
            ..IlcOptions::default()
        };
        match learn(&sim, &m.traj, m.speed, 7, &opts) {
            Err(eval::EvalError::InvalidOption { what, value }) => {
                assert!(
                    what.contains("rest") && value.contains(" s"),
                    "{what}: {value}"
                )
            }
            other => panic!("rest {bad} s: {:?}", other.map(|l| l.history)),
        }
    }
}

/// The identity FC plus one ReLU path: joint 0's position correction is
/// 0.05 s · max(θ̇₀(t+1), 0), a correction that varies along the motion, so the lead and the
/// goal blend change the commands.
fn ramp_fc(joints: Vec<String>, dt: f64) -> deploy::ModelFile {
    let mut model = identity_fc(joints.clone(), dt);
    let n = joints.len();
    for p in &mut model.params.list {
        match p.name.as_str() {
            "net.0.weight" => p.data[4 * n] = 1.0,
            "net.2.weight" => p.data[0] = 1.0,
            "net.4.weight" => p.data[0] = 0.05,
            _ => {}
        }
    }
    model
}

/// Baxter, three main motions, its plant without payload, and [`ramp_fc`] for its joints.
fn tuning_fixture() -> (
    Profile,
    Vec<traj::Sample>,
    sim::Simulator,
    deploy::ModelFile,
) {
    let profile = Profile::baxter();
    let motions = eval::calibrate::eval_motions(&profile, 3, 1.0, SEED).unwrap();
    let sim = sim::Simulator::new(&profile, 0.0).unwrap();
    let model = ramp_fc(motions[0].traj.joints.clone(), motions[0].traj.dt);
    (profile, motions, sim, model)
}

/// Independent path for a tuning point: `model`'s feed-forward executed on `motions` with the
/// tuning noise seeds; per motion, the joint position error (rad) and extra time (s).
fn tuning_runs(
    sim: &sim::Simulator,
    model: &deploy::ModelFile,
    motions: &[traj::Sample],
) -> Vec<[f64; 2]> {
    let net = deploy::Net::new(model).unwrap();
    let run = |(i, mo): (usize, &traj::Sample)| {
        let (cmd, _) = deploy::feedforward(&net, &mo.traj, sim.arm().limits()).unwrap();
        let seed = sim::job_seed(SEED, eval::experiments::tune::TUNING_FIRST + i);
        let rec = sim
            .run(
                Mode::PositionWId,
                &mo.traj,
                &cmd,
                mo.speed,
                seed,
                Default::default(),
            )
            .unwrap()
            .recording;
        [
            eval::metrics::pos_error(&mo.traj, &rec.achieved).unwrap(),
            rec.extra_s,
        ]
    };
    motions.iter().enumerate().map(run).collect()
}

/// Column `k`'s mean of per-motion runs.
fn col_mean(runs: &[[f64; 2]], k: usize) -> f64 {
    runs.iter().map(|r| r[k]).sum::<f64>() / runs.len() as f64
}

#[test]
fn lead_tuning_keeps_the_lowest_error_of_its_curve_and_each_point_is_that_lead_executed() {
    let (profile, motions, sim, model) = tuning_fixture();
    let setup = common::setup(&profile, SEED);
    let (joints, dt) = (model.joints.clone(), model.dt);
    let plan = eval::LeadPlan {
        candidates: vec![0.0, 1.0, 2.0],
    };
    let (lead_s, curve) = eval::tune_lead(&setup, &sim, &model, &motions, &plan, "fc").unwrap();
    let leads: Vec<f64> = curve.iter().map(|p| p[0]).collect();
    assert_eq!(leads, [0.0, dt, 2.0 * dt]);
    let best = curve.iter().min_by(|a, b| a[1].total_cmp(&b[1])).unwrap();
    assert_eq!(lead_s, best[0]);
    let mut spread = (f64::INFINITY, 0.0f64);
    for [lead, pos] in &curve {
        let m = deploy::ModelFile {
            lead_s: *lead,
            ..model.clone()
        };
        let mean = col_mean(&tuning_runs(&sim, &m, &motions), 0);
        assert!((mean - pos).abs() < 1e-12, "lead {lead}: {mean} vs {pos}");
        spread = (spread.0.min(mean), spread.1.max(mean));
    }
    assert!(spread.1 - spread.0 > 1e-6, "the lead matters: {spread:?}");
    // Where the lead changes nothing (no correction), the smallest lead is kept.
    let flat = identity_fc(joints, dt);
    let (lead_s, curve) = eval::tune_lead(&setup, &sim, &flat, &motions, &plan, "fc").unwrap();
    assert_eq!(lead_s, 0.0);
    assert!(curve.iter().all(|p| p[1] == curve[0][1]));
}

#[test]
fn blend_tuning_starts_from_the_models_rule_and_keeps_the_soonest_settle_within_the_tolerance() {
    let (profile, motions, sim, model) = tuning_fixture();
    let setup = common::setup(&profile, SEED);
    let (joints, dt) = (model.joints.clone(), model.dt);
    let own = model.robot.goal_blend.clone();
    let plan = eval::BlendPlan {
        candidates: vec![
            record::GoalBlend::fixed(0.1),
            own.clone(),
            record::GoalBlend::fixed(1.0),
        ],
    };
    let (kept, curve) = eval::tune_blend(&setup, &sim, &model, &motions, &plan, "fc").unwrap();
    let rules: Vec<_> = curve.iter().map(|p| p.rule.clone()).collect();
    assert_eq!(
        rules,
        [
            own.clone(),
            plan.candidates[0].clone(),
            plan.candidates[2].clone()
        ],
        "the model's own rule first, and not twice"
    );
    // Independent path: each point is its rule's commands executed with the tuning seeds.
    let runs: Vec<_> = curve
        .iter()
        .map(|p| {
            let mut m = model.clone();
            m.robot.goal_blend = p.rule.clone();
            tuning_runs(&sim, &m, &motions)
        })
        .collect();
    for (p, r) in curve.iter().zip(&runs) {
        let (pos, extra) = (col_mean(r, 0), col_mean(r, 1));
        assert!(
            (pos - p.pos).abs() < 1e-12,
            "{}: {pos} vs {}",
            p.rule,
            p.pos
        );
        assert!(
            (extra - p.extra_s).abs() < 1e-12,
            "{}: {extra} vs {}",
            p.rule,
            p.extra_s
        );
    }
    assert!(
        curve.iter().any(|p| p.pos != curve[0].pos),
        "the blend matters: {curve:?}"
    );
    // The rule, recomputed: among the points within 1 % of the own rule's position error
    // whose paired extra-time difference to it is below zero by more than two standard
    // errors, the first of the lowest mean extra times; else the own rule.
    let significant = |r: &[[f64; 2]]| {
        let d: Vec<f64> = r.iter().zip(&runs[0]).map(|(c, o)| c[1] - o[1]).collect();
        let n = d.len() as f64;
        let m = d.iter().sum::<f64>() / n;
        let sd = (d.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        m + 2.0 * sd / n.sqrt() < 0.0
    };
    let expect = (1..curve.len())
        .filter(|&i| curve[i].pos <= curve[0].pos * 1.01 && significant(&runs[i]))
        .fold(0, |b, i| {
            if curve[i].extra_s < curve[b].extra_s {
                i
            } else {
                b
            }
        });
    assert_eq!(kept, curve[expect].rule);
    // Where the blend changes nothing (no correction), the model's own rule is kept.
    let flat = identity_fc(joints, dt);
    let (kept, curve) = eval::tune_blend(&setup, &sim, &flat, &motions, &plan, "fc").unwrap();
    assert_eq!(kept, own);
    assert!(curve
        .iter()
        .all(|p| p.pos == curve[0].pos && p.extra_s == curve[0].extra_s));
    // Nothing to try is refused.
    let none = eval::BlendPlan { candidates: vec![] };
    let err = eval::tune_blend(&setup, &sim, &model, &motions, &none, "fc").unwrap_err();
    assert!(
        matches!(
            err,
            EvalError::InvalidOption {
                what: "goal-blend tuning",
                ..
            }
        ),
        "{err}"
    );
}
