//! `foresight train --init --payload-head`: on simulated Baxter logs with 1.1 kg, a base
//! FIN-DWH gets a payload head that lowers the position residual it prints, the written file
//! carries the head (the network left as it was) and `foresight feedforward` runs it within
//! the joint limits; missing or malformed options, a forward model and logs of another robot
//! are refused with nothing written. Also, on simulated logs in-process: the fit gives back
//! the weights that made the commands. `foresight collect --model` logs the head's own
//! commands, and `train --payload-head --refine` on those logs gives a head that tracks
//! better on motions the logs never saw; logs of other commands are refused.

mod common;

use common::{ok, refused, run, s};
use deploy::payload::{PayloadHead, FEATURES};
use deploy::{Arch, ModelFile, Net};
use nalgebra::{DMatrix, DVector};
use record::{Dataset, Recording};
use std::path::Path;
use traj::Trajectory;

/// `foresight collect` of `minutes` of `profile` with `payload` kg into `out`.
fn collect(profile: &str, minutes: &str, payload: &str, seed: &str, out: &Path) {
    ok(&[
        "collect",
        "--profile",
        profile,
        "--minutes",
        minutes,
        "--payload",
        payload,
        "--seed",
        seed,
        "--out",
        s(out),
    ]);
}

/// A FIN-DWH (and its FIN, `<stem>.fin.safetensors`) trained briefly on `data` into `out`.
fn base(data: &Path, out: &Path) {
    ok(&[
        "train",
        "--model",
        "fin-dwh",
        "--data",
        s(data),
        "--quick",
        "--epochs",
        "2",
        "--quiet",
        "--out",
        s(out),
    ]);
}

/// `train --model fin-dwh --data data --init init --payload-head --out out` and `extra`.
fn head_args(data: &Path, init: &Path, out: &Path, extra: &[&str]) -> Vec<String> {
    let mut a = vec![
        "train",
        "--model",
        "fin-dwh",
        "--data",
        s(data),
        "--init",
        s(init),
        "--payload-head",
        "--out",
        s(out),
    ];
    a.extend_from_slice(extra);
    a.into_iter().map(String::from).collect()
}

