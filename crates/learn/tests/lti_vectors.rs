//! The LTI layer and the whole DWH against dynoNet's reference vectors, and the LTI gradients
//! against central finite differences.

mod common;

use candle_core::{DType, Device, Tensor, Var};
use deploy::{Arch, ModelFile, Norm, Param, Params};
use learn::lti::LtiOp;
use learn::Graph;
use serde_json::Value;

/// The repository's copy of dynoNet's reference vectors (`tests/fixtures/README.md`).
const VECTORS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../tests/fixtures/dynonet/dwh_vectors.json"
);

fn vectors() -> Value {
    let text = std::fs::read_to_string(VECTORS).unwrap_or_else(|e| panic!("{VECTORS}: {e}"));
    serde_json::from_str(&text).expect("valid json")
}

#[path = "../../../tests/shared/mod.rs"]
mod shared;

/// Where the project's data folder is present, its copy must equal the fixture.
#[test]
fn the_fixture_equals_the_data_folder_copy_when_present() {
    shared::matches_upstream_if_present(std::path::Path::new(VECTORS), "dynonet/dwh_vectors.json");
}

fn arr(v: &Value) -> (Vec<usize>, Vec<f64>) {
    let shape = v["shape"]
        .as_array()
        .expect("shape")
        .iter()
        .map(|s| s.as_u64().expect("dim") as usize)
        .collect();
    let data = v["data"]
        .as_array()
        .expect("data")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect();
    (shape, data)
}

fn tensor(v: &Value, dtype: DType) -> Tensor {
    let (shape, data) = arr(v);
    Tensor::from_vec(data, shape, &Device::Cpu)
        .unwrap()
        .to_dtype(dtype)
        .unwrap()
}

/// max|x − ref| ≤ tol · max|ref|.
fn assert_close(what: &str, got: &Tensor, want: &Value, tol: f64) {
    let (shape, want) = arr(want);
    assert_eq!(got.dims(), shape.as_slice(), "{what}: shape");
    let got = got
        .flatten_all()
        .unwrap()
        .to_dtype(DType::F64)
        .unwrap()
        .to_vec1::<f64>()
        .unwrap();
    let scale = want.iter().fold(0f64, |m, v| m.max(v.abs()));
    let err = got
        .iter()
        .zip(&want)
        .fold(0f64, |m, (g, w)| m.max((g - w).abs()));
    assert!(
        err <= tol * scale,
        "{what}: max error {err:e} > {tol:e} × {scale:e}"
    );
}

/// A FIN-DWH over 7 joints whose DWH part carries the case's parameters (its DWH takes the 56
/// channels of the reference model); the FIN part is irrelevant to `forward_augmented`.
fn case_model(case: &Value) -> ModelFile {
    let mut params = Params::default();
    for spec in Arch::FinDwh.specs(7, 1) {
        let (shape, data) = arr(&case["params"][&spec.name]);
        params.list.push(Param {
            name: spec.name,
            shape,
            data: data.iter().map(|&v| v as f32).collect(),
        });
    }
    let norm = |ni: usize, no: usize| Norm {
        in_mean: vec![0.0; ni],
        in_std: vec![1.0; ni],
        out_mean: vec![0.0; no],
        out_std: vec![1.0; no],
    };
    let fin = ModelFile {
        arch: Arch::Fin,
        robot: common::robot(),
        joints: (0..7).map(|j| format!("j{j}")).collect(),
        dt: 0.05,
        lookahead: 1,
        norm: norm(42, 14),
        params: learn::init::init(&Arch::Fin.specs(7, 1), 1),
        fin: None,
        fin_steps: 1,
        lead_s: 0.0,
        train: None,
    };
    ModelFile {
        arch: Arch::FinDwh,
        robot: common::robot(),
        joints: fin.joints.clone(),
        dt: 0.05,
        lookahead: 1,
        norm: norm(42, 14),
        params,
        fin: Some(Box::new(fin)),
        fin_steps: 1,
        lead_s: 0.0,
        train: None,
    }
}

