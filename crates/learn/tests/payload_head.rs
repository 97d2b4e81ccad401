//! Fitting a payload head (`learn::fit_payload_head`): on logs whose sent commands were made
//! from known weights (corrected command + w·φ), the fit gives those weights back and leaves
//! no residual, and feed-forward with the fitted head sends the logged commands; weights of
//! physical size in every direction are explained up to what the ridge holds back; the same
//! logs give the same file, bit for bit; a forward model, logs of another robot, joints or
//! period, an arm of other joints and too few points are refused with typed errors.
//!
//! Refinement (`learn::refine_payload_head`): on logs of the model's own commands whose
//! tracking error is w_e·φ, a step of share γ moves the weights by γ·w_e (in the determined
//! directions) and leaves (1 − γ) of the error; the lead picks the error λ samples ahead; a
//! model without a head, a step out of range, logs of other commands or another robot and
//! a non-finite achieved position are refused.
//!
//! The known weights lie in the directions the logs determine: the eigenvectors of ΦᵀΦ whose
//! eigenvalues are at least 1e4 times the fit's ridge (1e-6 of the features' mean square),
//! where the ridge moves a weight by 1e-4 of its size at most. The features are strongly
//! collinear (the payload torque at t and t + 1, g and tanh(g / 3 N m) at small g, the
//! network's correction at t − 1, t and t + 1), so on these logs only 1–8 of a joint's 22
//! directions are that well determined, and weights in the others are not identifiable.
//!
//! The logs are Baxter's (the built-in `baxter_left` arm: its joints, limits and dynamics give
//! the features), with smooth achieved motions inside the joint limits. The simulator is not a
//! dependency of this crate; `crates/cli/tests/payload_head.rs` repeats the identity on
//! simulated logs.

use deploy::payload::{PayloadHead, FEATURES};
use deploy::{Arch, DeployError, ModelFile, Net};
use learn::{fit_payload_head, HeadPlan, LearnError};
use nalgebra::{DMatrix, DVector};
use record::{Dataset, DatasetMeta, Recording, DATASET_VERSION};
use traj::Trajectory;

const DT: f64 = 0.05;
const COM: [f64; 3] = [0.0, 0.0, 0.05];
const RADIUS: f64 = 0.04;

