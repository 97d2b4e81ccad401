//! Windows of k future points in training: the pairs' layout and end padding by hand (the
//! settle tail is not looked into), the candle graph against the deployment forward for k > 1,
//! and training runs that store their lookahead.

mod common;

use candle_core::{DType, Device, Tensor};
use deploy::{testing, Arch, ModelFile};
use learn::data::{pairs, Direction};
use learn::nets::Graph;
use learn::{train, LearnError, RunOptions, TrainConfig};

#[test]
fn pairs_list_the_next_k_points_and_repeat_the_last_desired_row() {
    let ds = common::dataset(1);
    let r = &ds.records[0];
    let (t_len, n, k) = (r.desired.len(), 7, 3);
    assert!(r.achieved.len() > t_len, "the achieved trajectory runs on");
    let p = pairs(r, Direction::Inverse, k, 0, 0).unwrap();
    let w = 3 * n * (k + 1);
    assert_eq!((p.len, p.x.len()), (t_len - 1, (t_len - 1) * w));
    for t in [0, 10, t_len - 3, t_len - 2] {
        for point in 0..=k {
            let s = (t + point).min(t_len - 1);
            for j in 0..n {
                let at = t * w + 3 * n * point;
                assert_eq!(p.x[at + j], r.achieved.pos[(s, j)], "t {t} point {point}");
                assert_eq!(p.x[at + n + j], r.achieved.vel[(s, j)]);
                assert_eq!(p.x[at + 2 * n + j], r.achieved.acc[(s, j)]);
            }
        }
    }
    // The targets do not depend on k: the command at t + 1 minus the window's next point.
    let p1 = pairs(r, Direction::Inverse, 1, 0, 0).unwrap();
    assert_eq!(p.y, p1.y);
    for t in 0..t_len - 1 {
        assert_eq!(p.x[t * w..t * w + 6 * n], p1.x[t * 6 * n..(t + 1) * 6 * n]);
    }
}

/// The candle graph's output in physical units for windows of `w` values.
fn candle_forward(m: &ModelFile, windows: &[f64], w: usize) -> Vec<f64> {
    let net = Graph::new(m, DType::F64, false).unwrap();
    let mut x = windows.to_vec();
    x.chunks_exact_mut(w).for_each(|r| m.norm.input(r));
    let t = x.len() / w;
    let y = net
        .forward(&Tensor::from_vec(x, (1, t, w), &Device::Cpu).unwrap())
        .unwrap();
    let mut y = y.flatten_all().unwrap().to_vec1::<f64>().unwrap();
    y.chunks_exact_mut(14).for_each(|r| m.norm.output_inv(r));
    // Residual output: add the window's next point [θ(t+1), θ̇(t+1)] (elements 21..35).
    for (r, win) in y.chunks_exact_mut(14).zip(windows.chunks_exact(w)) {
        r.iter_mut().zip(&win[21..35]).for_each(|(v, b)| *v += b);
    }
    y
}

#[test]
fn the_training_graph_equals_the_deployment_forward_for_k_future_points() {
    let k = 4;
    let w = deploy::window::width(7, k);
    let d = common::desired(50, 2);
    let mut windows = vec![0.0; 49 * w];
    for (t, row) in windows.chunks_exact_mut(w).enumerate() {
        deploy::window::window(&d.pos, &d.vel, &d.acc, d.len(), t, k, row);
    }
    // The five architectures, and a FIN-DWH whose DWH reads three FIN steps.
    let models = Arch::ALL
        .map(|arch| testing::model_looking_ahead(arch, 7, k, 9))
        .into_iter()
        .chain([testing::model_with_fin_steps(Arch::FinDwh, 7, k, 3, 9)]);
    for m in models {
        let arch = format!("{} s={}", m.arch, m.fin_steps);
        let reference = candle_forward(&m, &windows, w);
        let net = deploy::Net::new(&m).unwrap();
        let mut y = vec![0.0; 49 * 14];
        net.run(&mut net.workspace(), &windows, &mut y).unwrap();
        let scale = reference.iter().fold(0f64, |a, v| a.max(v.abs()));
        let err = y
            .iter()
            .zip(&reference)
            .fold(0f64, |a, (x, r)| a.max((x - r).abs()))
            / scale;
        assert!(err < 1e-5, "{arch}: deploy vs candle {err:e}");
    }
}

