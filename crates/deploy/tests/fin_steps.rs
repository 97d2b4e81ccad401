//! FIN-DWH with several FIN steps (`ModelFile::fin_steps`) against two identities that need no
//! second implementation: zero weights on the extra predictions give the one-step model, and
//! a model that reads only its second prediction computes what a one-step model does on the
//! window one point later (run j of the FIN reads the window from its point j, restandardised
//! from those channels' statistics). Also: the file keeps the steps, and steps the window has
//! no room for are refused.

use deploy::window::{width, NEXT};
use deploy::{testing, Arch, DeployError, ModelFile, Net, Param};

const N: usize = 3;

/// `m` (one FIN step) with `steps` steps: G1 channel c of `m` moves to `place(c)` (`None`:
/// dropped), every other channel of the wider G1 has zero weights.
fn regrouped(m: &ModelFile, steps: usize, place: impl Fn(usize) -> Option<usize>) -> ModelFile {
    let mut out = m.clone();
    out.fin_steps = steps;
    let specs = out.specs();
    out.params.list = specs
        .iter()
        .map(|s| {
            let old = m.params.find(&s.name).unwrap();
            if !s.name.contains(".G1.") {
                return old.clone();
            }
            // LTI (out, in, order): the input axis is 1.
            let (outs, ins, order) = (s.shape[0], s.shape[1], s.shape[2]);
            let mut data = vec![0f32; outs * ins * order];
            for o in 0..outs {
                for c in 0..old.shape[1] {
                    if let Some(c2) = place(c) {
                        let (src, dst) = ((o * old.shape[1] + c) * order, (o * ins + c2) * order);
                        data[dst..dst + order].copy_from_slice(&old.data[src..src + order]);
                    }
                }
            }
            Param {
                name: s.name.clone(),
                shape: s.shape.clone(),
                data,
            }
        })
        .collect();
    out.check().unwrap();
    out
}

/// Deterministic values in [lo, hi).
fn spread(len: usize, seed: u64, lo: f64, hi: f64) -> Vec<f64> {
    (0..len as u64)
        .map(|i| {
            let x = (i + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ seed.wrapping_mul(0xbf58_476d);
            lo + (hi - lo) * ((x >> 11) as f64 / (1u64 << 53) as f64)
        })
        .collect()
}

fn run(m: &ModelFile, windows: &[f64]) -> Vec<f64> {
    let net = Net::new(m).unwrap();
    let mut y = vec![0.0; windows.len() / net.window_len() * 2 * N];
    net.run(&mut net.workspace(), windows, &mut y).unwrap();
    y
}

fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1e-12f64, |s, v| s.max(v.abs()));
    a.iter().zip(b).fold(0f64, |e, (x, y)| e.max((x - y).abs())) / scale
}

#[test]
fn zero_weights_on_the_extra_steps_give_the_one_step_model() {
    let (k, t) = (3, 40);
    let m1 = testing::model_looking_ahead(Arch::FinDwh, N, k, 5);
    let m3 = regrouped(&m1, 3, Some);
    let w = width(N, k);
    assert_eq!(
        m3.params.find("branch1.G1.b_coeff").unwrap().shape[1],
        w + 6 * N
    );
    let windows = spread(t * w, 1, -1.0, 1.0);
    let (y1, y3) = (run(&m1, &windows), run(&m3, &windows));
    assert!(max_rel(&y3, &y1) < 1e-6, "{:e}", max_rel(&y3, &y1));
}

#[test]
fn the_second_step_is_the_fin_on_the_window_one_point_later() {
    let (k, t) = (2, 40);
    let w = width(N, k);
    let point = 3 * N;
    let mut base = testing::model_looking_ahead(Arch::FinDwh, N, k, 8);
    // Statistics that differ per channel, for the model and its FIN, so a run that read the
    // wrong channels or mapped them with the wrong statistics would show.
    base.norm.in_mean = spread(w, 2, -0.5, 0.5);
    base.norm.in_std = spread(w, 3, 0.5, 2.0);
    let fin = base.fin.as_mut().unwrap();
    fin.norm.in_mean = spread(width(N, 1), 4, -0.3, 0.3);
    fin.norm.in_std = spread(width(N, 1), 5, 0.7, 1.5);
    // Both read only FIN predictions: the one-step model its first (channels w…), the
    // two-step one its second (channels w + 2N…).
    let one = regrouped(&base, 1, |c| (c >= w).then_some(c));
    let mut two = regrouped(&base, 2, |c| (c >= w).then_some(c + 2 * N));
    // The two-step model's channels from point 1 on carry the one-step model's first ones.
    let shift = |v: &[f64], fill: f64| {
        let mut s = vec![fill; w];
        s[point..].copy_from_slice(&v[..w - point]);
        s
    };
    two.norm.in_mean = shift(&one.norm.in_mean, 0.1);
    two.norm.in_std = shift(&one.norm.in_std, 1.3);
    two.check().unwrap();

    let windows = spread(t * w, 6, -1.0, 1.0);
    // The one-step model sees each window from its point 1 on (the rest padded).
    let later: Vec<f64> = windows
        .chunks_exact(w)
        .flat_map(|r| {
            let mut v = r[point..].to_vec();
            v.extend_from_slice(&r[..point]);
            v
        })
        .collect();
    let (y1, y2) = (run(&one, &later), run(&two, &windows));
    // Outputs are residuals on each window's own next point, which the shift moved: compare
    // what the networks added.
    let added = |y: &[f64], ws: &[f64]| -> Vec<f64> {
        y.chunks_exact(2 * N)
            .zip(ws.chunks_exact(w))
            .flat_map(|(y, r)| {
                let next = &r[NEXT * N..(NEXT + 2) * N];
                y.iter().zip(next).map(|(a, b)| a - b).collect::<Vec<_>>()
            })
            .collect()
    };
    let (a1, a2) = (added(&y1, &later), added(&y2, &windows));
    assert!(max_rel(&a2, &a1) < 1e-5, "{:e}", max_rel(&a2, &a1));
    // And the first step matters: the same weights on the first prediction differ.
    let first = regrouped(&base, 2, |c| (c >= w).then_some(c));
    let first = ModelFile {
        norm: two.norm.clone(),
        ..first
    };
    let a0 = added(&run(&first, &windows), &windows);
    assert!(max_rel(&a0, &a1) > 1e-3);
}

#[test]
fn the_file_keeps_the_steps_and_refuses_steps_past_the_window() {
    let m = testing::model_with_fin_steps(Arch::FinDwh, N, 4, 4, 3);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.safetensors");
    m.save(&path).unwrap();
    assert_eq!(ModelFile::load(&path).unwrap(), m);
    // The paper's one step is not written, so such files read as before.
    let one = testing::model_looking_ahead(Arch::FinDwh, N, 4, 3);
    let meta = |m: &ModelFile| String::from_utf8_lossy(&m.to_bytes().unwrap()).to_string();
    assert!(meta(&m).contains("steps"));
    assert!(!meta(&one).contains("steps"));
    for (steps, arch) in [(5, Arch::FinDwh), (0, Arch::FinDwh), (2, Arch::Dwh)] {
        let mut bad = testing::model_looking_ahead(arch, N, 4, 3);
        bad.fin_steps = steps;
        match bad.check() {
            Err(DeployError::Param { name, what }) => {
                assert_eq!(name, "fin.");
                assert!(what.contains(&format!("{steps} step")), "{what}");
            }
            other => panic!("{steps} steps on {arch}: {other:?}"),
        }
    }
}
