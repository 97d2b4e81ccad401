//! Architectures, model files and the deployment forward pass.

mod common;

use candle_core::{DType, Device, Tensor};
use deploy::window::window;
use deploy::{Arch, ModelFile, Norm};
use learn::data::{pairs, Direction};
use learn::Graph;

#[test]
fn parameter_counts_match_the_paper() {
    assert_eq!(Arch::Fc.params_for(7, 1), 5_294);
    assert_eq!(Arch::Dwh.params_for(7, 1), 6_518);
    assert_eq!(Arch::Fin.params_for(7, 1), 5_294);
    assert_eq!(Arch::FinDwh.params_for(7, 1), 8_086);
    // The paper's 7,772 cannot come from the structure it describes; with h = 14 and biases,
    // (56→64→32→14) + (56→32→14) has 6,190 + 2,286 parameters (documented in the README).
    assert_eq!(Arch::Rnn.params_for(7, 1), 8_476);
    // One DWH branch: 3,259 with 42 inputs, 4,043 with 56.
    let branch = |a: Arch| {
        a.specs(7, 1)
            .iter()
            .filter(|s| s.name.starts_with("branch1."))
            .map(|s| s.shape.iter().product::<usize>())
            .sum::<usize>()
    };
    assert_eq!(branch(Arch::Dwh), 3_259);
    assert_eq!(branch(Arch::FinDwh), 4_043);
}

fn norm(ni: usize, no: usize, k: f64) -> Norm {
    Norm {
        in_mean: (0..ni).map(|i| 0.1 * (i as f64 + k).sin()).collect(),
        in_std: (0..ni)
            .map(|i| 0.5 + 0.3 * (i as f64 * k).cos().abs())
            .collect(),
        out_mean: (0..no).map(|i| 0.2 * (i as f64 - k).cos()).collect(),
        out_std: (0..no).map(|i| 0.4 + 0.1 * i as f64).collect(),
    }
}

/// A model with random weights; LTI coefficients enlarged so the poles matter.
fn model(arch: Arch, seed: u64) -> ModelFile {
    let mut params = learn::init::init(&arch.specs(7, 1), seed);
    for p in &mut params.list {
        let k = if p.name.ends_with("a_coeff") {
            40.0
        } else if p.name.ends_with("b_coeff") {
            20.0
        } else {
            1.0
        };
        p.data.iter_mut().for_each(|v| *v *= k);
    }
    let fin = (arch == Arch::FinDwh).then(|| Box::new(model(Arch::Fin, seed + 1)));
    ModelFile {
        arch,
        robot: common::robot(),
        joints: common::joints(),
        dt: common::DT,
        lookahead: 1,
        norm: norm(42, 14, seed as f64 + 1.0),
        params,
        fin,
        fin_steps: 1,
        lead_s: 0.0,
        train: None,
    }
}

/// The windows of a desired trajectory (T − 1 rows of 42).
fn windows(len: usize) -> Vec<f64> {
    let d = common::desired(len, 3);
    let mut w = vec![0.0; (len - 1) * 42];
    for t in 0..len - 1 {
        window(
            &d.pos,
            &d.vel,
            &d.acc,
            d.len(),
            t,
            1,
            &mut w[t * 42..(t + 1) * 42],
        );
    }
    w
}

/// The candle graph's output in physical units.
fn candle_forward(m: &ModelFile, w: &[f64], dtype: DType) -> Vec<f64> {
    let net = Graph::new(m, dtype, false).unwrap();
    let mut x = w.to_vec();
    x.chunks_exact_mut(42).for_each(|r| m.norm.input(r));
    let t = x.len() / 42;
    let xt = Tensor::from_vec(x, (1, t, 42), &Device::Cpu)
        .unwrap()
        .to_dtype(dtype)
        .unwrap();
    let y = net.forward(&xt).unwrap();
    let mut y = y
        .flatten_all()
        .unwrap()
        .to_dtype(DType::F64)
        .unwrap()
        .to_vec1::<f64>()
        .unwrap();
    y.chunks_exact_mut(14).for_each(|r| m.norm.output_inv(r));
    // Residual output: add the window's next point [θ(t+1), θ̇(t+1)] (elements 21..35).
    for (r, win) in y.chunks_exact_mut(14).zip(w.chunks_exact(42)) {
        r.iter_mut().zip(&win[21..35]).for_each(|(v, b)| *v += b);
    }
    y
}