/// The points and the RMS before and after of the `payload head:` line.
fn head_line(text: &str) -> (usize, f64, f64) {
    let line = text
        .lines()
        .find(|l| l.starts_with("payload head: 7 joints × "))
        .unwrap_or_else(|| panic!("no payload head line in {text}"));
    let points = line
        .split(" features from ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| panic!("{line}"));
    let rms = line
        .split("RMS ")
        .nth(1)
        .and_then(|r| r.split(" rad").next())
        .unwrap_or_else(|| panic!("{line}"));
    let v: Vec<f64> = rms.split(" → ").map(|v| v.parse().unwrap()).collect();
    assert_eq!(v.len(), 2, "{line}");
    (points, v[0], v[1])
}

/// A rest-to-rest minimum-jerk move of Baxter's left arm, 3 s, between two poses well
/// inside the joint limits, then held for 1 s.
fn baxter_move(arm: &robot::Model) -> Trajectory {
    let (start, goal): (Vec<f64>, Vec<f64>) = arm
        .limits()
        .iter()
        .enumerate()
        .map(|(j, l)| {
            let (mid, half) = ((l.lower + l.upper) / 2.0, (l.upper - l.lower) / 2.0);
            let k = if j % 2 == 0 { 1.0 } else { -1.0 };
            (mid - 0.2 * k * half, mid + 0.25 * k * half)
        })
        .unzip();
    let joints = arm.joint_names().to_vec();
    let mv = traj::min_jerk_move(joints.clone(), &start, &goal, 3.0, 0.05).unwrap();
    let hold = traj::hold(joints, &goal, 1.0, 0.05).unwrap();
    traj::concat(&mv, &hold).unwrap()
}

/// In `d`: 0.3 minutes of Baxter logs without payload (seed 1) and with 1.1 kg (seed 2), a base
/// FIN-DWH on the first, and a head fitted to the second with the profile's payload shape
/// (sim's baxter.toml, in the documented `x,y,z` form). The paths of the payload logs, the
/// base and the head, and what the head's fit printed.
fn fitted(
    d: &Path,
) -> (
    std::path::PathBuf,
    std::path::PathBuf,
    std::path::PathBuf,
    String,
) {
    let (plain, loaded) = (d.join("plain.fsd"), d.join("payload.fsd"));
    collect("baxter", "0.3", "0", "1", &plain);
    collect("baxter", "0.3", "1.1", "2", &loaded);
    let init = d.join("base.safetensors");
    base(&plain, &init);
    let head = d.join("head.safetensors");
    let shape = ["--payload-com", "0,0,0.05", "--payload-radius", "0.04"];
    let text = ok(&head_args(&loaded, &init, &head, &shape));
    (loaded, init, head, text)
}

#[test]
fn a_payload_head_is_fitted_written_and_fed_forward() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (loaded, init, head, text) = fitted(d);
    let (points, before, after) = head_line(&text);
    let data = Dataset::load(&loaded).unwrap();
    let t_total: usize = data.records.iter().map(|r| r.desired.len()).sum();
    assert_eq!(points, t_total, "{text}");
    assert!(before > 0.0 && after < before, "{text}");
    assert!(
        text.trim_end().ends_with(&format!("-> {}", head.display())),
        "{text}"
    );

    let m = ModelFile::load(&head).unwrap();
    let h = m
        .robot
        .payload_head
        .clone()
        .expect("the written model has a head");
    assert_eq!(h.weights.len(), 7 * FEATURES);
    assert!(h.weights.iter().all(|w| w.is_finite()));
    let arm = robot::Model::baxter_left();
    let want = PayloadHead {
        arm: arm.spec(),
        com: [0.0, 0.0, 0.05],
        radius: 0.04,
        weights: h.weights.clone(),
    };
    assert!(h == want, "the built-in arm and the payload shape given");
    let mut rest = m.clone();
    rest.robot.payload_head = None;
    assert_eq!(
        rest,
        ModelFile::load(&init).unwrap(),
        "the network unchanged"
    );

    // Feed-forward with it, and with the base, on a move of Baxter's arm.
    let desired = baxter_move(&arm);
    let input = d.join("move.csv");
    let mut csv = Vec::new();
    traj::csv::write(&mut csv, &desired, 0.0).unwrap();
    std::fs::write(&input, csv).unwrap();
    let feed = |model: &Path, out: &Path| {
        ok(&[
            "feedforward",
            "--model",
            s(model),
            "--in",
            s(&input),
            "--out",
            s(out),
        ]);
        traj::csv::read(out).unwrap().traj
    };
    let with = feed(&head, &d.join("with.csv"));
    let without = feed(&init, &d.join("without.csv"));
    assert_eq!(with.len(), desired.len());
    for (j, l) in m.robot.limits.iter().enumerate() {
        for t in 0..with.len() {
            let (p, v) = (with.pos[(t, j)], with.vel[(t, j)]);
            assert!(
                (l.lower..=l.upper).contains(&p) && v.abs() <= l.velocity,
                "joint {j} at {t}: {p} rad, {v} rad/s outside {l:?}"
            );
        }
    }
    // The head moves the commands, by a moderate amount.
    let moved = (&with.pos - &without.pos).amax();
    assert!(
        (1e-4..0.5).contains(&moved),
        "head offsets up to {moved} rad"
    );
}

/// Mean joint position error per point (rad, summed over joints) of `model`'s feed-forward on
/// `motions`, on the simulated Baxter carrying `kg`.
fn tracking(model: &Path, motions: &[traj::Sample], kg: f64) -> f64 {
    let sim = sim::Simulator::new(&sim::Profile::baxter(), kg).unwrap();
    let net = Net::new(&ModelFile::load(model).unwrap()).unwrap();
    let mut sum = 0.0;
    for (i, m) in motions.iter().enumerate() {
        let d = &m.traj;
        let (c, _) = deploy::feedforward(&net, d, sim.arm().limits()).unwrap();
        let opts = sim::ExecuteOptions { full_rate: false };
        let run = sim
            .run(sim::Mode::PositionWId, d, &c, m.speed, 40 + i as u64, opts)
            .unwrap();
        let a = &run.recording.achieved;
        let e: f64 = (0..d.len())
            .map(|t| {
                (0..7)
                    .map(|j| (a.pos[(t, j)] - d.pos[(t, j)]).abs())
                    .sum::<f64>()
            })
            .sum();
        sum += e / d.len() as f64;
    }
    sum / motions.len() as f64
}