/// A three-epoch run of `arch` with `lookahead` future points and `fin_steps` FIN steps.
fn short(arch: Arch, lookahead: usize, fin_steps: usize) -> TrainConfig {
    TrainConfig {
        epochs: 3,
        lr: 3e-3,
        batch: 4,
        lookahead,
        fin_steps,
        ..TrainConfig::paper(arch)
    }
}

/// `m`'s feed-forward of the first recording's desired trajectory is finite.
fn feeds_forward(m: &ModelFile, ds: &record::Dataset) {
    let net = deploy::Net::new(m).unwrap();
    let (cmd, _) = deploy::feedforward(&net, &ds.records[0].desired, &m.robot.limits).unwrap();
    assert!(cmd.pos.iter().all(|v| v.is_finite()));
}

#[test]
fn a_run_stores_its_lookahead_and_refuses_zero() {
    let ds = common::dataset(6);
    let dir = tempfile::tempdir().unwrap();
    let quiet = RunOptions::default();
    let cfg = |arch: Arch, lookahead: usize| short(arch, lookahead, 1);
    let out = dir.path().join("m.safetensors");
    let out1 = dir.path().join("m1.safetensors");
    assert!(matches!(
        train(Arch::Dwh, &ds, &cfg(Arch::Dwh, 0), None, &out, &quiet),
        Err(LearnError::Config(_))
    ));
    let m = train(Arch::FinDwh, &ds, &cfg(Arch::FinDwh, 2), None, &out, &quiet).unwrap();
    let back = ModelFile::load(&out).unwrap();
    assert_eq!(back, m);
    assert_eq!((m.lookahead, m.fin.as_ref().unwrap().lookahead), (2, 2));
    assert_eq!(m.norm.in_mean.len(), 63);
    assert_eq!(m.train.as_ref().unwrap().config["lookahead"], 2);
    feeds_forward(&m, &ds);
    // The paper's k = 1 leaves the stored options as they were.
    let m1 = train(Arch::Fc, &ds, &cfg(Arch::Fc, 1), None, &out1, &quiet).unwrap();
    assert!(m1.train.unwrap().config.get("lookahead").is_none());
}

#[test]
fn a_fin_dwh_with_fin_steps_stores_them_and_trains_its_fin_on_the_window_left() {
    let ds = common::dataset(6);
    let dir = tempfile::tempdir().unwrap();
    let quiet = RunOptions::default();
    let cfg = |arch: Arch, fin_steps: usize| short(arch, 3, fin_steps);
    let out = dir.path().join("m.safetensors");
    // Only a FIN-DWH has FIN steps, and they must fit the window.
    for (arch, s) in [(Arch::Dwh, 2), (Arch::FinDwh, 4), (Arch::FinDwh, 0)] {
        match train(arch, &ds, &cfg(arch, s), None, &out, &quiet) {
            Err(LearnError::Config(what)) => assert!(what.contains("fin_steps"), "{what}"),
            other => panic!("{arch} with {s} FIN steps: {other:?}"),
        }
    }
    let m = train(Arch::FinDwh, &ds, &cfg(Arch::FinDwh, 2), None, &out, &quiet).unwrap();
    assert_eq!(ModelFile::load(&out).unwrap(), m);
    // The FIN trained first gets the widest window two runs leave room for: k − s + 1 = 2.
    assert_eq!((m.fin_steps, m.fin.as_ref().unwrap().lookahead), (2, 2));
    assert_eq!(m.train.as_ref().unwrap().config["fin_steps"], 2);
    // G1 reads the window (3N·4) and two FIN predictions (2N each).
    let g1 = m.params.find("branch1.G1.b_coeff").unwrap();
    assert_eq!(g1.shape[1], 84 + 28);
    feeds_forward(&m, &ds);
    // The paper's one step is left out of the stored options.
    let out1 = dir.path().join("m1.safetensors");
    let m1 = train(
        Arch::FinDwh,
        &ds,
        &cfg(Arch::FinDwh, 1),
        None,
        &out1,
        &quiet,
    )
    .unwrap();
    assert!(m1.train.unwrap().config.get("fin_steps").is_none());
}