fn deploy_forward(m: &ModelFile, w: &[f64]) -> Vec<f64> {
    let net = deploy::Net::new(m).unwrap();
    let mut ws = net.workspace();
    let mut y = vec![0.0; w.len() / 42 * 14];
    net.run(&mut ws, w, &mut y).unwrap();
    y
}

fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0f64, |m, v| m.max(v.abs()));
    a.iter().zip(b).fold(0f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

#[test]
fn deployment_forward_equals_candle_forward() {
    let w = windows(60);
    for arch in Arch::ALL {
        let m = model(arch, 5);
        let reference = candle_forward(&m, &w, DType::F64);
        let f32_graph = candle_forward(&m, &w, DType::F32);
        let dep = deploy_forward(&m, &w);
        let spread = reference.iter().fold(0f64, |a, v| a.max(v.abs()));
        assert!(spread > 0.1, "{arch}: output too small to test ({spread})");
        assert!(
            max_rel(&f32_graph, &reference) < 1e-5,
            "{arch}: candle f32 vs f64"
        );
        let e = max_rel(&dep, &reference);
        assert!(e < 1e-5, "{arch}: deploy vs candle f64: {e:e}");
    }
}

#[test]
fn streaming_steps_equal_a_whole_run_and_restart_from_rest() {
    let w = windows(30);
    for arch in [Arch::Rnn, Arch::FinDwh] {
        let m = model(arch, 9);
        let net = deploy::Net::new(&m).unwrap();
        let whole = deploy_forward(&m, &w);
        let mut ws = net.workspace();
        let mut y = [0.0; 14];
        for pass in 0..2 {
            net.reset(&mut ws);
            for (t, win) in w.chunks_exact(42).enumerate() {
                net.step(&mut ws, win, &mut y).unwrap();
                assert_eq!(
                    &y[..],
                    &whole[t * 14..(t + 1) * 14],
                    "{arch} pass {pass} step {t}"
                );
            }
        }
    }
}

#[test]
fn saved_models_load_back_bit_identical() {
    let dir = tempfile::tempdir().unwrap();
    let w = windows(40);
    for arch in Arch::ALL {
        let m = model(arch, 11);
        let path = dir.path().join(format!("{arch}.safetensors"));
        m.save(&path).unwrap();
        let back = ModelFile::load(&path).unwrap();
        assert!(back.norm == m.norm, "{arch}: norm round trip");
        assert!(back.params == m.params, "{arch}: params round trip");
        assert!(back.fin == m.fin, "{arch}: fin round trip");
        assert!(back == m, "{arch}: file round trip");
        assert_eq!(
            deploy_forward(&back, &w),
            deploy_forward(&m, &w),
            "{arch}: deploy"
        );
        assert_eq!(
            candle_forward(&back, &w, DType::F32),
            candle_forward(&m, &w, DType::F32),
            "{arch}: candle"
        );
    }
}

#[test]
fn model_files_use_dynonet_names_and_metadata() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.safetensors");
    model(Arch::FinDwh, 2).save(&path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let st = safetensors::SafeTensors::deserialize(&bytes).unwrap();
    assert_eq!(
        st.tensor("branch1.G1.b_coeff").unwrap().shape(),
        &[14, 56, 2]
    );
    assert_eq!(st.tensor("branch2.G2.a_coeff").unwrap().shape(), &[7, 7, 2]);
    assert_eq!(
        st.tensor("branch1.F.net.0.weight").unwrap().shape(),
        &[32, 14]
    );
    assert_eq!(st.tensor("fin.net.4.weight").unwrap().shape(), &[14, 32]);
    let (_, header) = safetensors::SafeTensors::read_metadata(&bytes).unwrap();
    let meta = header.metadata().clone().unwrap();
    assert_eq!(
        meta.len(),
        1,
        "one metadata entry, so the bytes are reproducible"
    );
    let h: serde_json::Value = serde_json::from_str(&meta["foresight"]).unwrap();
    assert_eq!(h["format"], "foresight-model");
    assert_eq!(h["version"], deploy::MODEL_VERSION);
    assert_eq!(h["architecture"], "fin_dwh");
    assert_eq!(h["kind"], "inverse");
    assert_eq!(h["robot"]["name"], "synthetic");
    assert_eq!(h["robot"]["limits"].as_array().unwrap().len(), 7);
    for key in ["joints", "dt", "normalisation"] {
        assert!(h.get(key).is_some(), "metadata {key}");
    }
    assert!(h["fin"]["normalisation"].is_object());
    // The same model gives the same bytes.
    model(Arch::FinDwh, 2).save(&path).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), bytes);
}