/// SplitMix64 values in (−1, 1).
fn uniform(seed: u64, count: usize) -> Vec<f64> {
    let mut z = seed;
    (0..count)
        .map(|_| {
            z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut x = z;
            x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            x ^= x >> 31;
            (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        })
        .collect()
}

fn arm() -> robot::Model {
    robot::Model::baxter_left()
}

fn plan() -> HeadPlan {
    HeadPlan {
        arm: arm().spec(),
        com: COM,
        radius: RADIUS,
    }
}

/// A smooth motion of `len` samples: per joint two sines about the middle of its range, at
/// most 30 % of the half range away from it (rad, rad/s, rad/s², analytic).
fn motion(len: usize, seed: u64) -> Trajectory {
    let arm = arm();
    let joints = arm.joint_names().to_vec();
    let mut tr = Trajectory::zeros(DT, joints, len);
    let r = uniform(seed, 6 * arm.nq());
    for (j, l) in arm.limits().iter().enumerate() {
        let (mid, half) = ((l.lower + l.upper) / 2.0, (l.upper - l.lower) / 2.0);
        let c = &r[6 * j..6 * j + 6];
        let waves = [
            (
                0.18 * half * (1.0 + 0.3 * c[0]),
                0.9 + 0.4 * c[1],
                3.0 * c[2],
            ),
            (
                0.07 * half * (1.0 + 0.3 * c[3]),
                2.4 + 0.6 * c[4],
                3.0 * c[5],
            ),
        ];
        for t in 0..len {
            let s = t as f64 * DT;
            for (a, w, p) in waves {
                tr.pos[(t, j)] += a * (w * s + p).sin();
                tr.vel[(t, j)] += a * w * (w * s + p).cos();
                tr.acc[(t, j)] -= a * w * w * (w * s + p).sin();
            }
            tr.pos[(t, j)] += mid;
        }
    }
    tr
}

/// Baxter logs: `records` recordings of 60–99 desired points, the achieved motion 6 points
/// longer (its settle tail, which the fit must not read), the commands the desired motion
/// (replaced by [`relabel`]).
fn logs(records: usize) -> Dataset {
    let arm = arm();
    let recs = (0..records)
        .map(|r| {
            let t_len = 60 + (r * 13) % 40;
            let achieved = motion(t_len + 6, 100 + r as u64);
            let mut desired = achieved.clone();
            for m in [&mut desired.pos, &mut desired.vel, &mut desired.acc] {
                *m = m.rows(0, t_len).into_owned();
            }
            Recording {
                command: desired.clone(),
                desired,
                achieved,
                payload_kg: 1.1,
                speed: 1.0,
                extra_s: 0.3,
            }
        })
        .collect();
    Dataset {
        meta: DatasetMeta {
            version: DATASET_VERSION,
            robot: "baxter_left".into(),
            dt: DT,
            joints: arm.joint_names().to_vec(),
            limits: arm.limits().to_vec(),
            profile: "sines".into(),
            seed: 0,
            mode: "position_w_id".into(),
            goal_blend: Default::default(),
        },
        records: recs,
    }
}

/// A seeded (untrained) model of `arch` relabelled as a Baxter model at the logs' period,
/// with limits no command reaches.
fn base(arch: Arch, seed: u64) -> ModelFile {
    let arm = arm();
    let mut m = deploy::testing::model(arch, arm.nq(), seed);
    let as_baxter = |m: &mut ModelFile| {
        m.joints = arm.joint_names().to_vec();
        m.robot.name = "baxter_left".into();
        m.robot.limits = vec![deploy::testing::wide_limit(); arm.nq()];
        m.dt = DT;
    };
    as_baxter(&mut m);
    if let Some(fin) = m.fin.as_deref_mut() {
        as_baxter(fin);
    }
    m.check().unwrap();
    m
}

/// The achieved motion's first T points (T = the desired length): what the fit treats as
/// desired.
fn achieved_motion(rec: &Recording) -> Trajectory {
    let t_len = rec.desired.len();
    let mut a = rec.achieved.clone();
    for m in [&mut a.pos, &mut a.vel, &mut a.acc] {
        *m = m.rows(0, t_len).into_owned();
    }
    a
}

/// The head with `weights` built for `m`'s joints.
fn head(weights: Vec<f64>) -> PayloadHead {
    PayloadHead {
        arm: plan().arm,
        com: COM,
        radius: RADIUS,
        weights,
    }
}

/// Per joint, ΦᵀΦ of the head's features over `data`'s achieved motions (φ read through the
/// public [`deploy::payload::HeadArm::features`]).
fn gram(base: &ModelFile, data: &Dataset) -> Vec<DMatrix<f64>> {
    let n = base.joints.len();
    let built = head(vec![0.0; n * FEATURES]).build(&base.joints).unwrap();
    let net = Net::new(base).unwrap();
    let mut a = vec![DMatrix::zeros(FEATURES, FEATURES); n];
    for rec in &data.records {
        let m = achieved_motion(rec);
        let (corrected, _) = deploy::corrected(&net, &m).unwrap();
        let phi = built.features(&m, &corrected).unwrap();
        for (k, f) in phi.chunks_exact(FEATURES).enumerate() {
            let x = DVector::from_column_slice(f);
            a[k % n] += &x * x.transpose();
        }
    }
    a
}

/// Physically plausible weights (feature order of `deploy::payload`): 0.01 rad per N m of
/// payload gravity, 0.005 per N m of its motion torque, 0.003 rad per saturating part, 0.005
/// per N m of high-passed gravity, 0.3 of the network's position correction and 0.02 s of
/// its velocity correction (at each offset), 0.01 s of the desired velocity, 0.001 s² of its
/// acceleration, 0.003 rad of the friction sign, 0.01 rad constant; each scaled by 0.5–1 with
/// a seeded sign.
fn plausible(seed: u64, n: usize) -> Vec<f64> {
    let mut scales = Vec::with_capacity(FEATURES);
    for _ in 0..2 {
        scales.extend([0.01, 0.005, 0.003, 0.003, 0.003, 0.003]);
    }
    scales.extend([0.005; 3]);
    for _ in deploy::payload::CORRECTION_AT {
        scales.extend([0.3, 0.02]);
    }
    scales.extend([0.01, 0.001, 0.003, 0.01]);
    assert_eq!(
        scales.len(),
        FEATURES,
        "the feature layout of deploy::payload"
    );
    let u = uniform(seed, n * FEATURES);
    u.iter()
        .enumerate()
        .map(|(k, u)| scales[k % FEATURES] * (0.5 + 0.5 * u.abs()) * u.signum())
        .collect()
}

/// The ridge the fit documents: 1e-6 of the features' mean square (of ΦᵀΦ's mean diagonal).
fn ridge(a: &DMatrix<f64>) -> f64 {
    1e-6 * a.trace() / FEATURES as f64
}

/// Eigenvalues of ΦᵀΦ at least this many ridges count as determined by the logs: there the
/// ridge moves a weight by at most 1/DETERMINED of its size.
const DETERMINED: f64 = 1e4;

/// [`plausible`] weights projected, joint by joint, onto the eigenvectors of ΦᵀΦ whose
/// eigenvalues are at least [`DETERMINED`] ridges: weights the logs determine, which a least
/// squares fit must give back. Also the number of such directions per joint.
fn determined_weights(base: &ModelFile, data: &Dataset, seed: u64) -> (Vec<f64>, Vec<usize>) {
    let n = base.joints.len();
    let w0 = plausible(seed, n);
    let mut w = Vec::with_capacity(n * FEATURES);
    let mut dims = Vec::with_capacity(n);
    for (j, a) in gram(base, data).into_iter().enumerate() {
        let lam = ridge(&a);
        let e = a.symmetric_eigen();
        let w0 = DVector::from_column_slice(&w0[j * FEATURES..(j + 1) * FEATURES]);
        let mut p = DVector::zeros(FEATURES);
        let mut d = 0;
        for (i, s) in e.eigenvalues.iter().enumerate() {
            if *s >= DETERMINED * lam {
                let v = e.eigenvectors.column(i);
                p += v * v.dot(&w0);
                d += 1;
            }
        }
        w.extend(p.iter());
        dims.push(d);
    }
    (w, dims)
}

/// Replaces the first T command positions of every record by corrected + w·φ (φ at the
/// achieved motion and the network's corrected commands for it), and returns the offsets w·φ.
fn relabel(base: &ModelFile, data: &mut Dataset, weights: &[f64]) -> Vec<DMatrix<f64>> {
    let n = base.joints.len();
    let built = head(weights.to_vec()).build(&base.joints).unwrap();
    let net = Net::new(base).unwrap();
    let mut offsets = Vec::new();
    for rec in &mut data.records {
        let a = achieved_motion(rec);
        let (corrected, _) = deploy::corrected(&net, &a).unwrap();
        let phi = built.features(&a, &corrected).unwrap();
        let mut off = DMatrix::zeros(a.len(), n);
        for t in 0..a.len() {
            for j in 0..n {
                let f = &phi[(t * n + j) * FEATURES..(t * n + j + 1) * FEATURES];
                let w = &weights[j * FEATURES..(j + 1) * FEATURES];
                off[(t, j)] = f.iter().zip(w).map(|(f, w)| f * w).sum::<f64>();
                rec.command.pos[(t, j)] = corrected.pos[(t, j)] + off[(t, j)];
            }
        }
        offsets.push(off);
    }
    offsets
}

#[test]
fn the_fit_recovers_the_weights_that_made_the_commands() {
    let mut data = logs(14);
    let base = base(Arch::FinDwh, 5);
    let (w_true, dims) = determined_weights(&base, &data, 9);
    // Every joint has its constant; the loaded ones (s1, e0, e1, w0, w1) far more.
    assert!(dims.iter().all(|d| *d >= 1), "{dims:?}");
    assert!(dims.iter().filter(|d| **d >= 4).count() >= 5, "{dims:?}");
    let offsets = relabel(&base, &mut data, &w_true);
    let largest = offsets.iter().map(|o| o.amax()).fold(0.0, f64::max);
    assert!(
        (0.003..0.2).contains(&largest),
        "offsets of moderate size: largest {largest} rad"
    );

    let fit = fit_payload_head(&base, &data, &plan()).unwrap();
    let t_total: usize = data.records.iter().map(|r| r.desired.len()).sum();
    assert_eq!(fit.points, t_total, "the first T points of every record");
    // Before the head the residual is the offsets themselves; after it, nothing is left.
    let n = base.joints.len();
    let ss: f64 = offsets.iter().map(|o| o.norm_squared()).sum();
    let rms_off = (ss / (t_total * n) as f64).sqrt();
    assert!(
        (fit.rms[0] - rms_off).abs() <= 1e-9 * rms_off,
        "{} vs {rms_off}",
        fit.rms[0]
    );
    assert!(
        fit.rms[1] <= 1e-4 * fit.rms[0],
        "residual left: {:?}",
        fit.rms
    );

    let h = fit.model.robot.payload_head.as_ref().expect("a head");
    assert_eq!((h.com, h.radius), (COM, RADIUS));
    assert_eq!(h.weights.len(), n * FEATURES);
    for j in 0..n {
        let (got, want) = (
            &h.weights[j * FEATURES..(j + 1) * FEATURES],
            &w_true[j * FEATURES..(j + 1) * FEATURES],
        );
        // The ridge moves a determined weight vector by at most 1/DETERMINED of its length.
        let size = want.iter().map(|w| w * w).sum::<f64>().sqrt();
        for (k, (g, w)) in got.iter().zip(want).enumerate() {
            assert!(
                (g - w).abs() <= 2.0 / DETERMINED * size + 1e-12,
                "joint {} feature {k}: fitted {g}, true {w} (|w| {size})",
                base.joints[j]
            );
        }
    }
    // The network and everything else are the base's.
    let mut rest = fit.model.clone();
    rest.robot.payload_head = None;
    assert_eq!(rest, base);
}

#[test]
fn plausible_weights_are_explained_up_to_what_the_ridge_holds_back() {
    // Weights of physical size in every direction, most of which these logs barely excite:
    // there the ridge keeps the fitted weights near zero, so the offsets are not reproduced
    // exactly, but all but a small part of them is.
    let mut data = logs(14);
    let base = base(Arch::FinDwh, 5);
    let n = base.joints.len();
    let offsets = relabel(&base, &mut data, &plausible(9, n));
    let largest = offsets.iter().map(|o| o.amax()).fold(0.0, f64::max);
    assert!((0.01..0.2).contains(&largest), "{largest} rad");
    let fit = fit_payload_head(&base, &data, &plan()).unwrap();
    assert!(fit.rms[0] > 0.005, "{:?}", fit.rms);
    assert!(fit.rms[1] <= 0.02 * fit.rms[0], "{:?}", fit.rms);
    // The same logs without the offsets: nothing to explain, weights of zero.
    let mut zero = data.clone();
    relabel(&base, &mut zero, &vec![0.0; n * FEATURES]);
    let fit = fit_payload_head(&base, &zero, &plan()).unwrap();
    assert!(fit.rms[0] < 1e-12, "{:?}", fit.rms);
    let h = fit.model.robot.payload_head.unwrap();
    assert!(h.weights.iter().all(|w| w.abs() < 1e-9), "{:?}", h.weights);
}

#[test]
fn feedforward_with_the_fitted_head_sends_the_logged_commands() {
    let mut data = logs(10);
    let base = base(Arch::Dwh, 11);
    let (w_true, _) = determined_weights(&base, &data, 4);
    relabel(&base, &mut data, &w_true);
    let fit = fit_payload_head(&base, &data, &plan()).unwrap();
    let net = Net::new(&fit.model).unwrap();
    let plain = Net::new(&base).unwrap();
    let limits = fit.model.robot.limits.clone();
    for (i, rec) in data.records.iter().enumerate() {
        let a = achieved_motion(rec);
        let (cmd, report) = deploy::feedforward(&net, &a, &limits).unwrap();
        assert_eq!(report.pos_clamped.iter().sum::<usize>(), 0);
        // Before the goal blend, where the head's offset is w·φ itself.
        let k = net.goal_blend().samples(&a);
        let t_len = a.len();
        assert!(k < t_len / 2, "record {i}: blend of {k} samples");
        let gap = |c: &Trajectory| {
            let mut worst = 0.0f64;
            for t in 0..t_len - k {
                for j in 0..a.dof() {
                    worst = worst.max((c.pos[(t, j)] - rec.command.pos[(t, j)]).abs());
                }
            }
            worst
        };
        assert!(
            gap(&cmd) < 1e-5,
            "record {i}: feed-forward {} rad off",
            gap(&cmd)
        );
        // The base model's feed-forward is not what was sent: the head does the work.
        let (without, _) = deploy::feedforward(&plain, &a, &limits).unwrap();
        assert!(gap(&without) > 1e-3, "record {i}: {}", gap(&without));
    }
}

#[test]
fn the_same_logs_give_the_same_file_and_an_old_head_is_replaced() {
    let mut data = logs(8);
    let base = base(Arch::FinDwh, 3);
    let (w_true, _) = determined_weights(&base, &data, 2);
    relabel(&base, &mut data, &w_true);
    let a = fit_payload_head(&base, &data, &plan()).unwrap();
    let b = fit_payload_head(&base, &data, &plan()).unwrap();
    assert_eq!(a.model.to_bytes().unwrap(), b.model.to_bytes().unwrap());
    assert_eq!(a.rms, b.rms);
    // Refitting the fitted model: its head is replaced and the residual is taken against the
    // network alone, so the result is the same, bit for bit.
    let again = fit_payload_head(&a.model, &data, &plan()).unwrap();
    assert_eq!(a.model.to_bytes().unwrap(), again.model.to_bytes().unwrap());
    assert_eq!(a.rms, again.rms);
    // Another payload shape gives another head.
    let other = HeadPlan {
        com: [0.0, 0.0, 0.15],
        ..plan()
    };
    let c = fit_payload_head(&base, &data, &other).unwrap();
    assert_ne!(a.model.to_bytes().unwrap(), c.model.to_bytes().unwrap());
    assert!(c.rms[1] > a.rms[1]);
}

#[test]
fn a_forward_model_other_logs_another_arm_and_too_few_points_are_refused() {
    let data = logs(4);
    let fd = base(Arch::FinDwh, 2);

    let fin = base(Arch::Fin, 2);
    let e = fit_payload_head(&fin, &data, &plan()).unwrap_err();
    assert!(
        matches!(
            e,
            LearnError::Deploy(DeployError::ForwardModel { arch: Arch::Fin })
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("forward model"), "{e}");

    let mismatch = |d: &Dataset, want: &str| {
        let e = fit_payload_head(&fd, d, &plan()).unwrap_err();
        match &e {
            LearnError::InitMismatch { field, .. } => assert_eq!(*field, want, "{e}"),
            other => panic!("{want}: {other:?}"),
        }
    };
    let mut d = data.clone();
    d.meta.robot = "sawyer_right".into();
    mismatch(&d, "robot");
    let mut d = data.clone();
    d.meta.joints[3] = "left_e9".into();
    mismatch(&d, "joints");
    let mut d = data.clone();
    d.meta.dt = 0.01;
    mismatch(&d, "dt");

    // An arm whose joints are not the model's.
    let sawyer = HeadPlan {
        arm: robot::Model::sawyer_right().spec(),
        ..plan()
    };
    let e = fit_payload_head(&fd, &data, &sawyer).unwrap_err();
    assert!(
        matches!(&e, LearnError::Deploy(DeployError::Param { name, .. }) if name == "robot.payload_head"),
        "{e:?}"
    );

    // A recording whose achieved motion is shorter than its desired one.
    let mut d = data.clone();
    let t_len = d.records[1].desired.len();
    let a = &mut d.records[1].achieved;
    for m in [&mut a.pos, &mut a.vel, &mut a.acc] {
        *m = m.rows(0, t_len - 1).into_owned();
    }
    let e = fit_payload_head(&fd, &d, &plan()).unwrap_err();
    assert!(
        matches!(&e, LearnError::Data(m) if m.contains("record 1")),
        "{e:?}"
    );

    // Fewer logged points than features: one recording of FEATURES − 1 points.
    let mut d = data.clone();
    d.records.truncate(1);
    let t_len = FEATURES - 1;
    let r = &mut d.records[0];
    for tr in [&mut r.desired, &mut r.command] {
        for m in [&mut tr.pos, &mut tr.vel, &mut tr.acc] {
            *m = m.rows(0, t_len).into_owned();
        }
    }
    let e = fit_payload_head(&fd, &d, &plan()).unwrap_err();
    assert!(
        matches!(&e, LearnError::Data(m) if m.contains(&format!("at least {FEATURES}"))),
        "{e:?}"
    );
    // Exactly FEATURES points pass the count (the ridge settles what they leave open).
    let r = &mut d.records[0];
    let full = logs(1).records.remove(0);
    for (tr, src) in [
        (&mut r.desired, &full.desired),
        (&mut r.command, &full.command),
    ] {
        for (m, s) in [
            (&mut tr.pos, &src.pos),
            (&mut tr.vel, &src.vel),
            (&mut tr.acc, &src.acc),
        ] {
            *m = s.rows(0, FEATURES).into_owned();
        }
    }
    let fit = fit_payload_head(&fd, &d, &plan()).unwrap();
    assert_eq!(fit.points, FEATURES);
}

/// `base` with a head of `weights`, and `data` made into logs of its own runs: every command
/// is that model's feed-forward for the desired motion, and the achieved motion trails the
/// desired one by w_e·φ (φ at the desired motion and the network's corrected commands for
/// it), a tracking error the head's features explain exactly. Returns the model and the
/// error per record (rad).
fn own_runs(
    base: &ModelFile,
    data: &mut Dataset,
    weights: &[f64],
    w_e: &[f64],
) -> (ModelFile, Vec<DMatrix<f64>>) {
    let mut model = base.clone();
    model.robot.payload_head = Some(head(weights.to_vec()));
    let net = Net::new(&model).unwrap();
    let plain = Net::new(base).unwrap();
    let n = base.joints.len();
    let built = head(w_e.to_vec()).build(&base.joints).unwrap();
    let limits = data.meta.limits.clone();
    let mut errors = Vec::new();
    for rec in &mut data.records {
        let d = rec.desired.clone();
        let (cmd, _) = deploy::feedforward(&net, &d, &limits).unwrap();
        rec.command = cmd;
        let (corrected, _) = deploy::corrected(&plain, &d).unwrap();
        let phi = built.features(&d, &corrected).unwrap();
        let mut e = DMatrix::zeros(d.len(), n);
        for t in 0..d.len() {
            for j in 0..n {
                let f = &phi[(t * n + j) * FEATURES..(t * n + j + 1) * FEATURES];
                let w = &w_e[j * FEATURES..(j + 1) * FEATURES];
                e[(t, j)] = f.iter().zip(w).map(|(f, w)| f * w).sum::<f64>();
                rec.achieved.pos[(t, j)] = d.pos[(t, j)] - e[(t, j)];
            }
        }
        errors.push(e);
    }
    (model, errors)
}

#[test]
fn refinement_adds_its_share_of_the_error_the_features_explain() {
    let mut data = logs(14);
    let base = base(Arch::FinDwh, 5);
    let (w0, _) = determined_weights(&base, &data, 4);
    let (w_e, _) = determined_weights(&base, &data, 9);
    let (model, errors) = own_runs(&base, &mut data, &w0, &w_e);
    let step = learn::Refine { gain: 0.5, lead: 0 };
    let fit = learn::refine_payload_head(&model, &data, &step).unwrap();
    let n = base.joints.len();
    let t_total: usize = data.records.iter().map(|r| r.desired.len()).sum();
    assert_eq!(fit.points, t_total);
    // Before: the tracking error itself; after: the half the step does not take.
    let ss: f64 = errors.iter().map(|e| e.norm_squared()).sum();
    let rms = (ss / (t_total * n) as f64).sqrt();
    assert!(
        (fit.rms[0] - rms).abs() <= 1e-9 * rms,
        "{} vs {rms}",
        fit.rms[0]
    );
    assert!(
        (fit.rms[1] - 0.5 * rms).abs() <= 1e-3 * rms,
        "{:?}",
        fit.rms
    );
    // The weights move by half the error's weights, in the directions the logs determine.
    let got = &fit.model.robot.payload_head.as_ref().unwrap().weights;
    for j in 0..n {
        let r = j * FEATURES..(j + 1) * FEATURES;
        let size = w_e[r.clone()].iter().map(|w| w * w).sum::<f64>().sqrt();
        for k in r {
            let want = w0[k] + 0.5 * w_e[k];
            assert!(
                (got[k] - want).abs() <= 1.0 / DETERMINED * size + 1e-12,
                "weight {k}: {} against {want}",
                got[k]
            );
        }
    }
    // Only the head's weights change, and the same logs give the same file.
    let mut rest = fit.model.clone();
    rest.robot.payload_head.as_mut().unwrap().weights = w0.clone();
    assert_eq!(rest, model);
    let again = learn::refine_payload_head(&model, &data, &step).unwrap();
    assert_eq!(
        fit.model.to_bytes().unwrap(),
        again.model.to_bytes().unwrap()
    );

    // With a lead λ the target at point t is the error at t + λ (the last point's past the
    // end): on logs whose error trails by 3 samples, λ = 3 reads e itself (but at the last 3
    // points), λ = 0 the delayed error; each RMS is checked against its own sum.
    let mut late = data.clone();
    let mut ss_lead = 0.0;
    let mut ss_late = 0.0;
    for (rec, e) in late.records.iter_mut().zip(&errors) {
        let t_len = rec.desired.len();
        for t in 0..t_len {
            for j in 0..n {
                let delayed = e[(t.saturating_sub(3), j)];
                rec.achieved.pos[(t, j)] = rec.desired.pos[(t, j)] - delayed;
                ss_late += delayed * delayed;
                let ahead = e[((t + 3).min(t_len - 1) - 3, j)];
                ss_lead += ahead * ahead;
            }
        }
    }
    let count = (t_total * n) as f64;
    let lead = |lead| learn::refine_payload_head(&model, &late, &learn::Refine { gain: 0.5, lead });
    let (at3, at0) = (lead(3).unwrap(), lead(0).unwrap());
    assert!(
        (at3.rms[0] - (ss_lead / count).sqrt()).abs() <= 1e-12,
        "{:?}",
        at3.rms
    );
    assert!(
        (at0.rms[0] - (ss_late / count).sqrt()).abs() <= 1e-12,
        "{:?}",
        at0.rms
    );
    // The two targets differ (at the ends), by far more than the tolerance above.
    assert!(
        (ss_lead - ss_late).abs() > 1e-6 * ss_lead,
        "{ss_lead} {ss_late}"
    );
}

#[test]
fn refinement_needs_a_head_its_own_logs_and_a_sane_step() {
    let mut data = logs(4);
    let base = base(Arch::FinDwh, 2);
    let (w0, _) = determined_weights(&base, &data, 4);
    let (model, _) = own_runs(&base, &mut data, &w0, &w0);
    let step = learn::Refine::default();
    assert_eq!((step.gain, step.lead), (0.5, 4));
    let e = learn::refine_payload_head(&base, &data, &step).unwrap_err();
    assert!(matches!(e, LearnError::NoPayloadHead), "{e:?}");
    for (gain, lead) in [
        (0.0, 4),
        (1.5, 4),
        (f64::NAN, 4),
        (0.5, learn::payload::MAX_LEAD + 1),
    ] {
        let e =
            learn::refine_payload_head(&model, &data, &learn::Refine { gain, lead }).unwrap_err();
        assert!(
            matches!(&e, LearnError::Config(m) if m.contains("gain")),
            "{gain} {lead}: {e:?}"
        );
    }
    // A command that is not the model's (logs of another feed-forward) names its record.
    let mut other = data.clone();
    other.records[2].command.pos[(5, 3)] += 0.01;
    let e = learn::refine_payload_head(&model, &other, &step).unwrap_err();
    assert!(
        matches!(&e, LearnError::Data(m) if m.contains("record 2") && m.contains("left_e1")),
        "{e:?}"
    );
    // Logs of another robot are refused as for the fit.
    let mut other = data.clone();
    other.meta.robot = "sawyer_right".into();
    let e = learn::refine_payload_head(&model, &other, &step).unwrap_err();
    assert!(
        matches!(e, LearnError::InitMismatch { field: "robot", .. }),
        "{e:?}"
    );
    // A non-finite achieved position is a typed error, not a NaN weight.
    let mut other = data.clone();
    other.records[1].achieved.pos[(7, 0)] = f64::NAN;
    let e = learn::refine_payload_head(&model, &other, &step).unwrap_err();
    assert!(matches!(e, LearnError::NonFinite { .. }), "{e:?}");
}