#[test]
fn dwh_cases_match_dynonet_in_f64_and_f32() {
    let v = vectors();
    let cases = v["cases"].as_array().expect("cases");
    assert_eq!(cases.len(), 2);
    for case in cases {
        let name = case["name"].as_str().unwrap();
        let model = case_model(case);
        for (dtype, key, tol) in [
            (DType::F64, "float64", 1e-12),
            (DType::F32, "float32", 1e-5),
        ] {
            let refs = &case[key];
            let net = Graph::new(&model, dtype, false).unwrap();
            let x = Var::from_tensor(&tensor(&case["input"], dtype)).unwrap();
            let y = net.forward_augmented(x.as_tensor()).unwrap();
            assert_close(&format!("{name} {key} output"), &y, &refs["output"], tol);
            let loss = y.sqr().unwrap().sum_all().unwrap();
            let want_loss = refs["loss_sum_y2"].as_f64().unwrap();
            let got_loss = loss
                .to_dtype(DType::F64)
                .unwrap()
                .to_scalar::<f64>()
                .unwrap();
            assert!(
                (got_loss - want_loss).abs() <= tol * want_loss.abs(),
                "{name} {key} loss"
            );
            let grads = loss.backward().unwrap();
            assert_close(
                &format!("{name} {key} grad input"),
                grads.get(x.as_tensor()).unwrap(),
                &refs["grad_input"],
                tol,
            );
            assert_eq!(net.vars().len(), 16, "the DWH's 16 tensors are trainable");
            for (pname, var) in net.vars() {
                let g = grads
                    .get(var.as_tensor())
                    .expect("gradient for every tensor");
                assert_close(
                    &format!("{name} {key} grad {pname}"),
                    g,
                    &refs["grad_params"][pname],
                    tol,
                );
            }
        }
    }
}

#[test]
fn lti_unit_matches_dynonet() {
    let v = vectors();
    let u = &v["lti_unit"];
    let op = LtiOp {
        nb: 3,
        na: 2,
        nk: 1,
    };
    let x = Var::from_tensor(&tensor(&u["input"], DType::F64)).unwrap();
    let b = Var::from_tensor(&tensor(&u["params"]["b_coeff"], DType::F64)).unwrap();
    let a = Var::from_tensor(&tensor(&u["params"]["a_coeff"], DType::F64)).unwrap();
    let y = op.apply(&x, &b, &a).unwrap();
    assert_close("lti output", &y, &u["output"], 1e-12);
    let grads = y.sqr().unwrap().sum_all().unwrap().backward().unwrap();
    assert_close(
        "lti grad input",
        grads.get(&x).unwrap(),
        &u["grad_input"],
        1e-12,
    );
    assert_close(
        "lti grad b",
        grads.get(&b).unwrap(),
        &u["grad_params"]["b_coeff"],
        1e-12,
    );
    assert_close(
        "lti grad a",
        grads.get(&a).unwrap(),
        &u["grad_params"]["a_coeff"],
        1e-12,
    );
}

/// Deterministic pseudo-random numbers in (−1, 1) (a 64-bit LCG; no RNG crate needed here).
fn noise(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        })
        .collect()
}

#[test]
fn lti_gradients_match_finite_differences() {
    let (batch, time, inp, out) = (2, 15, 3, 2);
    for (nb, na, nk) in [(2, 2, 0), (3, 2, 1), (1, 3, 2)] {
        let op = LtiOp { nb, na, nk };
        let u = noise(batch * time * inp, 1);
        let b = noise(out * inp * nb, 2);
        // Stable denominators: small coefficients keep the poles inside the unit circle.
        let a: Vec<f64> = noise(out * inp * na, 3).iter().map(|v| 0.3 * v).collect();
        let w = noise(batch * time * out, 4);
        let dev = &Device::Cpu;
        let wt = Tensor::from_vec(w.clone(), (batch, time, out), dev).unwrap();
        let loss = |u: &[f64], b: &[f64], a: &[f64]| -> f64 {
            let y = op
                .apply(
                    &Tensor::from_slice(u, (batch, time, inp), dev).unwrap(),
                    &Tensor::from_slice(b, (out, inp, nb), dev).unwrap(),
                    &Tensor::from_slice(a, (out, inp, na), dev).unwrap(),
                )
                .unwrap();
            (y * &wt)
                .unwrap()
                .sum_all()
                .unwrap()
                .to_scalar::<f64>()
                .unwrap()
        };
        let uv = Var::from_vec(u.clone(), (batch, time, inp), dev).unwrap();
        let bv = Var::from_vec(b.clone(), (out, inp, nb), dev).unwrap();
        let av = Var::from_vec(a.clone(), (out, inp, na), dev).unwrap();
        let y = op.apply(&uv, &bv, &av).unwrap();
        let grads = (y * &wt).unwrap().sum_all().unwrap().backward().unwrap();
        let h = 1e-6;
        for (k, var) in [&uv, &bv, &av].into_iter().enumerate() {
            let g = grads
                .get(var)
                .unwrap()
                .flatten_all()
                .unwrap()
                .to_vec1::<f64>()
                .unwrap();
            for (i, gi) in g.iter().enumerate() {
                let mut args = [u.clone(), b.clone(), a.clone()];
                args[k][i] += h;
                let lp = loss(&args[0], &args[1], &args[2]);
                args[k][i] -= 2.0 * h;
                let lm = loss(&args[0], &args[1], &args[2]);
                let fd = (lp - lm) / (2.0 * h);
                assert!(
                    (fd - gi).abs() <= 1e-7 * (1.0 + fd.abs()),
                    "n_b={nb} n_a={na} n_k={nk} operand {k} entry {i}: analytic {gi} vs fd {fd}"
                );
            }
        }
    }
}
