//! Windows of k future points: the layout and the end padding against hand-built cases, a k-model
//! whose weights on the extra points are zero giving the k = 1 model's outputs (every
//! architecture), steps against a whole run, the stream against batch feed-forward, and the
//! model file's `lookahead` (round trip; absent for k = 1, so files without it read as 1).

use deploy::window::{width, window, NEXT};
use deploy::{
    blend_goal, clamp, commands_raw, fill_window, match_acceleration, testing, Arch, DeployError,
    ModelFile, Net, Param, Sample, StepFault, Stepper,
};
use nalgebra::DMatrix;
use std::path::Path;
use traj::Trajectory;

/// A smooth desired trajectory of `t_len` points over 7 joints.
fn desired(t_len: usize) -> Trajectory {
    let s = |t: usize, j: usize| 0.21 * t as f64 + 0.7 * j as f64;
    Trajectory {
        dt: 0.05,
        joints: (0..7).map(|j| format!("j{j}")).collect(),
        pos: DMatrix::from_fn(t_len, 7, |t, j| 1.9 * s(t, j).sin()),
        vel: DMatrix::from_fn(t_len, 7, |t, j| 8.0 * s(t, j).cos()),
        acc: DMatrix::from_fn(t_len, 7, |t, j| -30.0 * s(t, j).sin()),
    }
}

/// The windows of `d` at t = 0 … T − 2 with `k` future points, row-major.
fn windows(d: &Trajectory, k: usize) -> Vec<f64> {
    let w = width(7, k);
    let mut out = vec![0.0; (d.len() - 1) * w];
    for (t, row) in out.chunks_exact_mut(w).enumerate() {
        window(&d.pos, &d.vel, &d.acc, d.len(), t, k, row);
    }
    out
}

#[test]
fn a_window_lists_the_points_t_to_t_plus_k_and_repeats_the_last_past_the_end() {
    // Two joints, four rows; value = 100·kind + 10·row + joint, kind 1 = θ, 2 = θ̇, 3 = θ̈.
    let m = |kind: f64| DMatrix::from_fn(4, 2, |r, j| 100.0 * kind + 10.0 * r as f64 + j as f64);
    let (p, v, a) = (m(1.0), m(2.0), m(3.0));
    assert_eq!(width(2, 3), 24);
    let mut w = vec![0.0; 24];
    window(&p, &v, &a, 4, 1, 3, &mut w);
    #[rustfmt::skip]
    let want = [
        110.0, 111.0, 210.0, 211.0, 310.0, 311.0, // t = 1
        120.0, 121.0, 220.0, 221.0, 320.0, 321.0, // t + 1
        130.0, 131.0, 230.0, 231.0, 330.0, 331.0, // t + 2
        130.0, 131.0, 230.0, 231.0, 330.0, 331.0, // t + 3: past row 3, so row 3 again
    ];
    assert_eq!(w, want);
    // `len` ends the trajectory before the matrices do (an achieved trajectory's settle tail).
    window(&p, &v, &a, 3, 1, 3, &mut w);
    assert_eq!(w[12..18], want[6..12]);
    assert_eq!(w[18..24], want[6..12]);
    // k = 1 is the paper's window [θ, θ̇, θ̈](t), [θ, θ̇, θ̈](t + 1); its next point is at NEXT·N.
    let mut w1 = vec![0.0; 12];
    window(&p, &v, &a, 4, 2, 1, &mut w1);
    #[rustfmt::skip]
    let paper = [
        120.0, 121.0, 220.0, 221.0, 320.0, 321.0, // t = 2
        130.0, 131.0, 230.0, 231.0, 330.0, 331.0, // t + 1
    ];
    assert_eq!(w1, paper);
    assert_eq!(w1[NEXT * 2..NEXT * 2 + 2], [130.0, 131.0]);
}