#[test]
fn older_formats_and_other_files_say_what_they_are() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("old.safetensors");
    // A format-2 file: metadata keys of their own, `format` = `foresight-model/2`.
    let meta =
        std::collections::HashMap::from([("format".to_string(), "foresight-model/2".to_string())]);
    let bytes = safetensors::serialize(
        Vec::<(String, safetensors::tensor::TensorView)>::new(),
        Some(meta),
    )
    .unwrap();
    std::fs::write(&path, bytes).unwrap();
    let e = ModelFile::load(&path).unwrap_err().to_string();
    assert!(
        e.contains("format version 2") && e.contains("reads version 3"),
        "{e}"
    );
    // A dataset given as a model.
    let ds = dir.path().join("d.fsd");
    common::dataset(2).save(&ds).unwrap();
    let e = ModelFile::load(&ds).unwrap_err().to_string();
    assert!(
        e.contains("a Foresight dataset file") && e.contains("expected a Foresight model"),
        "{e}"
    );
    // A CSV given as a model: refused from its first 8 bytes.
    let csv = dir.path().join("d.csv");
    std::fs::write(&csv, "t,a_pos,a_vel,a_acc\n0,0,0,0\n").unwrap();
    let e = ModelFile::load(&csv).unwrap_err().to_string();
    assert!(e.contains("not a safetensors file"), "{e}");
    // A model given as data.
    let m = dir.path().join("m.safetensors");
    model(Arch::Fc, 1).save(&m).unwrap();
    let e = record::Dataset::load(&m).unwrap_err().to_string();
    assert!(
        e.contains("a Foresight model file") && e.contains("expected a Foresight dataset"),
        "{e}"
    );
}

#[test]
fn corrupt_or_mismatched_files_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.safetensors");
    std::fs::write(&path, b"not a model").unwrap();
    assert!(ModelFile::load(&path).is_err());
    // Non-finite weights are never written.
    let mut m = model(Arch::Fc, 1);
    m.params.list[0].data[3] = f32::NAN;
    let e = m.save(&path).unwrap_err().to_string();
    assert!(
        e.contains("net.0.weight") && e.contains("non-finite"),
        "{e}"
    );
    assert_eq!(std::fs::read(&path).unwrap(), b"not a model");
    let mut m = model(Arch::Dwh, 1);
    m.params.list.pop();
    assert!(deploy::Net::new(&m).is_err());
}