#[test]
fn a_head_is_refined_from_logs_of_its_own_commands() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (loaded, init, head, _) = fitted(d);

    // Logs of the head's own commands: every command is its feed-forward for the motion.
    let own = d.join("own.fsd");
    let m = s(&head);
    let collect_own = [
        "collect",
        "--minutes",
        "0.5",
        "--payload",
        "1.1",
        "--seed",
        "3",
    ];
    ok(&[&collect_own[..], &["--model", m, "--out", s(&own)]].concat());
    let logs = Dataset::load(&own).unwrap();
    let net = Net::new(&ModelFile::load(&head).unwrap()).unwrap();
    for (i, rec) in logs.records.iter().enumerate() {
        let (c, _) = deploy::feedforward(&net, &rec.desired, &logs.meta.limits).unwrap();
        assert_eq!(rec.command.pos, c.pos, "record {i}");
        assert!(
            (&rec.command.pos - &rec.desired.pos).amax() > 1e-4,
            "record {i}"
        );
    }

    let refined = d.join("refined.safetensors");
    let text = ok(&head_args(&own, &head, &refined, &["--refine"]));
    let line = text
        .lines()
        .find(|l| l.starts_with("refined payload head: 7 joints × "))
        .unwrap_or_else(|| panic!("{text}"));
    let rms: Vec<f64> = line
        .split("RMS (a lead ahead) ")
        .nth(1)
        .and_then(|r| r.split(" rad").next())
        .unwrap_or_else(|| panic!("{line}"))
        .split(" → ")
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(rms.len() == 2 && rms[1] < rms[0], "{line}");
    let mut rest = ModelFile::load(&refined).unwrap();
    let w = rest.robot.payload_head.take().unwrap().weights;
    let mut before = ModelFile::load(&head).unwrap();
    assert_ne!(w, before.robot.payload_head.take().unwrap().weights);
    assert_eq!(rest, before, "only the head's weights change");

    // On motions the logs never saw, the refined head tracks better with the payload.
    let motions = eval::calibrate::eval_motions(&sim::Profile::baxter(), 4, 1.0, 1).unwrap();
    let (e_head, e_refined) = (
        tracking(&head, &motions, 1.1),
        tracking(&refined, &motions, 1.1),
    );
    assert!(e_refined < 0.95 * e_head, "{e_refined} against {e_head}");

    // Refused, nothing written: logs of other commands (the baseline's), a model without a
    // head, and the fitting options beside --refine.
    let out = d.join("never.safetensors");
    let e = refused(&head_args(&loaded, &head, &out, &["--refine"]));
    assert!(
        e.contains(s(&loaded)) && e.contains("record 0") && e.contains("is not the model's"),
        "{e}"
    );
    let e = refused(&head_args(&own, &init, &out, &["--refine"]));
    assert!(
        e.contains(&format!("--init {}", init.display())) && e.contains("no payload head"),
        "{e}"
    );
    let e = refused(&head_args(
        &own,
        &head,
        &out,
        &["--refine", "--payload-radius", "0.1"],
    ));
    assert!(
        e.contains("--payload-radius") && e.contains("--refine"),
        "{e}"
    );
    let e = refused(&head_args(
        &own,
        &head,
        &out,
        &["--refine", "--refine-gain", "1.5"],
    ));
    assert!(e.contains("gain 1.5"), "{e}");
    assert!(!out.exists());
}