/// `m1` (lookahead 1) widened to `k` future points, with zero weights on the inputs of the
/// points t + 2 … t + k (standardised as mean 0, std 1), so it must compute what `m1` does.
fn widened(m1: &ModelFile, k: usize) -> ModelFile {
    let n = m1.joints.len();
    let (w1, wk) = (width(n, 1), width(n, k));
    // Input channel c of the k = 1 model is channel c of the wide one below 6N, else c + extra
    // (the FIN output or the RNN's hidden state come after the window).
    let map = |c: usize| if c < w1 { c } else { c + wk - w1 };
    let mut m = m1.clone();
    m.lookahead = k;
    for (stat, fill) in [(&mut m.norm.in_mean, 0.0), (&mut m.norm.in_std, 1.0)] {
        stat.splice(w1..w1, vec![fill; wk - w1]);
    }
    let specs = m1.arch.specs(n, k);
    m.params.list = specs
        .iter()
        .map(|s| {
            let old = m1.params.find(&s.name).unwrap();
            if old.shape == s.shape {
                return old.clone();
            }
            // Linear (out, in) or LTI (out, in, order): the input axis is 1.
            let (outs, ins, inner) = (
                s.shape[0],
                s.shape[1],
                s.shape[2..].iter().product::<usize>(),
            );
            let mut data = vec![0f32; outs * ins * inner];
            for o in 0..outs {
                for c in 0..old.shape[1] {
                    let (src, dst) = ((o * old.shape[1] + c) * inner, (o * ins + map(c)) * inner);
                    data[dst..dst + inner].copy_from_slice(&old.data[src..src + inner]);
                }
            }
            Param {
                name: s.name.clone(),
                shape: s.shape.clone(),
                data,
            }
        })
        .collect();
    m.check().unwrap();
    m
}

#[test]
fn zero_weights_on_the_extra_points_give_the_paper_window_model() {
    let d = desired(50);
    for arch in Arch::ALL {
        let m1 = testing::model(arch, 7, 11);
        let m5 = widened(&m1, 5);
        let (net1, net5) = (Net::new(&m1).unwrap(), Net::new(&m5).unwrap());
        assert_eq!((net5.lookahead(), net5.window_len()), (5, 126));
        let (mut y1, mut y5) = (vec![0.0; 49 * 14], vec![0.0; 49 * 14]);
        net1.run(&mut net1.workspace(), &windows(&d, 1), &mut y1)
            .unwrap();
        net5.run(&mut net5.workspace(), &windows(&d, 5), &mut y5)
            .unwrap();
        // Adding exact zeros leaves every sum as it was.
        assert_eq!(y1, y5, "{arch}");
        assert!(y1.iter().any(|v| *v != 0.0));
    }
}

#[test]
fn steps_agree_with_a_whole_run_bit_for_bit() {
    let d = desired(80);
    for k in [2, 5, 10] {
        let w = windows(&d, k);
        for arch in Arch::ALL {
            let net = Net::new(&testing::model_looking_ahead(arch, 7, k, 4)).unwrap();
            let mut ws = net.workspace();
            let mut whole = vec![0.0; 79 * 14];
            net.run(&mut ws, &w, &mut whole).unwrap();
            net.reset(&mut ws);
            for (t, (win, want)) in w
                .chunks_exact(width(7, k))
                .zip(whole.chunks_exact(14))
                .enumerate()
            {
                let mut y = [0.0; 14];
                net.step(&mut ws, win, &mut y).unwrap();
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&y), bits(want), "{arch} k {k} window {t}");
            }
            let mut y = [0.0; 14];
            assert!(matches!(
                net.step(&mut ws, &w[..42], &mut y),
                Err(DeployError::Data(_))
            ));
        }
    }
}