#[test]
fn the_settle_tail_holds_the_last_command() {
    let ds = common::dataset(1);
    let r = &ds.records[0];
    let (t_len, recorded) = (r.desired.len(), r.achieved.len() - r.desired.len());
    assert!(recorded >= 3, "the fixture recording has a settle tail");
    let inv = pairs(r, Direction::Inverse, 1, 0, 3).unwrap();
    let fwd = pairs(r, Direction::Forward, 1, 0, 3).unwrap();
    assert_eq!(inv.len, t_len + 3 - 1);
    // More tail than recorded: only what was recorded.
    let all = pairs(r, Direction::Inverse, 1, 0, recorded + 50).unwrap();
    assert_eq!(all.len, r.achieved.len() - 1);
    // The pair predicting row T + 1 (two rows past the end): target = held command − achieved,
    // and the forward window's next point is the held command at rest.
    let t = t_len;
    for j in 0..7 {
        let held = r.command.pos[(t_len - 1, j)];
        assert_eq!(inv.x[t * 42 + 21 + j], r.achieved.pos[(t + 1, j)]);
        assert_eq!(inv.y[t * 14 + j], held - r.achieved.pos[(t + 1, j)]);
        assert_eq!(inv.y[t * 14 + 7 + j], -r.achieved.vel[(t + 1, j)]);
        assert_eq!(fwd.x[t * 42 + 21 + j], held);
        assert_eq!(fwd.x[t * 42 + 28 + j], 0.0);
        assert_eq!(fwd.x[t * 42 + 35 + j], 0.0);
        assert_eq!(fwd.y[t * 14 + j], r.achieved.pos[(t + 1, j)] - held);
    }
    // Within the trajectory the pairs are the paper's.
    let paper = pairs(r, Direction::Inverse, 1, 0, 0).unwrap();
    assert_eq!(inv.x[..paper.x.len()], paper.x[..]);
    assert_eq!(inv.y[..paper.y.len()], paper.y[..]);
}

#[test]
fn hindsight_relabelling_swaps_achieved_and_command() {
    let ds = common::dataset(1);
    let r = &ds.records[0];
    let inv = pairs(r, Direction::Inverse, 1, 0, 0).unwrap();
    let fwd = pairs(r, Direction::Forward, 1, 0, 0).unwrap();
    assert_eq!(inv.len, r.desired.len() - 1);
    let t = 10;
    let x = &inv.x[t * 42..(t + 1) * 42];
    let y = &inv.y[t * 14..(t + 1) * 14];
    for j in 0..7 {
        assert_eq!(x[j], r.achieved.pos[(t, j)]);
        assert_eq!(x[14 + j], r.achieved.acc[(t, j)]);
        assert_eq!(x[21 + j], r.achieved.pos[(t + 1, j)]);
        assert_eq!(x[28 + j], r.achieved.vel[(t + 1, j)]);
        // Residual targets: destination minus the window's own next point.
        assert_eq!(y[j], r.command.pos[(t + 1, j)] - r.achieved.pos[(t + 1, j)]);
        assert_eq!(
            y[7 + j],
            r.command.vel[(t + 1, j)] - r.achieved.vel[(t + 1, j)]
        );
        assert_eq!(fwd.x[t * 42 + 35 + j], r.command.acc[(t + 1, j)]);
        assert_eq!(
            fwd.y[t * 14 + j],
            r.achieved.pos[(t + 1, j)] - r.command.pos[(t + 1, j)]
        );
    }
}

#[test]
fn unstable_lti_pairs_are_counted_by_the_stability_triangle() {
    let mut m = model(Arch::Dwh, 4);
    let a = m
        .params
        .list
        .iter_mut()
        .find(|p| p.name == "branch2.G2.a_coeff")
        .unwrap();
    a.data.iter_mut().for_each(|v| *v = 0.0);
    // (a1, a2): pole radius √1.5 > 1; real pole at 1.1; a stable resonant pair (r ≈ 0.95).
    a.data[..6].copy_from_slice(&[0.0, 1.5, -2.1, 1.1, -1.8, 0.9]);
    let small = model(Arch::Dwh, 4).unstable_lti_pairs();
    assert_eq!(small, 0, "default-scale coefficients are stable");
    assert_eq!(m.unstable_lti_pairs(), 2);
}