#[test]
fn payload_head_options_that_do_not_fit_are_refused_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (baxter, sawyer) = (d.join("baxter.fsd"), d.join("sawyer.fsd"));
    collect("baxter", "0.2", "1.1", "1", &baxter);
    collect("sawyer", "0.2", "1.1", "1", &sawyer);
    let init = d.join("base.safetensors");
    base(&baxter, &init);
    let out = d.join("head.safetensors");

    // Without --init: clap's refusal names it.
    let e = refused(&[
        "train",
        "--model",
        "fin-dwh",
        "--data",
        s(&baxter),
        "--payload-head",
        "--out",
        s(&out),
    ]);
    assert!(e.contains("--init"), "{e}");
    assert!(!out.exists());

    // A centre of mass of two values, and one that is not finite.
    for com in [&["1,2"][..], &["1,2,nan"], &["inf,0,0"], &["1,2,3,4"]] {
        let mut extra = vec!["--payload-com"];
        extra.extend_from_slice(com);
        let r = run(&head_args(&baxter, &init, &out, &extra));
        let e = String::from_utf8_lossy(&r.stderr);
        assert!(!r.status.success(), "{com:?}");
        assert!(e.contains("--payload-com"), "{com:?}: {e}");
        assert!(!out.exists(), "{com:?}: nothing written");
    }
    // A negative radius.
    let e = refused(&head_args(
        &baxter,
        &init,
        &out,
        &["--payload-radius", "-0.1"],
    ));
    assert!(e.contains("radius -0.1 m"), "{e}");
    // Another --model than the --init file's architecture.
    let mut args = head_args(&baxter, &init, &out, &[]);
    args[2] = "fc".into();
    let e = refused(&args);
    assert!(
        e.contains("architecture is fin_dwh") && e.contains(s(&init)),
        "{e}"
    );
    assert!(!out.exists());
    // The head's options without --payload-head.
    let mut args = head_args(&baxter, &init, &out, &["--payload-radius", "0.1"]);
    args.retain(|a| a != "--payload-head");
    let e = refused(&args);
    assert!(e.contains("--payload-head"), "{e}");
    assert!(!out.exists());

    // A forward model: the FIN the base was trained over.
    let fin = d.join("base.fin.safetensors");
    let mut args = head_args(&baxter, &fin, &out, &[]);
    args[2] = "fin".into();
    let e = refused(&args);
    assert!(
        e.contains(&format!("--init {}", fin.display())) && e.contains("forward model"),
        "{e}"
    );
    // Logs of another robot.
    let e = refused(&head_args(&sawyer, &init, &out, &[]));
    assert!(
        e.contains(&format!("--init {}", init.display()))
            && e.contains("initial model: robot is baxter_left, but the data's is sawyer_right"),
        "{e}"
    );
    assert!(!out.exists(), "nothing written");
}

#[test]
fn payload_com_is_taken_in_its_documented_x_y_z_form() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let data = d.join("payload.fsd");
    collect("baxter", "0.2", "1.1", "1", &data);
    let init = d.join("base.safetensors");
    base(&data, &init);
    let out = d.join("head.safetensors");
    ok(&head_args(
        &data,
        &init,
        &out,
        &["--payload-com", "0,0,0.05"],
    ));
    let h = ModelFile::load(&out).unwrap().robot.payload_head.unwrap();
    assert_eq!(h.com, [0.0, 0.0, 0.05]);
}

// --- The fit on simulated logs, in-process (learn's own tests use synthetic motions) ---

/// The achieved motion's first T points (T = the desired length).
fn achieved_motion(rec: &Recording) -> Trajectory {
    let t_len = rec.desired.len();
    let mut a = rec.achieved.clone();
    for m in [&mut a.pos, &mut a.vel, &mut a.acc] {
        *m = m.rows(0, t_len).into_owned();
    }
    a
}

/// For every record: the network's corrected commands for its achieved motion and the
/// head's features there.
fn features(model: &ModelFile, head: &PayloadHead, data: &Dataset) -> Vec<(Trajectory, Vec<f64>)> {
    let built = head.build(&model.joints).unwrap();
    let net = Net::new(model).unwrap();
    data.records
        .iter()
        .map(|rec| {
            let a = achieved_motion(rec);
            let (corrected, _) = deploy::corrected(&net, &a).unwrap();
            let phi = built.features(&a, &corrected).unwrap();
            (corrected, phi)
        })
        .collect()
}