#[test]
fn the_stream_gives_the_batch_commands_from_k_plus_d_plus_one_points() {
    let k = 3;
    let m = testing::model_looking_ahead(Arch::FinDwh, 7, k, 3);
    let net = Net::new(&m).unwrap();
    let d = desired(40);
    // The batch path without its filter (the stream's), clamped.
    let mut want = commands_raw(&net, &mut net.workspace(), &d).unwrap();
    blend_goal(&mut want, &d, net.goal_blend());
    match_acceleration(&mut want, &d);
    let report = clamp(&mut want, &m.robot.limits).unwrap();
    let mut s = Stepper::from_model(&m).unwrap();
    // No lead: the stream runs one sample behind, for the matching acceleration.
    assert_eq!((s.lookahead(), s.delay(), s.points()), (k, 1, k + 2));
    assert_eq!(s.window_len(), 3 * 7 * (k + 2));
    let row = |m: &DMatrix<f64>, t: usize| m.row(t).iter().copied().collect::<Vec<f64>>();
    let rows: Vec<[Vec<f64>; 3]> = (0..d.len())
        .map(|t| [row(&d.pos, t), row(&d.vel, t), row(&d.acc, t)])
        .collect();
    let sample = |t: usize| {
        // A planner that knows the trajectory ends repeats its final point.
        let [p, v, a] = &rows[t.min(d.len() - 1)];
        Sample {
            pos: p,
            vel: v,
            acc: a,
        }
    };
    s.set_end(d.len(), deploy::GoalBlend::decel_s(&d)).unwrap();
    for t in 0..d.len() - 1 {
        let points: Vec<Sample> = (t..t + s.points()).map(sample).collect();
        let mut cmd = [0.0; 21];
        s.step_samples(&points, &mut cmd).unwrap();
        for j in 0..7 {
            for (part, m) in [&want.pos, &want.vel, &want.acc].into_iter().enumerate() {
                assert_eq!(
                    cmd[7 * part + j].to_bits(),
                    m[(t + 1, j)].to_bits(),
                    "t {t} part {part} joint {j}"
                );
            }
        }
    }
    assert!(report.total() > 0, "the test should clamp");
    // The model's own k + 1 points are not enough for the stream.
    let mut cmd = [0.0; 21];
    let few: Vec<Sample> = (0..=k).map(sample).collect();
    assert_eq!(
        s.step_samples(&few, &mut cmd),
        Err(StepFault::Points {
            got: k + 1,
            values: 105
        })
    );
    let mut w = vec![0.0; 105];
    assert!(matches!(
        fill_window(&[sample(0), sample(1)], &mut w[..83]),
        Err(StepFault::Points { got: 2, values: 83 })
    ));
}

#[test]
fn the_model_file_keeps_the_lookahead_and_files_without_it_read_as_one() {
    let path = Path::new("m.safetensors");
    let metadata = |bytes: &[u8]| -> serde_json::Value {
        let (_, meta) = safetensors::SafeTensors::read_metadata(bytes).unwrap();
        serde_json::from_str(&meta.metadata().as_ref().unwrap()["foresight"]).unwrap()
    };
    let m5 = testing::model_looking_ahead(Arch::FinDwh, 7, 5, 2);
    let bytes = m5.to_bytes().unwrap();
    assert_eq!(metadata(&bytes)["lookahead"], 5);
    let back = ModelFile::from_bytes(&bytes, path).unwrap();
    assert_eq!(
        (back.lookahead, back.fin.as_ref().unwrap().lookahead),
        (5, 1)
    );
    assert!(back == m5);
    // k = 1 writes no `lookahead` (the bytes of the format before it), and reads back as 1.
    let m1 = testing::model(Arch::FinDwh, 7, 2);
    let bytes = m1.to_bytes().unwrap();
    let meta = metadata(&bytes);
    assert!(meta.get("lookahead").is_none() && meta["fin"].get("lookahead").is_none());
    assert_eq!(ModelFile::from_bytes(&bytes, path).unwrap().lookahead, 1);
    // A lookahead of 0, too large, or a FIN looking further ahead than its FIN-DWH: refused.
    for bad in [0, deploy::window::MAX_LOOKAHEAD + 1] {
        let mut m = m1.clone();
        m.lookahead = bad;
        assert!(matches!(m.check(), Err(DeployError::Param { name, .. }) if name == "lookahead"));
    }
    let mut m = m1.clone();
    *m.fin.as_mut().unwrap().as_mut() = testing::model_looking_ahead(Arch::Fin, 7, 2, 3);
    assert!(matches!(m.check(), Err(DeployError::Param { name, .. }) if name == "fin."));
}