#[test]
fn the_fit_gives_back_the_weights_that_made_simulated_commands() {
    let profile = sim::Profile::baxter();
    let mut data = sim::dataset(&profile, 1.0, 3, sim::Mode::PositionWId, 1.1, |_, _| {}).unwrap();
    let arm = profile.model().unwrap();
    let n = arm.nq();
    // A seeded FIN-DWH as the base, named for the logs' arm.
    let mut base = deploy::testing::model(Arch::FinDwh, n, 6);
    base.joints = data.meta.joints.clone();
    base.robot.name = data.meta.robot.clone();
    base.robot.limits = data.meta.limits.clone();
    base.dt = data.meta.dt;
    let fin = base.fin.as_deref_mut().unwrap();
    fin.joints = data.meta.joints.clone();
    fin.robot.name = data.meta.robot.clone();
    fin.dt = data.meta.dt;
    let plan = learn::HeadPlan {
        arm: arm.spec(),
        com: profile.payload.com,
        radius: profile.payload.radius,
    };
    let zero = PayloadHead {
        arm: plan.arm.clone(),
        com: plan.com,
        radius: plan.radius,
        weights: vec![0.0; n * FEATURES],
    };
    let phis = features(&base, &zero, &data);

    // Known weights in the directions the logs determine: seeded weights projected onto the
    // eigenvectors of ΦᵀΦ with eigenvalues of at least 1e4 times the fit's ridge (1e-6 of
    // the features' mean square), where the ridge moves them by 1e-4 of their size at most.
    let mut w_true: Vec<f64> = Vec::with_capacity(n * FEATURES);
    for j in 0..n {
        let mut a = DMatrix::<f64>::zeros(FEATURES, FEATURES);
        for (_, phi) in &phis {
            for f in phi.chunks_exact(FEATURES).skip(j).step_by(n) {
                let x = DVector::from_column_slice(f);
                a += &x * x.transpose();
            }
        }
        let lam = 1e-6 * a.trace() / FEATURES as f64;
        let e = a.symmetric_eigen();
        let seed: Vec<f64> = (0..FEATURES)
            .map(|k| 0.01 * ((j * FEATURES + k) as f64 * 1.7).sin())
            .collect();
        let w0 = DVector::from_vec(seed);
        let mut p = DVector::zeros(FEATURES);
        for (i, sv) in e.eigenvalues.iter().enumerate() {
            if *sv >= 1e4 * lam {
                let v = e.eigenvectors.column(i);
                p += v * v.dot(&w0);
            }
        }
        w_true.extend(p.iter());
    }
    // The sent commands: corrected + w·φ over the first T points.
    let mut largest = 0.0f64;
    for (rec, (corrected, phi)) in data.records.iter_mut().zip(&phis) {
        for t in 0..rec.desired.len() {
            for j in 0..n {
                let f = &phi[(t * n + j) * FEATURES..(t * n + j + 1) * FEATURES];
                let w = &w_true[j * FEATURES..(j + 1) * FEATURES];
                let off: f64 = f.iter().zip(w).map(|(f, w)| f * w).sum();
                largest = largest.max(off.abs());
                rec.command.pos[(t, j)] = corrected.pos[(t, j)] + off;
            }
        }
    }
    assert!(
        (0.003..0.2).contains(&largest),
        "offsets up to {largest} rad"
    );

    let fit = learn::fit_payload_head(&base, &data, &plan).unwrap();
    assert!(fit.rms[0] > 1e-3, "{:?}", fit.rms);
    assert!(fit.rms[1] <= 1e-4 * fit.rms[0], "{:?}", fit.rms);
    let h = fit.model.robot.payload_head.unwrap();
    for j in 0..n {
        let (got, want) = (
            &h.weights[j * FEATURES..(j + 1) * FEATURES],
            &w_true[j * FEATURES..(j + 1) * FEATURES],
        );
        let size = want.iter().map(|w| w * w).sum::<f64>().sqrt();
        for (k, (g, w)) in got.iter().zip(want).enumerate() {
            assert!(
                (g - w).abs() <= 2e-4 * size + 1e-12,
                "joint {j} feature {k}: fitted {g}, true {w} (|w| {size})"
            );
        }
    }
}
